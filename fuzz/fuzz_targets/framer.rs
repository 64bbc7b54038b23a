//! The byte framer: any bytes, split anywhere, never panic and give the same frames.
#![no_main]

use deadreckon::log::{Frame, Framer};
use libfuzzer_sys::fuzz_target;

fn frames(chunks: &[&[u8]]) -> Vec<Result<Vec<u8>, String>> {
    let mut f: Framer<128> = Framer::new(false);
    let mut out = Vec::new();
    for c in chunks {
        let mut rest = *c;
        while !rest.is_empty() {
            let (used, frame) = f.push(rest);
            let none = frame.is_none();
            match frame {
                Some(Frame::Line(l)) => out.push(Ok(l.to_vec())),
                Some(Frame::Rejected(e)) => out.push(Err(format!("{e:?}"))),
                None => {}
            }
            rest = &rest[used..];
            if used == 0 && none {
                break;
            }
        }
    }
    match f.finish() {
        Some(Frame::Line(l)) => out.push(Ok(l.to_vec())),
        Some(Frame::Rejected(e)) => out.push(Err(format!("{e:?}"))),
        None => {}
    }
    out
}

fuzz_target!(|data: &[u8]| {
    let whole = frames(&[data]);
    if !data.is_empty() {
        let at = data[0] as usize % data.len();
        let split = frames(&[&data[..at], &data[at..]]);
        assert_eq!(whole, split, "split at {at}");
    }
});
