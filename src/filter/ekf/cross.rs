//! The cross-covariance a fixed-interval smoother needs between two of its epochs (maths
//! only).
//!
//! Between the smoother's epochs `k` and `j` the forward filter predicts and fuses many
//! inputs (every motion batch, fix and heading). Rather than storing each of them, the
//! forward pass carries, beside its own state `x`, the earlier epoch's state given every
//! input since (`x_k|now`, `P_k|now`) and the cross-covariance `M = Cov(x_now, x_k)`:
//!
//! - a time update `x ← f(x)` with Jacobian `F`: `M ← F M`;
//! - a measurement `z = h(x) + r` with `H`, `S = H P Hᵀ + R`, innovation `y` and gain `K`:
//!   with `B = H M = Cov(z, x_k)`, `x_k ← x_k + Bᵀ S⁻¹ y`, `P_k ← P_k − Bᵀ S⁻¹ B` and
//!   `M ← M − K B`;
//! - a sign change of one state (reverse gear): that row of `M` changes sign;
//! - states started afresh, independent of the rest (their rows of `P` zeroed, a new
//!   variance: a heading forgotten or started again from a compass reading): their rows of
//!   `M` are zero.
//!
//! At the next epoch `j` this gives `x_k|j`, `P_k|j` and `Cov(x_k, x_j | j) = Mᵀ`: what
//! the backward pass ([`smoother`](crate::filter::smoother)) needs, and exact for the
//! linearised model (inputs after `j` depend on `x_k` only through `x_j`). A reset that sets
//! part of the state outright from a measurement has no such form: it breaks the chain, and
//! the smoother starts a new segment there; `x_k` given the inputs up to the break (the fix
//! the filter reset to included) is then the smoothed state of the old segment's last epoch.

use super::predict::jacobian_with;
use super::state::{A, E, Matrix, N, NO, PSI, State, V, Vector, W, symmetrise};
use super::update::{Linearised, spd_inverse};
use crate::angle::wrap_rad_pi;
use nalgebra::SMatrix;

/// The earlier epoch's state given every input since, and its cross-covariance with the
/// current state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cross {
    /// The epoch's state and covariance given every input up to now (`x_k|now`, `P_k|now`).
    pub epoch: State,
    /// `Cov(x_now, x_k)`.
    pub m: Matrix,
    /// Whether the chain from the epoch to now is unbroken (no reset since).
    pub joined: bool,
}

impl Cross {
    /// An epoch at `now`: the earlier state is the current one.
    pub(crate) fn start(now: &State) -> Self {
        Self {
            epoch: *now,
            m: now.p,
            joined: true,
        }
    }

    #[cfg(test)]
    /// The current state was predicted by `dt` from `x_before`: `M ← F M`, with `F = I + G`
    /// and `G` nonzero only in rows `e`, `n`, `ψ` and columns `ψ`, `v`, `ω`
    /// ([`super::predict::jacobian`]), so only those three rows change.
    pub(crate) fn predict(&mut self, x_before: &Vector, dt: f64) {
        self.predict_with(x_before, dt, f64::INFINITY);
    }

    /// As [`Cross::predict`], the turn rate reverting with time constant `yaw_rate_tau_s`
    /// ([`super::predict::jacobian_with`]; `F` is then dense in more rows).
    pub(crate) fn predict_with(&mut self, x_before: &Vector, dt: f64, yaw_rate_tau_s: f64) {
        if !self.joined {
            return;
        }
        let f = jacobian_with(x_before, dt, yaw_rate_tau_s);
        if yaw_rate_tau_s.is_finite() {
            self.m = f * self.m;
            return;
        }
        let rows = [E, NO, PSI];
        let cols = [PSI, V, W];
        let mut gm = [[0.0f64; N]; 3];
        for (a, &r) in rows.iter().enumerate() {
            for (j, out) in gm[a].iter_mut().enumerate() {
                *out = cols
                    .iter()
                    .map(|&c| {
                        let g = if c == r { f[(r, c)] - 1.0 } else { f[(r, c)] };
                        g * self.m[(c, j)]
                    })
                    .sum::<f64>();
            }
        }
        for (a, &r) in rows.iter().enumerate() {
            for (j, g) in gm[a].iter().enumerate() {
                self.m[(r, j)] += g;
            }
        }
    }

