//! The held-out independent drives (opt-in): `tools/drives/make_heldout.sh DIR`, then
//! `HELDOUT_DIR=DIR cargo test --release --test real heldout:: -- --ignored --nocapture`.
//!
//! Written by code that shares nothing with the crate's simulator or filter (another road
//! model, other sensor error models, another place: Christchurch, southern hemisphere), with
//! five 60 s outages in each 20-minute drive (the fixes removed: the log's own gaps, scored
//! against its truth). Never tuned on: the budgets here are the issues' targets.

use deadreckon::drift::{self, DriftConfig, DriftResult, Summary};
use deadreckon::filter::{FusionSettings, Method};
use deadreckon::log::{ReadOptions, Record, read_all};
use deadreckon::pipeline::{DeadReckoner, Grid, PipelineConfig};
use deadreckon::replay::Replay;
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(std::env::var("HELDOUT_DIR").expect("HELDOUT_DIR: the held-out set"))
}

const SEEDS: [u32; 3] = [701, 702, 703];

fn read(name: &str) -> Vec<Record> {
    let f = std::fs::File::open(dir().join(format!("{name}.log"))).expect(name);
    let (records, stats) = read_all(std::io::BufReader::new(f), &ReadOptions::default()).unwrap();
    assert_eq!(
        stats.rejected_total(),
        0,
        "{name}: {}",
        stats.summary_line()
    );
    records
}

/// The benchmark pooled over the seeds of `config`, with `fusion` settings.
fn pooled(config: &str, fusion: FusionSettings) -> DriftResult {
    let cfg = DriftConfig {
        outages_s: vec![60.0],
        fusion,
        ..DriftConfig::default()
    };
    let methods = [Method::Fusion, Method::Paper, Method::Cv];
    let results = SEEDS
        .iter()
        .map(|s| {
            drift::run(
                &read(&format!("{config}-{s}")),
                &methods,
                &cfg,
                &mut |_, _| {},
            )
        })
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    drift::pool(results, &cfg).unwrap()
}

/// The fusion filter's figures over the drives' own gaps.
fn own_gaps<'a>(r: &'a DriftResult, method: &str) -> &'a Summary {
    let m = r.natural.iter().find(|m| m.name == method).unwrap();
    &m.lengths[0].summary
}

fn d_over_s(s: &Summary) -> f64 {
    s.d_over_s_median_pct.unwrap()
}

fn show(what: &str, r: &DriftResult) {
    for m in ["fusion", "paper", "cv"] {
        let s = own_gaps(r, m);
        eprintln!(
            "{what:<34} {m:<7} gaps {:>2}  d/S median {:>6.2} %  p95 {:>6.2} %  radius95 covers {:.3}",
            s.count,
            d_over_s(s),
            s.d_over_s_p95_pct.unwrap(),
            s.consistency.unwrap_or(f64::NAN)
        );
    }
}

/// Issue 11: NMEA inside the own log (interleaved with 50 Hz sensors) against the same
/// drives with FIX records, and the FIX drives with every fix line written 0.4 s late.
#[test]
#[ignore]
fn nmea_in_the_log_late_fixes_and_fix_records_agree() {
    let on_time = FusionSettings::default();
    let a = pooled("a-nmea", on_time);
    let b = pooled("b-fix", on_time);
    let c = pooled(
        "c-fix-late",
        FusionSettings {
            gnss_latency_s: 0.4,
            ..on_time
        },
    );
    show("(a) NMEA in the log", &a);
    show("(b) FIX records", &b);
    show("(c) FIX 0.4 s late, latency set", &c);
    let (da, db, dc) = (
        d_over_s(own_gaps(&a, "fusion")),
        d_over_s(own_gaps(&b, "fusion")),
        d_over_s(own_gaps(&c, "fusion")),
    );
    assert_eq!(own_gaps(&a, "fusion").count, 15);
    assert!(da <= 0.6, "NMEA in the log: {da} %");
    assert!((da - db).abs() <= 0.15, "NMEA {da} % vs FIX {db} %");
    assert!((dc - db).abs() <= 0.15, "late {dc} % vs on time {db} %");
    for r in [&a, &b, &c] {
        assert!(own_gaps(r, "fusion").consistency.unwrap() >= 0.9);
    }
}

/// Issue 11: the mode at the end of every outage of the NMEA-in-the-log drives is `dr`.
#[test]
#[ignore]
fn the_mode_at_every_outage_end_is_dr() {
    for s in SEEDS {
        let name = format!("a-nmea-{s}");
        let side: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir().join(format!("{name}.log.json"))).unwrap(),
        )
        .unwrap();
        let fusion = Method::Fusion
            .navigator(&FusionSettings::default())
            .unwrap();
        let dr =
            DeadReckoner::with_schedule(PipelineConfig::default(), fusion, Grid::new(0.5).unwrap())
                .unwrap();
        let records = read(&name).into_iter().map(Ok::<_, ()>);
        let samples: Vec<_> = Replay::new(records, dr).map(|s| s.unwrap()).collect();
        for o in side["outages"].as_array().unwrap() {
            let end = o["end_t_s"].as_f64().unwrap();
            // The last estimate before the first fix after the outage.
            let last = samples.iter().rev().find(|s| s.estimate.t_s < end).unwrap();
            assert!(end - last.estimate.t_s <= 0.5);
            assert_eq!(
                last.estimate.mode.as_str(),
                "dr",
                "{name} at {end} s: {last:?}"
            );
            assert!(last.estimate.since_fix_s > 58.0);
        }
    }
}
