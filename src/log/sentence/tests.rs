//! The sentence parser's unit tests.

use super::field::{lat_lon_field, num, tod};
use super::*;
use crate::log::stats::RejectReason;
use proptest::prelude::*;

#[test]
fn strict_numbers() {
    for bad in ["nan", "inf", "1e5", "+5", "5.5.5", "-", ".", "0x10", " 1"] {
        assert!(num(bad).is_err(), "{bad}");
    }
    assert_eq!(num("").unwrap(), None);
    assert_eq!(num("-0").unwrap(), Some(0.0));
    assert_eq!(num(".5").unwrap(), Some(0.5));
    assert_eq!(num("5.").unwrap(), Some(5.0));
    assert!(tod("0927nan").is_err());
    assert!(tod("235960").unwrap().unwrap().is_leap());
    assert!(tod("125960").is_err());
    assert!(!tod("235959.9999999999").unwrap().unwrap().is_leap());
    assert!(
        lat_lon_field("4870.038", "N", true).is_err(),
        "minutes >= 60"
    );
    assert!(lat_lon_field("9959.9999", "N", true).is_err());
    assert!(lat_lon_field("25500.0000", "E", false).is_err());
}

#[test]
fn sentences_nmea_gets_wrong() {
    let cs = |b: &str| format!("${b}*{:02X}", checksum(b));
    // VTG with km/h only.
    match parse_sentence(&cs("GPVTG,054.7,T,034.4,M,,N,036.0,K,A")).unwrap() {
        Sentence::Vtg(v) => assert!((v.speed_mps.unwrap() - 10.0).abs() < 1e-12),
        s => panic!("{s:?}"),
    }
    // NMEA 2.x GLL without the mode field.
    assert!(matches!(
        parse_sentence(&cs("GPGLL,4916.45,N,12311.12,W,225444,A")).unwrap(),
        Sentence::Gll(_)
    ));
    // HDG: deviation and variation signs.
    match parse_sentence(&cs("HCHDG,101.1,2.0,W,7.1,E")).unwrap() {
        Sentence::Heading(Some(h)) => {
            assert!((h.heading_deg - 99.1).abs() < 1e-9 && !h.is_true);
            assert_eq!(h.variation_deg, Some(7.1));
        }
        s => panic!("{s:?}"),
    }
    assert!(matches!(
        parse_sentence(&cs("GPTHS,77.5,V")).unwrap(),
        Sentence::Heading(None)
    ));
    // Leap second accepted in GGA.
    match parse_sentence(&cs(
        "GPGGA,235960,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",
    )) {
        Ok(Sentence::Gga(g)) => {
            assert!(g.tod.unwrap().is_leap());
            assert_eq!((g.alt_m, g.geoid_sep_m), (Some(545.4), Some(46.9)));
        }
        s => panic!("{s:?}"),
    }
    // Geoid separation: empty or implausible is unknown.
    for (sep, want) in [("", None), ("-32.5", Some(-32.5)), ("999.0", None)] {
        let line = cs(&format!(
            "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,{sep},M,,"
        ));
        match parse_sentence(&line) {
            Ok(Sentence::Gga(g)) => assert_eq!(g.geoid_sep_m, want, "{sep}"),
            s => panic!("{s:?}"),
        }
    }
    match parse_sentence(&cs(
        "GNGNS,112257.00,3844.24011,N,00908.43828,W,AN,03,10.5,25.0,51.2,,",
    )) {
        Ok(Sentence::Gns(g)) => assert_eq!((g.alt_m, g.geoid_sep_m), (Some(25.0), Some(51.2))),
        s => panic!("{s:?}"),
    }
    // Values nmea accepts that are wrong.
    for bad in [
        "GPGGA,123519,9959.99,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",
        "GPGGA,123519,4807.038,N,25500.000,W,1,08,0.9,545.4,M,46.9,M,,",
        "GPRMC,123519,A,4807.038,N,01131.000,E,-5.0,084.4,230394,003.1,W",
        "GPRMC,123519,A,4807.038,N,01131.000,E,nan,084.4,230394,003.1,W",
        "GPRMC,123519,A,4807.038,N,01131.000,E,5.0,720.0,230394,003.1,W",
        "GPGGA,0927nan,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",
        "GPGGA,123519,4807.038,N,01131.000,E,1,08,-1,545.4,M,46.9,M,,",
    ] {
        assert!(parse_sentence(&cs(bad)).is_err(), "{bad}");
    }
    let good = cs("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
    assert_eq!(
        parse_sentence(&format!("{good}GARBAGE")),
        Err(RejectReason::TrailingBytes)
    );
    assert_eq!(
        parse_sentence(&good.replace("*", "*+")[..good.len()]),
        Err(RejectReason::Malformed)
    );
    assert_eq!(
        parse_sentence(
            &good
                .to_lowercase()
                .replace("$gpgga", "$GPGGA")
                .replace(",n,", ",N,")
                .replace(",e,", ",E,")
                .replace(",m,", ",M,")
        )
        .map(|_| ()),
        Ok(())
    );
    assert_eq!(parse_sentence("$PSRF105,1"), Err(RejectReason::NoChecksum));
    // Receiver dead reckoning is labelled.
    match parse_sentence(&cs(
        "GPRMC,123519,A,4807.038,N,01131.000,E,5.0,84.4,230324,003.1,W,E",
    )) {
        Ok(Sentence::Rmc(r)) => assert_eq!(r.kind, FixKind::Dr),
        s => panic!("{s:?}"),
    }
}

proptest! {
    #[test]
    fn fast_number_path_matches_std(m in 0u64..1_000_000_000_000_000, k in 0usize..15, neg in any::<bool>()) {
        let digits = m.to_string();
        let s = if k > 0 && k < digits.len() {
            format!("{}{}.{}", if neg { "-" } else { "" }, &digits[..digits.len() - k], &digits[digits.len() - k..])
        } else {
            format!("{}{digits}", if neg { "-" } else { "" })
        };
        prop_assert_eq!(num(&s).unwrap(), Some(s.parse::<f64>().unwrap()));
    }

    #[test]
    fn corrupted_checksum_is_always_rejected(i in 1usize..60, b in 0x20u8..0x7f) {
        let good = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47";
        let mut v = good.as_bytes().to_vec();
        let i = i % (v.len() - 4) + 1;
        prop_assume!(v[i] != b);
        v[i] = b;
        let s = String::from_utf8(v).unwrap();
        prop_assert!(parse_sentence(&s).is_err());
    }
}
