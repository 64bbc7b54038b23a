//! The loopback harness of the live-mode tests: simulated drives (with an outage made by
//! dropping fixes), free ports, a TCP server on loopback that replays a log by its own clock,
//! the CLI as a child process and how it is stopped, and NMEA checks.

use deadreckon::log::write_record;
use deadreckon::sample::Record;
use deadreckon::sim::{Scenario, SimConfig, simulate};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream, UdpSocket};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A drive in the crate's log format; fixes with `a ≤ T < b` dropped (the outage).
pub fn drive_text(
    scenario: Scenario,
    minutes: f64,
    seed: u64,
    outage: Option<(f64, f64)>,
) -> String {
    let cfg = SimConfig {
        duration_s: minutes * 60.0,
        ..SimConfig::default()
    };
    let d = simulate(scenario, &cfg, seed).expect("simulated");
    let mut out = Vec::new();
    for r in &d.records {
        if let (Record::Fix(f), Some((a, b))) = (r, outage) {
            if f.t_s >= a && f.t_s < b {
                continue;
            }
        }
        write_record(&mut out, r).expect("written");
    }
    String::from_utf8(out).expect("utf-8")
}

/// A fresh folder for one test.
pub fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("deadreckon-live-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("tmp dir");
    d
}

/// A TCP listener on a free loopback port, and the port.
pub fn loopback_listener() -> (TcpListener, u16) {
    let l = TcpListener::bind("127.0.0.1:0").expect("bind");
    let p = l.local_addr().expect("addr").port();
    (l, p)
}

/// [`serve_log`] on a free loopback port: the port, and the server's thread.
pub fn serve_log_on_loopback(
    text: String,
    pace: f64,
    drop: Option<(f64, f64)>,
    linger: Duration,
) -> (u16, std::thread::JoinHandle<Vec<Instant>>) {
    let (listener, port) = loopback_listener();
    (port, serve_log(listener, text, pace, drop, linger))
}

/// A port that was free a moment ago.
pub fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .expect("bind")
        .local_addr()
        .expect("addr")
        .port()
}

/// A free UDP port, bound: the test's receiver.
pub fn udp_receiver() -> (UdpSocket, u16) {
    let s = UdpSocket::bind("127.0.0.1:0").expect("bind udp");
    let p = s.local_addr().expect("addr").port();
    s.set_read_timeout(Some(Duration::from_millis(200)))
        .expect("timeout");
    (s, p)
}

/// `EXE live ARGS` with stdout and stderr piped (`EXE` is the test crate's
/// `env!("CARGO_BIN_EXE_deadreckon")`).
pub fn spawn_live(exe: &str, args: &[&str]) -> Child {
    Command::new(exe)
        .arg("live")
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("deadreckon runs")
}

/// Sends SIGTERM to a child.
pub fn terminate(c: &Child) {
    // SAFETY: kill(2) on our own child's pid.
    unsafe {
        libc::kill(c.id() as libc::pid_t, libc::SIGTERM);
    }
}

