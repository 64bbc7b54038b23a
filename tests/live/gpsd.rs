//! Live mode against real components (opt-in: `LIVE_GPSD=1`, with gpsd and gpsd-clients
//! installed, `GPSD_LOGS` for gpsfake's log, network for pynmea2; `.ci/run` sets them up).
//!
//! - A drive served over TCP (and over a pty) → `live` → NMEA over UDP (a pty) → gpsd →
//!   `gpspipe -w`: TPV reports with gpsd's dead-reckoning status inside the outage and a
//!   GNSS status outside it.
//! - gpsd fed by `gpsfake` from one of its regression logs → `live --in gpsd://` → the
//!   fixes arrive.
//! - pynmea2 (in a virtual environment the test makes) accepts every sentence written.

use super::live;
use common::live::*;
use deadreckon::sim::Scenario;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const START_TOD_S: f64 = 8.0 * 3600.0;

fn enabled() -> bool {
    if std::env::var_os("LIVE_GPSD").is_none() {
        eprintln!("LIVE_GPSD not set: skipped");
        return false;
    }
    for tool in ["gpsd", "gpspipe", "gpsfake"] {
        let ok = Command::new("sh")
            .args(["-c", &format!("command -v {tool}")])
            .output()
            .is_ok_and(|o| o.status.success());
        assert!(ok, "LIVE_GPSD is set but {tool} is not installed");
    }
    true
}

struct Killed(Child);
impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn gpsd(port: u16, dir: &Path, device: &str) -> Killed {
    Killed(
        Command::new("gpsd")
            .args(["-N", "-n", "-b", "-S", &port.to_string(), "-F"])
            .arg(dir.join("gpsd.sock"))
            .arg(device)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("gpsd starts"),
    )
}

/// `gpspipe -w` on gpsd's port: its lines, collected by a thread.
fn gpspipe(port: u16) -> (Killed, Arc<Mutex<Vec<String>>>) {
    let mut c = Command::new("gpspipe")
        .args(["-w", &format!("127.0.0.1:{port}")])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("gpspipe starts");
    let out = c.stdout.take().expect("piped");
    let lines: Arc<Mutex<Vec<String>>> = Arc::default();
    let l2 = lines.clone();
    std::thread::spawn(move || {
        for l in BufReader::new(out).lines().map_while(Result::ok) {
            if let Ok(mut v) = l2.lock() {
                v.push(l);
            }
        }
    });
    (Killed(c), lines)
}

/// gpsd's TPV reports with a time: (time of day s, mode, status).
fn tpvs(lines: &[String]) -> Vec<(f64, u64, u64)> {
    lines
        .iter()
        .filter(|l| l.starts_with("{\"class\":\"TPV\""))
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter_map(|v| {
            let t = v["time"].as_str()?;
            let hms = t.split('T').nth(1)?.trim_end_matches('Z');
            let mut p = hms.split(':');
            let tod = p.next()?.parse::<f64>().ok()? * 3600.0
                + p.next()?.parse::<f64>().ok()? * 60.0
                + p.next()?.parse::<f64>().ok()?;
            // gpsd 3.22 leaves `status` out for a plain GNSS fix (1).
            Some((tod, v["mode"].as_u64()?, v["status"].as_u64().unwrap_or(1)))
        })
        .collect()
}

/// Checks gpsd's reports against the outage (UTC time of day `a..b`): every report with a
/// position inside has status 5 (dead reckoning); none outside does, after the first 30 s
/// and apart from the one epoch that confirms the first fix back.
fn check_outage(tpv: &[(f64, u64, u64)], a: f64, b: f64) -> (usize, usize) {
    let (mut inside, mut outside) = (0, 0);
    for &(t, mode, status) in tpv {
        if t >= a && t < b {
            if mode >= 2 {
                inside += 1;
                assert_eq!(
                    status, 5,
                    "inside the outage at {t}: mode {mode} status {status}"
                );
            }
        } else if t >= START_TOD_S + 30.0 && (t < a || t >= b + 1.0) {
            outside += 1;
            assert!(mode >= 2, "no position outside the outage at {t}");
            assert_ne!(status, 5, "dead reckoning outside the outage at {t}");
        }
    }
    (inside, outside)
}

