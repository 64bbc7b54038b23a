//! The samples a drive gives a calibration (std): magnetometer, accelerometer and GNSS
//! fixes, sorted by time, from a log's records or from a plain `x y z` magnetometer dump.

use super::deviation::DeviationGate;
use super::pairs::{DeviationPairs, TimedVector, deviation_pairs};
use crate::compass::IronCorrection;
use crate::gnss::GnssFix;
use crate::sample::Record;
use chrono::NaiveDate;

/// How many leading lines [`looks_like_xyz`] looks at.
pub(crate) const XYZ_SNIFF_LINES: usize = 5;

/// A drive's calibration samples, each series sorted by time.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CalibrationSamples {
    /// `(t_s, field)` in the body frame, input unit.
    pub mag: Vec<TimedVector>,
    /// `(t_s, specific force)`, m/s², body frame.
    pub acc: Vec<TimedVector>,
    /// GNSS epochs.
    pub fixes: Vec<GnssFix>,
}

impl CalibrationSamples {
    /// The MAG, ACC and FIX records (the others are ignored), each series sorted by time
    /// (stably: records of one time keep their order).
    pub fn from_records(records: impl IntoIterator<Item = Record>) -> Self {
        let mut d = CalibrationSamples::default();
        for r in records {
            match r {
                Record::Mag { t_s, ut } => d.mag.push((t_s, ut)),
                Record::Acc { t_s, mps2 } => d.acc.push((t_s, mps2)),
                Record::Fix(f) => d.fixes.push(f),
                _ => {}
            }
        }
        d.mag.sort_by(|x, y| x.0.total_cmp(&y.0));
        d.acc.sort_by(|x, y| x.0.total_cmp(&y.0));
        d.fixes.sort_by(|x, y| x.t_s.total_cmp(&y.t_s));
        d
    }

    /// Magnetometer readings only, the `k`-th stamped `k` seconds.
    pub fn from_mag(readings: impl IntoIterator<Item = [f64; 3]>) -> Self {
        CalibrationSamples {
            mag: readings
                .into_iter()
                .enumerate()
                .map(|(i, m)| (i as f64, m))
                .collect(),
            ..CalibrationSamples::default()
        }
    }

    /// The magnetometer readings without their times, in time order.
    pub fn mag_readings(&self) -> Vec<[f64; 3]> {
        self.mag.iter().map(|(_, m)| *m).collect()
    }

    /// The UTC date of the first fix that has one.
    pub fn first_fix_date(&self) -> Option<NaiveDate> {
        self.fixes
            .iter()
            .find_map(|f| f.utc.map(|u| u.date_naive()))
    }

    /// The (compass, reference) pairs for a deviation fit: see [`DeviationPairs`]. `date` is
    /// the day for fixes without a UTC date.
    pub fn deviation_pairs(
        &self,
        correction: IronCorrection,
        gate: DeviationGate,
        date: Option<NaiveDate>,
    ) -> DeviationPairs<'_> {
        deviation_pairs(&self.fixes, &self.mag, &self.acc, correction, gate, date)
    }
}

/// Plain `x y z` lines (whitespace or comma separated, `#` comments): a raw magnetometer dump.
/// Returns `None` when any non-comment line is not three numbers.
pub fn parse_xyz(text: &str) -> Option<Vec<[f64; 3]>> {
    let mut out = Vec::new();
    for line in text.lines() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let v: Vec<f64> = l
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|s| !s.is_empty())
            .map(|s| s.parse::<f64>())
            .collect::<Result<_, _>>()
            .ok()?;
        if v.len() != 3 {
            return None;
        }
        out.push([v[0], v[1], v[2]]);
    }
    Some(out)
}

/// Whether the start of a file reads as an `x y z` dump: its first `XYZ_SNIFF_LINES` lines
/// parse with [`parse_xyz`] and give at least one reading.
pub fn looks_like_xyz(head: &str) -> bool {
    let first_lines: String = head
        .lines()
        .take(XYZ_SNIFF_LINES)
        .collect::<Vec<_>>()
        .join("\n");
    parse_xyz(&first_lines).is_some_and(|v| !v.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xyz_lines_parse_with_comments_commas_and_blanks() {
        let v = parse_xyz("# dump\n1 2 3\n\n 4,5,6 \n-7\t8e1  -9.5\n").unwrap();
        assert_eq!(
            v,
            vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [-7.0, 80.0, -9.5]]
        );
        assert_eq!(parse_xyz("# nothing\n"), Some(vec![]));
        assert_eq!(parse_xyz("1 2\n"), None);
        assert_eq!(parse_xyz("1 2 3 4\n"), None);
        assert_eq!(parse_xyz("1 2 x\n"), None);
    }

    #[test]
    fn a_log_does_not_look_like_xyz_and_a_dump_does() {
        assert!(looks_like_xyz("1 2 3\n4 5 6\n"));
        // Only the first lines are looked at: a bad line later is found by parse_xyz.
        assert!(looks_like_xyz("1 2 3\n1 2 3\n1 2 3\n1 2 3\n1 2 3\nbad\n"));
        assert!(!looks_like_xyz("0.004,MAG,30.1,7.2,50.6\n"));
        assert!(!looks_like_xyz("$GPGGA,235958.00,4807.0440,N\n"));
        assert!(!looks_like_xyz("# only a comment\n"));
        assert!(!looks_like_xyz(""));
    }

    #[test]
    fn records_sort_into_series() {
        let recs = vec![
            Record::Mag {
                t_s: 2.0,
                ut: [2.0; 3],
            },
            Record::Acc {
                t_s: 1.0,
                mps2: [0.0, 0.0, -9.8],
            },
            Record::Fix(GnssFix::new(3.0, 48.0, 11.0)),
            Record::Mag {
                t_s: 1.0,
                ut: [1.0; 3],
            },
            Record::Spd { t_s: 1.5, mps: 3.0 },
            Record::Fix(GnssFix::new(0.5, 48.0, 11.0)),
        ];
        let d = CalibrationSamples::from_records(recs);
        assert_eq!(d.mag, vec![(1.0, [1.0; 3]), (2.0, [2.0; 3])]);
        assert_eq!(d.acc.len(), 1);
        assert_eq!(
            d.fixes.iter().map(|f| f.t_s).collect::<Vec<_>>(),
            vec![0.5, 3.0]
        );
        assert_eq!(d.mag_readings(), vec![[1.0; 3], [2.0; 3]]);
        assert_eq!(d.first_fix_date(), None);
        let m = CalibrationSamples::from_mag([[1.0; 3], [2.0; 3]]);
        assert_eq!(m.mag, vec![(0.0, [1.0; 3]), (1.0, [2.0; 3])]);
        assert!(m.acc.is_empty() && m.fixes.is_empty());
    }
}
