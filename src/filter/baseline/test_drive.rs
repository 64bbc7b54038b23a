//! The drive the baselines' tests share: a fix, then speed and heading inputs.

use crate::compass::{CompassFlags, Heading, TrueHeading};
use crate::filter::{Estimate, HeadingObs, Input, Navigator, Outcome};
use crate::geodesy::{Geodetic, LocalFrame};
use crate::gnss::GnssFix;

pub(super) const LAT: f64 = 48.0;
pub(super) const LON: f64 = 11.0;

pub(super) fn fix(t: f64, speed: f64, course: f64) -> Input {
    let mut f = GnssFix::new(t, LAT, LON);
    f.sigma_m = Some(2.0);
    f.speed_mps = Some(speed);
    f.course_deg = Some(course);
    Input::Fix(f)
}

pub(super) fn heading(t: f64, deg: f64) -> Input {
    Input::Heading(HeadingObs {
        t_s: t,
        heading: Heading::True(TrueHeading::from_deg(deg)),
        sigma_deg: 1.0,
        flags: CompassFlags::default(),
    })
}

pub(super) fn en_of(e: &Estimate) -> (f64, f64) {
    LocalFrame::new(Geodetic {
        lat_deg: LAT,
        lon_deg: LON,
        height_m: 0.0,
    })
    .lat_lon_to_en(e.lat_deg, e.lon_deg)
}

/// Drive east at 10 m/s for 60 s with speed and heading at 10 Hz.
pub(super) fn drive_east(nav: &mut dyn Navigator, heading_deg: f64) {
    assert_eq!(nav.push(&fix(0.0, 10.0, 90.0)), Outcome::Accepted);
    for k in 1..=600 {
        let t = k as f64 * 0.1;
        nav.push(&Input::Speed { t_s: t, mps: 10.0 });
        nav.push(&heading(t, heading_deg));
    }
}
