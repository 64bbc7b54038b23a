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
