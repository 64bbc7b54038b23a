//! The epoch assembler's unit tests.

use super::*;
use crate::log::sentence::parse_sentence;

fn gga(hms: &str, lat_min: f64) -> Sentence {
    let body = format!("GPGGA,{hms},48{lat_min:07.4},N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
    let x = crate::log::sentence::checksum(&body);
    parse_sentence(&format!("${body}*{x:02X}")).unwrap()
}

fn sentence(body: &str) -> Sentence {
    let x = crate::log::sentence::checksum(body);
    parse_sentence(&format!("${body}*{x:02X}")).unwrap()
}

fn rmc(hms: &str, lat_min: f64, kn: f64) -> Sentence {
    sentence(&format!(
        "GPRMC,{hms},A,48{lat_min:07.4},N,01131.000,E,{kn:.1},90.0,150626,,,A"
    ))
}

fn vtg(kn: f64) -> Sentence {
    sentence(&format!("GPVTG,91.0,T,,M,{kn:.1},N,{:.1},K,A", kn * 1.852))
}

fn gsa() -> Sentence {
    sentence("GPGSA,A,3,04,05,09,12,24,,,,,,,,1.8,1.0,1.5")
}

fn gst(hms: &str) -> Sentence {
    sentence(&format!("GPGST,{hms},1.0,2.0,1.0,0.0,2.0,2.0,3.0"))
}

/// Pushes the sentences one by one (`t_log` from `t`); for each, the fixes it handed on.
fn feed(
    a: &mut EpochAssembler,
    s: &[Sentence],
    t: impl Fn(usize) -> Option<f64>,
) -> Vec<Vec<GnssFix>> {
    s.iter()
        .enumerate()
        .map(|(i, x)| {
            let mut out = Vec::new();
            let _ = a.push(x, t(i), &mut |f| out.push(f));
            out
        })
        .collect()
}

fn run(a: &mut EpochAssembler, s: &[Sentence]) -> (Vec<GnssFix>, usize) {
    let mut out = Vec::new();
    let mut rejected = 0;
    for x in s {
        if a.push(x, None, &mut |f| out.push(f)).is_err() {
            rejected += 1;
        }
    }
    a.finish(&mut |f| out.push(f));
    (out, rejected)
}

#[test]
fn conflicting_duplicate_is_rejected_and_talkers_merge() {
    let mut a = EpochAssembler::new(EpochOptions::default());
    let s = [
        gga("120000", 7.0),
        gga("120000", 7.0),
        gga("120000", 8.0),
        gga("120001", 7.1),
    ];
    let (out, rejected) = run(&mut a, &s);
    assert_eq!((out.len(), rejected), (2, 1));
}

#[test]
fn time_base_reset_after_two_epochs_by_default() {
    let mut s = vec![gga("120000", 7.0), gga("120001", 7.0)];
    for t in ["110000", "110001", "110002", "110003"] {
        s.push(gga(t, 7.0));
    }
    let mut a = EpochAssembler::new(EpochOptions::default());
    let (out, rejected) = run(&mut a, &s);
    assert_eq!((out.len(), rejected, a.time_resets), (5, 1, 1));
    let mut a = EpochAssembler::new(EpochOptions {
        time_reset_after: None,
        ..Default::default()
    });
    let (out, rejected) = run(&mut a, &s);
    assert_eq!((out.len(), rejected, a.time_resets), (2, 4, 0));
    let mut a = EpochAssembler::new(EpochOptions {
        time_reset_after: Some(3),
        ..Default::default()
    });
    let (out, rejected) = run(&mut a, &s);
    assert_eq!((out.len(), rejected, a.time_resets), (4, 2, 1));
}

#[test]
fn epoch_is_handed_on_at_the_learned_cycle_end() {
    // RMC, VTG, GGA, two GSAs: the second GSA ends the cycle, not the first.
    let mut s = Vec::new();
    for k in 0..4 {
        let hms = format!("1200{k:02}.00");
        s.extend([
            rmc(&hms, 7.0 + 0.01 * k as f64, 10.0),
            vtg(10.0),
            gga(&hms, 7.0 + 0.01 * k as f64),
            gsa(),
            gsa(),
        ]);
    }
    let mut a = EpochAssembler::new(EpochOptions::default());
    let out = feed(&mut a, &s, |_| None);
    // The first epoch is handed on when the second starts (its RMC, sentence 5); from
    // then on at the cycle's last sentence: 9, 14, 19.
    let at: Vec<usize> = (0..out.len()).filter(|&i| !out[i].is_empty()).collect();
    assert_eq!(at, [5, 9, 14, 19]);
    assert!(out.iter().all(|o| o.len() <= 1));
    assert_eq!(a.cycle.at_cycle_end, 3);
    assert_eq!(a.cycle.by_next_epoch, 1);
    assert_eq!(a.cycle.late_sentences, 0);
    let f = &out[9][0];
    assert_eq!(f.sats, Some(8));
    assert!((f.speed_mps.unwrap() - 10.0 * 0.514_444).abs() < 1e-3);
}

#[test]
fn late_sentence_is_checked_and_counted_and_the_cycle_relearned() {
    let mut s = Vec::new();
    for k in 0..3 {
        let hms = format!("1200{k:02}.00");
        s.extend([gga(&hms, 7.0), rmc(&hms, 7.0, 10.0)]);
    }
    // This epoch has a VTG after its RMC (the cycle end): late, consistent.
    s.extend([
        gga("120003.00", 7.0),
        rmc("120003.00", 7.0, 10.0),
        vtg(10.2),
    ]);
    // A late GGA of the same time 1 km away: still a contradiction.
    s.push(gga("120003.00", 7.54));
    // The cycle now ends with the VTG.
    s.extend([
        gga("120004.00", 7.0),
        rmc("120004.00", 7.0, 10.0),
        vtg(10.0),
    ]);
    let mut a = EpochAssembler::new(EpochOptions::default());
    let mut out = Vec::new();
    let mut rejected = Vec::new();
    for x in &s {
        if let Err(e) = a.push(x, None, &mut |f| out.push(f)) {
            rejected.push(e);
        }
    }
    assert_eq!(rejected, [RejectReason::EpochConflict]);
    assert_eq!(a.cycle.late_sentences, 1);
    assert_eq!(a.cycle.late_changed, 1, "the VTG's decimals of speed");
    // Epochs 1 to 3 at the RMC; epoch 4 at its VTG, already out before the end.
    assert_eq!(out.len(), 5);
    assert_eq!(a.cycle.at_cycle_end, 4);
    a.finish(&mut |f| out.push(f));
    assert_eq!(out.len(), 5);
    assert!((out[3].speed_mps.unwrap() - 10.0 * 0.514_444).abs() < 1e-3);
}

#[test]
fn timed_stream_hands_on_by_the_timeout() {
    let mut a = EpochAssembler::new(EpochOptions::default());
    let mut out = Vec::new();
    let push = |a: &mut EpochAssembler, s: Sentence, t: f64, out: &mut Vec<GnssFix>| {
        a.tick(t, &mut |f| out.push(f));
        a.push(&s, Some(t), &mut |f| out.push(f)).unwrap();
    };
    push(&mut a, gga("120000.00", 7.0), 10.0, &mut out);
    push(&mut a, gst("120000.00"), 10.1, &mut out);
    push(&mut a, gga("120001.00", 7.0), 11.0, &mut out);
    assert_eq!(out.len(), 1, "the first epoch by the next one's start");
    push(&mut a, gst("120001.00"), 11.1, &mut out);
    assert_eq!(out.len(), 2, "at the cycle end, the GST");
    assert_eq!(out[1].t_s, 11.0, "the logger time of the first sentence");
    // The GST of this epoch never comes (an outage begins).
    push(&mut a, gga("120002.00", 7.0), 12.0, &mut out);
    assert_eq!(a.deadline(), Some(13.0));
    a.tick(12.9, &mut |f| out.push(f));
    a.tick(13.0, &mut |f| out.push(f));
    assert_eq!(out.len(), 2);
    a.tick(13.02, &mut |f| out.push(f));
    assert_eq!(out.len(), 3);
    assert_eq!(out[2].t_s, 12.0);
    assert_eq!(a.cycle.by_timeout, 1);
    // After the outage the cycle is still known to end with the GST.
    push(&mut a, gga("120009.00", 7.0), 19.0, &mut out);
    push(&mut a, gst("120009.00"), 19.1, &mut out);
    assert_eq!(out.len(), 4);
    assert_eq!(a.cycle.at_cycle_end, 2);
}

#[test]
fn epoch_waiting_for_a_date_takes_a_late_sentence() {
    // GGA-only cycles without a date: held. Then an epoch with an RMC after its GGA
    // (the learned cycle end): not handed on yet, so the RMC joins it and dates it.
    let mut s = Vec::new();
    for k in 0..3 {
        s.push(gga(&format!("1200{k:02}.00"), 7.0));
    }
    s.extend([gga("120003.00", 7.0), rmc("120003.00", 7.0, 10.0)]);
    let mut a = EpochAssembler::new(EpochOptions::default());
    let (out, rejected) = run(&mut a, &s);
    assert_eq!((out.len(), rejected), (4, 0));
    assert_eq!(a.cycle.late_sentences, 0);
    assert!(out.iter().all(|f| f.utc.is_some()), "all dated by the RMC");
    assert!(out[3].speed_mps.is_some());
}

#[test]
fn resent_rmc_vtg_pair_is_one_epoch() {
    // A plotter re-sends RMC and VTG of one time: one epoch, speed from the last VTG.
    let s = [
        rmc("120000.00", 7.0, 10.0),
        vtg(10.0),
        rmc("120000.00", 7.0, 10.0),
        vtg(10.3),
        rmc("120001.00", 7.0, 10.0),
    ];
    let mut a = EpochAssembler::new(EpochOptions::default());
    let (out, _) = run(&mut a, &s);
    assert_eq!(out.len(), 2);
    assert!((out[0].speed_mps.unwrap() - 10.3 * 0.514_444).abs() < 1e-3);
    // Time-less GGAs with a VTG each: every second VTG begins the next cycle.
    let empty = sentence("GPGGA,,,,,,0,00,,,M,,M,,");
    let s = [gga("120000.00", 7.0), vtg(10.0), empty, vtg(20.0)];
    let mut a = EpochAssembler::new(EpochOptions::default());
    let (out, rejected) = run(&mut a, &s);
    assert_eq!((out.len(), rejected), (1, 0));
    assert!((out[0].speed_mps.unwrap() - 10.0 * 0.514_444).abs() < 1e-3);
}

#[test]
fn times_closer_than_ten_milliseconds_are_one_epoch() {
    let s = [
        sentence("GPGLL,4807.0000,N,01131.0000,E,120000.295,A,A"),
        gga("120000.30", 7.0),
        gga("120000.99", 7.0),
        gga("120001.00", 7.0),
    ];
    let mut a = EpochAssembler::new(EpochOptions::default());
    let (out, _) = run(&mut a, &s);
    assert_eq!(out.len(), 3);
}
