use crate::filter::ekf::predict::{self, ProcessNoise};
use crate::filter::ekf::state::{self, Matrix, N, State, Vector, is_spd};
use crate::filter::ekf::update::{self, UpdateError};
use crate::filter::ekf::update_gnss;

fn noise() -> ProcessNoise {
    ProcessNoise {
        accel: 1.0,
        yaw_accel: 0.09,
        yaw_accel_into_heading: true,
        heading: 1e-4,
        position: 0.0025,
        speed_scale: 1e-10,
        heading_bias: 1e-8,
        deviation: 1e-10,
        gyro_bias: 1e-10,
        gyro_scale: 1e-12,
        yaw_rate_tau_s: f64::INFINITY,
    }
}

/// A dense SPD covariance with correlations everywhere.
fn full_state() -> State {
    let mut x = Vector::zeros();
    x[state::PSI] = -2.0;
    x[state::V] = 9.0;
    x[state::W] = -0.1;
    x[state::K] = 1.0;
    let mut l = Matrix::zeros();
    for i in 0..N {
        for j in 0..=i {
            l[(i, j)] = if i == j {
                1.0 + 0.1 * i as f64
            } else {
                0.05 * ((i * 7 + j * 3) % 5) as f64 - 0.1
            };
        }
    }
    State {
        t_s: 0.0,
        x,
        p: l * l.transpose(),
    }
}

#[test]
fn structured_predict_equals_dense() {
    let q = noise();
    let mut st = full_state();
    let dt = 0.1;
    let f = predict::jacobian(&st.x, dt);
    let expect = f * st.p * f.transpose() + predict::process_noise(&st.x, dt, &q);
    let x_expect = predict::transition(&st.x, dt);
    predict::predict(&mut st, dt, &q);
    assert!((st.x - x_expect).norm() < 1e-12);
    let err = (st.p - expect).abs().max();
    assert!(err < 1e-9 * expect.abs().max(), "{err}");
    assert!(is_spd(&st.p));
}

#[test]
fn process_noise_is_positive_semidefinite() {
    let q = noise();
    let st = full_state();
    let qd = predict::process_noise(&st.x, 0.2, &q);
    let eig = qd.symmetric_eigenvalues();
    assert!(eig.iter().all(|&l| l > -1e-15), "{eig}");
}

#[test]
fn gated_update_leaves_state_untouched() {
    let mut st = full_state();
    let before = st;
    let m = update_gnss::position(&st.x, 1e4, 0.0, 1.0, 0.0);
    match update::apply(&mut st, &m, 18.4) {
        Err(UpdateError::Gate { nis }) => assert!(nis > 18.4),
        other => panic!("expected a gate rejection, got {other:?}"),
    }
    assert_eq!(st, before);
}

#[test]
fn accepted_update_shrinks_covariance_and_stays_spd() {
    let mut st = full_state();
    let before = st;
    let m = update_gnss::position(&st.x, 1.0, -1.0, 1.0, 0.0);
    let nis = update::apply(&mut st, &m, 18.4).unwrap();
    assert!(nis >= 0.0);
    assert!(st.p[(0, 0)] < before.p[(0, 0)] && st.p[(1, 1)] < before.p[(1, 1)]);
    assert!(is_spd(&st.p));
    // Joseph form: identical to the textbook (I − KH) P for the optimal gain.
    let h = m.h;
    let s = h * before.p * h.transpose() + m.r;
    let k = before.p * h.transpose() * s.try_inverse().unwrap();
    let simple = (Matrix::identity() - k * h) * before.p;
    assert!((st.p - simple).abs().max() < 1e-9);
}

#[test]
fn singular_innovation_covariance_is_numerical() {
    let mut st = full_state();
    st.p = Matrix::zeros();
    let before = st;
    let m = update_gnss::position(&st.x, 1.0, 1.0, 0.0, 0.0);
    assert_eq!(
        update::apply(&mut st, &m, 18.4),
        Err(UpdateError::Numerical)
    );
    assert_eq!(st, before);
}