    /// The current state, whose covariance was `p_before`, took the measurement `m` (its
    /// update used `m.r`). A singular `S` breaks the chain.
    pub(crate) fn update<const D: usize>(&mut self, p_before: &Matrix, m: &Linearised<D>) {
        if !self.joined {
            return;
        }
        let ht = m.h.transpose();
        let u = p_before * ht;
        let Some(s_inv) = spd_inverse(&(m.h * u + m.r)) else {
            self.joined = false;
            return;
        };
        let b: SMatrix<f64, D, { super::state::N }> = m.h * self.m;
        let bt_s = b.transpose() * s_inv;
        self.epoch.x += bt_s * m.y;
        self.epoch.x[PSI] = wrap_rad_pi(self.epoch.x[PSI]);
        self.epoch.x[A] = wrap_rad_pi(self.epoch.x[A]);
        self.epoch.p -= bt_s * b;
        symmetrise(&mut self.epoch.p);
        let k = u * s_inv;
        self.m -= k * b;
    }

    /// States `rows` of the current state were started afresh, independent of everything
    /// before (their rows and columns of `P` zeroed, a new variance set: a heading forgotten,
    /// or started again from a compass reading): those rows of `M` are zero, and the chain
    /// holds through the other states.
    pub(crate) fn forget(&mut self, rows: &[usize]) {
        if !self.joined {
            return;
        }
        for &r in rows {
            self.m.row_mut(r).fill(0.0);
        }
    }

    /// Part of the current state was set outright: the chain is broken, and the epoch's
    /// state stays as every input up to here made it (the smoother's value for it).
    pub(crate) fn break_chain(&mut self) {
        self.joined = false;
    }

    /// The epoch at the current state `now`, whose state predicted to the output time is `at`;
    /// the tracking starts again from `now`.
    pub(crate) fn close(&mut self, now: &State, at: &State) -> SmoothingEpoch {
        let epoch = SmoothingEpoch {
            filtered: *now,
            previous: self.epoch,
            cross: self.m.transpose(),
            joined: self.joined,
            at: *at,
        };
        *self = Self::start(now);
        epoch
    }
}

/// What the forward pass hands the smoother at one output time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothingEpoch {
    /// The forward state at its own latest time `t_j` (`x_j|j`, `P_j|j`).
    pub filtered: State,
    /// The previous epoch's state given every input up to `t_j` (`x_k|j`, `P_k|j`).
    pub previous: State,
    /// `Cov(x_k, x_j | inputs up to t_j)`.
    pub cross: Matrix,
    /// Whether the chain from the previous epoch is unbroken; `false` starts a new segment.
    pub joined: bool,
    /// The forward state predicted to the output time (motion samples still batched
    /// included), `t_s` the output time.
    pub at: State,
}

#[cfg(test)]
pub(crate) mod tests {
    //! The tracker against the filter run on the augmented state `[x_now; x_k]` (26 states),
    //! where the cross-covariance is a block of the joint covariance.
    use super::*;
    use crate::filter::ekf::predict::{ProcessNoise, jacobian, predict, process_noise, transition};
    use crate::filter::ekf::state::{E, N, NO, V, W};
    use crate::filter::ekf::update::apply;
    use crate::filter::ekf::update_gnss::position;
    use crate::filter::ekf::update_speed::speed;
    use nalgebra::{SMatrix, SVector};

    type Joint = SMatrix<f64, 26, 26>;

    /// Process noise of the test runs (here and in the smoother's tests).
    pub(crate) fn q() -> ProcessNoise {
        ProcessNoise {
            accel: 1.0,
            yaw_accel: 0.5,
            yaw_accel_into_heading: true,
            heading: 1e-4,
            position: 1e-3,
            speed_scale: 1e-6,
            heading_bias: 1e-7,
            deviation: 1e-8,
            gyro_bias: 1e-9,
            gyro_scale: 1e-8,
            yaw_rate_tau_s: f64::INFINITY,
        }
    }

    /// The state the test runs start from: 12 m/s in a gentle turn.
    pub(crate) fn start() -> State {
        let mut x = Vector::zeros();
        x[V] = 12.0;
        x[W] = 0.05;
        x[PSI] = 0.7;
        x[super::super::state::K] = 1.0;
        let mut p = Matrix::identity() * 0.01;
        p[(E, E)] = 4.0;
        p[(NO, NO)] = 4.0;
        p[(E, NO)] = 0.5;
        p[(NO, E)] = 0.5;
        State { t_s: 0.0, x, p }
    }

