//! Runs every method on the same records with the fixes inside outage windows withheld,
//! samples each estimate through the outages, and scores it against the reference: the
//! log's TRUTH records where it has them, else the withheld fixes. Every run goes through
//! [`DeadReckoner`], as `replay` does, so the two give the same estimates for the same
//! records.

use super::metrics::{Epoch, OutageScore, Summary, summarize};
use super::outage::{Motion, OutageConfig, Window, plan};
use super::reference::Reference;
use crate::angle::diff_deg;
use crate::filter::{AnyNavigator, Fusion, FusionSettings, Method};
use crate::geodesy::{Geodetic, LocalFrame};
use crate::gnss::GnssFix;
use crate::pipeline::{DeadReckoner, Never, PipelineConfig, Sample, Schedule, Times};
use crate::sample::{Record, Sensor, Sensors, Truth};
use crate::smoothing::SmoothedReplay;
use core::convert::Infallible;

/// Shortest log gap scored as a natural outage, s.
pub(crate) const NATURAL_MIN_S: f64 = 10.0;

/// How the benchmark runs.
#[derive(Debug, Clone)]
pub struct DriftConfig {
    /// Outage lengths, s.
    pub outages_s: Vec<f64>,
    /// Sampling interval inside an outage, s.
    pub every_s: f64,
    /// Seed for the window placement.
    pub seed: u64,
    /// Window placement rules.
    pub outage: OutageConfig,
    /// The record-to-input conversion (compass calibration, reorder window, ...).
    pub pipeline: PipelineConfig,
    /// The fusion filter's settings (the baselines take their defaults).
    pub fusion: FusionSettings,
    /// The sensors the vehicle has: the records of the others are left out (`--sensors`).
    /// GNSS must be among them (its fixes are what the outages withhold).
    pub sensors: Sensors,
    /// Also score the fixed-interval smoother over the fusion filter's run, as the method
    /// `smoothed` (after the others).
    pub smoothed: bool,
}

/// What one column of the benchmark runs: a navigator, or the smoother over the fusion
/// filter's run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Runner {
    Navigator(Method),
    Smoothed,
}

impl Runner {
    fn name(self) -> &'static str {
        match self {
            Runner::Navigator(m) => m.as_str(),
            Runner::Smoothed => "smoothed",
        }
    }
}

impl Default for DriftConfig {
    fn default() -> Self {
        Self {
            outages_s: vec![30.0, 60.0, 120.0],
            every_s: 1.0,
            seed: 1,
            outage: OutageConfig::default(),
            pipeline: PipelineConfig::default(),
            fusion: FusionSettings::default(),
            sensors: Sensors::ALL,
            smoothed: false,
        }
    }
}

/// What the errors were measured against.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReferenceKind {
    /// The log's TRUTH records.
    Truth,
    /// The withheld GNSS fixes themselves (a real log without truth).
    WithheldFixes,
}

/// One method's scores for one outage length.
#[derive(Debug, Clone, PartialEq)]
pub struct LengthResult {
    /// Outage length, s.
    pub length_s: f64,
    /// Per outage.
    pub outages: Vec<OutageScore>,
    /// Across outages.
    pub summary: Summary,
}

/// One method's results.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodResult {
    /// Method name.
    pub name: String,
    /// Per outage length, in the order of [`DriftConfig::outages_s`].
    pub lengths: Vec<LengthResult>,
}

/// The whole benchmark's results.
#[derive(Debug, Clone, PartialEq)]
pub struct DriftResult {
    /// The reference used.
    pub reference: ReferenceKind,
    /// The windows per outage length.
    pub windows: Vec<OutageWindows>,
    /// Per method.
    pub methods: Vec<MethodResult>,
    /// Per method, on the log's own GNSS gaps of at least `NATURAL_MIN_S` (tunnels),
    /// nothing withheld; scored only when the log has truth. One [`LengthResult`] each, whose
    /// `length_s` is the longest gap. Empty without truth or gaps.
    pub natural: Vec<MethodResult>,
    /// The reference track, for plots.
    pub track: Vec<ReferencePoint>,
}

/// The outage windows of one length.
#[derive(Debug, Clone, PartialEq)]
pub struct OutageWindows {
    /// The outages' length, s.
    pub length_s: f64,
    /// Where they were placed.
    pub windows: Vec<Window>,
}