#[test]
fn hand_cholesky_agrees_with_nalgebra() {
    let st = full_state();
    assert!(state::cholesky_succeeds(&st.p));
    assert!(st.p.cholesky().is_some());
    let mut bad = st.p;
    bad[(3, 3)] = -1.0;
    assert!(!state::cholesky_succeeds(&bad));
    // Positive diagonal but indefinite.
    let mut ind = Matrix::identity();
    ind[(0, 1)] = 2.0;
    ind[(1, 0)] = 2.0;
    assert!(!state::cholesky_succeeds(&ind) && ind.cholesky().is_none());
    let mut nan = st.p;
    nan[(5, 5)] = f64::NAN;
    assert!(!state::cholesky_succeeds(&nan));
    // Random `B Bᵀ − c I`, definite and indefinite, and a non-finite entry in the last rows
    // (each row of the factorisation is its own code).
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let (mut definite, mut indefinite) = (0, 0);
    for trial in 0..400 {
        let b = Matrix::from_fn(|_, _| uniform());
        let shift = 0.2 * f64::from(trial % 8) / 8.0;
        let a = b * b.transpose() - Matrix::identity() * shift;
        let expected = a.cholesky().is_some();
        assert_eq!(state::cholesky_succeeds(&a), expected, "trial {trial}");
        if expected {
            definite += 1;
            let mut broken = a;
            broken[(N - 1, N - 2)] = f64::INFINITY;
            assert!(!state::cholesky_succeeds(&broken), "trial {trial}");
        } else {
            indefinite += 1;
        }
    }
    assert!(
        definite > 50 && indefinite > 50,
        "{definite} / {indefinite}"
    );
}

#[test]
fn speed_sample_nis_equals_the_general_one() {
    use crate::filter::ekf::update_speed;
    let st = full_state();
    for z in [-3.0, 0.0, 8.5, 9.0, 30.0] {
        let m = update_speed::speed(&st.x, z, 0.04);
        let general = update::nis(&st.p, &m).unwrap();
        let direct = update_speed::sample_nis(&st, z, 0.04).unwrap();
        assert!(
            (general - direct).abs() <= 1e-12 * general.max(1.0),
            "{general} {direct}"
        );
    }
}

