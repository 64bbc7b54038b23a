//! Property tests of the reader: no panic on any bytes, balanced accounting, split
//! invariance through `std::io::Read`, time never decreasing, own-format round trip.

use deadreckon::gnss::{FixKind, GnssFix};
use deadreckon::log::write_record;
use deadreckon::log::{Event, Format, ReadOptions, Reader, Record, Truth, read_all};
use proptest::prelude::*;
use std::io::Read;

/// A reader that hands out its bytes in the given chunk sizes (as a serial port would).
struct Chunked {
    data: Vec<u8>,
    pos: usize,
    sizes: Vec<usize>,
    i: usize,
}

impl Read for Chunked {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.pos >= self.data.len() {
            return Ok(0);
        }
        let want = self
            .sizes
            .get(self.i % self.sizes.len().max(1))
            .copied()
            .unwrap_or(1)
            .max(1);
        self.i += 1;
        let n = want.min(buf.len()).min(self.data.len() - self.pos);
        buf[..n].copy_from_slice(&self.data[self.pos..self.pos + n]);
        self.pos += n;
        Ok(n)
    }
}

fn events(r: impl Read, opts: &ReadOptions) -> (Vec<Event>, deadreckon::log::Stats) {
    let mut rd = Reader::new(r, opts);
    let mut v = Vec::new();
    while let Some(e) = rd.next_event().expect("in-memory read") {
        v.push(e);
    }
    (v, rd.into_stats())
}

fn cs(body: &str) -> String {
    let x = deadreckon::log::checksum(body);
    format!("${body}*{x:02X}")
}

/// A small valid NMEA log: 1 Hz RMC/GGA/VTG/GSA/GSV across a midnight.
fn valid_log(n: usize) -> Vec<u8> {
    let mut s = String::from("# Date: 2024-12-31\n");
    for i in 0..n {
        let t = (86_400 - n / 2 + i) % 86_400;
        let hms = format!("{:02}{:02}{:02}.00", t / 3600, (t / 60) % 60, t % 60);
        let d = if t >= 43_200 { "311224" } else { "010125" };
        let lat = format!("48{:07.4}", 7.0 + i as f64 * 0.001);
        s += &cs(&format!(
            "GPRMC,{hms},A,{lat},N,01131.000,E,010.0,084.4,{d},003.1,W,A"
        ));
        s += "\r\n";
        s += &cs(&format!(
            "GPGGA,{hms},{lat},N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"
        ));
        s += "\r\n";
        s += &cs("GPVTG,084.4,T,087.5,M,010.0,N,018.5,K,A");
        s += "\n";
        s += &cs("GPGSA,A,3,04,05,,09,12,,,24,,,,,2.5,0.9,2.1");
        s += "\n";
        s += &cs("GPGSV,2,1,08,01,40,083,46,02,17,308,41,12,07,344,39,14,22,228,45");
        s += "\n";
    }
    s.into_bytes()
}

fn fix_times(ev: &[Event]) -> Vec<f64> {
    ev.iter()
        .filter_map(|e| match e {
            Event::Record(Record::Fix(f)) => Some(f.t_s),
            _ => None,
        })
        .collect()
}

