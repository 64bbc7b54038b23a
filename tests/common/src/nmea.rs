//! NMEA text for the time hazards: GGA and RMC sentences of a vehicle driving north at
//! 15 m/s, with the times of day and dates the test chooses, and a runner that reads the bytes
//! with `log::Reader` and feeds `Pipeline` → `Fusion`, asserting the invariants after every
//! record.

use crate::records::{Recording, is_spd};
use deadreckon::DeadReckoner;
use deadreckon::filter::{Fusion, FusionSettings, Outcome};
use deadreckon::gnss::GnssFix;
use deadreckon::log::{Event, ReadOptions, Reader, Record, Stats};
use deadreckon::pipeline::{Pipeline, PipelineConfig};

/// Speed of the generated vehicle, m/s (north).
pub const SPEED_MPS: f64 = 15.0;

/// `$body*hh`: a sentence with its checksum, no line end.
pub fn sentence(body: &str) -> String {
    let cs = deadreckon::log::checksum(body);
    format!("${body}*{cs:02X}")
}

/// [`sentence`] with the CR LF that ends it on the wire.
pub fn nmea(body: &str) -> String {
    sentence(body) + "\r\n"
}

/// Degrees as NMEA's `ddmm.mmmm` (`deg_digits` 2 for latitude, 3 for longitude), no sign.
pub fn dm(v: f64, deg_digits: usize) -> String {
    let a = v.abs();
    let d = a.floor();
    let m = (a - d) * 60.0;
    format!("{:0w$}{:07.4}", d as u32, m, w = deg_digits)
}

/// Position after `k_s` seconds of driving north from the origin.
pub fn position(k_s: f64) -> (f64, f64) {
    crate::drive::origin().en_to_lat_lon(0.0, SPEED_MPS * k_s)
}

/// GGA for time of day `hms` ("235959.00") at drive second `k_s`; RMC too when `ddmmyy`.
pub fn epoch(hms: &str, ddmmyy: Option<&str>, k_s: f64) -> String {
    let (lat, lon) = position(k_s);
    let (la, lo) = (dm(lat, 2), dm(lon, 3));
    let mut s = nmea(&format!(
        "GPGGA,{hms},{la},N,{lo},E,1,09,0.9,520.0,M,47.0,M,,"
    ));
    if let Some(d) = ddmmyy {
        let kn = SPEED_MPS / 0.514_444;
        s.push_str(&nmea(&format!(
            "GPRMC,{hms},A,{la},N,{lo},E,{kn:.2},0.0,{d},,,A"
        )));
    }
    s
}

/// `hh mm ss` after adding `k` seconds to `h:m:s` (within the day, wrapping at midnight).
pub fn hms_plus(h: u32, m: u32, s: u32, k: u32) -> String {
    let t = (h * 3600 + m * 60 + s + k) % 86_400;
    format!("{:02}{:02}{:02}.00", t / 3600, (t / 60) % 60, t % 60)
}

pub struct TimeRun {
    pub fixes: Vec<GnssFix>,
    pub outcomes: Vec<Outcome>,
    pub stats: Stats,
    pub pipeline: Pipeline,
    pub fusion: Fusion,
}

/// Reads `text` and replays it; the filter's time never goes backwards.
pub fn replay(text: &str, opts: &ReadOptions) -> TimeRun {
    let mut reader = Reader::new(text.as_bytes(), opts);
    let nav = Recording::new(Fusion::new(FusionSettings::default()).unwrap());
    let log = nav.log.clone();
    let mut dr = DeadReckoner::new(PipelineConfig::default(), nav).unwrap();
    let (mut fixes, mut outcomes) = (Vec::new(), Vec::new());
    let mut t_filter = f64::NEG_INFINITY;
    while let Some(ev) = reader.next_event().unwrap() {
        let Event::Record(r) = ev else { continue };
        if let Record::Fix(f) = &r {
            fixes.push(f.clone());
        }
        let before = log.borrow().len();
        let outcome = dr.push(&r);
        if outcome == Outcome::Rejected(deadreckon::filter::Rejection::Late) {
            outcomes.push(outcome);
        }
        if log.borrow().len() > before {
            outcomes.push(outcome);
            if let Some(st) = dr.navigator().inner.state() {
                assert!(st.x.iter().all(|v| v.is_finite()));
                assert!(is_spd(&st.p));
                assert!(st.t_s >= t_filter, "filter rewound");
                t_filter = st.t_s;
            }
        }
    }
    let stats = reader.stats().clone();
    assert!(stats.balanced(), "{stats:?}");
    TimeRun {
        fixes,
        outcomes,
        stats,
        pipeline: dr.pipeline().clone(),
        fusion: dr.navigator().inner.clone(),
    }
}
