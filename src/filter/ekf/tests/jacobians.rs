use crate::filter::ekf::predict;
use crate::filter::ekf::state::{self, N, Vector};
use crate::filter::ekf::update::Linearised;
use crate::filter::ekf::{update_gnss, update_heading, update_speed, update_yaw};
use nalgebra::{SMatrix, SVector};

/// A state away from every special point: moving, turning, biased.
fn sample_state() -> Vector {
    let mut x = Vector::zeros();
    x[state::E] = 120.0;
    x[state::NO] = -35.0;
    x[state::PSI] = 0.7;
    x[state::V] = 11.0;
    x[state::W] = 0.2;
    x[state::K] = 1.03;
    x[state::A] = 0.3;
    x[state::BG] = 0.004;
    x[state::SG] = 0.01;
    x[state::DB] = 0.03;
    x[state::DC] = -0.02;
    x[state::DD] = 0.01;
    x[state::DE] = 0.015;
    x
}

const STEP: [f64; N] = [
    1e-3, 1e-3, 1e-6, 1e-5, 1e-6, 1e-6, 1e-6, 1e-7, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6,
];

/// Central-difference Jacobian of `f` at `x`.
fn numeric<const M: usize>(
    x: &Vector,
    f: impl Fn(&Vector) -> SVector<f64, M>,
) -> SMatrix<f64, M, N> {
    let mut j = SMatrix::<f64, M, N>::zeros();
    for i in 0..N {
        let mut xp = *x;
        let mut xm = *x;
        xp[i] += STEP[i];
        xm[i] -= STEP[i];
        let d = (f(&xp) - f(&xm)) / (2.0 * STEP[i]);
        j.set_column(i, &d);
    }
    j
}

fn assert_close<const M: usize>(what: &str, a: &SMatrix<f64, M, N>, b: &SMatrix<f64, M, N>) {
    for r in 0..M {
        for c in 0..N {
            let (x, y) = (a[(r, c)], b[(r, c)]);
            assert!(
                (x - y).abs() <= 1e-6 * (1.0 + y.abs()),
                "{what}: d{r}/dx{c}: analytic {x} numeric {y}"
            );
        }
    }
}

/// The predicted measurement `h(x)` recovered from a linearisation at `x` for a fixed `z`:
/// `h = z − y` (angles are not wrapped near the sample state).
fn h_of<const M: usize>(
    z: SVector<f64, M>,
    lin: impl Fn(&Vector) -> Linearised<M>,
) -> impl Fn(&Vector) -> SVector<f64, M> {
    move |x| z - lin(x).y
}

#[test]
fn transition_jacobian() {
    for dt in [0.01, 0.2, 1.0] {
        let x = sample_state();
        let f = predict::jacobian(&x, dt);
        let num = numeric(&x, |x| predict::transition(x, dt));
        assert_close("transition", &f, &num);
    }
}

#[test]
fn mean_reverting_transition_jacobian() {
    for tau in [0.5, 2.0, f64::INFINITY] {
        for dt in [0.01, 0.2, 1.0] {
            let x = sample_state();
            let f = predict::jacobian_with(&x, dt, tau);
            let num = numeric(&x, |x| predict::transition_with(x, dt, tau));
            assert_close("transition_with", &f, &num);
        }
    }
    // τ = ∞ is the random walk, bit for bit.
    let x = sample_state();
    assert_eq!(
        predict::transition_with(&x, 0.2, f64::INFINITY),
        predict::transition(&x, 0.2)
    );
}

#[test]
fn gnss_jacobians() {
    let x = sample_state();
    for latency in [0.0, 0.15] {
        let z = SVector::<f64, 2>::new(125.0, -30.0);
        let lin = |x: &Vector| update_gnss::position(x, z[0], z[1], 4.0, latency);
        assert_close("position", &lin(&x).h, &numeric(&x, h_of(z, lin)));
    }
    let z = SVector::<f64, 1>::new(0.75);
    let lin = |x: &Vector| update_gnss::course(x, z[0], 1e-3, 0.15);
    assert_close("course", &lin(&x).h, &numeric(&x, h_of(z, lin)));
    let z = SVector::<f64, 1>::new(10.5);
    let lin = |x: &Vector| update_gnss::speed(x, z[0], 0.04);
    assert_close("gnss speed", &lin(&x).h, &numeric(&x, h_of(z, lin)));
}

#[test]
fn heading_speed_yaw_jacobians() {
    let x = sample_state();
    let z = SVector::<f64, 1>::new(0.4);
    let lin = |x: &Vector| update_heading::heading(x, z[0], 1e-4);
    assert_close("heading", &lin(&x).h, &numeric(&x, h_of(z, lin)));
    let z = SVector::<f64, 1>::new(11.2);
    let lin = |x: &Vector| update_speed::speed(x, z[0], 0.01);
    assert_close("speed", &lin(&x).h, &numeric(&x, h_of(z, lin)));
    let z = SVector::<f64, 1>::new(0.21);
    let lin = |x: &Vector| update_yaw::gyro(x, z[0], 1e-5);
    assert_close("gyro", &lin(&x).h, &numeric(&x, h_of(z, lin)));
    let z = SVector::<f64, 1>::new(0.0);
    let lin = |x: &Vector| update_yaw::zero_rate(x, 1e-5);
    assert_close("zero rate", &lin(&x).h, &numeric(&x, h_of(z, lin)));
    let lin = |x: &Vector| update_speed::zero_speed(x, 1e-5);
    assert_close("zero speed", &lin(&x).h, &numeric(&x, h_of(z, lin)));
}

#[test]
fn reverse_course_and_speed_jacobians() {
    let mut x = sample_state();
    x[state::V] = -3.0;
    let z = SVector::<f64, 1>::new(0.7 + core::f64::consts::PI - 0.05);
    let lin = |x: &Vector| update_gnss::course(x, z[0], 1e-3, 0.15);
    assert_close("course reverse", &lin(&x).h, &numeric(&x, h_of(z, lin)));
    let z = SVector::<f64, 1>::new(3.1);
    let lin = |x: &Vector| update_gnss::speed(x, z[0], 0.04);
    assert_close("gnss speed reverse", &lin(&x).h, &numeric(&x, h_of(z, lin)));
}
