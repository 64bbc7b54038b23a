//! Compass deviation from GNSS course: the fit of the curve ([`DeviationCurve`], which the
//! compass applies) and a 16-sector table of mean deviations, with ψ the compass (magnetic)
//! heading and δ = reference − compass. The reference is the GNSS course turned magnetic
//! with the declination, taken only while moving straight at speed ([`DeviationGate`], the
//! policy, kept apart from the fit).

use super::error::CalibrationError;
use crate::angle::{diff_deg, sector_index, wrap_deg_360};
use crate::compass::DeviationCurve;
use crate::math::{atan2, cos, sin, sqrt};
use nalgebra::{SMatrix, SVector};

/// Sectors of compass heading in the deviation table.
pub(crate) const SECTORS: usize = 16;
/// Width of one sector, degrees (22.5°).
pub(crate) const SECTOR_DEG: f64 = 360.0 / SECTORS as f64;

/// Mean deviation per `SECTOR_DEG` sector of compass heading (sector k centred on
/// k·`SECTOR_DEG`), degrees; `None` where no data fell.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SectorTable {
    /// Deviation per sector, degrees.
    pub deviation_deg: [Option<f64>; SECTORS],
}

impl SectorTable {
    /// δ at a compass heading, interpolated linearly between the two neighbouring sector
    /// centres that have data; `None` when neither has.
    pub fn deviation_deg(&self, compass_deg: f64) -> Option<f64> {
        let h = wrap_deg_360(compass_deg);
        let k0 = ((h / SECTOR_DEG) as usize).min(SECTORS - 1);
        let k1 = (k0 + 1) % SECTORS;
        let t = (h - k0 as f64 * SECTOR_DEG) / SECTOR_DEG;
        match (self.deviation_deg[k0], self.deviation_deg[k1]) {
            (Some(a), Some(b)) => Some(a + t * diff_deg(b, a)),
            (Some(a), None) => Some(a),
            (None, Some(b)) => Some(b),
            (None, None) => None,
        }
    }
}

/// Fewest (compass, reference) pairs a deviation fit takes.
pub const MIN_DEVIATION_PAIRS: usize = 10;

/// When a (compass, course) pair may enter the fit: moving and going straight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeviationGate {
    /// Slowest speed, m/s: GNSS course is noise below it. Default 5.
    pub min_speed_mps: f64,
    /// Fastest course change, rad/s: in turns the compass and course disagree by lag and
    /// side slip. Default 3 °/s.
    pub max_turn_rate_rad_s: f64,
}

impl Default for DeviationGate {
    fn default() -> Self {
        DeviationGate {
            min_speed_mps: 5.0,
            max_turn_rate_rad_s: 3f64.to_radians(),
        }
    }
}

impl DeviationGate {
    /// Whether a pair taken at this speed and course change rate may be used.
    pub fn accept(&self, speed_mps: f64, turn_rate_rad_s: f64) -> bool {
        speed_mps.is_finite()
            && turn_rate_rad_s.is_finite()
            && speed_mps >= self.min_speed_mps
            && turn_rate_rad_s.abs() <= self.max_turn_rate_rad_s
    }
}

/// Quality of a deviation fit.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
pub struct DeviationStats {
    /// Pairs used.
    pub samples: usize,
    /// 45° compass-heading sectors with data (0–8); 0 when read from a file written before
    /// it was stored.
    #[cfg_attr(feature = "std", serde(default))]
    pub coverage_8: u8,
    /// RMS of reference − compass before correction, degrees.
    pub rms_before_deg: f64,
    /// RMS after the curve, degrees.
    pub rms_after_deg: f64,
    /// RMS after the sector table, degrees.
    pub rms_after_table_deg: f64,
    /// Whether the full five-term curve was fitted (else only A, for want of coverage).
    pub full_curve: bool,
}

/// Accumulates (compass, reference) pairs; no heap.
#[derive(Debug, Clone, PartialEq)]
pub struct DeviationFit {
    /// Deviations are fitted relative to this constant (degrees), so that a large constant
    /// (a phone mounted sideways) does not wrap the residuals across ±180°.
    centre_deg: f64,
    ata: SMatrix<f64, 5, 5>,
    atb: SVector<f64, 5>,
    n: usize,
    sum_sq: f64,
    sec_sin: [f64; SECTORS],
    sec_cos: [f64; SECTORS],
    sec_n: [u32; SECTORS],
    // for the constant-only fallback
    mean_sin: f64,
    mean_cos: f64,
}

impl Default for DeviationFit {
    fn default() -> Self {
        Self::new()
    }
}

fn basis(p_deg: f64) -> SVector<f64, 5> {
    let p = p_deg.to_radians();
    SVector::<f64, 5>::from([1.0, sin(p), cos(p), sin(2.0 * p), cos(2.0 * p)])
}

