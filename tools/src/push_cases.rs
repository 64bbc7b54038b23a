//! The push cases of `benches/filter.rs`, shared with the `push_cost` tool (which runs
//! one of them a given number of times, for instruction counts under callgrind).
//!
//! `FusionPush` is the navigator alone: `Fusion::push` of a fix and a heading, 0.1 s apart
//! from the previous pair. `DeadReckonerPush` pushes the same fix and heading as records
//! through the whole `DeadReckoner`: ordering (key, ring copy, a checkpoint of the whole
//! state every window/12 of log time, expiry), the record-to-input conversion (health
//! checks) and the same navigator. The heading sentence's sigma is set to the 1° of
//! `FusionPush`, so the navigator receives the very same inputs. The two records share a
//! time, so they are pushed in the fusion order of equal times (heading, then fix, as the
//! readers emit them), which fuses them without reordering; the navigator does the same
//! work (one prediction to the pair's time, two updates) in the other order.

use deadreckon::compass::{CompassFlags, Heading, TrueHeading};
use deadreckon::filter::{Fusion, FusionSettings, HeadingObs, Input, Navigator};
use deadreckon::gnss::GnssFix;
use deadreckon::pipeline::{DeadReckoner, PipelineConfig};
use deadreckon::sample::Record;
use std::hint::black_box;

/// The navigator of both cases.
fn settings() -> FusionSettings {
    FusionSettings {
        heading_bias_init_deg: Some(0.0),
        ..FusionSettings::default()
    }
}

/// The fixes that initialise the navigator: 11 m/s north, one a second.
fn start_fix(t_s: f64, i: u32) -> GnssFix {
    let mut fix = GnssFix::new(t_s, 48.0 + 1e-4 * f64::from(i), 11.0);
    fix.speed_mps = Some(11.0);
    fix.course_deg = Some(0.0);
    fix
}

/// The fix of the pair at `t_s`.
fn fix_at(t_s: f64) -> GnssFix {
    GnssFix::new(t_s, 48.0002 + 1e-5 * t_s, 11.0)
}

/// `Fusion::push` of a fix and a heading.
pub struct FusionPush {
    f: Fusion,
    t_s: f64,
}

impl FusionPush {
    /// The navigator initialised by three fixes.
    pub fn start() -> Self {
        let mut f = Fusion::new(settings()).expect("valid settings");
        let mut t_s = 0.0;
        for i in 0..3 {
            f.push(&Input::Fix(start_fix(t_s, i)));
            t_s += 1.0;
        }
        Self { f, t_s }
    }

    /// One pair, 0.1 s after the previous one.
    pub fn step(&mut self) {
        self.t_s += 0.1;
        let t = self.t_s;
        black_box(self.f.push(&Input::Fix(fix_at(t))));
        black_box(self.f.push(&Input::Heading(HeadingObs {
            t_s: t,
            heading: Heading::True(TrueHeading::from_deg(0.5)),
            sigma_deg: 1.0,
            flags: CompassFlags::default(),
        })));
    }
}

/// `DeadReckoner::push` of the same fix and heading as records.
pub struct DeadReckonerPush {
    dr: DeadReckoner<Fusion>,
    t_s: f64,
}

impl DeadReckonerPush {
    /// Initialised by the same three fixes.
    pub fn start() -> Self {
        let config = PipelineConfig {
            heading_sentence_sigma_deg: 1.0,
            ..PipelineConfig::default()
        };
        let nav = Fusion::new(settings()).expect("valid settings");
        let mut dr = DeadReckoner::new(config, nav).expect("valid settings");
        let mut t_s = 0.0;
        for i in 0..3 {
            dr.push(&Record::Fix(start_fix(t_s, i)));
            t_s += 1.0;
        }
        Self { dr, t_s }
    }

    /// One pair, 0.1 s after the previous one.
    pub fn step(&mut self) {
        self.t_s += 0.1;
        let t = self.t_s;
        black_box(self.dr.push(&Record::Heading {
            t_s: t,
            heading_deg: 0.5,
            is_true: true,
        }));
        black_box(self.dr.push(&Record::Fix(fix_at(t))));
    }

    /// Panics unless every record went straight through: none reordered, late or dropped.
    pub fn check(&self) {
        let s = self.dr.stats();
        assert_eq!((s.order.reordered, s.order.late), (0, 0), "reordered");
        assert_eq!(s.pipeline.dropped(), 0, "dropped by the conversion");
    }
}