    /// One linear KF update of the joint state with the measurement's `H` on `x_now`.
    fn joint_update<const D: usize>(z: &mut SVector<f64, 26>, pj: &mut Joint, m: &Linearised<D>) {
        let mut h = SMatrix::<f64, D, 26>::zeros();
        h.fixed_view_mut::<D, N>(0, 0).copy_from(&m.h);
        let s = h * *pj * h.transpose() + m.r;
        let k = *pj * h.transpose() * s.try_inverse().expect("S invertible");
        *z += k * m.y;
        *pj = (Joint::identity() - k * h) * *pj;
        *pj = 0.5 * (*pj + pj.transpose());
    }

    #[test]
    fn tracker_matches_the_augmented_filter() {
        augmented_run(None);
    }

    #[test]
    fn a_state_started_afresh_keeps_the_chain_through_the_others() {
        // At step 20 the heading and turn rate start afresh (rows and columns zeroed, new
        // variances), as a forgotten heading does: in the augmented filter that is the same
        // on the `x_now` block of the joint covariance.
        let cross = augmented_run(Some(20));
        assert!(cross.joined);
    }

    /// The tracker and the augmented filter over 40 steps, states ψ and ω started afresh at
    /// step `forget_at`; checks that they agree and returns the tracker.
    fn augmented_run(forget_at: Option<usize>) -> Cross {
        let mut st = start();
        let mut cross = Cross::start(&st);
        let mut z = SVector::<f64, 26>::zeros();
        z.fixed_rows_mut::<N>(0).copy_from(&st.x);
        z.fixed_rows_mut::<N>(N).copy_from(&st.x);
        let mut pj = Joint::zeros();
        for (r, c) in [(0, 0), (0, N), (N, 0), (N, N)] {
            pj.fixed_view_mut::<N, N>(r, c).copy_from(&st.p);
        }
        let q = q();
        for step in 0..40 {
            if forget_at == Some(step) {
                for r in [PSI, W] {
                    for i in 0..N {
                        st.p[(r, i)] = 0.0;
                        st.p[(i, r)] = 0.0;
                    }
                    for i in 0..26 {
                        pj[(r, i)] = 0.0;
                        pj[(i, r)] = 0.0;
                    }
                }
                st.p[(PSI, PSI)] = 0.3;
                st.p[(W, W)] = 0.02;
                pj[(PSI, PSI)] = 0.3;
                pj[(W, W)] = 0.02;
                cross.forget(&[PSI, W]);
            }
            let dt = 0.1;
            // Time update: x_now moves, x_k stays.
            let f = jacobian(&st.x, dt);
            let qd = process_noise(&st.x, dt, &q);
            let x_before = st.x;
            predict(&mut st, dt, &q);
            cross.predict(&x_before, dt);
            let mut fj = Joint::identity();
            fj.fixed_view_mut::<N, N>(0, 0).copy_from(&f);
            let xn = transition(&z.fixed_rows::<N>(0).into_owned(), dt);
            z.fixed_rows_mut::<N>(0).copy_from(&xn);
            pj = fj * pj * fj.transpose();
            let mut qj = Joint::zeros();
            qj.fixed_view_mut::<N, N>(0, 0).copy_from(&qd);
            pj += qj;
            // Measurements: a speed every step, a position every fourth.
            let p_before = st.p;
            let m = speed(&st.x, 12.3, 0.04);
            apply(&mut st, &m, f64::INFINITY).expect("speed update");
            cross.update(&p_before, &m);
            joint_update(&mut z, &mut pj, &m);
            if step % 4 == 3 {
                let p_before = st.p;
                let m = position(&st.x, st.x[E] + 1.5, st.x[NO] - 0.8, 2.0, 0.0);
                apply(&mut st, &m, f64::INFINITY).expect("position update");
                cross.update(&p_before, &m);
                joint_update(&mut z, &mut pj, &m);
            }
        }
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= 1e-6 * (1.0 + b.abs()),
                "{what}: {a} against {b}"
            );
        };
        for i in 0..N {
            close(cross.epoch.x[i], z[N + i], "x_k");
            close(st.x[i], z[i], "x_now");
            for j in 0..N {
                close(cross.epoch.p[(i, j)], pj[(N + i, N + j)], "P_k");
                close(cross.m[(i, j)], pj[(i, N + j)], "Cov(x_now, x_k)");
                close(st.p[(i, j)], pj[(i, j)], "P_now");
            }
        }
        assert!(cross.joined);
        cross
    }
}
