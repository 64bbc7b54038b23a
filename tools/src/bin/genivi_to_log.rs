//! `genivi_to_log IN.gvsl OUT.log [--date YYYY-MM-DD] [--fix-sigma-m M] [--reverse-code N]
//! [--with-course]`: a GENIVI positioning log to the crate's own log (what is read and how:
//! [`deadreckon_tools::genivi`]).

use chrono::NaiveDate;
use deadreckon::log::Record;
use deadreckon::log::own::write_record;
use deadreckon_tools::genivi::{Options, convert};
use std::io::{BufWriter, Write};

fn fail(msg: String) -> ! {
    eprintln!("genivi_to_log: {msg}");
    std::process::exit(2)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mut files = Vec::new();
    let mut date = NaiveDate::from_ymd_opt(2009, 4, 1).unwrap_or_default();
    let mut sigma_m = 11.0_f64;
    let mut reverse_code: Option<i64> = None;
    let mut with_course = false;
    while let Some(a) = args.next() {
        match a.as_str() {
            "--date" => {
                let d = args.next().unwrap_or_default();
                date = NaiveDate::parse_from_str(&d, "%Y-%m-%d")
                    .unwrap_or_else(|_| fail(format!("--date {d}: want YYYY-MM-DD")));
            }
            "--fix-sigma-m" => {
                let v = args.next().unwrap_or_default();
                sigma_m = v
                    .parse()
                    .ok()
                    .filter(|x: &f64| x.is_finite() && *x > 0.0)
                    .unwrap_or_else(|| fail(format!("--fix-sigma-m {v}: want a positive number")));
            }
            "--with-course" => with_course = true,
            "--reverse-code" => {
                let v = args.next().unwrap_or_default();
                reverse_code = Some(
                    v.parse()
                        .unwrap_or_else(|_| fail(format!("--reverse-code {v}"))),
                );
            }
            _ => files.push(a),
        }
    }
    let [input, output] = files.as_slice() else {
        fail("usage: genivi_to_log IN.gvsl OUT.log [--date YYYY-MM-DD] [--fix-sigma-m M] [--reverse-code N]".into())
    };
    let f = std::fs::File::open(input).unwrap_or_else(|e| fail(format!("{input}: {e}")));
    let o = Options {
        date,
        sigma_m,
        reverse_code,
        with_course,
    };
    let (records, counts) = convert(std::io::BufReader::new(f), &o);
    let out = std::fs::File::create(output).unwrap_or_else(|e| fail(format!("{output}: {e}")));
    let mut w = BufWriter::new(out);
    let write = |w: &mut BufWriter<std::fs::File>| -> std::io::Result<()> {
        writeln!(w, "# deadreckon log converted from GENIVI {input}")?;
        writeln!(
            w,
            "# nominal UTC: {date} 00:00:00 + the log's ms clock (no time of day in the source)"
        )?;
        for r in &records {
            write_record(w, r)?;
        }
        w.flush()
    };
    write(&mut w).unwrap_or_else(|e| fail(format!("{output}: {e}")));
    let summary: Vec<String> = counts
        .iter()
        .map(|(k, (ok, bad))| {
            format!(
                "{k}={ok}{}",
                if *bad > 0 {
                    format!("(bad {bad})")
                } else {
                    String::new()
                }
            )
        })
        .collect();
    let fixes = records
        .iter()
        .filter(|r| matches!(r, Record::Fix(_)))
        .count();
    eprintln!(
        "{input}: {} records written ({fixes} FIX); read {}",
        records.len(),
        summary.join(" ")
    );
}
