//! Byte framing: bytes in as they arrive, complete lines or typed rejections out.
//!
//! This file uses `core` only (no allocation, no I/O) so that it can run on a device; the
//! buffer is a fixed `[u8; N]`, so memory is bounded whatever the input.
//!
//! Rules, applied byte by byte (so splitting the input anywhere gives the same frames):
//! - CR and LF both end a line; empty lines are dropped, so LF, CRLF, CR and LF-CR give the
//!   same frames. Leading spaces and tabs are dropped.
//! - A `$` or `!` inside a line that itself began with `$` or `!` starts a new sentence: the
//!   piece before it is handed on as a line when it ends like a complete sentence
//!   (`*hh`), else rejected as [`FrameError::Truncated`]. In other lines (the crate's own
//!   log `T,NMEA,$GPGGA...`, CSV) `$` is an ordinary byte.
//! - A control byte (other than tab, CR, LF), DEL, or, unless 8-bit text is allowed, a byte
//!   ≥ 0x80 makes the current line a [`FrameError::Binary`] rejection; bytes are then
//!   skipped up to the next line end or `$`/`!`.
//! - A line longer than `N` bytes is rejected once as [`FrameError::Overlong`]; bytes are
//!   skipped up to the next line end or `$`/`!`.
//! - At the end of the input, [`Framer::finish`] hands on a last line without a line end,
//!   or rejects it as truncated when it is an unfinished sentence.

/// The default line capacity, bytes. NMEA allows 82; real receivers reach about 100; the
/// crate's own log and CSV lines are longer.
pub(crate) const DEFAULT_MAX_LINE: usize = 1024;

/// Why the framer rejected a run of bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FrameError {
    /// Longer than the buffer.
    Overlong,
    /// Binary, control or (unless allowed) non-ASCII bytes.
    Binary,
    /// An unfinished sentence, cut by a new `$`/`!` or by the end of the input.
    Truncated,
}

/// One output of the framer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame<'a> {
    /// A complete line, without its line end and leading blanks.
    Line(&'a [u8]),
    /// A rejected run of bytes.
    Rejected(FrameError),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    /// Collecting a line.
    Line,
    /// Skipping to the next line end or `$`/`!`.
    Skip,
}

/// A streaming line framer with a fixed capacity of `N` bytes.
#[derive(Debug, Clone)]
pub struct Framer<const N: usize = DEFAULT_MAX_LINE> {
    buf: [u8; N],
    len: usize,
    state: State,
    clear_pending: bool,
    allow_8bit: bool,
}

impl<const N: usize> Default for Framer<N> {
    fn default() -> Self {
        Self::new(false)
    }
}

fn is_start(b: u8) -> bool {
    b == b'$' || b == b'!'
}

fn is_binary(b: u8, allow_8bit: bool) -> bool {
    (b < 0x20 && b != b'\t') || b == 0x7f || (b >= 0x80 && !allow_8bit)
}

/// Bytes that need the state machine inside a line (everything else is copied in bulk):
/// line ends, sentence starts, blanks (leading blanks are dropped), control bytes, DEL
/// and bytes ≥ 0x80.
const fn special_table() -> [bool; 256] {
    let mut t = [false; 256];
    let mut i = 0;
    while i < 256 {
        let b = i as u8;
        t[i] = b < 0x21 || b == b'$' || b == b'!' || b >= 0x7f;
        i += 1;
    }
    t
}
static SPECIAL: [bool; 256] = special_table();

