//! One NMEA sentence in a fixed buffer: `$`, the body, `*hh`, CR LF.

use super::checksum;
use core::fmt;

/// The longest sentence NMEA 0183 allows, `$` to LF included.
pub const MAX_SENTENCE_LEN: usize = 82;

/// A sentence being written. Text that would make it longer than [`MAX_SENTENCE_LEN`]
/// makes [`Line::finish`] fail instead of cutting a field.
#[derive(Debug, Clone)]
pub struct Line {
    buf: [u8; MAX_SENTENCE_LEN],
    len: usize,
    overflow: bool,
}

/// A sentence that would be longer than [`MAX_SENTENCE_LEN`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Overlong;

impl Line {
    /// A sentence starting with `$`.
    pub fn new() -> Self {
        let mut buf = [0u8; MAX_SENTENCE_LEN];
        buf[0] = b'$';
        Self {
            buf,
            len: 1,
            overflow: false,
        }
    }

    /// Appends `*hh` and CR LF; the whole sentence.
    ///
    /// # Errors
    /// `Overlong` when the body did not fit.
    pub fn finish(&mut self) -> Result<&[u8], Overlong> {
        if self.overflow || self.len + 5 > MAX_SENTENCE_LEN {
            return Err(Overlong);
        }
        let cs = checksum(&self.buf[1..self.len]);
        const HEX: &[u8; 16] = b"0123456789ABCDEF";
        let tail = [
            b'*',
            HEX[usize::from(cs >> 4)],
            HEX[usize::from(cs & 0xF)],
            b'\r',
            b'\n',
        ];
        self.buf[self.len..self.len + 5].copy_from_slice(&tail);
        self.len += 5;
        Ok(&self.buf[..self.len])
    }
}

impl Default for Line {
    fn default() -> Self {
        Self::new()
    }
}

impl fmt::Write for Line {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let b = s.as_bytes();
        // Room is kept for `*hh\r\n`.
        if self.len + b.len() + 5 > MAX_SENTENCE_LEN || b.contains(&b'*') || b.contains(&b'$') {
            self.overflow = true;
            return Err(fmt::Error);
        }
        self.buf[self.len..self.len + b.len()].copy_from_slice(b);
        self.len += b.len();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::fmt::Write;

    #[test]
    fn checksum_and_line_end() {
        let mut l = Line::new();
        write!(l, "GPHDT,274.1,T").unwrap();
        assert_eq!(l.finish().unwrap(), b"$GPHDT,274.1,T*35\r\n");
    }

    #[test]
    fn too_long_fails_whole() {
        let mut l = Line::new();
        let long = [b'1'; 80];
        let s = core::str::from_utf8(&long).unwrap();
        assert!(write!(l, "{s}").is_err());
        assert_eq!(l.finish(), Err(Overlong));
    }
}
