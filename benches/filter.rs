//! One predict + one GNSS position update + one compass heading update: the fusion filter's
//! `push` against a bare nalgebra EKF of the same size (13 states) and the same measurements,
//! written as plainly as possible, in the same run; and the same fix and heading as records through
//! the whole `DeadReckoner` (reorder window, checkpoints, record-to-input conversion) against
//! `Fusion::push` of the inputs. Run:
//! `cargo bench --bench filter -- --warm-up-time 1 --measurement-time 3`.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{SMatrix, SVector};
use std::hint::black_box;

use deadreckon_tools::push_cases;

/// The fusion filter's number of states.
const N: usize = 13;
type M = SMatrix<f64, N, N>;
type V = SVector<f64, N>;

fn start() -> (V, M) {
    let mut x = V::zeros();
    // Speed, heading, yaw rate and speed scale, in the fusion filter's state order.
    x[3] = 10.0;
    x[2] = 0.3;
    x[4] = 0.05;
    x[5] = 1.0;
    (x, M::identity() * 0.5)
}

/// The bare EKF: dense `F P Fᵀ + Q`, textbook gain with an explicit inverse, `(I − K H) P`.
fn bare_step(x: &mut V, p: &mut M, dt: f64, z_pos: [f64; 2], z_head: f64) {
    // Predict.
    let psi_m = x[2] + 0.5 * x[4] * dt;
    let (s, c) = psi_m.sin_cos();
    let mut f = M::identity();
    f[(0, 2)] = x[3] * c * dt;
    f[(0, 3)] = s * dt;
    f[(0, 4)] = 0.5 * x[3] * c * dt * dt;
    f[(1, 2)] = -x[3] * s * dt;
    f[(1, 3)] = c * dt;
    f[(1, 4)] = -0.5 * x[3] * s * dt * dt;
    f[(2, 4)] = dt;
    let mut q = M::zeros();
    for i in 0..N {
        q[(i, i)] = 1e-4 * dt;
    }
    x[0] += x[3] * s * dt;
    x[1] += x[3] * c * dt;
    x[2] += x[4] * dt;
    *p = f * *p * f.transpose() + q;
    // GNSS position.
    let mut h = SMatrix::<f64, 2, N>::zeros();
    h[(0, 0)] = 1.0;
    h[(1, 1)] = 1.0;
    let r = SMatrix::<f64, 2, 2>::identity() * 4.0;
    let y = SVector::<f64, 2>::new(z_pos[0] - x[0], z_pos[1] - x[1]);
    let s2 = h * *p * h.transpose() + r;
    if let Some(si) = s2.try_inverse() {
        let k = *p * h.transpose() * si;
        *x += k * y;
        *p = (M::identity() - k * h) * *p;
    }
    // Compass heading with the same model (bias and Smith deviation terms).
    let (s1, c1) = x[2].sin_cos();
    let (s2_, c2) = (2.0 * x[2]).sin_cos();
    let mut hh = SMatrix::<f64, 1, N>::zeros();
    hh[(0, 2)] = 1.0 - x[9] * c1 + x[10] * s1 - 2.0 * x[11] * c2 + 2.0 * x[12] * s2_;
    hh[(0, 6)] = -1.0;
    hh[(0, 9)] = -s1;
    hh[(0, 10)] = -c1;
    hh[(0, 11)] = -s2_;
    hh[(0, 12)] = -c2;
    let pred = x[2] - x[6] - x[9] * s1 - x[10] * c1 - x[11] * s2_ - x[12] * c2;
    let yh = SVector::<f64, 1>::new(deadreckon::angle::wrap_rad_pi(z_head - pred));
    let sh = hh * *p * hh.transpose() + SMatrix::<f64, 1, 1>::new(1e-3);
    if let Some(si) = sh.try_inverse() {
        let k = *p * hh.transpose() * si;
        *x += k * yh;
        *p = (M::identity() - k * hh) * *p;
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("predict+gnss+heading");
    g.warm_up_time(std::time::Duration::from_secs(1));
    g.measurement_time(std::time::Duration::from_secs(3));
    g.bench_function("bare_nalgebra_ekf", |b| {
        let (mut x, mut p) = start();
        let mut k = 0u64;
        b.iter(|| {
            k += 1;
            let z = [x[0] + 0.3 * ((k % 7) as f64 - 3.0), x[1] - 0.2];
            bare_step(&mut x, &mut p, 0.1, black_box(z), black_box(0.3));
            if k % 1000 == 0 {
                let (x0, p0) = start();
                x = x0;
                p = p0;
            }
        })
    });
    g.bench_function("fusion_push", |b| {
        // The whole navigator: policy, gates, snapshot for rejections, mode bookkeeping.
        let mut case = push_cases::FusionPush::start();
        b.iter(|| case.step())
    });
    g.bench_function("dead_reckoner_push", |b| {
        // The same fix and heading as records through the whole DeadReckoner
        // (`push_cases.rs` says what differs and what does not).
        let mut case = push_cases::DeadReckonerPush::start();
        b.iter(|| case.step());
        case.check();
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