impl DeviationFit {
    /// Empty.
    pub fn new() -> Self {
        Self::with_centre(0.0)
    }

    /// Empty, fitting deviations relative to `centre_deg` (use the circular mean of the
    /// deviations, `circular_mean_deg`, when it may be large).
    pub fn with_centre(centre_deg: f64) -> Self {
        DeviationFit {
            centre_deg: if centre_deg.is_finite() {
                centre_deg
            } else {
                0.0
            },
            ata: SMatrix::zeros(),
            atb: SVector::zeros(),
            n: 0,
            sum_sq: 0.0,
            sec_sin: [0.0; SECTORS],
            sec_cos: [0.0; SECTORS],
            sec_n: [0; SECTORS],
            mean_sin: 0.0,
            mean_cos: 0.0,
        }
    }

    /// Adds one pair: the compass heading and the reference (magnetic) heading, degrees.
    /// Non-finite pairs are ignored; returns whether the pair was taken.
    pub fn push(&mut self, compass_deg: f64, reference_deg: f64) -> bool {
        if !(compass_deg.is_finite() && reference_deg.is_finite()) {
            return false;
        }
        let d = diff_deg(reference_deg, compass_deg);
        let phi = basis(compass_deg);
        self.ata += phi * phi.transpose();
        self.atb += phi * diff_deg(d, self.centre_deg);
        self.n += 1;
        self.sum_sq += d * d;
        let k = sector_index(compass_deg, SECTORS);
        let dr = d.to_radians();
        self.sec_sin[k] += sin(dr);
        self.sec_cos[k] += cos(dr);
        self.sec_n[k] += 1;
        self.mean_sin += sin(dr);
        self.mean_cos += cos(dr);
        true
    }

    /// Pairs taken so far.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether no pair was taken.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    fn coverage_8(&self) -> u8 {
        let mut c = 0;
        for k8 in 0..8 {
            // 16-sector k covers the 8-sector k/2 (sector 15 and 0 straddle north)
            if self.sec_n[(2 * k8) % SECTORS] > 0 || self.sec_n[(2 * k8 + 1) % SECTORS] > 0 {
                c += 1;
            }
        }
        c
    }

    /// The curve and the table. With at least 5 of 8 sectors covered the five-term curve is
    /// fitted; with less only the constant A (the rest would be extrapolation).
    ///
    /// # Errors
    /// [`CalibrationError::TooFewSamples`] below [`MIN_DEVIATION_PAIRS`] pairs; [`CalibrationError::Collinear`]
    /// when the five-term system is singular.
    pub fn solve(&self) -> Result<(DeviationCurve, SectorTable), CalibrationError> {
        if self.n < MIN_DEVIATION_PAIRS {
            return Err(CalibrationError::TooFewSamples {
                got: self.n,
                need: MIN_DEVIATION_PAIRS,
            });
        }
        let curve = if self.coverage_8() >= 5 {
            let eig = self.ata.symmetric_eigenvalues();
            let condition = eig.min() / eig.max();
            let x = self
                .ata
                .cholesky()
                .filter(|_| condition > 1e-10)
                .ok_or(CalibrationError::Collinear { condition })?
                .solve(&self.atb);
            DeviationCurve {
                a_deg: crate::angle::wrap_deg_180(x[0] + self.centre_deg),
                b_deg: x[1],
                c_deg: x[2],
                d_deg: x[3],
                e_deg: x[4],
            }
        } else {
            DeviationCurve {
                a_deg: atan2(self.mean_sin, self.mean_cos).to_degrees(),
                ..DeviationCurve::default()
            }
        };
        let mut table = SectorTable::default();
        for k in 0..SECTORS {
            if self.sec_n[k] > 0 {
                table.deviation_deg[k] = Some(atan2(self.sec_sin[k], self.sec_cos[k]).to_degrees());
            }
        }
        Ok((curve, table))
    }

    /// The fit with its statistics, evaluated on the pairs given again (the accumulator keeps
    /// no pairs).
    ///
    /// # Errors
    /// As [`DeviationFit::solve`].
    pub fn solve_with_stats(
        &self,
        pairs: impl Iterator<Item = (f64, f64)> + Clone,
    ) -> Result<(DeviationCurve, SectorTable, DeviationStats), CalibrationError> {
        let (curve, table) = self.solve()?;
        let stats = evaluate(&curve, &table, pairs, self.n, self.coverage_8());
        Ok((curve, table, stats))
    }

    /// Fits the pairs in two passes: their circular mean deviation first, then the curve
    /// relative to it (robust to a large constant such as a sideways phone mount).
    ///
    /// # Errors
    /// As [`DeviationFit::solve`].
    pub fn fit_pairs(
        pairs: impl Iterator<Item = (f64, f64)> + Clone,
    ) -> Result<(DeviationCurve, SectorTable, DeviationStats), CalibrationError> {
        let centre = circular_mean_deg(pairs.clone().map(|(c, r)| diff_deg(r, c)));
        let mut f = DeviationFit::with_centre(centre);
        for (c, r) in pairs.clone() {
            f.push(c, r);
        }
        f.solve_with_stats(pairs)
    }
}

