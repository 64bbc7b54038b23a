//! The figures of live mode, measured on loopback (opt-in: `LIVE_FIGURES=1`; they take
//! minutes and depend on the machine's load, so they are reported, and checked against the
//! targets only here). `docs/notes/live.md` records the results.
//!
//! - `forty_times_over_tcp`: a 10-minute drive served at 40× over TCP with a 60 s outage
//!   and one dropped connection: RMC count, flags inside and outside the outage, the
//!   position error at the outage's end against the distance driven since the last fix,
//!   and how soon the output resumes after the source comes back.
//! - `latency_on_loopback`: from sending the line that makes an epoch due to receiving the
//!   epoch's datagram.
//! - `soak_24_hours_at_1000x`: a 24-hour drive at 1000× from a source that disconnects
//!   every 10 minutes of its clock: memory, output rate, no panic.

use super::live;
use common::live::*;
use deadreckon::log::write_record;
use deadreckon::sample::Record;
use deadreckon::sim::{Scenario, SimConfig, simulate};
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

fn enabled() -> bool {
    let on = std::env::var_os("LIVE_FIGURES").is_some();
    if !on {
        eprintln!("LIVE_FIGURES not set: skipped");
    }
    on
}

/// `ddmm.mmmmmm` and a hemisphere to degrees.
fn deg(v: &str, hemi: &str, lat: bool) -> Option<f64> {
    let d = if lat { 2 } else { 3 };
    let x = v[..d].parse::<f64>().ok()? + v[d..].parse::<f64>().ok()? / 60.0;
    Some(if hemi == "S" || hemi == "W" { -x } else { x })
}

fn dist_m(a: (f64, f64), b: (f64, f64)) -> f64 {
    let r = 6_371_000.0;
    let (la1, la2) = (a.0.to_radians(), b.0.to_radians());
    let dla = la2 - la1;
    let dlo = (b.1 - a.1).to_radians();
    let h = (dla / 2.0).sin().powi(2) + la1.cos() * la2.cos() * (dlo / 2.0).sin().powi(2);
    2.0 * r * h.sqrt().asin()
}

fn tod(s: &str) -> Option<f64> {
    Some(
        s.get(0..2)?.parse::<f64>().ok()? * 3600.0
            + s.get(2..4)?.parse::<f64>().ok()? * 60.0
            + s.get(4..)?.parse::<f64>().ok()?,
    )
}

