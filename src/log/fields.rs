//! Comma-separated fields without allocation: commas are found eight bytes at a time. In
//! `d = word ^ ",,,,,,,,"` a comma is a zero byte, and the lowest byte flagged by
//! `(d - 0x01..) & !d & 0x80..` is the first zero byte (flags above it may be false).

const ONES: u64 = 0x0101_0101_0101_0101;
const HIGH: u64 = 0x8080_8080_8080_8080;
const COMMAS: u64 = ONES * b',' as u64;

fn word(b: &[u8]) -> u64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(b);
    u64::from_le_bytes(a)
}

/// Index of the first comma in `b`.
#[inline]
pub(crate) fn comma_at(b: &[u8]) -> Option<usize> {
    let mut i = 0;
    while let Some(w) = b.get(i..i + 8) {
        let d = word(w) ^ COMMAS;
        let hit = d.wrapping_sub(ONES) & !d & HIGH;
        if hit != 0 {
            return Some(i + (hit.trailing_zeros() / 8) as usize);
        }
        i += 8;
    }
    b[i..].iter().position(|&c| c == b',').map(|p| i + p)
}

/// `s` split at its first comma, or `None` when it has none.
#[inline]
pub(crate) fn split_comma(s: &str) -> Option<(&str, &str)> {
    let p = comma_at(s.as_bytes())?;
    Some((&s[..p], &s[p + 1..]))
}

/// The `N` comma-separated fields of `s` (as `s.split(',')` gives them), or `None` when
/// there are more or fewer.
pub(crate) fn fields<const N: usize>(s: &str) -> Option<[&str; N]> {
    let mut out = [""; N];
    let mut rest = Some(s);
    for o in &mut out {
        let r = rest?;
        (*o, rest) = match split_comma(r) {
            Some((field, tail)) => (field, Some(tail)),
            None => (r, None),
        };
    }
    match rest {
        None => Some(out),
        Some(_) => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn split_n(s: &str, n: usize) -> Option<Vec<&str>> {
        let f: Vec<&str> = s.split(',').collect();
        (f.len() == n).then_some(f)
    }

    #[test]
    fn examples() {
        assert_eq!(fields::<3>("1,2,3"), Some(["1", "2", "3"]));
        assert_eq!(fields::<1>(""), Some([""]));
        assert_eq!(fields::<3>(",,"), Some(["", "", ""]));
        assert_eq!(fields::<3>("1,2"), None);
        assert_eq!(fields::<3>("1,2,3,"), None);
        let long = "-0.0052669071189422115,-0.09829262800811037,-9.734589830483511,1";
        assert_eq!(long.len(), 64);
        assert_eq!(fields::<4>(long).map(|f| f.to_vec()), split_n(long, 4));
        let longer = "1,".repeat(40) + "2";
        assert_eq!(
            fields::<41>(&longer).map(|f| f.to_vec()),
            split_n(&longer, 41)
        );
    }

    proptest! {
        #[test]
        fn comma_at_finds_the_first_comma(
            bytes in proptest::collection::vec(
                prop_oneof![8 => b'0'..=b'9', 2 => Just(b','), 1 => any::<u8>()], 0..40),
        ) {
            prop_assert_eq!(comma_at(&bytes), bytes.iter().position(|&b| b == b','));
        }

        #[test]
        fn fields_are_those_of_split(s in "[0-9.,é-]{0,90}") {
            prop_assert_eq!(fields::<1>(&s).map(|f| f.to_vec()), split_n(&s, 1));
            prop_assert_eq!(fields::<3>(&s).map(|f| f.to_vec()), split_n(&s, 3));
            prop_assert_eq!(fields::<4>(&s).map(|f| f.to_vec()), split_n(&s, 4));
            prop_assert_eq!(fields::<7>(&s).map(|f| f.to_vec()), split_n(&s, 7));
        }
    }
}
