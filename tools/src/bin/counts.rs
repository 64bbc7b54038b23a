//! Counts what a log holds: `cargo run --release -p deadreckon-tools --bin counts -- FILE [FORMAT [MAP|@MAPFILE]]`.

use deadreckon::log::{Format, ReadOptions, Record, read_all};

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: counts FILE [auto|nmea|log|gnsslogger|csv]");
        std::process::exit(2);
    };
    let format = match args.next().map(|f| f.parse::<Format>()) {
        Some(Ok(f)) => f,
        Some(Err(e)) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
        None => Format::Auto,
    };
    let f = match std::fs::File::open(&path) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("{path}: {e}");
            std::process::exit(1);
        }
    };
    let csv = match args.next() {
        Some(m) => {
            let text = match m.strip_prefix('@') {
                Some(p) => std::fs::read_to_string(p).unwrap_or_default(),
                None => m,
            };
            match text.parse::<deadreckon::log::CsvMapping>() {
                Ok(c) => Some(c),
                Err(e) => {
                    eprintln!("{e}");
                    std::process::exit(2);
                }
            }
        }
        None => None,
    };
    let opts = ReadOptions {
        format,
        csv,
        ..Default::default()
    };
    match read_all(f, &opts) {
        Ok((recs, st)) => {
            let mut n = [0usize; 7];
            let mut dr = 0;
            for r in &recs {
                let i = match r {
                    Record::Fix(f) => {
                        dr += usize::from(f.kind == deadreckon::gnss::FixKind::Dr);
                        0
                    }
                    Record::Mag { .. } => 1,
                    Record::Acc { .. } => 2,
                    Record::Gyr { .. } => 3,
                    Record::Spd { .. } => 4,
                    Record::Heading { .. } => 5,
                    Record::Truth(_) => 6,
                };
                n[i] += 1;
            }
            let span = match (recs.first(), recs.last()) {
                (Some(a), Some(b)) => b.t_s() - a.t_s(),
                _ => 0.0,
            };
            println!(
                "{path}: fixes={} (dr={dr}) mag={} acc={} gyr={} spd={} heading={} truth={} span_s={span:.1} rollover_fixed={}",
                n[0], n[1], n[2], n[3], n[4], n[5], n[6], st.week_rollover_corrected
            );
            println!("  {}", st.summary_line());
        }
        Err(e) => {
            eprintln!("{path}: {e}");
            std::process::exit(1);
        }
    }
}
