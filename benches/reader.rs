//! Reading a 1 M-line realistic NMEA stream (RMC, GGA, VTG, GSA, 3×GSV per epoch at 1 and
//! 10 Hz) into epochs, against bare `nmea::parse_str` over the same lines, in the same run.
//!
//! `cargo bench --bench reader -- --warm-up-time 1 --measurement-time 5`.
//! The ratio the issue asks for is `parse_str time / reader time` (≥ 0.75).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use deadreckon::log::{Format, ReadOptions, Reader, Record};
use std::hint::black_box;

use deadreckon_tools::nmea_gen;

fn bench(c: &mut Criterion) {
    let data = nmea_gen::generate(1_000_000);
    let text = String::from_utf8(data.clone()).unwrap_or_default();
    let lines: Vec<&str> = text
        .split(['\r', '\n'])
        .filter(|l| l.starts_with('$'))
        .collect();
    // Sanity: every line is accepted and every epoch comes out.
    {
        let mut r = Reader::new(&data[..], &ReadOptions::default());
        let mut fixes = 0usize;
        while let Ok(Some(rec)) = r.next_record() {
            if matches!(rec, Record::Fix(_)) {
                fixes += 1;
            }
        }
        let st = r.stats();
        assert_eq!(st.rejected_total(), 0, "{}", st.summary_line());
        assert_eq!(fixes, lines.len() / 7);
    }
    let mut g = c.benchmark_group("nmea_1m_lines");
    g.sample_size(10);
    g.throughput(Throughput::Bytes(data.len() as u64));
    g.bench_function("nmea_parse_str", |b| {
        b.iter(|| {
            let mut ok = 0usize;
            for l in &lines {
                if nmea::parse_str(black_box(l)).is_ok() {
                    ok += 1;
                }
            }
            ok
        })
    });
    g.bench_function("reader_epochs", |b| {
        b.iter(|| {
            let opts = ReadOptions {
                format: Format::Nmea,
                ..Default::default()
            };
            let mut r = Reader::new(black_box(&data[..]), &opts);
            let mut fixes = 0usize;
            while let Ok(Some(rec)) = r.next_record() {
                if let Record::Fix(f) = rec {
                    fixes += usize::from(f.lat_deg > 0.0);
                }
            }
            fixes
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