#[test]
#[ignore = "needs gpsd and gpsd-clients (LIVE_GPSD=1)"]
fn drive_over_tcp_to_gpsd_over_udp() {
    if !enabled() {
        return;
    }
    let dir = tmpdir("gpsd-udp");
    let (gport, uport) = (free_port(), free_port());
    let _gpsd = gpsd(gport, &dir, &format!("udp://127.0.0.1:{uport}"));
    std::thread::sleep(Duration::from_millis(700));
    let (_pipe, lines) = gpspipe(gport);
    std::thread::sleep(Duration::from_millis(300));
    let text = drive_text(Scenario::Highway, 4.0, 21, Some((100.0, 160.0)));
    let (sport, server) = serve_log_on_loopback(text, 40.0, None, Duration::from_millis(500));
    let mut c = live(&[
        "--in",
        &format!("tcp://127.0.0.1:{sport}"),
        "--out",
        &format!("udp://127.0.0.1:{uport}"),
    ]);
    server.join().unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let (st, _) = stop(&mut c);
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    let got = lines.lock().unwrap().clone();
    let tpv = tpvs(&got);
    let (inside, outside) = check_outage(&tpv, START_TOD_S + 100.0, START_TOD_S + 160.0);
    eprintln!(
        "gpsd TPV reports: {} ({inside} inside the outage, {outside} outside)",
        tpv.len()
    );
    assert!(inside >= 55, "{inside} reports inside\n{err}");
    assert!(outside >= 100, "{outside} reports outside\n{err}");
}

#[test]
#[ignore = "needs gpsd and gpsd-clients (LIVE_GPSD=1)"]
fn drive_to_gpsd_through_a_pty() {
    if !enabled() {
        return;
    }
    let dir = tmpdir("gpsd-pty");
    let gport = free_port();
    let dev = dir.join("gps0");
    let text = drive_text(Scenario::City, 2.5, 8, Some((60.0, 90.0)));
    let (listener, sport) = loopback_listener();
    let mut c = live(&[
        "--in",
        &format!("tcp://127.0.0.1:{sport}"),
        "--out",
        &format!("pty:{}", dev.display()),
    ]);
    wait_path(&dev, Duration::from_secs(5));
    let _gpsd = gpsd(gport, &dir, dev.to_str().unwrap());
    std::thread::sleep(Duration::from_millis(700));
    let (_pipe, lines) = gpspipe(gport);
    std::thread::sleep(Duration::from_millis(500));
    let server = serve_log(listener, text, 20.0, None, Duration::from_millis(500));
    server.join().unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let (st, _) = stop(&mut c);
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    let got = lines.lock().unwrap().clone();
    let tpv = tpvs(&got);
    let (inside, outside) = check_outage(&tpv, START_TOD_S + 60.0, START_TOD_S + 90.0);
    eprintln!(
        "gpsd TPV reports through the pty: {} ({inside} inside, {outside} outside)",
        tpv.len()
    );
    assert!(inside >= 25, "{inside} inside\n{err}\n{}", got.join("\n"));
    assert!(outside >= 80, "{outside} outside\n{err}");
}

fn gpsd_log(name: &str) -> PathBuf {
    let p = common::real::gpsd_daemon_dir()
        .expect("GPSD_LOGS set")
        .join(name);
    assert!(p.exists(), "{name} not under GPSD_LOGS");
    p
}