#[test]
#[ignore = "figures: LIVE_FIGURES=1"]
fn forty_times_over_tcp() {
    if !enabled() {
        return;
    }
    let scenario: Scenario = std::env::var("LIVE_SCENARIO")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(Scenario::City);
    let (a, b) = (240.0, 300.0);
    let text = drive_text(scenario, 10.0, 17, Some((a, b)));
    // Truth and the fixes' (T, UTC time of day) from the log.
    let mut truth: Vec<(f64, f64, f64)> = Vec::new();
    let mut fixes: Vec<(f64, f64)> = Vec::new();
    for l in text.lines() {
        let f: Vec<&str> = l.split(',').collect();
        if f.len() > 3 && f[1] == "TRUTH" {
            truth.push((
                f[0].parse().unwrap(),
                f[2].parse().unwrap(),
                f[3].parse().unwrap(),
            ));
        } else if f.len() > 3 && f[1] == "FIX" {
            let hms = f[2]
                .split('T')
                .nth(1)
                .unwrap()
                .trim_end_matches('Z')
                .replace(':', "");
            fixes.push((f[0].parse().unwrap(), tod(&hms).unwrap()));
        }
    }
    let (sport, server) =
        serve_log_on_loopback(text, 40.0, Some((420.0, 3.0)), Duration::from_millis(500));
    let (rx, uport) = udp_receiver();
    let mut c = live(&[
        "--in",
        &format!("tcp://127.0.0.1:{sport}"),
        "--out",
        &format!("udp://127.0.0.1:{uport}"),
    ]);
    let got = udp_lines(&rx, Duration::from_secs(40), |l| {
        l.iter().filter(|s| s.contains("RMC")).count() >= 600
    });
    let accepted = server.join().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let (st, _) = stop(&mut c);
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    // (UTC tod, status, mode, lat, lon) per RMC, and GGA quality by time.
    let mut rmcs = Vec::new();
    let mut ggaq = std::collections::HashMap::new();
    for (_, l) in &got {
        let f: Vec<&str> = l.split(['*', ',']).collect();
        if f[0].ends_with("RMC") && f[1].len() >= 6 && !f[3].is_empty() {
            rmcs.push((
                tod(f[1]).unwrap(),
                f[2].to_string(),
                f[12].to_string(),
                deg(f[3], f[4], true).unwrap(),
                deg(f[5], f[6], false).unwrap(),
            ));
        } else if f[0].ends_with("GGA") && f[1].len() >= 6 {
            ggaq.insert(f[1].to_string(), f[6].to_string());
        }
    }
    let last_before = fixes.iter().rfind(|(t, _)| *t < a).copied().unwrap();
    let first_after = fixes.iter().find(|(t, _)| *t >= b).copied().unwrap();
    // UTC of T = a (the first fix dropped) and of the first fix back.
    let (ua, ub) = (last_before.1 + (a - last_before.0).round(), first_after.1);
    let start_tod = fixes[0].1;
    let mut inside = (0, 0);
    let mut outside = (0, 0);
    let mut outside_dr = Vec::new();
    for (t, st, mode, _, _) in &rmcs {
        let q = ggaq
            .get(&format!(
                "{:02}{:02}{:05.2}",
                (*t / 3600.0) as u32,
                ((*t % 3600.0) / 60.0) as u32,
                t % 60.0
            ))
            .cloned()
            .unwrap_or_default();
        if *t >= ua && *t < ub {
            inside.0 += 1;
            if mode == "E" && q == "6" {
                inside.1 += 1;
            }
        } else if *t >= start_tod + 30.0 {
            outside.0 += 1;
            if mode == "E" || q == "6" {
                outside.1 += 1;
                outside_dr.push((*t - start_tod, st.clone()));
            }
        }
    }
    // The last epoch inside the outage against the truth at its time.
    let (t_end, _, _, lat, lon) = rmcs.iter().rfind(|r| r.0 < ub).cloned().unwrap();
    let t_log = last_before.0 + (t_end - last_before.1);
    let at = |t: f64| -> (f64, f64) {
        let i = truth
            .partition_point(|x| x.0 <= t)
            .clamp(1, truth.len() - 1);
        let (p, q) = (truth[i - 1], truth[i]);
        let w = ((t - p.0) / (q.0 - p.0)).clamp(0.0, 1.0);
        (p.1 + w * (q.1 - p.1), p.2 + w * (q.2 - p.2))
    };
    let mut driven = 0.0;
    let mut prev = at(last_before.0);
    for x in truth.iter().filter(|x| x.0 > last_before.0 && x.0 < t_log) {
        driven += dist_m(prev, (x.1, x.2));
        prev = (x.1, x.2);
    }
    driven += dist_m(prev, at(t_log));
    let err_m = dist_m((lat, lon), at(t_log));
    let resume = accepted.get(1).and_then(|t0| {
        got.iter()
            .find(|(t, _)| t > t0)
            .map(|(t, _)| t.duration_since(*t0))
    });
    let n_rmc = got.iter().filter(|(_, l)| l.contains("RMC,")).count();
    eprintln!(
        "{scenario}: RMC {n_rmc}; inside the outage {} of {} E with GGA 6; outside (after 30 s) {} of {} E {:?}; end of outage: error {err_m:.1} m after {driven:.0} m driven = {:.2} %; output resumed {resume:?} after the reconnection\n{err}",
        inside.1,
        inside.0,
        outside.1,
        outside.0,
        outside_dr,
        100.0 * err_m / driven
    );
    assert!(n_rmc >= 540);
    assert!(inside.0 >= 55, "{} epochs inside", inside.0);
    assert_eq!(inside.0, inside.1);
    assert!(err_m <= 0.015 * driven);
    assert!(resume.is_some_and(|d| d < Duration::from_secs(1)));
}

