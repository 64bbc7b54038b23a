//! Lists every rejected line of a log with its reason: `cargo run --example rejections FILE`.

use deadreckon::log::{Event, ReadOptions, Reader};

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: rejections FILE");
        std::process::exit(2);
    };
    let f = match std::fs::File::open(&path) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("{path}: {e}");
            std::process::exit(1);
        }
    };
    let mut r = Reader::new(f, &ReadOptions::default());
    loop {
        match r.next_event() {
            Ok(Some(Event::Rejected(j))) => println!("{}\t{}\t{}", j.line, j.reason, j.excerpt),
            Ok(Some(Event::Record(_))) => {}
            Ok(None) => break,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        }
    }
    eprintln!("{}", r.stats().summary_line());
}
