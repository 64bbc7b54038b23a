//! Live mode through the command line, on loopback, with short simulated drives: outages
//! flagged, sources that drop and come back, garbage counted, slow clients dropped, a pty,
//! a serial device that disappears, SIGTERM. Everything here is fast; the gpsd, gpsfake and
//! pynmea2 tests are in `tests/live/gpsd.rs` (opt-in).

use super::live;
use common::live::*;
use deadreckon::sim::Scenario;
use std::io::{Read, Write};
use std::net::UdpSocket;
use std::time::{Duration, Instant};

/// UTC time of day of the simulator's start (08:00:00).
const START_TOD_S: f64 = 8.0 * 3600.0;

#[test]
fn file_in_file_out_flags_the_outage_and_nothing_else() {
    let dir = tmpdir("file");
    let log = dir.join("drive.log");
    // Fixes with 100 ≤ T < 140 dropped: UTC 08:01:40 to 08:02:20 has none.
    std::fs::write(
        &log,
        drive_text(Scenario::Highway, 3.0, 11, Some((100.0, 140.0))),
    )
    .unwrap();
    let out = dir.join("out.nmea");
    let mut c = live(&[
        "--in",
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let (st, _) = wait_for(&mut c, Duration::from_secs(60));
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.lines().all(checksum_ok),
        "a sentence with a bad checksum"
    );
    assert!(text.ends_with("\r\n"));
    let rmcs: Vec<(f64, char, char)> = text.lines().filter_map(rmc).collect();
    let ggas: Vec<(f64, char)> = text.lines().filter_map(gga).collect();
    assert_eq!(rmcs.len(), ggas.len());
    assert!(rmcs.len() >= 178, "{} RMC", rmcs.len());
    let (a, b) = (START_TOD_S + 100.0, START_TOD_S + 140.0);
    // The filter holds its fixes while it starts (standing, then the first seconds of
    // driving until a reset settles it): checked from T = 30 s.
    let t_moving = START_TOD_S + 30.0;
    let mut inside = 0;
    for ((t, st, mode), (tg, q)) in rmcs.iter().zip(&ggas) {
        assert!((t - tg).abs() < 1e-6);
        if *t >= a && *t < b {
            inside += 1;
            assert_eq!(
                (*st, *mode, *q),
                ('A', 'E', '6'),
                "inside the outage at {t}"
            );
        } else if *t >= t_moving && (*t < a || *t >= b + 1.0) {
            // After the start (standing still, the filter holds its fixes) and outside the
            // outage and the one epoch that confirms the first fix back.
            assert_eq!(
                (*st, *mode, *q),
                ('A', 'A', '1'),
                "outside the outage at {t}"
            );
        }
    }
    assert!(inside >= 39, "{inside} epochs inside");
    // Every epoch has its RMC (the first ones, before any UTC, with empty times).
    let all_rmc = text.lines().filter(|l| l.contains("RMC,")).count() as u64;
    assert_eq!(summary_value(&err, "epochs"), Some(all_rmc));
    assert_eq!(summary_value(&err, "rejected"), Some(0));
    // Batch run: nothing dropped.
    assert_eq!(summary_value(&err, "out0_dropped"), Some(0));
}

#[test]
fn tcp_source_drops_and_comes_back() {
    let text = drive_text(Scenario::City, 2.0, 5, None);
    // 40× its own clock; the link drops at T = 50 s for 4 s of the source's clock.
    let (port, server) =
        serve_log_on_loopback(text, 40.0, Some((50.0, 4.0)), Duration::from_millis(300));
    let (rx, rx_port) = udp_receiver();
    let mut c = live(&[
        "--in",
        &format!("tcp://127.0.0.1:{port}"),
        "--out",
        &format!("udp://127.0.0.1:{rx_port}"),
    ]);
    let got = udp_lines(&rx, Duration::from_secs(20), |l| {
        l.iter().filter(|s| s.contains("RMC")).count() >= 110
    });
    server.join().unwrap();
    let (st, took) = stop(&mut c);
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    assert!(took < Duration::from_secs(2), "{took:?}");
    // The drop, and the end of the source (the client may reconnect once more before the
    // server's listener closes).
    assert!(
        summary_value(&err, "in0_connects").unwrap_or(0) >= 2,
        "{err}"
    );
    assert!(summary_value(&err, "in0_drops").unwrap_or(0) >= 1, "{err}");
    let rmc_n = got.iter().filter(|(_, l)| l.contains("RMC")).count();
    // 120 s of drive, of which 4 s never sent: every epoch is still written (the missing
    // stretch dead reckoned).
    assert!(rmc_n >= 110, "{rmc_n} RMC\n{err}");
    assert!(got.iter().all(|(_, l)| checksum_ok(l)));
}

#[test]
fn the_position_goes_on_when_every_input_falls_silent() {
    // A source that sends 30 s of a drive at 30× and then nothing, the link kept open (a
    // receiver in a tunnel that sends no fixes, and no sensors).
    let text: String = drive_text(Scenario::Highway, 1.0, 6, None)
        .lines()
        .filter(|l| {
            !l.contains(",MAG,")
                && !l.contains(",ACC,")
                && !l.contains(",GYR,")
                && !l.contains(",SPD,")
        })
        .filter(|l| {
            l.split(',')
                .next()
                .and_then(|t| t.parse::<f64>().ok())
                .is_none_or(|t| t < 30.0)
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let (port, server) = serve_log_on_loopback(text, 30.0, None, Duration::from_secs(4));
    let mut c = live(&["--in", &format!("tcp://127.0.0.1:{port}"), "--emit", "json"]);
    server.join().unwrap();
    let (st, _) = stop(&mut c);
    let out = stdout_of(&mut c);
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    let tpv: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    // About 4 s of silence on the host clock: at least 3 epochs written by the clock, dead
    // reckoned, the position still moving.
    let clock = summary_value(&err, "clock_epochs").unwrap();
    assert!(clock >= 3, "{clock} clock epochs\n{err}");
    let tail = &tpv[tpv.len() - clock as usize..];
    for w in tail.windows(2) {
        assert_eq!(w[1]["status"], 5, "{}", w[1]);
        assert_ne!(w[0]["lat"], w[1]["lat"], "the position stopped");
    }
}

/// `$body*hh`.
fn sentence(body: &str) -> String {
    let cs = body.bytes().fold(0u8, |a, b| a ^ b);
    format!("${body}*{cs:02X}\r\n")
}

/// `ddmm.mmmm,N` / `dddmm.mmmm,E`.
fn nmea_angle(deg: f64, lat: bool) -> String {
    let a = deg.abs();
    let d = a.floor();
    let m = (a - d) * 60.0;
    let h = match (lat, deg < 0.0) {
        (true, false) => "N",
        (true, true) => "S",
        (false, false) => "E",
        (false, true) => "W",
    };
    if lat {
        format!("{:02}{:07.4},{h}", d as u32, m)
    } else {
        format!("{:03}{:07.4},{h}", d as u32, m)
    }
}

#[test]
fn a_receiver_and_sensors_on_another_clock_are_merged() {
    use chrono::Timelike;
    use deadreckon::sample::Record;
    use deadreckon::sim::{SimConfig, simulate};
    // A receiver (plain NMEA, UTC) over TCP and motion sensors (the crate's log, T from the
    // logger's start) over UDP, both sent in their own time at 4× (network sources are
    // taken to run at 1×, so a pace biases the alignment by a part of the fix spacing; at 4×
    // every summary count but `reordered` is the same as at 2×).
    let cfg = SimConfig {
        duration_s: 20.0,
        ..SimConfig::default()
    };
    let d = simulate(Scenario::City, &cfg, 12).unwrap();
    let pace = 4.0;
    let mut nmea: Vec<(f64, String)> = Vec::new();
    let mut sensors: Vec<(f64, String)> = Vec::new();
    for r in &d.records {
        match r {
            Record::Fix(f) => {
                let u = f.utc.unwrap();
                let hms = format!("{:02}{:02}{:02}.00", u.hour(), u.minute(), u.second());
                let pos = format!(
                    "{},{}",
                    nmea_angle(f.lat_deg, true),
                    nmea_angle(f.lon_deg, false)
                );
                let kn = f.speed_mps.unwrap_or(0.0) * 3600.0 / 1852.0;
                let mut s = sentence(&format!(
                    "GPGGA,{hms},{pos},1,09,0.9,{:.1},M,47.0,M,,",
                    f.alt_m.unwrap_or(500.0)
                ));
                s.push_str(&sentence(&format!(
                    "GPRMC,{hms},A,{pos},{kn:.2},{:.1},{},,,A",
                    f.course_deg.unwrap_or(0.0),
                    u.format("%d%m%y")
                )));
                nmea.push((f.t_s, s));
            }
            Record::Truth(_) => {}
            r => {
                let mut line = Vec::new();
                deadreckon::log::write_record(&mut line, r).unwrap();
                sensors.push((r.t_s(), String::from_utf8(line).unwrap()));
            }
        }
    }
    let (listener, tport) = loopback_listener();
    let uport = {
        let s = UdpSocket::bind("127.0.0.1:0").unwrap();
        s.local_addr().unwrap().port()
    };
    let mut c = live(&[
        "--in",
        &format!("tcp://127.0.0.1:{tport}"),
        "--in",
        &format!("udp://127.0.0.1:{uport}"),
        "--emit",
        "json",
    ]);
    let (mut conn, _) = listener.accept().unwrap();
    let t0 = Instant::now() + Duration::from_millis(100);
    let rx = std::thread::spawn(move || {
        for (t, s) in nmea {
            let due = t0 + Duration::from_secs_f64(t / pace);
            std::thread::sleep(due.saturating_duration_since(Instant::now()));
            conn.write_all(s.as_bytes()).unwrap();
        }
        std::thread::sleep(Duration::from_millis(300));
    });
    let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
    for (t, s) in sensors {
        let due = t0 + Duration::from_secs_f64(t / pace);
        std::thread::sleep(due.saturating_duration_since(Instant::now()));
        tx.send_to(s.as_bytes(), ("127.0.0.1", uport)).unwrap();
    }
    rx.join().unwrap();
    let (st, _) = stop(&mut c);
    let out = stdout_of(&mut c);
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    assert!(
        err.contains("in0_format=nmea") && err.contains("in1_format=log"),
        "{err}"
    );
    let speed = summary_value(&err, "speed_accepted").unwrap();
    let records = summary_value(&err, "in1_records").unwrap();
    // The sensors are fused (moved onto the receiver's UTC): a quarter of the records are
    // speed samples; few are lost to the alignment or the reorder window.
    assert!(
        speed * 5 >= records,
        "{speed} speed samples of {records}\n{err}"
    );
    assert!(speed >= 300, "{err}");
    let lost = summary_value(&err, "unaligned").unwrap() + summary_value(&err, "late").unwrap();
    assert!(lost * 20 <= records, "{lost} of {records} lost\n{err}");
    // The epochs are on whole UTC seconds (the receiver's clock), GNSS + sensors.
    let tpv: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let fused = tpv.iter().filter(|v| v["status"] == 6).count();
    assert!(fused >= 10, "{fused} GNSS+DR epochs\n{out}\n{err}");
    assert!(
        tpv.iter()
            .filter_map(|v| v["time"].as_str())
            .all(|t| t.ends_with(".000Z")),
        "{out}"
    );
}

#[test]
fn garbage_binary_and_partial_lines_are_counted_and_the_rest_used() {
    let text = drive_text(Scenario::City, 1.0, 2, None);
    let mut dirty = Vec::new();
    for (i, l) in text.lines().enumerate() {
        match i % 97 {
            13 => dirty.extend_from_slice(b"\x00\xff\xfe binary \x01\x02\n"),
            29 => dirty.extend_from_slice(b"garbage, not a record\n"),
            41 => dirty.extend_from_slice(&l.as_bytes()[..l.len() / 2]),
            _ => {}
        }
        dirty.extend_from_slice(l.as_bytes());
        dirty.push(b'\n');
    }
    let dir = tmpdir("garbage");
    let out = dir.join("out.csv");
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_deadreckon"))
        .args([
            "live",
            "--in",
            "-",
            "--emit",
            "csv",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdin(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    c.stdin.take().unwrap().write_all(&dirty).unwrap();
    let (st, _) = wait_for(&mut c, Duration::from_secs(30));
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    let rejected = summary_value(&err, "rejected").unwrap();
    // Every bad line is counted; a half line glued to the next is one bad line.
    let bad = dirty.split(|b| *b == b'\n').count() as u64 - text.lines().count() as u64 - 1;
    assert!(
        rejected >= bad,
        "{rejected} rejected, {bad} bad lines\n{err}"
    );
    assert!(rejected <= 2 * bad + 2);
    let csv = std::fs::read_to_string(&out).unwrap();
    assert!(csv.starts_with("time,lat,lon,heading_deg,"));
    assert!(csv.lines().count() >= 55, "{} rows", csv.lines().count());
}

#[test]
fn a_client_that_stops_reading_is_dropped_and_the_others_continue() {
    let dir = tmpdir("slow");
    let log = dir.join("drive.log");
    std::fs::write(&log, drive_text(Scenario::City, 2.0, 3, None)).unwrap();
    let port = free_port();
    let addr = format!("127.0.0.1:{port}");
    let mut c = live(&[
        "--in",
        log.to_str().unwrap(),
        "--pace",
        "40",
        "--rate",
        "50",
        "--out",
        &format!("tcp-listen://{addr}"),
    ]);
    let slow = connect_retry(&addr, Duration::from_secs(5));
    // A small receive window, so that the kernel's buffers fill soon.
    {
        use std::os::unix::io::AsRawFd;
        let v: libc::c_int = 2048;
        // SAFETY: setsockopt on our own socket with a c_int value.
        unsafe {
            libc::setsockopt(
                slow.as_raw_fd(),
                libc::SOL_SOCKET,
                libc::SO_RCVBUF,
                (&v as *const libc::c_int).cast(),
                std::mem::size_of::<libc::c_int>() as libc::socklen_t,
            );
        }
    }
    let fast = connect_retry(&addr, Duration::from_secs(5));
    let reader = std::thread::spawn(move || {
        let mut n = 0usize;
        let mut buf = vec![0u8; 1 << 16];
        let mut f = fast;
        while let Ok(k) = f.read(&mut buf) {
            if k == 0 {
                break;
            }
            n += buf[..k].iter().filter(|b| **b == b'\n').count();
        }
        n
    });
    let (st, _) = wait_for(&mut c, Duration::from_secs(60));
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    let lines = reader.join().unwrap();
    drop(slow);
    assert_eq!(summary_value(&err, "out0_clients"), Some(2), "{err}");
    assert_eq!(
        summary_value(&err, "out0_clients_dropped"),
        Some(1),
        "{err}"
    );
    // The reading client got the epochs written after it connected: ~50 Hz × 120 s.
    let epochs = summary_value(&err, "epochs").unwrap() as usize;
    assert!(
        lines >= 4 * (epochs - 100),
        "{lines} lines of {epochs} epochs\n{err}"
    );
}

#[test]
fn pty_output_and_a_serial_device_that_disappears() {
    use deadreckon::live::Pty;
    let dir = tmpdir("pty");
    let dev = dir.join("gps-in");
    let outp = dir.join("gps-out");
    let text = drive_text(Scenario::City, 1.0, 4, None);
    let lines: Vec<String> = text.lines().map(str::to_string).collect();
    // A receiver on a pseudo-terminal standing in for a serial port.
    let mut a = Pty::open().unwrap();
    a.link(&dev).unwrap();
    let mut c = live(&[
        "--in",
        &format!("serial:{}@115200", dev.display()),
        "--out",
        &format!("pty:{}", outp.display()),
    ]);
    wait_path(&outp, Duration::from_secs(5));
    let reader = std::thread::spawn({
        let outp = outp.clone();
        move || {
            let f = std::fs::File::open(&outp).unwrap();
            read_lines(f, 80)
        }
    });
    let write_part = |p: &Pty, part: &[String]| {
        let mut m = p.master();
        for l in part {
            let mut s = l.clone();
            s.push('\n');
            // Non-blocking master: retry while the reader catches up.
            let mut rest = s.as_bytes();
            while !rest.is_empty() {
                match m.write(rest) {
                    Ok(n) => rest = &rest[n..],
                    Err(_) => std::thread::sleep(Duration::from_millis(1)),
                }
            }
            if l.contains(",FIX,") {
                std::thread::sleep(Duration::from_millis(10));
            }
        }
    };
    let half = lines.len() / 2;
    std::thread::sleep(Duration::from_millis(300));
    write_part(&a, &lines[..half]);
    std::thread::sleep(Duration::from_millis(200));
    // The device goes away, and comes back as another pty behind the same path.
    drop(a);
    std::thread::sleep(Duration::from_millis(300));
    let mut b = Pty::open().unwrap();
    b.link(&dev).unwrap();
    std::thread::sleep(Duration::from_millis(800));
    write_part(&b, &lines[half..]);
    let got = reader.join().unwrap();
    let (st, _) = stop(&mut c);
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    assert_eq!(got.len(), 80, "{err}");
    assert!(got.iter().all(|l| checksum_ok(l)), "{got:?}");
    assert!(summary_value(&err, "in0_connects").unwrap() >= 2, "{err}");
    assert!(summary_value(&err, "in0_drops").unwrap() >= 1, "{err}");
    drop(b);
}

#[test]
fn sigterm_flushes_and_exits_zero_within_a_second() {
    let port = free_port();
    let mut c = live(&["--in", &format!("tcp-listen://127.0.0.1:{port}"), "--stats"]);
    let mut s = connect_retry(&format!("127.0.0.1:{port}"), Duration::from_secs(5));
    let text = drive_text(Scenario::City, 0.5, 1, None);
    s.write_all(text.as_bytes()).unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let (st, took) = stop(&mut c);
    let out = stdout_of(&mut c);
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    assert!(took < Duration::from_secs(1), "{took:?}");
    assert!(
        out.lines().filter(|l| l.contains("RMC")).count() >= 29,
        "{out}"
    );
    assert!(summary_value(&err, "epochs").unwrap() >= 29, "{err}");
}

#[test]
fn udp_input_without_line_ends_and_json_output() {
    let port = {
        let s = UdpSocket::bind("127.0.0.1:0").unwrap();
        s.local_addr().unwrap().port()
    };
    let mut c = live(&["--in", &format!("udp://127.0.0.1:{port}"), "--emit", "json"]);
    std::thread::sleep(Duration::from_millis(300));
    let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
    // A receiver sending one sentence per datagram, no CR LF: 20 epochs, 10 Hz.
    for k in 0..20u32 {
        let lat = 4808.0 + f64::from(k) * 0.001;
        for body in [
            format!(
                "GPGGA,0800{:02}.00,{lat:.4},N,01134.5360,E,1,08,0.9,520.0,M,47.0,M,,",
                k
            ),
            format!(
                "GPRMC,0800{:02}.00,A,{lat:.4},N,01134.5360,E,3.6,0.0,010626,,,A",
                k
            ),
        ] {
            let cs = body.bytes().fold(0u8, |a, b| a ^ b);
            tx.send_to(format!("${body}*{cs:02X}").as_bytes(), ("127.0.0.1", port))
                .unwrap();
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_millis(300));
    let (st, _) = stop(&mut c);
    let out = stdout_of(&mut c);
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    let tpv: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    assert!(tpv.len() >= 18, "{out}\n{err}");
    let with_fix: Vec<&serde_json::Value> = tpv.iter().filter(|v| v["lat"].is_number()).collect();
    assert!(with_fix.len() >= 15, "{out}");
    for v in &with_fix {
        assert_eq!(v["class"], "TPV");
        assert_eq!(v["status"], 1);
        assert_eq!(v["mode"], 3);
        for k in ["time", "track", "speed", "eph", "epx", "epy"] {
            assert!(!v[k].is_null(), "{k} missing: {v}");
        }
        assert!(v["deadreckon"]["radius95_m"].is_number());
        assert!(v["deadreckon"]["since_fix_s"].is_number());
    }
    assert_eq!(summary_value(&err, "rejected"), Some(0), "{err}");
}

#[test]
fn gpsd_input_watches_with_nmea_and_skips_gpsd_json() {
    let (listener, port) = loopback_listener();
    let server = std::thread::spawn(move || {
        let (mut s, _) = listener.accept().unwrap();
        s.write_all(b"{\"class\":\"VERSION\",\"release\":\"3.22\",\"proto_major\":3,\"proto_minor\":14}\r\n")
            .unwrap();
        let mut cmd = [0u8; 256];
        let n = s.read(&mut cmd).unwrap();
        let cmd = String::from_utf8_lossy(&cmd[..n]).to_string();
        s.write_all(b"{\"class\":\"DEVICES\",\"devices\":[]}\r\n{\"class\":\"WATCH\",\"enable\":true,\"nmea\":true}\r\n")
            .unwrap();
        for k in 0..15u32 {
            let lat = 4808.0 + f64::from(k) * 0.001;
            for body in [
                format!(
                    "GPRMC,0800{:02}.00,A,{lat:.4},N,01134.5360,E,3.6,0.0,010626,,,A",
                    k
                ),
                format!(
                    "GPGGA,0800{:02}.00,{lat:.4},N,01134.5360,E,1,08,0.9,520.0,M,47.0,M,,",
                    k
                ),
            ] {
                let cs = body.bytes().fold(0u8, |a, b| a ^ b);
                s.write_all(format!("${body}*{cs:02X}\r\n").as_bytes())
                    .unwrap();
            }
            std::thread::sleep(Duration::from_millis(30));
        }
        std::thread::sleep(Duration::from_millis(300));
        cmd
    });
    let mut c = live(&["--in", &format!("gpsd://127.0.0.1:{port}")]);
    let cmd = server.join().unwrap();
    let (st, _) = stop(&mut c);
    let out = stdout_of(&mut c);
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    assert!(
        cmd.starts_with("?WATCH={\"enable\":true,\"nmea\":true}"),
        "{cmd}"
    );
    assert_eq!(summary_value(&err, "in0_gpsd_json"), Some(3), "{err}");
    assert_eq!(summary_value(&err, "rejected"), Some(0), "{err}");
    let fixes = out
        .lines()
        .filter_map(rmc)
        .filter(|(_, s, _)| *s == 'A')
        .count();
    assert!(fixes >= 12, "{out}\n{err}");
}

#[test]
fn bad_specs_are_usage_errors() {
    for args in [
        vec!["--in", "ftp://x:1"],
        vec!["--in", "tcp://nohost"],
        vec!["--in", "-", "--rate", "0"],
        vec!["--in", "-", "--out", "tcp://x:1"],
        vec!["--in", "-", "--pace", "-1"],
    ] {
        let mut c = live(&args);
        let (st, _) = wait_for(&mut c, Duration::from_secs(5));
        let err = stderr_of(&mut c);
        assert_eq!(st.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    let t = Instant::now();
    let mut c = live(&["--in", "/nonexistent/drive.log"]);
    let (st, _) = wait_for(&mut c, Duration::from_secs(5));
    assert_eq!(st.code(), Some(1));
    assert!(t.elapsed() < Duration::from_secs(5));
}
