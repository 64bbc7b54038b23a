//! Online calibration while driving: hard-iron drift tracking gated by field magnitude and
//! dip against the World Magnetic Model, and magnetic-disturbance detection.
//!
//! Policy (when a sample may teach the calibration) is [`OnlineSettings`]; the update is a
//! damped Gauss–Newton step on one sample's residual `|S·(raw − h)| − F` in `h`, which over
//! a drive's changing headings converges like a least-mean-squares filter. A sample whose
//! magnitude or dip is off by more than the gate is a disturbance: it is flagged and never
//! learned from, so a steel bridge cannot drag the calibration away. Drifts larger than the
//! gate therefore need a new calibration ([`fit`](super::fit::fit)).

use crate::compass::tilt::{Tilt, level_field, tilt_from_accel};
use crate::compass::{ExpectedField, IronCorrection};
use crate::math::{atan2, sqrt};

/// Gates and gains of the online calibrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnlineSettings {
    /// Disturbance when |B| differs from the model's total intensity by more than this
    /// fraction. Default 0.15.
    pub field_gate_frac: f64,
    /// Disturbance when the dip differs from the model's inclination by more than this,
    /// degrees. Default 8.
    pub dip_gate_deg: f64,
    /// Fraction of the one-sample Gauss–Newton step taken (0–1). Default 0.02.
    pub gain: f64,
    /// Largest change of h from one sample, input unit. Default 0.5.
    pub max_step_in: f64,
}

impl Default for OnlineSettings {
    fn default() -> Self {
        OnlineSettings {
            field_gate_frac: 0.15,
            dip_gate_deg: 8.0,
            gain: 0.02,
            max_step_in: 0.5,
        }
    }
}

/// What one sample did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnlineOutcome {
    /// Magnitude or dip off beyond the gate: a magnetic disturbance (flag it to the filter).
    pub disturbed: bool,
    /// The sample updated the hard-iron estimate.
    pub used: bool,
    /// Corrected |B|, µT.
    pub field_ut: f64,
    /// Dip of the corrected field, degrees.
    pub dip_deg: f64,
}

/// Tracks hard-iron drift on top of a fitted calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnlineCalibrator {
    correction: IronCorrection,
    total_ut: f64,
    inclination_deg: f64,
    settings: OnlineSettings,
    /// Samples seen, used, and flagged as disturbed.
    pub counts: OnlineCounts,
}

/// Counters of the online calibrator.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OnlineCounts {
    /// Samples given.
    pub seen: u64,
    /// Samples learned from.
    pub used: u64,
    /// Samples flagged as disturbances.
    pub disturbed: u64,
    /// Samples rejected as non-finite.
    pub invalid: u64,
}

impl OnlineCalibrator {
    /// Starts from a correction scaled to µT (a fit with a place) and the model's field.
    /// Returns `None` when the expected field or the correction is not finite.
    pub fn new(
        correction: IronCorrection,
        expected: &ExpectedField,
        settings: OnlineSettings,
    ) -> Option<Self> {
        let total_ut = expected.total_ut();
        if !(correction.is_finite()
            && total_ut.is_finite()
            && total_ut > 0.0
            && expected.inclination_deg.is_finite())
        {
            return None;
        }
        Some(OnlineCalibrator {
            correction,
            total_ut,
            inclination_deg: expected.inclination_deg,
            settings,
            counts: OnlineCounts::default(),
        })
    }

    /// The current correction.
    pub fn correction(&self) -> &IronCorrection {
        &self.correction
    }

    /// One sample: raw field (input unit), body frame, and the accelerometer for levelling
    /// (`None`: level assumed). Non-finite input gives `None` and changes nothing.
    pub fn update(
        &mut self,
        raw: [f64; 3],
        accel_body_mps2: Option<[f64; 3]>,
    ) -> Option<OnlineOutcome> {
        self.counts.seen += 1;
        if !raw.iter().all(|v| v.is_finite()) {
            self.counts.invalid += 1;
            return None;
        }
        let tilt = match accel_body_mps2 {
            None => Tilt::LEVEL,
            Some(a) => match tilt_from_accel(a) {
                Ok(t) => t,
                Err(_) => {
                    self.counts.invalid += 1;
                    return None;
                }
            },
        };
        let m = self.correction.apply(raw);
        let f = sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
        let lv = level_field(m, tilt);
        let dip_deg = atan2(lv[2], sqrt(lv[0] * lv[0] + lv[1] * lv[1])).to_degrees();
        let s = &self.settings;
        let disturbed = f.is_nan()
            || f <= 0.0
            || (f - self.total_ut).abs() > s.field_gate_frac * self.total_ut
            || (dip_deg - self.inclination_deg).abs() > s.dip_gate_deg;
        let mut used = false;
        if disturbed {
            self.counts.disturbed += 1;
        } else {
            // r = |m| − F; ∂r/∂h = −Sᵀm/|m|; step Δh = −gain·r·g/|g|².
            let r = f - self.total_ut;
            let sm = &self.correction.soft_iron;
            let g = [
                -(sm[0][0] * m[0] + sm[1][0] * m[1] + sm[2][0] * m[2]) / f,
                -(sm[0][1] * m[0] + sm[1][1] * m[1] + sm[2][1] * m[2]) / f,
                -(sm[0][2] * m[0] + sm[1][2] * m[1] + sm[2][2] * m[2]) / f,
            ];
            let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
            if g2 > 0.0 {
                let k = -s.gain * r / g2;
                let mut step = [k * g[0], k * g[1], k * g[2]];
                let len = sqrt(step[0] * step[0] + step[1] * step[1] + step[2] * step[2]);
                if len > s.max_step_in {
                    for v in step.iter_mut() {
                        *v *= s.max_step_in / len;
                    }
                }
                for (h, d) in self.correction.hard_iron.iter_mut().zip(step) {
                    *h += d;
                }
                used = true;
                self.counts.used += 1;
            }
        }
        Some(OnlineOutcome {
            disturbed,
            used,
            field_ut: f,
            dip_deg,
        })
    }
}
