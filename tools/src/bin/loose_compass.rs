//! A compass that is not fixed to the car: rewrites the `MAG` lines of a log in the crate's
//! own format, turning each reading about the sensor's `z` axis by an angle that wanders as a
//! device in the driver's hand does (a first-order Gauss-Markov process, 100° sigma, 20 s
//! time constant, by default), about the hard-iron centre `HX,HY` (the `hard_iron` of a
//! `calibrate` file of the drive), so that the calibrated heading turns by that angle.
//! Every other line is copied as it is.
//!
//! `cargo run --release -p deadreckon-tools --bin loose_compass -- IN OUT [SEED [SIGMA_DEG [TAU_S [HX HY]]]]`

use std::io::{BufRead, BufWriter, Write};

/// xorshift64* and Box–Muller: a reproducible normal sequence without a dependency.
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        ((v >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn sample(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        eprintln!("usage: loose_compass IN OUT [SEED [SIGMA_DEG [TAU_S [HX HY]]]]");
        std::process::exit(2);
    }
    let num = |i: usize, default: f64| -> f64 {
        args.get(i).map_or(default, |a| {
            a.parse().unwrap_or_else(|_| {
                eprintln!("not a number: {a}");
                std::process::exit(2)
            })
        })
    };
    let seed = num(2, 1.0) as u64;
    let sigma = num(3, 100.0).to_radians();
    let tau_s = num(4, 20.0);
    let (hx, hy) = (num(5, 0.0), num(6, 0.0));
    let input = std::fs::File::open(&args[0]).unwrap_or_else(|e| {
        eprintln!("{}: {e}", args[0]);
        std::process::exit(1)
    });
    let output = std::fs::File::create(&args[1]).unwrap_or_else(|e| {
        eprintln!("{}: {e}", args[1]);
        std::process::exit(1)
    });
    let mut out = BufWriter::new(output);
    let mut rng = Normal(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let (mut angle, mut last_t) = (sigma * rng.sample(), None::<f64>);
    let (mut turned, mut lines) = (0u64, 0u64);
    for line in std::io::BufReader::new(input).lines() {
        let line = line.unwrap_or_else(|e| {
            eprintln!("{}: {e}", args[0]);
            std::process::exit(1)
        });
        lines += 1;
        let f: Vec<&str> = line.split(',').collect();
        let parsed = (f.len() == 5 && f[1] == "MAG")
            .then(|| -> Option<[f64; 4]> {
                Some([
                    f[0].parse().ok()?,
                    f[2].parse().ok()?,
                    f[3].parse().ok()?,
                    f[4].parse().ok()?,
                ])
            })
            .flatten();
        let Some([t, x, y, z]) = parsed else {
            writeln!(out, "{line}").expect("write");
            continue;
        };
        if let Some(t0) = last_t {
            let dt = (t - t0).max(0.0);
            let a = (-dt / tau_s).exp();
            angle = a * angle + sigma * (1.0 - a * a).sqrt() * rng.sample();
        }
        last_t = Some(t);
        let (s, c) = angle.sin_cos();
        let (dx, dy) = (x - hx, y - hy);
        let (xr, yr) = (hx + c * dx - s * dy, hy + s * dx + c * dy);
        writeln!(out, "{},MAG,{xr},{yr},{z}", f[0]).expect("write");
        turned += 1;
    }
    out.flush().expect("write");
    eprintln!("loose_compass: {lines} lines, {turned} MAG readings turned");
}