/// Waits for a child with a deadline; kills it past the deadline (and says so).
pub fn wait_for(c: &mut Child, limit: Duration) -> (std::process::ExitStatus, Duration) {
    let t0 = Instant::now();
    loop {
        if let Some(s) = c.try_wait().expect("wait") {
            return (s, t0.elapsed());
        }
        if t0.elapsed() > limit {
            let _ = c.kill();
            panic!("deadreckon live still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// SIGTERM, then the exit status and how long the child took to exit (at most 5 s).
pub fn stop(c: &mut Child) -> (std::process::ExitStatus, Duration) {
    terminate(c);
    wait_for(c, Duration::from_secs(5))
}

/// The child's stdout, whole.
pub fn stdout_of(c: &mut Child) -> String {
    let mut s = String::new();
    if let Some(mut o) = c.stdout.take() {
        o.read_to_string(&mut s).expect("stdout");
    }
    s
}

/// The child's stderr, whole.
pub fn stderr_of(c: &mut Child) -> String {
    let mut s = String::new();
    if let Some(mut e) = c.stderr.take() {
        let _ = e.read_to_string(&mut s);
    }
    s
}

/// `key=value` of the last summary line.
pub fn summary_value(stderr: &str, key: &str) -> Option<u64> {
    let line = stderr.lines().rev().find(|l| l.starts_with("summary:"))?;
    line.split_whitespace()
        .find_map(|kv| kv.strip_prefix(&format!("{key}=")))
        .and_then(|v| v.parse().ok())
}

/// Whether a line is `$...*hh` with the right checksum.
pub fn checksum_ok(line: &str) -> bool {
    let Some(body) = line.strip_prefix('$') else {
        return false;
    };
    let Some((body, cs)) = body.rsplit_once('*') else {
        return false;
    };
    let want = body.bytes().fold(0u8, |a, c| a ^ c);
    u8::from_str_radix(cs.trim_end(), 16).is_ok_and(|c| c == want)
}

/// An RMC's fields: UTC time of day (s), status, FAA mode.
pub fn rmc(line: &str) -> Option<(f64, char, char)> {
    let f: Vec<&str> = line.split(['*', ',']).collect();
    if !f[0].ends_with("RMC") || f[1].len() < 6 {
        return None;
    }
    let t = &f[1];
    let tod = t[0..2].parse::<f64>().ok()? * 3600.0
        + t[2..4].parse::<f64>().ok()? * 60.0
        + t[4..].parse::<f64>().ok()?;
    Some((tod, f[2].chars().next()?, f[12].chars().next()?))
}

/// A GGA's time of day (s) and quality digit.
pub fn gga(line: &str) -> Option<(f64, char)> {
    let f: Vec<&str> = line.split(['*', ',']).collect();
    if !f[0].ends_with("GGA") || f[1].len() < 6 {
        return None;
    }
    let t = &f[1];
    let tod = t[0..2].parse::<f64>().ok()? * 3600.0
        + t[2..4].parse::<f64>().ok()? * 60.0
        + t[4..].parse::<f64>().ok()?;
    Some((tod, f[6].chars().next()?))
}

/// Serves `text` (the crate's log) to TCP clients by its own clock at `pace`×: the lines
/// with `T < drop_at_s` to the first client, which is then disconnected; the lines of the
/// next `drop_len_s` are skipped (the source keeps going while nobody listens), the rest
/// go to the next client. Returns, when everything is sent (the last client stays open
/// `linger`), the instants the connections were accepted.
pub fn serve_log(
    listener: TcpListener,
    text: String,
    pace: f64,
    drop: Option<(f64, f64)>,
    linger: Duration,
) -> std::thread::JoinHandle<Vec<Instant>> {
    std::thread::spawn(move || {
        let (mut conn, _) = listener.accept().expect("accept");
        let mut accepted = vec![Instant::now()];
        let t0 = Instant::now();
        let mut first_t: Option<f64> = None;
        let mut dropped = false;
        for line in text.lines() {
            let t = line.split(',').next().and_then(|x| x.parse::<f64>().ok());
            if let Some(t) = t {
                let t00 = *first_t.get_or_insert(t);
                let due = t0 + Duration::from_secs_f64(((t - t00) / pace).max(0.0));
                let now = Instant::now();
                if due > now {
                    std::thread::sleep(due - now);
                }
                if let Some((at, len)) = drop {
                    if !dropped && t >= at {
                        dropped = true;
                        let _ = conn.shutdown(std::net::Shutdown::Both);
                        // The source goes on while the link is down.
                        let resume = t0 + Duration::from_secs_f64((at + len - t00) / pace);
                        let now = Instant::now();
                        if resume > now {
                            std::thread::sleep(resume - now);
                        }
                        conn = listener.accept().expect("accept again").0;
                        accepted.push(Instant::now());
                    }
                    if dropped && t < at + len {
                        continue;
                    }
                }
            }
            if conn.write_all(line.as_bytes()).is_err() || conn.write_all(b"\n").is_err() {
                return accepted;
            }
        }
        let _ = conn.flush();
        std::thread::sleep(linger);
        accepted
    })
}

/// Lines received on a UDP socket until `until` returns true or `limit` passes.
pub fn udp_lines(
    sock: &UdpSocket,
    limit: Duration,
    mut until: impl FnMut(&[String]) -> bool,
) -> Vec<(Instant, String)> {
    let mut out: Vec<(Instant, String)> = Vec::new();
    let mut plain: Vec<String> = Vec::new();
    let t0 = Instant::now();
    let mut buf = vec![0u8; 65_536];
    while t0.elapsed() < limit {
        if let Ok(n) = sock.recv(&mut buf) {
            let now = Instant::now();
            for l in String::from_utf8_lossy(&buf[..n]).lines() {
                out.push((now, l.to_string()));
                plain.push(l.to_string());
            }
            if until(&plain) {
                break;
            }
        }
    }
    out
}

/// Reads lines from a stream until `n` lines or `limit`.
pub fn read_lines(s: impl Read, n: usize) -> Vec<String> {
    BufReader::new(s)
        .lines()
        .map_while(Result::ok)
        .take(n)
        .collect()
}

/// Connects to a TCP server, retrying while it starts.
pub fn connect_retry(addr: &str, limit: Duration) -> TcpStream {
    let t0 = Instant::now();
    loop {
        match TcpStream::connect(addr) {
            Ok(s) => return s,
            Err(e) if t0.elapsed() > limit => panic!("{addr}: {e}"),
            Err(_) => std::thread::sleep(Duration::from_millis(20)),
        }
    }
}

/// Waits until `p` exists.
pub fn wait_path(p: &Path, limit: Duration) {
    let t0 = Instant::now();
    while std::fs::symlink_metadata(p).is_err() {
        assert!(t0.elapsed() < limit, "{} never appeared", p.display());
        std::thread::sleep(Duration::from_millis(10));
    }
}