/// Circular mean of angles in degrees (0 for none).
pub(crate) fn circular_mean_deg(angles: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut c) = (0.0, 0.0);
    for a in angles.filter(|a| a.is_finite()) {
        let r = a.to_radians();
        s += sin(r);
        c += cos(r);
    }
    if s == 0.0 && c == 0.0 {
        0.0
    } else {
        atan2(s, c).to_degrees()
    }
}

fn evaluate(
    curve: &DeviationCurve,
    table: &SectorTable,
    pairs: impl Iterator<Item = (f64, f64)>,
    samples: usize,
    coverage_8: u8,
) -> DeviationStats {
    let (mut n, mut b, mut a, mut t) = (0usize, 0.0, 0.0, 0.0);
    for (c, r) in pairs.filter(|(c, r)| c.is_finite() && r.is_finite()) {
        n += 1;
        let d0 = diff_deg(r, c);
        b += d0 * d0;
        let d1 = diff_deg(r, curve.apply(c));
        a += d1 * d1;
        let d2 = diff_deg(r, wrap_deg_360(c + table.deviation_deg(c).unwrap_or(0.0)));
        t += d2 * d2;
    }
    let rms = |s: f64| if n > 0 { sqrt(s / n as f64) } else { 0.0 };
    DeviationStats {
        samples,
        coverage_8,
        rms_before_deg: rms(b),
        rms_after_deg: rms(a),
        rms_after_table_deg: rms(t),
        full_curve: coverage_8 >= 5,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_known_curve() {
        let truth = DeviationCurve {
            a_deg: 1.5,
            b_deg: -4.0,
            c_deg: 2.5,
            d_deg: 0.8,
            e_deg: -1.2,
        };
        let mut f = DeviationFit::new();
        let mut pairs = vec![];
        for i in 0..720 {
            let compass = i as f64 * 0.5;
            let reference = truth.apply(compass);
            f.push(compass, reference);
            pairs.push((compass, reference));
        }
        let (c, table, stats) = f.solve_with_stats(pairs.iter().copied()).unwrap();
        for (got, want) in [
            (c.a_deg, 1.5),
            (c.b_deg, -4.0),
            (c.c_deg, 2.5),
            (c.d_deg, 0.8),
            (c.e_deg, -1.2),
        ] {
            assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        }
        assert!(stats.rms_before_deg > 3.0 && stats.rms_after_deg < 1e-9);
        assert!(
            stats.rms_after_table_deg < 0.5,
            "{}",
            stats.rms_after_table_deg
        );
        assert!(table.deviation_deg.iter().all(|d| d.is_some()));
        assert_eq!(stats.coverage_8, 8);
    }

    #[test]
    fn a_sideways_mount_does_not_wrap_the_fit() {
        let truth = DeviationCurve {
            a_deg: 178.0,
            b_deg: 3.0,
            c_deg: -2.0,
            d_deg: 1.0,
            e_deg: 0.5,
        };
        let pairs: Vec<(f64, f64)> = (0..360)
            .map(|i| (i as f64, truth.apply(i as f64)))
            .collect();
        let (c, _, stats) = DeviationFit::fit_pairs(pairs.iter().copied()).unwrap();
        assert!((c.a_deg - 178.0).abs() < 1e-9, "{c:?}");
        assert!((c.b_deg - 3.0).abs() < 1e-9 && (c.e_deg - 0.5).abs() < 1e-9);
        assert!(stats.rms_after_deg < 1e-9 && stats.rms_before_deg > 170.0);
        // one pass around 0 wraps: the curve is poor
        let mut f = DeviationFit::new();
        for (a, b) in &pairs {
            f.push(*a, *b);
        }
        let (_, _, naive) = f.solve_with_stats(pairs.iter().copied()).unwrap();
        assert!(naive.rms_after_deg > 1.0);
    }

    #[test]
    fn partial_coverage_fits_the_constant_only() {
        let mut f = DeviationFit::new();
        for i in 0..50 {
            f.push(80.0 + i as f64 * 0.5, 83.0 + i as f64 * 0.5);
        }
        let (c, table) = f.solve().unwrap();
        assert!((c.a_deg - 3.0).abs() < 1e-9 && c.b_deg == 0.0);
        assert!(table.deviation_deg(90.0).is_some());
        assert!(table.deviation_deg(270.0).is_none());
        let few = DeviationFit::new();
        assert!(few.solve().is_err());
        assert!(!DeviationGate::default().accept(2.0, 0.0));
        assert!(!DeviationGate::default().accept(10.0, 5f64.to_radians()));
        assert!(DeviationGate::default().accept(10.0, 1f64.to_radians()));
    }
}
