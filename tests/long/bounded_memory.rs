//! 1 GB without a newline, then valid sentences: generated on the fly, never held.
//!
//! Memory is flat by construction: the reader holds a 64 KiB read buffer and a fixed
//! 1 KiB line buffer, and this source generates its bytes in place. Peak RSS was also
//! measured (see docs/notes/reader.md). Opt-in because it reads 1 GB (a few seconds in
//! release, longer in debug).

use deadreckon::log::{ReadOptions, Reader, Record, RejectReason};
use std::io::Read;

struct Flood {
    left: u64,
    tail: Vec<u8>,
    tail_pos: usize,
}

impl Read for Flood {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.left > 0 {
            let n = (buf.len() as u64).min(self.left) as usize;
            buf[..n].fill(b'9');
            self.left -= n as u64;
            return Ok(n);
        }
        let n = buf.len().min(self.tail.len() - self.tail_pos);
        buf[..n].copy_from_slice(&self.tail[self.tail_pos..self.tail_pos + n]);
        self.tail_pos += n;
        Ok(n)
    }
}

fn cs(body: &str) -> String {
    let x = deadreckon::log::checksum(body);
    format!("${body}*{x:02X}\r\n")
}

fn tail() -> Vec<u8> {
    let mut t = cs("GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230324,003.1,W");
    t += &cs("GPGGA,123520,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
    t.into_bytes()
}

fn run(bytes: u64) {
    let src = Flood {
        left: bytes,
        tail: tail(),
        tail_pos: 0,
    };
    let mut r = Reader::new(src, &ReadOptions::default());
    let mut fixes = Vec::new();
    while let Some(rec) = r.next_record().expect("in-memory source") {
        if let Record::Fix(f) = rec {
            fixes.push(f);
        }
    }
    let st = r.stats();
    assert_eq!(st.rejected(RejectReason::Overlong), 1, "{st:?}");
    assert_eq!(st.accepted, 2, "{st:?}");
    assert_eq!(fixes.len(), 2);
    assert!((fixes[0].lat_deg - 48.1173).abs() < 1e-9);
    assert!(st.balanced());
}

#[test]
fn ten_megabytes_without_newline() {
    run(10_000_000);
}

#[test]
#[ignore = "reads 1 GB; run with --release"]
fn one_gigabyte_without_newline() {
    run(1_000_000_000);
}