/// Index of the first special byte of `s` (see [`special_table`]), or `s.len()`. Eight
/// bytes at a time: the word tests flag bytes < 0x22, equal to `$` (0x24) and ≥ 0x7f. A
/// borrow or carry can flag a byte above a flagged one, never below, so the lowest flag is
/// the first special byte.
fn first_special(s: &[u8]) -> usize {
    const ONES: u64 = 0x0101_0101_0101_0101;
    const HIGH: u64 = 0x8080_8080_8080_8080;
    let mut i = 0;
    while i + 8 <= s.len() {
        let mut w = [0u8; 8];
        w.copy_from_slice(&s[i..i + 8]);
        let x = u64::from_le_bytes(w);
        let below = x.wrapping_sub(ONES * 0x22) & !x & HIGH;
        let d = x ^ (ONES * 0x24);
        let dollar = d.wrapping_sub(ONES) & !d & HIGH;
        let above = (x.wrapping_add(ONES) | x) & HIGH;
        let flags = below | dollar | above;
        if flags != 0 {
            return i + (flags.trailing_zeros() / 8) as usize;
        }
        i += 8;
    }
    i + s[i..]
        .iter()
        .position(|&b| SPECIAL[usize::from(b)])
        .unwrap_or(s.len() - i)
}

/// At the start of a line: the index of the line end (CR or LF) when `input` holds the whole
/// line, of at most `N` bytes, and the byte-by-byte rules would take every byte before it
/// into the line (not a leading blank, binary byte, or, in a sentence, `$`/`!`). `None`
/// sends the line through those rules instead.
fn whole_line<const N: usize>(input: &[u8]) -> Option<usize> {
    let (&first, rest) = input.split_first()?;
    if SPECIAL[usize::from(first)] && !is_start(first) {
        return None;
    }
    let end = 1 + first_special(rest);
    match input.get(end) {
        Some(b'\r' | b'\n') if end <= N => Some(end),
        _ => None,
    }
}

/// Whether `line` ends like a complete sentence: `*` and two more bytes.
fn looks_complete(line: &[u8]) -> bool {
    line.len() >= 4 && line[line.len() - 3] == b'*'
}

impl<const N: usize> Framer<N> {
    /// A framer. `allow_8bit` lets bytes ≥ 0x80 through (UTF-8 CSV headers such as `µT`);
    /// NMEA framing leaves it off.
    pub const fn new(allow_8bit: bool) -> Self {
        Self {
            buf: [0; N],
            len: 0,
            state: State::Line,
            clear_pending: false,
            allow_8bit,
        }
    }

    /// The line capacity, bytes.
    pub const fn capacity(&self) -> usize {
        N
    }