#[test]
#[ignore = "figures: LIVE_FIGURES=1"]
fn latency_on_loopback() {
    if !enabled() {
        return;
    }
    let text = drive_text(Scenario::City, 1.0, 23, None);
    let port = free_port();
    let (rx, uport) = udp_receiver();
    let mut c = live(&[
        "--in",
        &format!("tcp-listen://127.0.0.1:{port}"),
        "--out",
        &format!("udp://127.0.0.1:{uport}"),
        // 10 Hz: about 600 epochs, so that the p99 is not the largest of 61.
        "--rate",
        "10",
    ]);
    let mut s = connect_retry(&format!("127.0.0.1:{port}"), Duration::from_secs(5));
    s.set_nodelay(true).unwrap();
    let sent: Arc<Mutex<Vec<Instant>>> = Arc::default();
    let done = Arc::new(AtomicBool::new(false));
    let recv = {
        let (sent, done) = (sent.clone(), done.clone());
        std::thread::spawn(move || {
            let mut lat = Vec::new();
            let mut buf = vec![0u8; 65_536];
            while !done.load(Ordering::SeqCst) {
                if rx.recv(&mut buf).is_ok() {
                    let now = Instant::now();
                    if let Some(t) = sent.lock().unwrap().last() {
                        lat.push(now.duration_since(*t));
                    }
                }
            }
            lat
        })
    };
    // Real time: each line at its own T.
    let t0 = Instant::now();
    let mut first = None;
    for l in text.lines() {
        let Some(t) = l.split(',').next().and_then(|x| x.parse::<f64>().ok()) else {
            continue;
        };
        let t00 = *first.get_or_insert(t);
        let due = t0 + Duration::from_secs_f64(t - t00);
        let now = Instant::now();
        if due > now {
            std::thread::sleep(due - now);
        }
        let mut g = sent.lock().unwrap();
        s.write_all(l.as_bytes()).unwrap();
        s.write_all(b"\n").unwrap();
        g.push(Instant::now());
    }
    std::thread::sleep(Duration::from_millis(300));
    done.store(true, Ordering::SeqCst);
    let mut lat = recv.join().unwrap();
    let (st, _) = stop(&mut c);
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    lat.sort();
    let p = |q: f64| lat[((lat.len() as f64 * q).ceil() as usize).clamp(1, lat.len()) - 1];
    eprintln!(
        "latency over {} epochs: p50 {:?} p99 {:?} max {:?}\n{err}",
        lat.len(),
        p(0.5),
        p(0.99),
        lat[lat.len() - 1]
    );
    assert!(lat.len() >= 550);
    assert!(p(0.99) <= Duration::from_millis(2));
}