#[test]
fn valid_log_reads_completely() {
    let (ev, st) = events(&valid_log(20)[..], &ReadOptions::default());
    assert_eq!(st.rejected_total(), 0, "{st:?}");
    let t = fix_times(&ev);
    assert_eq!(t.len(), 20);
    assert!(
        t.windows(2).all(|w| (w[1] - w[0] - 1.0).abs() < 1e-9),
        "{t:?}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn arbitrary_bytes_never_panic_and_balance(
        bytes in proptest::collection::vec(any::<u8>(), 0..4000),
        fmt in prop_oneof![Just(Format::Auto), Just(Format::Nmea), Just(Format::Log),
                           Just(Format::GnssLogger), Just(Format::Csv)],
    ) {
        let opts = ReadOptions { format: fmt, ..Default::default() };
        let mut rd = Reader::new(&bytes[..], &opts);
        let mut rejected = 0u64;
        loop {
            match rd.next_event() {
                Ok(Some(Event::Rejected(_))) => rejected += 1,
                Ok(Some(Event::Record(_))) => {}
                Ok(None) | Err(_) => break,
            }
        }
        let st = rd.stats();
        prop_assert!(st.balanced());
        prop_assert_eq!(st.rejected_total(), rejected);
    }

    #[test]
    fn mutated_logs_balance_and_time_never_decreases(
        muts in proptest::collection::vec((0usize..100_000, any::<u8>()), 0..40),
        n in 5usize..40,
    ) {
        let mut bytes = valid_log(n);
        for (pos, b) in &muts {
            let len = bytes.len();
            bytes[pos % len] = *b;
        }
        let (ev, st) = events(&bytes[..], &ReadOptions::default());
        prop_assert!(st.balanced());
        let t = fix_times(&ev);
        prop_assert!(t.windows(2).all(|w| w[1] >= w[0]), "{:?}", t);
        for e in &ev {
            if let Event::Record(Record::Fix(f)) = e {
                prop_assert!(f.lat_deg.is_finite() && f.lon_deg.abs() <= 180.0);
                prop_assert!(f.speed_mps.is_none_or(|v| v.is_finite() && v >= 0.0));
                prop_assert!(f.course_deg.is_none_or(|c| (0.0..360.0).contains(&c)));
            }
        }
    }

    #[test]
    fn any_split_gives_the_same_events(
        sizes in proptest::collection::vec(1usize..200, 1..20),
        muts in proptest::collection::vec((0usize..100_000, any::<u8>()), 0..10),
    ) {
        let mut bytes = valid_log(12);
        for (pos, b) in &muts {
            let len = bytes.len();
            bytes[pos % len] = *b;
        }
        let opts = ReadOptions::default();
        let (whole, st_whole) = events(&bytes[..], &opts);
        let chunked = Chunked { data: bytes.clone(), pos: 0, sizes, i: 0 };
        let (split, st_split) = events(chunked, &opts);
        prop_assert_eq!(whole, split);
        prop_assert_eq!(st_whole, st_split);
    }

    #[test]
    fn own_format_round_trip(
        recs in proptest::collection::vec(
            (0u8..7, -1e3f64..1e3, -1e3f64..1e3, -1e3f64..1e3, 0u16..3600, any::<bool>()), 1..40),
    ) {
        let mut t = 0.0f64;
        let mut out = Vec::new();
        let mut want = Vec::new();
        for (k, a, b, c, h, flag) in recs {
            t += 0.013;
            let r = match k {
                0 => Record::Mag { t_s: t, ut: [a, b, c] },
                1 => Record::Acc { t_s: t, mps2: [a / 10.0, b / 10.0, c / 10.0] },
                2 => Record::Gyr { t_s: t, rad_s: [a / 100.0, b / 100.0, c / 100.0] },
                3 => Record::Spd { t_s: t, mps: a / 10.0 },
                4 => Record::Truth(Truth {
                    t_s: t, lat_deg: a / 12.0, lon_deg: b / 6.0,
                    heading_deg: flag.then_some(f64::from(h) / 10.0),
                    speed_mps: (!flag).then_some(c.abs() / 10.0),
                }),
                5 => Record::Heading { t_s: t, heading_deg: f64::from(h) / 10.0, is_true: flag },
                _ => {
                    let mut f = GnssFix::new(t, a / 12.0, b / 6.0);
                    f.utc = chrono::DateTime::from_timestamp_millis(1_700_000_000_000 + (t * 1000.0) as i64);
                    f.alt_m = flag.then_some(c);
                    f.sigma_m = Some(a.abs() / 100.0);
                    f.speed_mps = Some(b.abs() / 10.0);
                    f.course_deg = Some(f64::from(h) / 10.0);
                    f.kind = FixKind::Gps;
                    Record::Fix(f)
                }
            };
            write_record(&mut out, &r).unwrap();
            want.push(r);
        }
        let (got, st) = read_all(&out[..], &ReadOptions { format: Format::Log, ..Default::default() }).unwrap();
        prop_assert_eq!(st.rejected_total(), 0, "{:?}", st);
        prop_assert_eq!(got, want);
    }
}
