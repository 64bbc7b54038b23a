//! An exact fast path for short decimal numbers, before `str::parse::<f64>`.
//!
//! Most numbers in logs are short decimals (`51.1813`, `0.002`, `-9.72`). With at most 15
//! digits, read as one integer `m` (< 10^15 < 2^53), both `m` and `10^k` are exact `f64`s
//! and `m / 10^k` is one correctly rounded division: the value `str::parse` gives, which is
//! also correctly rounded (Clinger's fast path). Longer numbers, exponents, `+`, `inf`,
//! `NaN` and junk are left to `str::parse`, so the accepted syntax does not change. The
//! standard parser is general (sign, exponent, special values, long mantissas); this one
//! reads a short field once and stops.

/// Powers of ten that are exact in `f64`.
const POW10: [f64; 16] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
];

/// The value of `s` when it is `-?digits[.digits]` or `-?[digits].digits` with 1 to 15
/// digits; `None` otherwise.
pub(crate) fn exact(s: &str) -> Option<f64> {
    let b = s.as_bytes();
    let (neg, body) = match b.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, b),
    };
    // At most 15 digits and a point: `m` < 10^15 < 2^53. Longer numbers go straight to
    // `str::parse` rather than being read twice.
    if body.is_empty() || body.len() > 16 {
        return None;
    }
    let mut m = 0u64;
    let mut frac = 0;
    let mut seen_point = false;
    for &c in body {
        match c {
            b'0'..=b'9' => {
                m = m * 10 + u64::from(c - b'0');
                frac += usize::from(seen_point);
            }
            b'.' if !seen_point => seen_point = true,
            _ => return None,
        }
    }
    let digits = body.len() - usize::from(seen_point);
    if digits == 0 || digits > 15 {
        return None;
    }
    let v = m as f64 / POW10[frac];
    Some(if neg { -v } else { v })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn same_as_parse(s: &str) {
        if let Some(v) = exact(s) {
            let want: f64 = s.parse().expect("a plain decimal parses");
            assert_eq!(v.to_bits(), want.to_bits(), "{s}");
        }
    }

    #[test]
    fn plain_decimals() {
        assert_eq!(exact("51.1813"), Some(51.1813));
        assert_eq!(exact("0.002"), Some(0.002));
        assert_eq!(exact("-20.9844"), Some(-20.9844));
        assert_eq!(exact("5."), Some(5.0));
        assert_eq!(exact(".5"), Some(0.5));
        assert_eq!(exact("-.5"), Some(-0.5));
        assert_eq!(exact("-0").map(f64::to_bits), Some((-0.0f64).to_bits()));
        assert_eq!(exact("123456789012345"), Some(123_456_789_012_345.0));
        assert_eq!(exact("-0.12345678901234"), Some(-0.123_456_789_012_34));
        for s in [
            "0.1",
            "0.3",
            "123.456",
            "-0.000",
            "0.0000000000000000000001",
            "1234567890123456.",
        ] {
            same_as_parse(s);
        }
    }

    #[test]
    fn everything_else_is_left_to_parse() {
        for s in [
            "",
            "-",
            ".",
            "-.",
            "+1",
            "1e5",
            "1E5",
            "inf",
            "NaN",
            "1.2.3",
            " 1",
            "1 ",
            "1_0",
            "0x10",
            "--1",
            "9007199254740993",
            "0.00000000000000000000001",
            "12345678901234567890",
            "0.0052669071189422115",
        ] {
            assert_eq!(exact(s), None, "{s:?}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4096))]
        #[test]
        fn agrees_with_parse_on_written_floats(x in any::<f64>()) {
            same_as_parse(&x.to_string());
        }

        #[test]
        fn agrees_with_parse_on_decimal_strings(s in "-?[0-9]{0,12}\\.?[0-9]{0,12}") {
            same_as_parse(&s);
        }

        #[test]
        fn takes_every_short_decimal(int in 0u64..1_000_000, frac in 0u64..1_000_000) {
            let s = format!("-{int}.{frac:06}");
            prop_assert_eq!(exact(&s).map(f64::to_bits), s.parse::<f64>().ok().map(f64::to_bits));
        }
    }
}
