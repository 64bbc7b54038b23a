//! Wire-count abuse (hazard B6) and a stream cut mid-sentence (A12) through reader →
//! pipeline → fusion: the stateful `nmea::Nmea` panics on these; our reader never indexes
//! with wire counts. The fixes around the abuse are still read and fused.

use common::nmea::*;
use deadreckon::filter::Outcome;
use deadreckon::log::{ReadOptions, RejectReason};

/// B6: GSV claiming 200 sentences, the poisoning `$GPGSV,15,15,60,...` 16 times, 60
/// satellites in view (15 GSV sentences of 4), GSA with 18 and 90 PRNs — between valid
/// GGA/RMC epochs. No panic, the accounting balances, every position epoch is read and,
/// after initialisation, fused.
#[test]
fn b6_satellite_counts_from_the_wire_never_index() {
    let mut text = String::new();
    for k in 0..12 {
        text.push_str(&epoch(&hms_plus(12, 0, 0, k), Some("150626"), k as f64));
        match k {
            2 => text.push_str(&common::nmea::nmea("GPGSV,200,1,60,01,40,083,46")),
            3 => {
                for _ in 0..16 {
                    text.push_str("$GPGSV,15,15,60,01,40,083,46*43\r\n");
                }
            }
            4 => {
                for i in 0..15 {
                    let sats: Vec<String> = (0..4)
                        .map(|j| format!("{:02},40,083,46", 1 + 4 * i + j))
                        .collect();
                    text.push_str(&common::nmea::nmea(&format!(
                        "GPGSV,15,{},60,{}",
                        i + 1,
                        sats.join(",")
                    )));
                }
            }
            5 => {
                for _ in 0..5 {
                    let prns: Vec<String> = (1..=18).map(|p| format!("{p:02}")).collect();
                    text.push_str(&common::nmea::nmea(&format!(
                        "GNGSA,A,3,{},1.5,0.9,1.2",
                        prns.join(",")
                    )));
                }
            }
            6 => {
                let prns: Vec<String> = (1..=90).map(|p| format!("{p:02}")).collect();
                text.push_str(&common::nmea::nmea(&format!(
                    "GNGSA,A,3,{},1.5,0.9,1.2",
                    prns.join(",")
                )));
            }
            _ => {}
        }
    }
    let r = replay(&text, &ReadOptions::default());
    assert_eq!(r.fixes.len(), 12, "{:?}", r.stats);
    assert!(r.stats.balanced());
    assert_eq!(r.stats.rejected(RejectReason::Checksum), 0, "{:?}", r.stats);
    let fused = r
        .outcomes
        .iter()
        .filter(|o| **o == Outcome::Accepted)
        .count();
    assert!(fused >= 11, "{:?}", r.outcomes);
}

/// A12: the stream ends in the middle of a sentence. The partial line is counted
/// `truncated`, every complete epoch before it is read and fused.
#[test]
fn a12_stream_cut_mid_sentence() {
    let mut text = String::new();
    for k in 0..8 {
        text.push_str(&epoch(&hms_plus(12, 0, 0, k), Some("150626"), k as f64));
    }
    let cut = epoch(&hms_plus(12, 0, 0, 8), Some("150626"), 8.0);
    text.push_str(&cut[..20]);
    let r = replay(&text, &ReadOptions::default());
    assert_eq!(r.fixes.len(), 8);
    assert_eq!(
        r.stats.rejected(RejectReason::Truncated),
        1,
        "{:?}",
        r.stats
    );
    assert!(r.outcomes.iter().skip(1).all(|o| *o == Outcome::Accepted));
}
