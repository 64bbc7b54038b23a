//! A test drive for the unit tests of the replay paths: straight north at 15 m/s for 20
//! minutes from 48° N 11° E, fixes at 1 Hz (sigma 2 m, with course and speed), speeds and a
//! true heading at 10 Hz.

use crate::geodesy::{Geodetic, LocalFrame};
use crate::gnss::GnssFix;
use crate::sample::{Record, Truth};

/// The drive's start, degrees.
pub(crate) const START_LAT_DEG: f64 = 48.0;
/// The drive's start, degrees.
pub(crate) const START_LON_DEG: f64 = 11.0;

/// The drive, its compass reading `compass_err_deg` off north, no fix inside `outage_s`
/// (start, end), with a `Truth` record beside each sample when `truth`.
pub(crate) fn straight_north(
    compass_err_deg: f64,
    outage_s: Option<(f64, f64)>,
    truth: bool,
) -> Vec<Record> {
    let frame = LocalFrame::new(Geodetic {
        lat_deg: START_LAT_DEG,
        lon_deg: START_LON_DEG,
        height_m: 0.0,
    });
    let mut records = Vec::new();
    for k in 0..=12_000 {
        let t = f64::from(k) * 0.1;
        let (lat, lon) = frame.en_to_lat_lon(0.0, 15.0 * t);
        if truth {
            records.push(Record::Truth(Truth {
                t_s: t,
                lat_deg: lat,
                lon_deg: lon,
                heading_deg: Some(0.0),
                speed_mps: Some(15.0),
            }));
        }
        let withheld = outage_s.is_some_and(|(a, b)| (a..=b).contains(&t));
        if k % 10 == 0 && !withheld {
            let mut f = GnssFix::new(t, lat, lon);
            f.sigma_m = Some(2.0);
            f.speed_mps = Some(15.0);
            f.course_deg = Some(0.0);
            records.push(Record::Fix(f));
        }
        records.push(Record::Spd { t_s: t, mps: 15.0 });
        records.push(Record::Heading {
            t_s: t,
            heading_deg: crate::angle::wrap_deg_360(compass_err_deg),
            is_true: true,
        });
    }
    records
}
