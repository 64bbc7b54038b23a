//! The reorder window (hazards C10, F8): records in any interleaving of their streams that
//! keeps each stream's own order and delays nothing beyond the window give exactly the
//! estimates of the time-sorted records; anything older is counted `late`, never dropped
//! silently.

use deadreckon::DeadReckoner;
use deadreckon::compass::CompassConfig;
use deadreckon::filter::{Fusion, FusionSettings, Outcome, Rejection};
use deadreckon::gnss::GnssFix;
use deadreckon::pipeline::{DeadReckonerStats, Grid, PipelineConfig, Sample};
use deadreckon::sample::Record;
use deadreckon::sim::{Scenario, SimConfig, simulate};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::OnceLock;

/// Three minutes of a simulated city drive with its compass calibrated, and the settings.
fn drive() -> &'static (Vec<Record>, PipelineConfig) {
    static D: OnceLock<(Vec<Record>, PipelineConfig)> = OnceLock::new();
    D.get_or_init(|| {
        let cfg = SimConfig {
            duration_s: 180.0,
            ..SimConfig::default()
        };
        let d = simulate(Scenario::City, &cfg, 11).expect("simulated drive");
        let p = PipelineConfig {
            compass: CompassConfig {
                iron: d.exact_iron_correction(),
                ..CompassConfig::default()
            },
            ..PipelineConfig::default()
        };
        (d.records, p)
    })
}

fn stream(r: &Record) -> usize {
    match r {
        Record::Fix(_) => 0,
        Record::Mag { .. } => 1,
        Record::Acc { .. } => 2,
        Record::Gyr { .. } => 3,
        Record::Spd { .. } => 4,
        Record::Heading { .. } => 5,
        Record::Truth(_) => 6,
    }
}

fn with_t(r: &Record, t_s: f64) -> Record {
    let mut r = r.clone();
    match &mut r {
        Record::Fix(f) => f.t_s = t_s,
        Record::Mag { t_s: t, .. }
        | Record::Acc { t_s: t, .. }
        | Record::Gyr { t_s: t, .. }
        | Record::Spd { t_s: t, .. }
        | Record::Heading { t_s: t, .. } => *t = t_s,
        Record::Truth(tr) => tr.t_s = t_s,
    }
    r
}

/// The records with their times rounded to `step_s`: streams then share time stamps.
fn quantised(records: &[Record], step_s: f64) -> Vec<Record> {
    records
        .iter()
        .map(|r| with_t(r, (r.t_s() / step_s).round() * step_s))
        .collect()
}

/// An arrival order: each record is delayed by up to `max_delay_s` behind its time, each
/// stream keeping its own order, and the streams merged by arrival.
fn interleave(records: &[Record], max_delay_s: f64, seed: u64) -> Vec<Record> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut last_arrival = [f64::NEG_INFINITY; 7];
    // A stream's delay wanders: some streams run late for a while, then catch up.
    let mut delay = [0.0f64; 7];
    let mut arrivals: Vec<(f64, usize, &Record)> = records
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let s = stream(r);
            if rng.random_bool(0.05) {
                delay[s] = rng.random_range(0.0..max_delay_s);
            }
            let a = (r.t_s() + delay[s]).max(last_arrival[s]);
            last_arrival[s] = a;
            (a, i, r)
        })
        .collect();
    arrivals.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    arrivals.into_iter().map(|(_, _, r)| r.clone()).collect()
}

fn sorted(records: &[Record]) -> Vec<Record> {
    let mut v = records.to_vec();
    v.sort_by(|a, b| a.t_s().total_cmp(&b.t_s()));
    v
}

fn replay(records: &[Record], pipeline: &PipelineConfig) -> (Vec<Sample>, DeadReckonerStats) {
    let fusion = Fusion::new(FusionSettings::default()).unwrap();
    let mut dr =
        DeadReckoner::with_schedule(pipeline.clone(), fusion, Grid::new(0.5).unwrap()).unwrap();
    let mut out = Vec::new();
    for r in records {
        dr.push_sampled(r, &mut |s| out.push(*s));
    }
    dr.finish(&mut |s| out.push(*s));
    (out, dr.stats())
}