/// A uniform generator in (−0.5, 0.5) (a 64-bit LCG, fixed seed).
fn uniform(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

/// A random SPD covariance `B Bᵀ + εI` with entries over several scales, and a random state.
fn random_state(seed: &mut u64) -> State {
    let scale: [f64; N] = core::array::from_fn(|i| 10f64.powi((i % 5) as i32 - 2));
    let b = Matrix::from_fn(|i, j| uniform(seed) * scale[i] * if j <= i + 3 { 1.0 } else { 0.1 });
    let mut p = b * b.transpose() + Matrix::identity() * 1e-9;
    state::symmetrise(&mut p);
    let x = Vector::from_fn(|i, _| 4.0 * uniform(seed) * scale[i]);
    State { t_s: 0.0, x, p }
}

/// The prediction as the plain loops compute it: `P + G P + (G P)ᵀ + G P Gᵀ` over the four
/// rows of `G` and its three columns, plus `Q`, then a full symmetrisation.
fn predict_plain(st: &mut State, dt: f64, q: &ProcessNoise) {
    use crate::filter::ekf::state::{E, NO, PSI, V, W};
    let x = st.x;
    let (a, h) = predict::yaw_rate_decay(dt, q.yaw_rate_tau_s);
    let (s, c) = crate::math::sin_cos(x[PSI] + 0.5 * x[W] * h);
    let v = x[V];
    let rows = [E, NO, PSI, W];
    let cols = [PSI, V, W];
    let g = [
        [v * c * dt, s * dt, 0.5 * v * c * dt * h],
        [-v * s * dt, c * dt, -0.5 * v * s * dt * h],
        [0.0, 0.0, h],
        [0.0, 0.0, a - 1.0],
    ];
    let p = &mut st.p;
    let mut gp = [[0.0f64; N]; 4];
    for (ai, out) in gp.iter_mut().enumerate() {
        for (j, o) in out.iter_mut().enumerate() {
            *o = g[ai][0] * p[(cols[0], j)]
                + g[ai][1] * p[(cols[1], j)]
                + g[ai][2] * p[(cols[2], j)];
        }
    }
    let mut gpg = [[0.0f64; 4]; 4];
    for (i, out) in gpg.iter_mut().enumerate() {
        for (k, o) in out.iter_mut().enumerate() {
            *o = gp[i][cols[0]] * g[k][0] + gp[i][cols[1]] * g[k][1] + gp[i][cols[2]] * g[k][2];
        }
    }
    for (i, &ri) in rows.iter().enumerate() {
        for j in 0..N {
            p[(ri, j)] += gp[i][j];
            p[(j, ri)] += gp[i][j];
        }
    }
    for (i, &ri) in rows.iter().enumerate() {
        for (k, &rk) in rows.iter().enumerate() {
            p[(ri, rk)] += gpg[i][k];
        }
    }
    predict::add_process_noise(p, s, c, dt, q);
    state::symmetrise(p);
    st.x = predict::transition_with(&x, dt, q.yaw_rate_tau_s);
    st.t_s += dt;
}

#[test]
fn sparse_predict_equals_plain_loops_to_the_bit() {
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    for trial in 0..300 {
        let mut q = noise();
        q.yaw_accel_into_heading = trial % 2 == 0;
        q.yaw_rate_tau_s = if trial % 3 == 0 { 20.0 } else { f64::INFINITY };
        let dt = 0.001 + 0.3 * (uniform(&mut seed) + 0.5);
        let st = random_state(&mut seed);
        let mut fast = st;
        predict::predict(&mut fast, dt, &q);
        let mut plain = st;
        predict_plain(&mut plain, dt, &q);
        assert_eq!(fast.x, plain.x, "trial {trial}");
        for j in 0..N {
            for i in 0..N {
                assert!(
                    fast.p[(i, j)] == plain.p[(i, j)],
                    "trial {trial} ({i}, {j}): {} {}",
                    fast.p[(i, j)],
                    plain.p[(i, j)]
                );
            }
        }
        // And the dense F P Fᵀ + Q to rounding.
        let f = predict::jacobian_with(&st.x, dt, q.yaw_rate_tau_s);
        let dense = f * st.p * f.transpose() + predict::process_noise(&st.x, dt, &q);
        let err = (fast.p - dense).abs().max();
        assert!(err <= 1e-12 * dense.abs().max(), "trial {trial}: {err}");
    }
}

#[test]
fn scalar_update_equals_the_general_one_to_the_bit() {
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let (mut accepted, mut gated) = (0, 0);
    for trial in 0..400 {
        let st = random_state(&mut seed);
        // 1 to 6 nonzero entries at random columns.
        let mut h = nalgebra::SMatrix::<f64, 1, N>::zeros();
        let nnz = 1 + trial % 6;
        for _ in 0..nnz {
            let col = ((uniform(&mut seed) + 0.5) * N as f64) as usize % N;
            h[(0, col)] = 2.0 * uniform(&mut seed);
        }
        let r = 10f64.powf(4.0 * uniform(&mut seed));
        let m = update::Linearised {
            y: nalgebra::SVector::<f64, 1>::new(3.0 * uniform(&mut seed)),
            h,
            r: nalgebra::SMatrix::<f64, 1, 1>::new(r),
        };
        let r_gate = if trial % 2 == 0 {
            m.r
        } else {
            nalgebra::SMatrix::<f64, 1, 1>::new(0.3 * r)
        };
        let gate = if trial % 5 == 0 { 0.5 } else { f64::INFINITY };
        let (mut fast, mut general) = (st, st);
        let a = update::apply_gated_with(&mut fast, &m, &r_gate, gate);
        let b = update::apply_general(&mut general, &m, &r_gate, gate);
        assert_eq!(a, b, "trial {trial}");
        assert_eq!(fast.x, general.x, "trial {trial}");
        assert!(fast.p == general.p, "trial {trial}");
        match a {
            Ok(_) => accepted += 1,
            Err(UpdateError::Gate { .. }) => gated += 1,
            Err(UpdateError::Numerical) => {}
        }
    }
    assert!(accepted > 100 && gated > 10, "{accepted} / {gated}");
    // Broken inputs: a non-finite covariance entry, a zero innovation variance.
    let mut st = full_state();
    st.p[(3, 5)] = f64::INFINITY;
    st.p[(5, 3)] = f64::INFINITY;
    let m = crate::filter::ekf::update_speed::speed(&st.x, 9.0, 0.04);
    let (mut fast, mut general) = (st, st);
    let a = update::apply(&mut fast, &m, f64::INFINITY);
    let b = update::apply_general(&mut general, &m, &m.r, f64::INFINITY);
    assert_eq!(
        (a, b),
        (Err(UpdateError::Numerical), Err(UpdateError::Numerical))
    );
    assert!(fast.p == st.p && general.p == st.p);
}
