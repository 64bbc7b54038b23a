//! `deadreckon fixes` end to end, on synthetic fixtures in tests/data/.

use std::io::Write;
use std::process::{Command, Output, Stdio};

const HEADER: &str = "time,lat,lon,alt_m,fix,sats,hdop,speed_mps,course_deg,sigma_m";

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_deadreckon"))
}

fn data(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("runs")
}

fn stdout(o: &Output) -> Vec<String> {
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(String::from)
        .collect()
}

fn summary(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr)
        .lines()
        .last()
        .unwrap_or("")
        .to_string()
}

#[test]
fn nmea_across_midnight_with_bad_lines() {
    let o = run(&["fixes", &data("midnight.nmea")]);
    assert_eq!(o.status.code(), Some(0));
    let out = stdout(&o);
    assert_eq!(out[0], HEADER);
    assert_eq!(
        &out[1..],
        &[
            "2024-12-31T23:59:57.000Z,48.117300000,11.516700000,545.400,gps,8,0.9,5.144,84.400,3.182",
            "2024-12-31T23:59:58.000Z,48.117400000,11.516800000,545.400,gps,8,0.9,5.144,84.400,3.182",
            "2024-12-31T23:59:59.000Z,48.117500000,11.516900000,545.400,gps,8,0.9,5.144,84.400,3.182",
            "2025-01-01T00:00:00.000Z,48.117600000,11.517000000,545.400,gps,8,0.9,5.144,84.400,3.182",
            "2025-01-01T00:00:01.000Z,48.117700000,11.517100000,545.400,gps,8,0.9,5.144,84.400,3.182",
        ]
    );
    assert_eq!(
        summary(&o),
        "summary: lines=33 accepted=27 rejected=6 checksum=1 malformed=1 out_of_range=1 \
         time_backwards=1 epoch_conflict=1 binary=1"
    );
    // A few examples with line numbers precede the summary.
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("line 12: checksum: $GPGGA,235958.00"), "{err}");
}

#[test]
fn json_has_the_same_keys() {
    let o = run(&["fixes", &data("midnight.nmea"), "--json"]);
    assert_eq!(o.status.code(), Some(0));
    let out = stdout(&o);
    assert_eq!(out.len(), 5);
    let v: serde_json::Value = serde_json::from_str(&out[3]).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    let mut want: Vec<&str> = HEADER.split(',').collect();
    want.sort();
    let mut keys = keys;
    keys.sort();
    assert_eq!(keys, want);
    assert_eq!(v["time"], "2025-01-01T00:00:00.000Z");
    assert_eq!(v["fix"], "gps");
    assert_eq!(v["sats"], 8);
}

#[test]
fn stdin_and_line_endings_give_the_same_rows() {
    let bytes = std::fs::read(data("midnight.nmea")).unwrap();
    let from_file = stdout(&run(&["fixes", &data("midnight.nmea")]));
    for conv in [b"\n".as_slice(), b"\r", b"\n\r"] {
        let text: Vec<u8> = String::from_utf8_lossy(&bytes)
            .replace("\r\n", "\u{1}")
            .bytes()
            .flat_map(|b| if b == 1 { conv.to_vec() } else { vec![b] })
            .collect();
        let mut child = bin()
            .args(["fixes", "-"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        child.stdin.take().unwrap().write_all(&text).unwrap();
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(0));
        assert_eq!(stdout(&o), from_file, "{conv:?}");
    }
}

#[test]
fn leap_second_and_receiver_dr_with_date() {
    let o = run(&["fixes", &data("leap_gga_only.nmea"), "--date", "2016-12-31"]);
    assert_eq!(o.status.code(), Some(0));
    let out = stdout(&o);
    let times: Vec<&str> = out[1..]
        .iter()
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(
        times,
        [
            "2016-12-31T23:59:59.000Z",
            "2016-12-31T23:59:60.000Z",
            "2017-01-01T00:00:00.000Z"
        ]
    );
    // GGA quality 6 is receiver dead reckoning, labelled as such.
    assert!(out[1..].iter().all(|l| l.split(',').nth(4) == Some("dr")));
    // Without a date, the time is unknown: an empty cell.
    let o = run(&["fixes", &data("leap_gga_only.nmea")]);
    assert!(stdout(&o)[1].starts_with(",10.500000000,"));
}

#[test]
fn own_log_format() {
    let o = run(&["fixes", &data("own.log")]);
    assert_eq!(o.status.code(), Some(0));
    let out = stdout(&o);
    assert_eq!(
        &out[1..],
        &[
            "2024-06-15T12:00:00.000Z,48.000000000,11.000000000,,gps,,,2.572,90.000,",
            "2024-06-15T12:00:01.000Z,48.000010000,11.000020000,520.500,gps,,,2.600,90.500,3.500",
        ]
    );
    assert_eq!(
        summary(&o),
        "summary: lines=12 accepted=9 rejected=3 out_of_range=1 unsupported=1 time_backwards=1"
    );
}

#[test]
fn gnsslogger_format() {
    let o = run(&["fixes", &data("gnsslogger.txt"), "--format", "gnsslogger"]);
    assert_eq!(o.status.code(), Some(0));
    let out = stdout(&o);
    assert_eq!(out.len(), 4, "{out:?}");
    // AccuracyMeters 4.545 is a 68 % radius: sigma 3.0 m per axis.
    assert_eq!(
        out[1],
        "2023-11-07T23:43:02.000Z,37.426507978,-122.173707961,23.670,gps,,,1.500,45.000,3.000"
    );
    assert_eq!(
        summary(&o),
        "summary: lines=16 accepted=13 rejected=3 unsupported=1 not_gnss=1 duplicate=1"
    );
}

#[test]
fn csv_with_a_mapping_file_and_inline() {
    let file = format!("@{}", data("mapped.map"));
    let o = run(&["fixes", &data("mapped.csv"), "--map", &file]);
    assert_eq!(o.status.code(), Some(0));
    let out = stdout(&o);
    assert_eq!(out.len(), 3);
    assert_eq!(
        out[1],
        "2023-11-14T22:13:20.000Z,45.500000000,-73.600000000,,gps,,,10.000,,"
    );
    assert_eq!(
        summary(&o),
        "summary: lines=5 accepted=3 rejected=2 malformed=1 time_backwards=1"
    );
    let o = run(&[
        "fixes",
        &data("mapped.csv"),
        "--format",
        "csv",
        "--map",
        "time=t_ms*0.001,lat=la,lon=lo",
    ]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(stdout(&o).len(), 4);
}

#[test]
fn exit_codes() {
    assert_eq!(
        run(&["fixes", &data("midnight.nmea"), "--format", "xml"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        run(&["fixes", &data("midnight.nmea"), "--date", "2024-13-01"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        run(&["fixes", &data("mapped.csv"), "--map", "lat=x"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        run(&["fixes", &data("midnight.nmea"), "--mount", "x=x"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(run(&["fixes"]).status.code(), Some(2));
    let o = run(&["fixes", "/nonexistent/file.nmea"]);
    assert_eq!(o.status.code(), Some(1));
    // A CSV whose header lacks a mapped column cannot be read: 1.
    let o = run(&["fixes", &data("mapped.csv"), "--map", "time=nope"]);
    assert_eq!(o.status.code(), Some(1));
    // Garbage in is read to its end: 0.
    let mut child = bin()
        .args(["fixes", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(&(0..=255u8).cycle().take(100_000).collect::<Vec<u8>>())
        .unwrap();
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(summary(&o).starts_with("summary: lines="));
}
