//! Replays a log through a `DeadReckoner` (pipeline and fusion filter) and prints what the
//! filter learned (`Fusion::learned()`), the outcome of every record by kind and reason, and
//! how many estimates a 1 s grid gave, by mode:
//!
//! `cargo run --release --example learned -- FILE|DIR [--mount SPEC] [--yaw-source z|gravity]
//! [--format F]`
//!
//! A directory is read file by file and merged by time, as `deadreckon replay DIR` does.

use deadreckon::DeadReckoner;
use deadreckon::filter::{Estimate, Fusion, FusionSettings, Outcome};
use deadreckon::log::{Format, Merge, Mount, ReadOptions, Record, read_all};
use deadreckon::pipeline::{Grid, PipelineConfig, Sample};
use std::collections::BTreeMap;
use std::path::Path;

fn fail(msg: String) -> ! {
    eprintln!("learned: {msg}");
    std::process::exit(2)
}

fn read(path: &Path, o: &ReadOptions) -> Vec<Record> {
    if path.is_dir() {
        let mut m =
            Merge::open_dir(path, o).unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
        let recs: Vec<Record> = m
            .by_ref()
            .collect::<Result<_, _>>()
            .unwrap_or_else(|e| fail(e.to_string()));
        eprintln!("{}: {}", path.display(), m.stats().summary_line());
        return recs;
    }
    let f = std::fs::File::open(path).unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
    let (recs, st) = read_all(std::io::BufReader::new(f), o)
        .unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
    eprintln!("{}: {}", path.display(), st.summary_line());
    recs
}

fn kind(r: &Record) -> &'static str {
    match r {
        Record::Fix(_) => "gnss",
        Record::Mag { .. } => "mag",
        Record::Heading { .. } => "heading",
        Record::Spd { .. } => "speed",
        Record::Gyr { .. } => "yaw_rate",
        Record::Acc { .. } => "accel",
        Record::Truth(_) => "truth",
    }
}

fn outcome(o: &Outcome) -> String {
    match o {
        Outcome::Accepted => "accepted".into(),
        Outcome::Ignored => "ignored".into(),
        Outcome::Rejected(r) => {
            let s = format!("{r:?}");
            let name = s.split([' ', '{', '(']).next().unwrap_or("");
            format!("rejected:{name}")
        }
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mut path = None;
    let mut o = ReadOptions::default();
    let mut cfg = PipelineConfig::default();
    let mut settings = FusionSettings::default();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--mount" => {
                let m = args
                    .next()
                    .unwrap_or_else(|| fail("--mount needs a value".into()));
                o.mount = m
                    .parse::<Mount>()
                    .unwrap_or_else(|e| fail(format!("--mount {m}: {e}")));
            }
            "--format" => {
                let f = args
                    .next()
                    .unwrap_or_else(|| fail("--format needs a value".into()));
                o.format = f.parse::<Format>().unwrap_or_else(|e| fail(e));
            }
            "--yaw-source" => match args.next().as_deref() {
                Some("z") => cfg.yaw_from_gravity = false,
                Some("gravity") => cfg.yaw_from_gravity = true,
                other => fail(format!("--yaw-source {other:?}: want z or gravity")),
            },
            "--gyro-scale-sigma" => {
                let v = args.next().unwrap_or_default();
                settings.init_gyro_scale_sigma = v
                    .parse()
                    .unwrap_or_else(|_| fail(format!("--gyro-scale-sigma {v}")));
            }
            _ if path.is_none() => path = Some(a),
            _ => fail(format!("unexpected argument {a}")),
        }
    }
    let Some(path) = path else {
        fail("usage: learned FILE|DIR [--mount SPEC] [--yaw-source z|gravity] [--format F]".into())
    };
    let records = read(Path::new(&path), &o);
    let fusion = Fusion::new(settings).unwrap_or_else(|e| fail(e.to_string()));
    let grid = Grid::new(1.0).unwrap_or_else(|e| fail(e.to_string()));
    let mut dr =
        DeadReckoner::with_schedule(cfg, fusion, grid).unwrap_or_else(|e| fail(e.to_string()));
    let mut tally: BTreeMap<(&'static str, String), u64> = BTreeMap::new();
    let mut modes: BTreeMap<&'static str, u64> = BTreeMap::new();
    let mut last: Option<Estimate> = None;
    let mut learned_at: Vec<(f64, deadreckon::filter::Learned)> = Vec::new();
    let mut grid = |s: &Sample| {
        *modes.entry(s.estimate.mode.as_str()).or_default() += 1;
        last = Some(s.estimate);
    };
    let t_first = records.first().map(Record::t_s).unwrap_or(0.0);
    let mut next_report = t_first + 60.0;
    for r in &records {
        let out = dr.push_sampled(r, &mut grid);
        *tally.entry((kind(r), outcome(&out))).or_default() += 1;
        if r.t_s() >= next_report {
            if let Some(l) = dr.learned() {
                learned_at.push((r.t_s() - t_first, l));
            }
            next_report += 60.0;
        }
    }
    dr.finish(&mut grid);
    let fusion = dr.navigator();
    println!("# {path}");
    println!("pipeline: {:?}", dr.pipeline().stats());
    println!("order: {:?}", dr.stats().order);
    for ((k, o), n) in &tally {
        println!("record {k:9} {o:28} {n}");
    }
    println!("estimates on a 1 s grid by mode: {modes:?}");
    if let Some(e) = last {
        println!(
            "last estimate: t={:.1} lat={:.6} lon={:.6} heading={:.1} speed={:.2} r95={:.1} mode={:?}",
            e.t_s, e.lat_deg, e.lon_deg, e.heading_deg, e.speed_mps, e.radius95_m, e.mode
        );
    }
    let (resets, n_resets) = fusion.resets();
    let list: Vec<String> = resets
        .map(|r| format!("{:.0}s {:?} {:.0}m", r.t_s - t_first, r.reason, r.jump_m))
        .collect();
    println!("resets: {n_resets} {list:?}");
    println!(
        "learned every 60 s: t_s speed_scale heading_bias_deg gyro_bias_deg_s gyro_scale_error"
    );
    for (t, l) in &learned_at {
        println!(
            "  {t:6.0} {:.4} {:8.2} {:7.3} {:+.4}",
            l.speed_scale,
            l.heading_bias_deg,
            l.gyro_bias_rad_s.to_degrees(),
            l.gyro_scale_error
        );
    }
    match fusion.learned() {
        Some(l) => println!(
            "learned at the end: speed_scale {:.4} ± {:.4}; heading_bias {:.2}° ± {:.2}° (known: {}); deviation B,C,D,E {:.2?}°; gyro_bias {:.3} ± {:.3} °/s; gyro_scale_error {:+.4} ± {:.4}",
            l.speed_scale,
            l.speed_scale_sigma,
            l.heading_bias_deg,
            l.heading_bias_sigma_deg,
            l.heading_bias_known,
            l.deviation_deg,
            l.gyro_bias_rad_s.to_degrees(),
            l.gyro_bias_sigma_rad_s.to_degrees(),
            l.gyro_scale_error,
            l.gyro_scale_error_sigma
        ),
        None => println!("learned at the end: nothing (the filter never initialised)"),
    }
}