/// A point of the reference track (the truth, else the fixes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferencePoint {
    /// Time, s.
    pub t_s: f64,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
}

impl DriftResult {
    /// Total outage windows over all lengths.
    pub fn outage_count(&self) -> usize {
        self.windows.iter().map(|w| w.windows.len()).sum()
    }
}

/// Why the benchmark could not run.
#[derive(Debug, Clone, PartialEq)]
pub enum DriftError {
    /// Nothing to score: no fixes in the inputs.
    NoFixes,
    /// A bad setting: its name and value.
    InvalidConfig(&'static str, f64),
    /// No method to run.
    NoMethods,
    /// The pipeline or the fusion filter refused its settings.
    Settings(String),
}

impl core::fmt::Display for DriftError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            DriftError::NoFixes => write!(f, "no GNSS fixes in the input: nothing to withhold"),
            DriftError::InvalidConfig(n, v) => write!(f, "drift setting {n} out of range: {v}"),
            DriftError::NoMethods => write!(f, "no methods to run"),
            DriftError::Settings(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for DriftError {}

fn horizontal_error_m(frame: &LocalFrame, lat: f64, lon: f64) -> f64 {
    let (e, n) = frame.lat_lon_to_en(lat, lon);
    e.hypot(n)
}

/// Runs every method in `methods` on `records` (in arrival order, as a log gives them),
/// once per outage length, with the fixes inside that length's windows withheld, and scores
/// the estimates against the records' truth (for a real log without truth: against the
/// withheld fixes). `progress(done, total)` is called now and then with counts of records
/// pushed.
///
/// # Errors
/// [`DriftError::NoFixes`] without fixes, [`DriftError::NoMethods`] without methods,
/// [`DriftError::InvalidConfig`] for a non-positive interval or outage length,
/// [`DriftError::Settings`] for settings the pipeline or the filter refuse.
pub fn run(
    records: &[Record],
    methods: &[Method],
    cfg: &DriftConfig,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<DriftResult, DriftError> {
    if !(cfg.every_s.is_finite() && cfg.every_s > 0.0) {
        return Err(DriftError::InvalidConfig("every_s", cfg.every_s));
    }
    if let Some(&l) = cfg.outages_s.iter().find(|l| !(l.is_finite() && **l > 0.0)) {
        return Err(DriftError::InvalidConfig("outage length", l));
    }
    if methods.is_empty() && !cfg.smoothed {
        return Err(DriftError::NoMethods);
    }
    let runners: Vec<Runner> = methods
        .iter()
        .map(|m| Runner::Navigator(*m))
        .chain(cfg.smoothed.then_some(Runner::Smoothed))
        .collect();
    if !cfg.sensors.has(Sensor::Gnss) {
        return Err(DriftError::Settings(format!(
            "sensors {}: the benchmark needs gnss (its fixes are what an outage withholds)",
            cfg.sensors
        )));
    }
    for m in methods
        .iter()
        .copied()
        .chain(cfg.smoothed.then_some(Method::Fusion))
    {
        dead_reckoner(m, cfg, Never)?;
    }
    let mut truths: Vec<Truth> = records
        .iter()
        .filter_map(|r| match r {
            Record::Truth(t) => Some(*t),
            _ => None,
        })
        .collect();
    truths.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    let truths = &truths[..];
    let mut fixes: Vec<&GnssFix> = records
        .iter()
        .filter_map(|r| match r {
            Record::Fix(f) if f.kind.is_gnss_position() && f.t_s.is_finite() => Some(f),
            _ => None,
        })
        .collect();
    fixes.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    if fixes.is_empty() {
        return Err(DriftError::NoFixes);
    }
    let reference = Reference { truths, fixes };
    let fix_times: Vec<f64> = reference.fixes.iter().map(|f| f.t_s).collect();
    let motion: Vec<Motion> = if truths.is_empty() {
        reference
            .fixes
            .iter()
            .map(|f| Motion {
                t_s: f.t_s,
                speed_mps: f.speed_mps.unwrap_or(0.0),
            })
            .collect()
    } else {
        truths
            .iter()
            .map(|t| Motion {
                t_s: t.t_s,
                speed_mps: t.speed_mps.unwrap_or(0.0),
            })
            .collect()
    };
    let point = |t_s, lat_deg, lon_deg| ReferencePoint {
        t_s,
        lat_deg,
        lon_deg,
    };
    let track: Vec<ReferencePoint> = if truths.is_empty() {
        reference
            .fixes
            .iter()
            .map(|f| point(f.t_s, f.lat_deg, f.lon_deg))
            .collect()
    } else {
        truths
            .iter()
            .map(|t| point(t.t_s, t.lat_deg, t.lon_deg))
            .collect()
    };

    let windows: Vec<OutageWindows> = cfg
        .outages_s
        .iter()
        .map(|&l| OutageWindows {
            length_s: l,
            windows: plan(l, &fix_times, &motion, &cfg.outage, cfg.seed),
        })
        .collect();
    let total = (records.len() * runners.len() * windows.len()) as u64;
    let mut done = 0u64;
    let tol = err_at_tolerance(cfg.every_s);

    let mut results: Vec<MethodResult> = runners
        .iter()
        .map(|m| MethodResult {
            name: m.name().to_string(),
            lengths: Vec::new(),
        })
        .collect();
    for OutageWindows {
        length_s,
        windows: wins,
    } in &windows
    {
        let plans: Vec<(Window, Vec<f64>, f64)> = wins
            .iter()
            .map(|w| {
                let (ts, d) = reference.schedule(w, cfg.every_s);
                (*w, ts, d)
            })
            .collect();
        for (m, res) in runners.iter().zip(results.iter_mut()) {
            let scores = score_method(records, &reference, &plans, *m, cfg, true, &mut |k| {
                progress(done + k, total)
            })?;
            done += records.len() as u64;
            progress(done, total);
            let summary = summarize(*length_s, &scores, tol);
            res.lengths.push(LengthResult {
                length_s: *length_s,
                outages: scores,
                summary,
            });
        }
    }

    // The log's own outages (tunnels), nothing withheld, when there is truth to score them.
    let mut natural = Vec::new();
    if reference.kind() == ReferenceKind::Truth {
        let gaps: Vec<Window> = super::outage::log_gaps(&fix_times, &cfg.outage)
            .into_iter()
            .filter(|g| g.length_s() >= NATURAL_MIN_S)
            .map(|g| Window {
                start_s: g.start_s,
                end_s: g.end_s - 1e-3,
            })
            .collect();
        if !gaps.is_empty() {
            let longest = gaps.iter().map(|g| g.length_s()).fold(0.0, f64::max);
            let plans: Vec<(Window, Vec<f64>, f64)> = gaps
                .iter()
                .map(|w| {
                    let (ts, d) = reference.schedule(w, cfg.every_s);
                    (*w, ts, d)
                })
                .collect();
            for m in &runners {
                let scores =
                    score_method(records, &reference, &plans, *m, cfg, false, &mut |_| {})?;
                let summary = summarize(longest, &scores, tol);
                natural.push(MethodResult {
                    name: m.name().to_string(),
                    lengths: vec![LengthResult {
                        length_s: longest,
                        outages: scores,
                        summary,
                    }],
                });
            }
        }
    }
    Ok(DriftResult {
        reference: reference.kind(),
        windows,
        methods: results,
        natural,
        track,
    })
}

/// How far from 10, 30, 60, 120 s into an outage a sample may be and still count for the
/// error at that time, s.
pub fn err_at_tolerance(every_s: f64) -> f64 {
    (every_s * 0.5).max(0.6)
}

/// Pools the results of several drives run with the same methods and `cfg` (for example
/// simulated drives with different seeds): outages are concatenated per method and length
/// and the summaries recomputed over the pool. The track is the first drive's. `None` for
/// no results or results whose methods or lengths differ.
pub fn pool(results: Vec<DriftResult>, cfg: &DriftConfig) -> Option<DriftResult> {
    let mut it = results.into_iter();
    let mut acc = it.next()?;
    let tol = err_at_tolerance(cfg.every_s);
    for r in it {
        if r.methods.len() != acc.methods.len() || r.windows.len() != acc.windows.len() {
            return None;
        }
        for (a, b) in acc.windows.iter_mut().zip(r.windows) {
            if a.length_s != b.length_s {
                return None;
            }
            a.windows.extend(b.windows);
        }
        for (a, b) in acc.methods.iter_mut().zip(r.methods) {
            if a.name != b.name || a.lengths.len() != b.lengths.len() {
                return None;
            }
            for (la, lb) in a.lengths.iter_mut().zip(b.lengths) {
                la.outages.extend(lb.outages);
            }
        }
        if acc.natural.is_empty() {
            acc.natural = r.natural;
        } else if r.natural.len() == acc.natural.len() {
            for (a, b) in acc.natural.iter_mut().zip(r.natural) {
                if let (Some(la), Some(lb)) = (a.lengths.first_mut(), b.lengths.into_iter().next())
                {
                    la.length_s = la.length_s.max(lb.length_s);
                    la.outages.extend(lb.outages);
                }
            }
        }
    }
    for m in acc.methods.iter_mut().chain(acc.natural.iter_mut()) {
        for l in &mut m.lengths {
            l.summary = summarize(l.length_s, &l.outages, tol);
        }
    }
    Some(acc)
}

/// A dead reckoner for `method` with the benchmark's settings, sampling at `schedule`.
fn dead_reckoner<S: Schedule>(
    method: Method,
    cfg: &DriftConfig,
    schedule: S,
) -> Result<DeadReckoner<AnyNavigator, S>, DriftError> {
    let nav = method
        .navigator(&cfg.fusion)
        .map_err(|e| DriftError::Settings(format!("fusion settings: {e}")))?;
    DeadReckoner::with_schedule(cfg.pipeline.clone(), nav, schedule)
        .map_err(|e| DriftError::Settings(e.to_string()))
}

/// Runs one method over `records`, withholding the fixes inside `plans`' windows when
/// `withhold`, and scores its estimates at each window's sample times.
fn score_method(
    records: &[Record],
    reference: &Reference<'_>,
    plans: &[(Window, Vec<f64>, f64)],
    runner: Runner,
    cfg: &DriftConfig,
    withhold: bool,
    progress: &mut dyn FnMut(u64),
) -> Result<Vec<OutageScore>, DriftError> {
    let mut scores: Vec<OutageScore> = plans
        .iter()
        .map(|(w, _, d)| OutageScore {
            window: *w,
            dist_m: *d,
            epochs: Vec::new(),
        })
        .collect();
    // Every sample time with its window (windows never overlap).
    let mut at: Vec<(f64, usize)> = plans
        .iter()
        .enumerate()
        .flat_map(|(i, (_, ts, _))| ts.iter().map(move |t| (*t, i)))
        .collect();
    at.sort_by(|a, b| a.0.total_cmp(&b.0));
    at.dedup_by(|a, b| a.0 == b.0);
    let times: Vec<f64> = at.iter().map(|(t, _)| *t).collect();
    let schedule = Times::new(&times).ok_or(DriftError::InvalidConfig("sample time", f64::NAN))?;
    let mut score = |s: &Sample| {
        let t = s.estimate.t_s;
        let Some(&(_, wi)) = at.get(at.partition_point(|(x, _)| *x < t)) else {
            return;
        };
        let Some(r) = reference.at(t) else {
            return;
        };
        let est = &s.estimate;
        let frame = LocalFrame::new(Geodetic {
            lat_deg: r.lat_deg,
            lon_deg: r.lon_deg,
            height_m: 0.0,
        });
        let err = horizontal_error_m(&frame, est.lat_deg, est.lon_deg);
        if !err.is_finite() {
            return;
        }
        scores[wi].epochs.push(Epoch {
            t_into_s: t - plans[wi].0.start_s,
            err_m: err,
            radius95_m: est.radius95_m,
            heading_err_deg: r.heading_deg.map(|h| diff_deg(est.heading_deg, h)),
            lat_deg: est.lat_deg,
            lon_deg: est.lon_deg,
        });
    };
    let kept = |r: &Record| {
        cfg.sensors.keeps(r)
            && !(withhold
                && matches!(r, Record::Fix(f) if plans.iter().any(|(w, _, _)| w.contains(f.t_s))))
    };
    match runner {
        Runner::Navigator(method) => {
            let mut dr = dead_reckoner(method, cfg, schedule)?;
            for (k, r) in records.iter().enumerate() {
                if kept(r) {
                    dr.push_sampled(r, &mut score);
                }
                if k % 20_000 == 0 {
                    progress(k as u64);
                }
            }
            dr.finish(&mut score);
        }
        Runner::Smoothed => {
            let fusion = Fusion::new(cfg.fusion)
                .map_err(|e| DriftError::Settings(format!("fusion settings: {e}")))?;
            let input = records.iter().enumerate().filter_map(|(k, r)| {
                if k % 20_000 == 0 {
                    progress(k as u64);
                }
                kept(r).then(|| Ok::<_, Infallible>(r.clone()))
            });
            let smoothed = SmoothedReplay::new(input, cfg.pipeline.clone(), fusion, schedule)
                .map_err(|e| DriftError::Settings(e.to_string()))?;
            for s in smoothed.flatten() {
                score(&s);
            }
        }
    }
    Ok(scores)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight drive north at 15 m/s for 1200 s; compass reads `compass_err_deg` off.
    fn straight(compass_err_deg: f64) -> Vec<Record> {
        crate::sim::straight::straight_north(compass_err_deg, None, true)
    }

    fn no_truth(records: &[Record]) -> Vec<Record> {
        records
            .iter()
            .filter(|r| !matches!(r, Record::Truth(_)))
            .cloned()
            .collect()
    }

    fn methods() -> Vec<Method> {
        vec![Method::Paper, Method::Cv, Method::Hold]
    }

    #[test]
    fn known_answers_on_a_straight_road() {
        let records = straight(2.0);
        let cfg = DriftConfig {
            outages_s: vec![60.0],
            ..DriftConfig::default()
        };
        let r = run(&records, &methods(), &cfg, &mut |_, _| {}).unwrap();
        assert_eq!(r.reference, ReferenceKind::Truth);
        let n = r.windows[0].windows.len();
        assert!(n >= 5, "{n}");
        let get =
            |name: &str| &r.methods.iter().find(|m| m.name == name).unwrap().lengths[0].summary;
        // paper: 2° heading error → chord error 2·S·sin 1° → d/S = 3.49 %.
        let p = get("paper");
        assert_eq!(p.count, n);
        let d = p.d_over_s_median_pct.unwrap();
        assert!(
            (d - 200.0 * 1f64.to_radians().sin()).abs() < 0.05,
            "paper d/S {d}"
        );
        assert!((p.heading_err_rms_deg.unwrap() - 2.0).abs() < 1e-6);
        // cv: exact on a straight line at constant speed.
        let c = get("cv");
        assert!(c.err_end_max_m.unwrap() < 0.5, "{:?}", c.err_end_max_m);
        // hold: error = distance from the last fix (up to 1 s before the window starts), so
        // d/S is 100–101.7 %; at 10 s, 150–165 m.
        let h = get("hold");
        let d = h.d_over_s_median_pct.unwrap();
        assert!((100.0..=101.7).contains(&d), "{d}");
        let e10 = h.err_at_s[0].median_m.unwrap();
        assert!((150.0..=165.0).contains(&e10), "{e10}");
        assert_eq!(h.consistency, Some(1.0));
        // Distance of each outage: 60 s × 15 m/s.
        for o in &r.methods[0].lengths[0].outages {
            assert!((o.dist_m - 900.0).abs() < 0.5, "{}", o.dist_m);
            assert!((o.epochs.last().unwrap().t_into_s - 60.0).abs() < 1e-9);
        }
    }

    #[test]
    fn the_logs_own_gaps_are_scored_against_truth() {
        let mut records = straight(2.0);
        // A 40 s tunnel: no fixes from 600 s to 640 s.
        records.retain(|i| !matches!(i, Record::Fix(f) if f.t_s > 600.5 && f.t_s < 639.5));
        let cfg = DriftConfig {
            outages_s: vec![30.0],
            ..DriftConfig::default()
        };
        let r = run(&records, &methods(), &cfg, &mut |_, _| {}).unwrap();
        // Injected windows keep clear of it.
        for w in &r.windows[0].windows {
            assert!(w.end_s + 5.0 < 600.0 || w.start_s - 60.0 > 640.0, "{w:?}");
        }
        assert_eq!(r.natural.len(), 3);
        let p = &r.natural[0].lengths[0];
        assert_eq!(p.outages.len(), 1);
        assert!((p.length_s - 40.0).abs() < 0.01);
        // 2° compass error over 600 m: d/S = 200·sin 1° %.
        let d = p.summary.d_over_s_median_pct.unwrap();
        assert!((d - 200.0 * 1f64.to_radians().sin()).abs() < 0.05, "{d}");
        // Without truth nothing natural is scored.
        let r = run(&no_truth(&records), &methods(), &cfg, &mut |_, _| {}).unwrap();
        assert!(r.natural.is_empty());
    }

    #[test]
    fn scores_against_withheld_fixes_without_truth() {
        let records = no_truth(&straight(2.0));
        let cfg = DriftConfig {
            outages_s: vec![30.0],
            ..DriftConfig::default()
        };
        let r = run(&records, &methods(), &cfg, &mut |_, _| {}).unwrap();
        assert_eq!(r.reference, ReferenceKind::WithheldFixes);
        let p = &r.methods[0].lengths[0].summary;
        let d = p.d_over_s_median_pct.unwrap();
        assert!((d - 3.49).abs() < 0.1, "{d}");
    }

    #[test]
    fn pooling_concatenates_outages_and_resummarises() {
        let records = straight(2.0);
        let cfg = DriftConfig {
            outages_s: vec![60.0],
            ..DriftConfig::default()
        };
        let a = run(&records, &methods(), &cfg, &mut |_, _| {}).unwrap();
        let n = a.windows[0].windows.len();
        let p = pool(vec![a.clone(), a.clone()], &cfg).unwrap();
        assert_eq!(p.outage_count(), 2 * n);
        assert_eq!(p.methods[0].lengths[0].summary.count, 2 * n);
        assert_eq!(
            p.methods[0].lengths[0].summary.d_over_s_median_pct,
            a.methods[0].lengths[0].summary.d_over_s_median_pct
        );
        assert!(pool(vec![], &cfg).is_none());
    }

    #[test]
    fn leaving_a_sensor_out_is_leaving_its_records_out() {
        let records = straight(2.0);
        let cfg = DriftConfig {
            outages_s: vec![60.0],
            sensors: "gnss,speed".parse().unwrap(),
            ..DriftConfig::default()
        };
        // With the compass 2° off, paper's dead reckoning ends 3.49 % of the distance off;
        // without it, it holds the last GNSS course, exact on this straight road.
        let d_over_s = |cfg: &DriftConfig| {
            let r = run(&records, &[Method::Paper], cfg, &mut |_, _| {}).unwrap();
            r.methods[0].lengths[0].summary.d_over_s_median_pct.unwrap()
        };
        let all = DriftConfig {
            sensors: Sensors::ALL,
            ..cfg.clone()
        };
        assert!((d_over_s(&all) - 3.49).abs() < 0.1, "{}", d_over_s(&all));
        assert!(d_over_s(&cfg) < 0.5, "{}", d_over_s(&cfg));
        let no_gnss = DriftConfig {
            sensors: "speed,compass".parse().unwrap(),
            ..cfg
        };
        assert!(matches!(
            run(&records, &[Method::Paper], &no_gnss, &mut |_, _| {}),
            Err(DriftError::Settings(_))
        ));
    }

    #[test]
    fn deterministic_and_errors_are_typed() {
        let records = straight(1.0);
        let cfg = DriftConfig::default();
        let a = run(&records, &methods(), &cfg, &mut |_, _| {}).unwrap();
        let b = run(&records, &methods(), &cfg, &mut |_, _| {}).unwrap();
        assert_eq!(a, b);
        assert_eq!(
            run(&[], &methods(), &cfg, &mut |_, _| {}).unwrap_err(),
            DriftError::NoFixes
        );
        let bad = DriftConfig {
            every_s: 0.0,
            ..DriftConfig::default()
        };
        assert!(matches!(
            run(&records, &methods(), &bad, &mut |_, _| {}),
            Err(DriftError::InvalidConfig(..))
        ));
        assert_eq!(
            run(&records, &[], &cfg, &mut |_, _| {}).unwrap_err(),
            DriftError::NoMethods
        );
    }
}
