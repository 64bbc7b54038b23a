//! Cases from ../shared/docs/hazards.md through the whole reader: the inputs that make
//! `nmea::Nmea` panic (upstream canaries), fix flags, week rollover, mounting.

use deadreckon::gnss::FixKind;
use deadreckon::log::{Format, Mount, ReadOptions, Record, RejectReason, read_all};

fn cs(body: &str) -> String {
    let x = deadreckon::log::checksum(body);
    format!("${body}*{x:02X}\n")
}

fn read(text: &str) -> (Vec<Record>, deadreckon::log::Stats) {
    read_all(text.as_bytes(), &ReadOptions::default()).expect("in memory")
}

fn fixes(recs: &[Record]) -> Vec<&deadreckon::gnss::GnssFix> {
    recs.iter()
        .filter_map(|r| match r {
            Record::Fix(f) => Some(f),
            _ => None,
        })
        .collect()
}

#[test]
fn inputs_that_panic_nmea_nmea_are_read() {
    // 1. `$GPGSV,15,15,60,01,40,083,46*43` sixteen times, then valid GSVs.
    let mut t = "$GPGSV,15,15,60,01,40,083,46*43\n".repeat(16);
    t += &cs("GPGSV,3,1,11,04,40,083,46,05,17,308,41,09,07,344,39,12,22,228,45");
    // 2. more than 58 satellites in view (multi-constellation).
    for i in 0..20 {
        t += &cs(&format!(
            "GPGSV,20,{},80,{:02},40,083,46,{:02},17,308,41,{:02},07,344,39,{:02},22,228,45",
            i + 1,
            i * 4 + 1,
            i * 4 + 2,
            i * 4 + 3,
            i * 4 + 4
        ));
    }
    // 3. five GSA with 18 distinct PRNs.
    let prns: Vec<String> = (1..=18).map(|p| format!("{p:02}")).collect();
    for _ in 0..5 {
        t += &cs(&format!("GNGSA,A,3,{},1.5,0.9,1.2", prns.join(",")));
    }
    t += &cs("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
    let (recs, st) = read(&t);
    assert!(st.balanced());
    assert_eq!(st.lines, 16 + 1 + 20 + 5 + 1);
    assert_eq!(fixes(&recs).len(), 1);
    // GGA's HDOP wins over the GSAs' (0.9 both here); the 18-PRN GSA itself is accepted.
    assert_eq!(fixes(&recs)[0].hdop, Some(0.9));
    assert_eq!(
        st.rejected(RejectReason::Malformed),
        0,
        "{}",
        st.summary_line()
    );
}

#[test]
fn fix_flags_are_kept_and_labelled() {
    let mut t = String::from("# Date: 2024-03-01\n");
    t += &cs("GPGGA,100000,4807.038,N,01131.000,E,6,08,0.9,545.4,M,46.9,M,,");
    t += &cs("GPRMC,100001,V,4807.038,N,01131.000,E,0.0,0.0,010324,,,N");
    t += &cs("GPRMC,100002,A,4807.038,N,01131.000,E,0.0,0.0,010324,,,E");
    t += &cs("GPGGA,100003,4807.038,N,01131.000,E,4,08,0.9,545.4,M,46.9,M,,");
    let (recs, st) = read(&t);
    assert_eq!(st.rejected_total(), 0);
    let kinds: Vec<FixKind> = fixes(&recs).iter().map(|f| f.kind).collect();
    assert_eq!(
        kinds,
        [FixKind::Dr, FixKind::None, FixKind::Dr, FixKind::Rtk]
    );
    assert!(
        kinds
            .iter()
            .all(|k| !k.is_gnss_position() || *k == FixKind::Rtk)
    );
}

#[test]
fn week_rollover_is_corrected_and_counted() {
    let t = cs("GPRMC,120000,A,4807.038,N,01131.000,E,0.0,0.0,220899,,,A");
    let (recs, st) = read(&t);
    assert_eq!(st.week_rollover_corrected, 1);
    let u = fixes(&recs)[0].utc.expect("dated");
    assert_eq!(u.date_naive().to_string(), "2019-04-07");
}

#[test]
fn mounting_is_applied_once_to_sensor_samples() {
    let log = "0.0,MAG,1,2,3\n0.0,ACC,0,0,-9.81\n0.0,GYR,0.1,0.2,0.3\n0.0,SPD,5\n";
    let opts = ReadOptions {
        format: Format::Log,
        mount: "x=-z,y=x,z=-y".parse::<Mount>().unwrap(),
        ..Default::default()
    };
    let (recs, _) = read_all(log.as_bytes(), &opts).unwrap();
    assert_eq!(
        recs,
        [
            Record::Mag {
                t_s: 0.0,
                ut: [-3.0, 1.0, -2.0]
            },
            Record::Acc {
                t_s: 0.0,
                mps2: [9.81, 0.0, 0.0]
            },
            Record::Gyr {
                t_s: 0.0,
                rad_s: [-0.3, 0.1, -0.2]
            },
            Record::Spd { t_s: 0.0, mps: 5.0 },
        ]
    );
}

#[test]
fn garbage_between_sentences() {
    let good = cs("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
    let t = format!(
        "{}*03GARBAGE\n$GPZDA,1,20{}\u{0}\u{1}binary\n{}",
        good.trim_end(),
        good.trim_end(),
        good.replace("123519", "123520").replace('*', "*x")
    );
    let (_, st) = read(&t);
    assert!(st.balanced());
    assert!(st.rejected(RejectReason::TrailingBytes) + st.rejected(RejectReason::Checksum) >= 1);
    assert_eq!(st.rejected(RejectReason::Truncated), 1);
    assert_eq!(st.rejected(RejectReason::Binary), 1);
}

#[test]
fn zda_date_wins_over_rmc_and_two_digit_zda_years() {
    // The receiver's ZDA says the 25th, its RMC the 26th: the four-digit ZDA wins (C8).
    let mut t = cs("GPZDA,222449,25,10,2010,00,00");
    t += &cs("GPRMC,222449,A,3349.0337,S,01843.9282,E,0.0,318.0,261010,,,A");
    // A plotter's two-digit ZDA year.
    t += &cs("GPZDA,222450,25,10,10,-02,00");
    t += &cs("GPGGA,222450,3349.0337,S,01843.9282,E,1,07,2.31,115.4,M,33.3,M,,");
    let (recs, st) = read(&t);
    assert_eq!(st.rejected_total(), 0, "{}", st.summary_line());
    let days: Vec<String> = fixes(&recs)
        .iter()
        .map(|f| f.utc.expect("dated").date_naive().to_string())
        .collect();
    assert_eq!(days, ["2010-10-25", "2010-10-25"]);
}
