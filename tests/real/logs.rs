//! The real logs in `../shared/data` read with sensible counts (opt-in: `DR_DATA`, default
//! `../shared/data` from the crate root). The figures are what the reader saw; see
//! docs/notes/reader.md.

use deadreckon::log::{Format, ReadOptions, Record, RejectReason, Stats, read_all};
use std::path::PathBuf;

fn data(rel: &str) -> PathBuf {
    common::real::data().join("real").join(rel)
}

#[derive(Default, Debug)]
struct Counts {
    fixes: usize,
    mag: usize,
    acc: usize,
    gyr: usize,
    heading: usize,
}

fn read(rel: &str, format: Format) -> (Counts, Stats) {
    read_mapped(rel, format, None)
}

fn read_mapped(rel: &str, format: Format, map: Option<&str>) -> (Counts, Stats) {
    let f = std::fs::File::open(data(rel)).unwrap_or_else(|e| panic!("{rel}: {e} (set DR_DATA)"));
    let csv = map.map(|m| m.parse::<deadreckon::log::CsvMapping>().expect("mapping"));
    let opts = ReadOptions {
        format,
        csv,
        ..Default::default()
    };
    let (recs, st) = read_all(f, &opts).expect(rel);
    assert!(st.balanced(), "{rel}: {st:?}");
    let mut c = Counts::default();
    let mut last = [f64::NEG_INFINITY; 5];
    for r in &recs {
        let (i, n) = match r {
            Record::Fix(_) => (0, &mut c.fixes),
            Record::Mag { .. } => (1, &mut c.mag),
            Record::Acc { .. } => (2, &mut c.acc),
            Record::Gyr { .. } => (3, &mut c.gyr),
            Record::Heading { .. } => (4, &mut c.heading),
            _ => continue,
        };
        *n += 1;
        assert!(r.t_s() >= last[i], "{rel}: time decreased in stream {i}");
        last[i] = r.t_s();
    }
    (c, st)
}

#[test]
#[ignore = "needs ../shared/data (DR_DATA)"]
fn real_logs_read_with_sensible_counts() {
    // Munich drive: 1 847 fixes claimed; ours 1 865 epochs (20 without a fix), 6 bad lines.
    let (c, st) = read("genivi/munich-gps.nmea", Format::Auto);
    assert!((1840..=1870).contains(&c.fixes), "{c:?}");
    assert!(st.rejected_total() <= 10, "{}", st.summary_line());
    assert_eq!(
        st.rejected(RejectReason::Malformed),
        2,
        "two `0NaN` HDOP fields"
    );

    let (c, st) = read("signalk/signalk_gps.log", Format::Auto);
    assert!((1195..=1205).contains(&c.fixes), "{c:?}");
    assert_eq!(st.rejected_total(), 0);

    // Boat: 1 Hz fixes, ~10 Hz HDG, AIS and glued VLW sentences rejected.
    let (c, st) = read("signalk/signalk_gofree-merrimac.log", Format::Auto);
    assert!((135..=145).contains(&c.fixes) && c.heading > 1300, "{c:?}");
    assert!(st.rejected(RejectReason::Truncated) > 900);
    assert!(st.rejected(RejectReason::Unsupported) > 2000);

    // Headings only, no time at all: nothing can be placed on the clock.
    let (c, st) = read("signalk/signalk_n2kd-183-merrimac.log", Format::Auto);
    assert_eq!(c.heading, 0);
    assert!(st.rejected(RejectReason::NoTime) > 300);

    let (c, _) = read(
        "android_gnsslogger/android__nmea__pixel6.nmea",
        Format::Auto,
    );
    assert_eq!(c.fixes, 48);
    let (c, st) = read(
        "android_gnsslogger/android__measurements__pixel6.txt",
        Format::Auto,
    );
    assert_eq!((c.fixes, c.mag, c.acc, c.gyr), (94, 10, 10, 10), "{c:?}");
    assert_eq!(st.rejected(RejectReason::NotGnss), 149);
    let (c, st) = read(
        "android_gnsslogger/google_decimeter_2021__Pixel4_GnssLog.txt",
        Format::Auto,
    );
    // An excerpt: its last `Mag` is stamped 30 s after every line around it (the fixes after
    // it are 27 s earlier), so it is not confirmed and is rejected as a time jump.
    assert_eq!((c.fixes, c.mag, c.acc, c.gyr), (2, 6, 22, 22), "{c:?}");
    assert_eq!(
        st.rejected(RejectReason::TimeJump),
        1,
        "{}",
        st.summary_line()
    );

    // SensorLog wide CSV: 10 Hz rows, 1 Hz fixes.
    let (c, st) = read("cloudpose/dataset1_phone.csv", Format::Auto);
    assert_eq!(
        (c.fixes, c.mag, c.acc, c.gyr),
        (343, 3419, 3419, 3419),
        "{c:?}"
    );
    assert_eq!(st.rejected_total(), 0);

    // Sensor Logger, one CSV per sensor, 1 Hz for 8 515 s.
    let (c, _) = read("pixel6a_sensorlogger/20230806_144805/gps.csv", Format::Auto);
    assert_eq!(c.fixes, 8516);
    let (c, _) = read(
        "pixel6a_sensorlogger/20230806_144805/magnetometer.csv",
        Format::Auto,
    );
    assert_eq!(c.mag, 8516);
    let (c, _) = read("pixel6a_sensorlogger/20230806_144805/imu.csv", Format::Auto);
    assert_eq!((c.acc, c.gyr), (8516, 8516));

    // RepoIMU: `;`, two header lines with repeated names: columns by index.
    let (c, st) = read_mapped(
        "repoimu/ahrs_repoIMU.csv",
        Format::Csv,
        Some(
            "sep=;,header=2,time=#1,acc_x=#6,acc_y=#7,acc_z=#8,gyr_x=#9,gyr_y=#10,gyr_z=#11,\
              mag_x=#12,mag_y=#13,mag_z=#14",
        ),
    );
    assert_eq!((c.acc, c.gyr, c.mag), (8993, 8993, 8993), "{c:?}");
    assert_eq!(st.rejected_total(), 0);

    // The BMW's CAN log: logger GPS ~14 Hz and CAN speed.
    let (c, st) = read_mapped(
        "cloudpose/dataset1_car.csv",
        Format::Csv,
        Some(
            "time=Time,tz=-05:00,lat=Latitude / Y Position (Degrees),\
              lon=Longitude / X Position (Degrees),speed=Speed (MPH)*0.44704",
        ),
    );
    assert_eq!(c.fixes, 4708, "{c:?}");
    assert_eq!(st.rejected_total(), 0);
}
