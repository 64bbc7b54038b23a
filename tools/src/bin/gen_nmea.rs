//! Writes the realistic NMEA test file used by `benches/reader.rs` (and for comparing with
//! gpsd's `gpsdecode`): `cargo run --release -p deadreckon-tools --bin gen_nmea -- OUT [LINES]`.

use deadreckon_tools::nmea_gen;

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(out) = args.next() else {
        eprintln!("usage: gen_nmea OUT [LINES]");
        std::process::exit(2);
    };
    let lines = args
        .next()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let data = nmea_gen::generate(lines);
    if let Err(e) = std::fs::write(&out, &data) {
        eprintln!("{out}: {e}");
        std::process::exit(1);
    }
    eprintln!("{out}: {lines} lines, {} bytes", data.len());
}