#[test]
#[ignore = "figures: LIVE_FIGURES=1"]
fn soak_24_hours_at_1000x() {
    if !enabled() {
        return;
    }
    let hours: f64 = std::env::var("LIVE_SOAK_HOURS")
        .ok()
        .and_then(|h| h.parse().ok())
        .unwrap_or(24.0);
    let pace = 1000.0;
    let chunk_s: f64 = 4.0 * 3600.0;
    let cfg = SimConfig {
        duration_s: chunk_s.min(hours * 3600.0),
        ..SimConfig::default()
    };
    let drive = simulate(Scenario::Mixed, &cfg, 31).expect("simulated");
    let (listener, sport) = loopback_listener();
    let (rx, uport) = udp_receiver();
    let finished = Arc::new(AtomicBool::new(false));
    let server = {
        let finished = finished.clone();
        std::thread::spawn(move || {
            let mut conns = 0u32;
            let (mut conn, _) = listener.accept().unwrap();
            conns += 1;
            let t0 = Instant::now();
            let mut next_drop = 600.0;
            let mut buf = Vec::with_capacity(1 << 16);
            let chunks = (hours * 3600.0 / chunk_s).ceil() as u32;
            for k in 0..chunks {
                let shift = f64::from(k) * chunk_s;
                for r in &drive.records {
                    let mut r = r.clone();
                    let t = r.t_s() + shift;
                    if t > hours * 3600.0 || finished.load(Ordering::Relaxed) {
                        break;
                    }
                    match &mut r {
                        Record::Fix(f) => {
                            f.t_s = t;
                            f.utc = f.utc.map(|u| u + chrono::Duration::seconds(shift as i64));
                        }
                        Record::Mag { t_s, .. }
                        | Record::Acc { t_s, .. }
                        | Record::Gyr { t_s, .. }
                        | Record::Spd { t_s, .. }
                        | Record::Heading { t_s, .. } => *t_s = t,
                        Record::Truth(x) => x.t_s = t,
                    }
                    write_record(&mut buf, &r).unwrap();
                    if buf.len() > 8192 || t >= next_drop {
                        let due = t0 + Duration::from_secs_f64(t / pace);
                        let now = Instant::now();
                        if due > now {
                            std::thread::sleep(due - now);
                        }
                        if conn.write_all(&buf).is_err() {
                            conn = listener.accept().unwrap().0;
                            conns += 1;
                        }
                        buf.clear();
                    }
                    if t >= next_drop {
                        // The source drops; the data after it waits for the reconnection.
                        let _ = conn.shutdown(std::net::Shutdown::Both);
                        conn = listener.accept().unwrap().0;
                        conns += 1;
                        next_drop += 600.0;
                    }
                }
            }
            let _ = conn.write_all(&buf);
            std::thread::sleep(Duration::from_millis(500));
            conns
        })
    };
    let mut c = live(&[
        "--in",
        &format!("tcp://127.0.0.1:{sport}"),
        "--out",
        &format!("udp://127.0.0.1:{uport}"),
    ]);
    let pid = c.id();
    let rss = || -> u64 {
        std::fs::read_to_string(format!("/proc/{pid}/status"))
            .ok()
            .and_then(|s| {
                s.lines()
                    .find(|l| l.starts_with("VmRSS:"))
                    .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
            })
            .unwrap_or(0)
    };
    let mut windows: Vec<(u64, u64)> = Vec::new();
    let mut count = 0u64;
    let mut buf = vec![0u8; 65_536];
    let mut w0 = Instant::now();
    while !server.is_finished() {
        if rx.recv(&mut buf).is_ok() {
            count += 1;
        }
        if w0.elapsed() >= Duration::from_secs(2) {
            windows.push((count, rss()));
            count = 0;
            w0 = Instant::now();
        }
    }
    let conns = server.join().unwrap();
    let (st, _) = stop(&mut c);
    let err = stderr_of(&mut c);
    assert!(windows.len() >= 4, "too short: {} windows", windows.len());
    let steady = &windows[1..windows.len() - 1];
    let (rmin, rmax) = steady
        .iter()
        .fold((u64::MAX, 0), |(a, b), w| (a.min(w.1), b.max(w.1)));
    let (emin, emax) = steady
        .iter()
        .fold((u64::MAX, 0), |(a, b), w| (a.min(w.0), b.max(w.0)));
    eprintln!(
        "soak {hours} h at {pace}×: {conns} connections; epochs per 2 s window {emin}–{emax}; RSS {rmin}–{rmax} kB over {} windows\n{err}",
        steady.len()
    );
    assert!(st.success(), "{err}");
    assert!(!err.contains("panicked"));
    assert!(
        rmax <= rmin + rmin / 10 + 1024,
        "memory grew: {rmin} → {rmax} kB"
    );
    assert!(emin * 10 >= emax * 8, "output rate unsteady: {emin}–{emax}");
}