#[test]
#[ignore = "needs gpsd, gpsfake and GPSD_LOGS (LIVE_GPSD=1)"]
fn gpsfake_to_live_over_gpsd() {
    if !enabled() {
        return;
    }
    let log = gpsd_log("telit-he910.log");
    let want = std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .filter(|l| l.contains("RMC,") && l.split(',').nth(2) == Some("A"))
        .count();
    let port = free_port();
    let mut fake = Killed(
        Command::new("gpsfake")
            .args(["-1", "-q", "-c", "0.01", "-P", &port.to_string()])
            .arg(&log)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("gpsfake starts"),
    );
    std::thread::sleep(Duration::from_millis(1500));
    let dir = tmpdir("gpsfake");
    let out = dir.join("out.nmea");
    let mut c = live(&[
        "--in",
        &format!("gpsd://127.0.0.1:{port}"),
        "--out",
        out.to_str().unwrap(),
    ]);
    // gpsfake sends the log's 974 lines 10 ms apart (about 10 s, longer on a loaded
    // machine), then ends its one pass (-1).
    let deadline = Instant::now() + Duration::from_secs(120);
    while Instant::now() < deadline && fake.0.try_wait().is_ok_and(|s| s.is_none()) {
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_secs(1));
    let (st, _) = stop(&mut c);
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let fixes = text
        .lines()
        .filter_map(rmc)
        .filter(|(_, s, m)| *s == 'A' && *m == 'A')
        .count();
    eprintln!("gpsfake: {want} valid RMC in the log, {fixes} GNSS epochs written\n{err}");
    assert!(
        summary_value(&err, "in0_gpsd_json").unwrap_or(0) >= 2,
        "{err}"
    );
    assert!(fixes * 10 >= want * 6, "{fixes} of {want}\n{err}");
}

/// A Python with pynmea2: `PYNMEA2_PYTHON`, or a virtual environment made under `target/`.
fn pynmea2_python() -> PathBuf {
    if let Some(p) = std::env::var_os("PYNMEA2_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("pynmea2-venv");
    let py = venv.join("bin/python");
    if !py.exists() {
        let ok = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&venv)
            .status()
            .is_ok_and(|s| s.success());
        assert!(ok, "python3 -m venv failed (install python3-venv)");
    }
    let ok = Command::new(&py)
        .args(["-m", "pip", "install", "-q", "pynmea2==1.19.0"])
        .status()
        .is_ok_and(|s| s.success());
    assert!(ok, "pip install pynmea2 failed");
    py
}

#[test]
#[ignore = "needs python3 with venv and network for pynmea2 (LIVE_GPSD=1)"]
fn pynmea2_accepts_every_sentence() {
    if std::env::var_os("LIVE_GPSD").is_none() {
        return;
    }
    let dir = tmpdir("pynmea2");
    let log = dir.join("drive.log");
    // No fix at the start, fixes, dead reckoning, then a long outage that degrades.
    std::fs::write(
        &log,
        drive_text(Scenario::City, 6.0, 9, Some((120.0, 400.0))),
    )
    .unwrap();
    let out = dir.join("out.nmea");
    let mut c = live(&[
        "--in",
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--talker",
        "GP",
    ]);
    let (st, _) = wait_for(&mut c, Duration::from_secs(60));
    let err = stderr_of(&mut c);
    assert!(st.success(), "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    for kind in [
        "GPGGA,", "GPRMC,", "GPVTG,", "GPGSA,", "GPHDT,", ",V,", ",E*", ",6,",
    ] {
        assert!(text.contains(kind), "no {kind} written");
    }
    let py = pynmea2_python();
    let script = r#"
import sys, pynmea2
n = bad = 0
kinds = {}
for line in open(sys.argv[1], newline=''):
    n += 1
    try:
        m = pynmea2.parse(line.strip(), check=True)
        kinds[m.sentence_type] = kinds.get(m.sentence_type, 0) + 1
    except Exception as e:
        bad += 1
        print('rejected:', repr(line), e)
print('sentences', n, 'rejected', bad, sorted(kinds.items()))
sys.exit(1 if bad or n == 0 else 0)
"#;
    let o = Command::new(py)
        .args(["-c", script])
        .arg(&out)
        .output()
        .unwrap();
    let report = String::from_utf8_lossy(&o.stdout);
    eprintln!("{report}");
    assert!(o.status.success(), "{report}");
    assert!(report.contains(&format!("sentences {} rejected 0", text.lines().count())));
}