    /// Takes bytes from the front of `input` until one frame is complete. Returns how many
    /// bytes were consumed and the frame, if one completed. Call again with the rest of the
    /// input; when it returns `(n, None)` all `n == input.len()` bytes were consumed.
    ///
    /// A line that lies whole in `input` is handed on as a slice of `input`, without being
    /// copied into the buffer.
    #[inline]
    pub fn push<'a>(&'a mut self, input: &'a [u8]) -> (usize, Option<Frame<'a>>) {
        if self.clear_pending {
            self.len = 0;
            self.clear_pending = false;
        }
        if self.state == State::Line && self.len == 0 {
            if let Some(end) = whole_line::<N>(input) {
                return (end + 1, Some(Frame::Line(&input[..end])));
            }
        }
        self.push_bytes(input)
    }

    /// [`Framer::push`] by the rules, byte by byte except for runs of ordinary bytes.
    fn push_bytes(&mut self, input: &[u8]) -> (usize, Option<Frame<'_>>) {
        let mut i = 0;
        while i < input.len() {
            if self.state == State::Line && self.len > 0 {
                // Fast path: copy a run of ordinary bytes at once.
                let run = first_special(&input[i..]);
                if run > 0 {
                    if self.len + run > N {
                        // Fill up to the capacity; the next byte reports the overflow.
                        let fit = N - self.len;
                        self.buf[self.len..N].copy_from_slice(&input[i..i + fit]);
                        self.len = N;
                        i += fit;
                    } else {
                        self.buf[self.len..self.len + run].copy_from_slice(&input[i..i + run]);
                        self.len += run;
                        i += run;
                        continue;
                    }
                    if i >= input.len() {
                        break;
                    }
                }
            }
            let b = input[i];
            i += 1;
            match self.state {
                State::Skip => {
                    if b == b'\r' || b == b'\n' {
                        self.state = State::Line;
                        self.len = 0;
                    } else if is_start(b) {
                        self.state = State::Line;
                        self.buf[0] = b;
                        self.len = 1;
                    }
                }
                State::Line => {
                    if b == b'\r' || b == b'\n' {
                        if self.len > 0 {
                            self.clear_pending = true;
                            return (i, Some(Frame::Line(&self.buf[..self.len])));
                        }
                    } else if is_start(b) && self.len > 0 && is_start(self.buf[0]) {
                        if looks_complete(&self.buf[..self.len]) {
                            // A complete sentence glued to the next: hand it on and keep
                            // this byte for the next call.
                            self.clear_pending = true;
                            return (i - 1, Some(Frame::Line(&self.buf[..self.len])));
                        }
                        self.buf[0] = b;
                        self.len = 1;
                        return (i, Some(Frame::Rejected(FrameError::Truncated)));
                    } else if is_binary(b, self.allow_8bit) {
                        self.len = 0;
                        self.state = State::Skip;
                        return (i, Some(Frame::Rejected(FrameError::Binary)));
                    } else if self.len == 0 && (b == b' ' || b == b'\t') {
                        // leading blanks
                    } else if self.len == N {
                        self.len = 0;
                        self.state = State::Skip;
                        return (i, Some(Frame::Rejected(FrameError::Overlong)));
                    } else {
                        self.buf[self.len] = b;
                        self.len += 1;
                    }
                }
            }
        }
        (i, None)
    }

    /// Ends the input: the last line if it had no line end (or its rejection), then the
    /// framer is empty again.
    pub fn finish(&mut self) -> Option<Frame<'_>> {
        if self.clear_pending {
            self.len = 0;
            self.clear_pending = false;
        }
        let state = self.state;
        self.state = State::Line;
        if state == State::Skip || self.len == 0 {
            self.len = 0;
            return None;
        }
        self.clear_pending = true;
        let line = &self.buf[..self.len];
        if is_start(line[0]) && !looks_complete(line) {
            Some(Frame::Rejected(FrameError::Truncated))
        } else {
            Some(Frame::Line(line))
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use proptest::prelude::*;
    use std::string::String;
    use std::vec::Vec;

    #[derive(Debug, Clone, PartialEq, Eq)]
    enum Out {
        L(Vec<u8>),
        R(FrameError),
    }

    fn frames_chunked<const N: usize>(chunks: &[&[u8]]) -> Vec<Out> {
        let mut f = Framer::<N>::new(false);
        let mut out = Vec::new();
        for c in chunks {
            let mut rest: &[u8] = c;
            loop {
                let (n, fr) = f.push(rest);
                match fr {
                    Some(Frame::Line(l)) => out.push(Out::L(l.to_vec())),
                    Some(Frame::Rejected(e)) => out.push(Out::R(e)),
                    None => {}
                }
                rest = &rest[n..];
                if rest.is_empty() {
                    break;
                }
            }
        }
        match f.finish() {
            Some(Frame::Line(l)) => out.push(Out::L(l.to_vec())),
            Some(Frame::Rejected(e)) => out.push(Out::R(e)),
            None => {}
        }
        out
    }

    fn frames<const N: usize>(input: &[u8]) -> Vec<Out> {
        frames_chunked::<N>(&[input])
    }

    fn l(s: &str) -> Out {
        Out::L(s.as_bytes().to_vec())
    }

    #[test]
    fn line_endings_are_equivalent() {
        let want = std::vec![l("$A*00"), l("$B*11")];
        for sep in ["\n", "\r\n", "\r", "\n\r"] {
            let s: String = std::format!("$A*00{sep}$B*11{sep}");
            assert_eq!(frames::<64>(s.as_bytes()), want, "{sep:?}");
        }
        assert_eq!(frames::<64>(b"  $A*00\n\n\n$B*11"), want);
    }

    #[test]
    fn resync_and_glue() {
        // gpsd's "interspersed" case: a cut ZDA, then a whole sentence.
        assert_eq!(
            frames::<128>(b"$GPZDA,1,20$PTNTA,2*32\n"),
            std::vec![Out::R(FrameError::Truncated), l("$PTNTA,2*32")]
        );
        // Two complete sentences glued together.
        assert_eq!(
            frames::<128>(b"$A,1*11$B,2*22\n"),
            std::vec![l("$A,1*11"), l("$B,2*22")]
        );
        // `$` is ordinary inside a line of the crate's own log.
        assert_eq!(
            frames::<128>(b"1.5,NMEA,$GPGGA,1*00\n"),
            std::vec![l("1.5,NMEA,$GPGGA,1*00")]
        );
        // End of input mid-sentence.
        assert_eq!(
            frames::<128>(b"$A,1*11\n$GPGGA,12"),
            std::vec![l("$A,1*11"), Out::R(FrameError::Truncated)]
        );
    }

    #[test]
    fn binary_and_overlong() {
        assert_eq!(
            frames::<128>(b"\xb5\x62\x01\x02abc$A*00\n"),
            std::vec![Out::R(FrameError::Binary), l("$A*00")]
        );
        assert_eq!(
            frames::<8>(b"123456789012\n$A*00\n"),
            std::vec![Out::R(FrameError::Overlong), l("$A*00")]
        );
        // Exactly N bytes fit.
        assert_eq!(frames::<8>(b"12345678\n"), std::vec![l("12345678")]);
        let mut f = Framer::<8>::new(true);
        let (_, fr) = f.push("µT\n".as_bytes());
        assert_eq!(fr, Some(Frame::Line("µT".as_bytes())));
    }

    proptest! {
        #[test]
        fn word_scan_finds_the_first_special_byte(
            bytes in proptest::collection::vec(
                prop_oneof![30 => 0x25u8..0x7f, 1 => Just(0x22u8), 1 => Just(0x23u8), 2 => any::<u8>()],
                0..64),
        ) {
            let want = bytes.iter().position(|&b| SPECIAL[usize::from(b)]).unwrap_or(bytes.len());
            prop_assert_eq!(first_special(&bytes), want);
        }
    }

    #[test]
    fn uses_core_only() {
        // The framer must build without std: no std or alloc paths outside the tests.
        let src = include_str!("framing.rs");
        let body = src.split("#[cfg(test)]").next().unwrap_or("");
        for bad in ["std::", "alloc::", "Vec<", "String", "Box<"] {
            assert!(!body.contains(bad), "framing.rs uses {bad}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        #[test]
        fn split_anywhere_gives_the_same_frames(
            bytes in proptest::collection::vec(
                prop_oneof![
                    Just(b'$'), Just(b'!'), Just(b'*'), Just(b'\r'), Just(b'\n'), Just(b','),
                    Just(b' '), Just(0u8), Just(0xb5u8), 0x20u8..0x7f
                ], 0..300),
            cut in 0usize..300,
        ) {
            let cut = cut.min(bytes.len());
            let whole = frames::<32>(&bytes);
            let split = frames_chunked::<32>(&[&bytes[..cut], &bytes[cut..]]);
            prop_assert_eq!(&whole, &split);
            // Byte by byte too.
            let singles: Vec<&[u8]> = bytes.chunks(1).collect();
            prop_assert_eq!(&whole, &frames_chunked::<32>(&singles));
            // No line is ever longer than the capacity or empty.
            for o in &whole {
                if let Out::L(line) = o {
                    prop_assert!(!line.is_empty() && line.len() <= 32);
                }
            }
        }
    }
}
