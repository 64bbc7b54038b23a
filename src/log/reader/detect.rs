//! Telling the input format from its first lines, and the `# Date:` header.

use super::Format;
use crate::log::csv::CsvMapping;
use chrono::NaiveDate;

/// Decides the format from the first bytes (the reader looks at up to 4 KiB, deciding on
/// the first complete line that tells): GnssLogger headers or record names, the
/// crate's `T,KIND,` lines, `$`/`!` sentences, or a CSV header (a recognised app's, or any
/// header when the caller has a mapping, `has_mapping`); NMEA otherwise (binary captures).
pub fn detect_format(head: &[u8], has_mapping: bool) -> Format {
    classify(head, has_mapping, false).unwrap_or(Format::Nmea)
}

/// The format the lines of `head` decide, if one does. With `complete_only`, a last line
/// without its line end is not looked at (more bytes may change it).
pub(super) fn classify(head: &[u8], has_mapping: bool, complete_only: bool) -> Option<Format> {
    let text = String::from_utf8_lossy(head);
    let mut lines: Vec<&str> = text.split(['\n', '\r']).collect();
    if complete_only && !text.ends_with(['\n', '\r']) {
        lines.pop();
    }
    for raw in lines.into_iter().take(200) {
        let line = raw.trim_start();
        if line.is_empty() {
            continue;
        }
        if line.starts_with("# Version: v") || line.starts_with("# Header Description") {
            return Some(Format::GnssLogger);
        }
        if line.starts_with('#') {
            continue;
        }
        if line.starts_with('$') || line.starts_with('!') {
            return Some(Format::Nmea);
        }
        let mut parts = line.splitn(3, ',');
        let first = parts.next().unwrap_or("");
        let second = parts.next();
        if crate::log::gnsslogger::is_record_name(first) && second.is_some() {
            return Some(Format::GnssLogger);
        }
        if let Some(k) = second {
            if first.parse::<f64>().is_ok()
                && matches!(k, "NMEA" | "FIX" | "MAG" | "ACC" | "GYR" | "SPD" | "TRUTH")
            {
                return Some(Format::Log);
            }
        }
        if line.contains([',', ';'])
            && line.bytes().any(|b| b.is_ascii_alphabetic())
            && (has_mapping || CsvMapping::preset_for(line).is_some())
        {
            return Some(Format::Csv);
        }
        // Something else: keep looking a little, then fall back to NMEA.
    }
    None
}

/// Parses a `# Date: yyyy-mm-dd` header (gpsd also writes `2019-3-14`).
pub(crate) fn header_date(line: &str) -> Option<NaiveDate> {
    let rest = line
        .strip_prefix('#')?
        .trim_start()
        .strip_prefix("Date:")?
        .trim();
    let mut it = rest.split('-');
    let y = it.next()?.trim().parse::<i32>().ok()?;
    let m = it.next()?.trim().parse::<u32>().ok()?;
    let d = it.next()?.split_whitespace().next()?.parse::<u32>().ok()?;
    if it.next().is_some() {
        return None;
    }
    NaiveDate::from_ymd_opt(y, m, d)
}