fn assert_same(a: &[Sample], b: &[Sample]) {
    assert_eq!(a.len(), b.len(), "sample counts");
    for (x, y) in a.iter().zip(b) {
        // Bit for bit: the same records fused in the same order.
        assert_eq!(x, y);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn any_interleaving_within_the_window_gives_the_sorted_estimates(
        seed in any::<u64>(),
        max_delay_s in 0.05f64..1.4,
        tied in any::<bool>(),
    ) {
        let (records, pipeline) = drive();
        // Half the cases with streams sharing time stamps (10 ms ticks).
        let base = if tied { quantised(records, 0.01) } else { records.clone() };
        let (want, want_stats) = replay(&sorted(&base), pipeline);
        prop_assert!(want.len() > 300);
        let shuffled = interleave(&base, max_delay_s, seed);
        let (got, got_stats) = replay(&shuffled, pipeline);
        assert_same(&got, &want);
        prop_assert_eq!(got_stats.navigator, want_stats.navigator);
        prop_assert_eq!(got_stats.pipeline, want_stats.pipeline);
        prop_assert_eq!(got_stats.order.late, 0);
        prop_assert!(got_stats.order.reordered > 0);
    }
}

#[test]
fn a_record_older_than_the_window_is_counted_late_and_the_rest_is_used() {
    let (records, pipeline) = drive();
    let mut v = sorted(records);
    // One fix held back by 5 s (a window of 1.5 s).
    let i = v
        .iter()
        .position(|r| matches!(r, Record::Fix(f) if f.t_s > 90.0))
        .unwrap();
    let late = v.remove(i);
    let at = v.iter().position(|r| r.t_s() > late.t_s() + 5.0).unwrap();
    v.insert(at, late);
    let fusion = Fusion::new(FusionSettings::default()).unwrap();
    let mut dr = DeadReckoner::new(pipeline.clone(), fusion).unwrap();
    let mut outcomes = Vec::new();
    for r in &v {
        outcomes.push(dr.push(r));
    }
    assert_eq!(outcomes[at], Outcome::Rejected(Rejection::Late));
    let s = dr.stats();
    assert_eq!(s.order.late, 1);
    assert_eq!(s.order.records, v.len() as u64);
    let fixes = v.iter().filter(|r| matches!(r, Record::Fix(_))).count() as u64;
    let c = s.navigator.gnss;
    assert_eq!(c.accepted + c.rejected + 1, fixes, "{s:?}");
}

#[test]
fn late_fixes_inside_the_window_are_fused_at_their_own_time() {
    // A fix arriving 1.2 s after the speed samples that follow it: the estimate is that of
    // the sorted stream, and nothing is late.
    let pipeline = PipelineConfig::default();
    let mut sorted_v = Vec::new();
    for k in 0..600 {
        let t = f64::from(k) * 0.1;
        sorted_v.push(Record::Spd { t_s: t, mps: 10.0 });
        if k % 10 == 5 {
            let mut f = GnssFix::new(t, 48.137 + 9e-6 * t * 10.0, 11.575);
            f.speed_mps = Some(10.0);
            f.course_deg = Some(0.0);
            f.sigma_m = Some(3.0);
            sorted_v.push(Record::Fix(f));
        }
    }
    let (want, _) = replay(&sorted_v, &pipeline);
    let mut late_v: Vec<(f64, Record)> = sorted_v
        .iter()
        .map(|r| {
            let arrive = match r {
                Record::Fix(f) => f.t_s + 1.2,
                _ => r.t_s(),
            };
            (arrive, r.clone())
        })
        .collect();
    late_v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let late_v: Vec<Record> = late_v.into_iter().map(|(_, r)| r).collect();
    let (got, stats) = replay(&late_v, &pipeline);
    assert_same(&got, &want);
    assert_eq!(stats.order.late, 0);
    assert_eq!(stats.order.reordered, 60);
    assert_eq!(
        stats.navigator.gnss.accepted + stats.navigator.gnss.rejected,
        60
    );
}

#[test]
fn estimates_across_a_long_gap_are_final_as_soon_as_it_ends() {
    // 10 s of records, a 100 s silence, 10 s more: every grid estimate of the gap is handed
    // on by the first record after it, not a window later.
    let mut v = Vec::new();
    for k in 0..100 {
        let t = f64::from(k) * 0.1;
        let mut f = GnssFix::new(t, 48.137 + 9e-6 * t * 10.0, 11.575);
        f.sigma_m = Some(3.0);
        v.push(Record::Fix(f));
    }
    let fusion = Fusion::new(FusionSettings::default()).unwrap();
    let mut dr =
        DeadReckoner::with_schedule(PipelineConfig::default(), fusion, Grid::new(1.0).unwrap())
            .unwrap();
    let mut out = Vec::new();
    for r in &v {
        dr.push_sampled(r, &mut |s| out.push(s.estimate.t_s));
    }
    let before = out.len();
    let mut f = GnssFix::new(110.0, 48.137 + 9e-5 * 110.0, 11.575);
    f.sigma_m = Some(3.0);
    dr.push_sampled(&Record::Fix(f), &mut |s| out.push(s.estimate.t_s));
    // The gap's estimates up to 1.5 s before the new record are out.
    assert!(out.len() >= before + 99, "{} then {}", before, out.len());
    assert!(out.windows(2).all(|w| w[1] - w[0] == 1.0), "{out:?}");
    assert!(*out.last().unwrap() <= 108.5);
}
