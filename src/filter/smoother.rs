//! [`Smoother`]: the fixed-interval Rauch–Tung–Striebel smoother over a recorded forward run
//! of the fusion filter, segment by segment.
//!
//! The forward pass hands over one [`SmoothingEpoch`] per output time: its state at its own
//! latest time `t_j` (`x_j|j`, `P_j|j`), the previous epoch's state given every input up to
//! `t_j` (`x_k|j`, `P_k|j`) with the cross-covariance `Cov(x_k, x_j | j)` (carried through
//! every prediction and update in between, [`Cross`](crate::filter::ekf::cross::Cross)),
//! and the forward state at the output time itself. The backward pass is then, from the
//! segment's last epoch (smoothed = filtered) down:
//!
//! ```text
//! C_k   = Cov(x_k, x_j | j) · P_j|j⁻¹
//! x_k|N = x_k|j + C_k (x_j|N − x_j|j)
//! P_k|N = P_k|j + C_k (P_j|N − P_j|j) C_kᵀ
//! ```
//!
//! and an output time `s` a little after `t_j` (the motion samples still batched) moves by
//! the step's Jacobian `F`: `x_s|N = x_s|j + F (x_j|N − x_j|j)`, `P_s|N = P_s|j + F (P_j|N −
//! P_j|j) Fᵀ`. Angles are differenced on the circle.
//!
//! Memory: a segment's epochs (about 5.5 kB each) and nothing else. A segment ends at a reset
//! of the forward filter (the chain of cross-covariances breaks there), when the caller
//! closes it, or at `max_epochs`; the caller may also write a segment's early
//! outputs and keep the rest ([`Smoother::flush_before`]: `replay --smooth` does so inside a
//! sustained run of fixes, once the inputs after them barely move them), so memory stays
//! flat for a log of any length.

use crate::angle::wrap_rad_pi;
use crate::filter::ekf::cross::SmoothingEpoch;
use crate::filter::ekf::predict::jacobian;
use crate::filter::ekf::state::{A, Matrix, PSI, State, Vector, symmetrise};
use nalgebra::Cholesky;

/// Epochs a segment holds at most by default (at one epoch a second, 5.5 hours; about 110 MB).
pub const DEFAULT_MAX_EPOCHS: usize = 20_000;

/// A smoothed output: the state at the epoch's output time, and what came with the epoch.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothed<T> {
    /// The smoothed state at the output time.
    pub state: State,
    /// The forward state at the output time (the epoch's `at`).
    pub forward: State,
    /// What the caller handed over with the epoch.
    pub payload: T,
}

/// The backward pass over a forward run, segment by segment (see the module docs).
#[derive(Debug, Clone)]
pub struct Smoother<T> {
    epochs: Vec<(SmoothingEpoch, T)>,
    max_epochs: usize,
}

impl<T> Default for Smoother<T> {
    fn default() -> Self {
        Self::new(DEFAULT_MAX_EPOCHS)
    }
}

impl<T> Smoother<T> {
    /// A smoother whose segments hold at most `max_epochs` epochs (at least 2).
    pub fn new(max_epochs: usize) -> Self {
        Self {
            epochs: Vec::new(),
            max_epochs: max_epochs.max(2),
        }
    }

    /// Epochs waiting in the open segment.
    pub fn len(&self) -> usize {
        self.epochs.len()
    }

    /// Whether no epoch waits.
    pub fn is_empty(&self) -> bool {
        self.epochs.is_empty()
    }

    /// Takes the next epoch of the forward run; smoothed outputs go to `out` in time order
    /// whenever a segment ends (a broken chain, or a full segment).
    pub fn push(&mut self, epoch: SmoothingEpoch, payload: T, out: &mut impl FnMut(Smoothed<T>)) {
        if !epoch.joined {
            // The last epoch as the inputs up to the break made it.
            let last = self
                .epochs
                .last()
                .map(|(e, _)| e.filtered.t_s)
                .filter(|t| *t == epoch.previous.t_s)
                .map(|_| epoch.previous);
            self.close_from(last, out);
        } else if self.epochs.len() >= self.max_epochs {
            self.close(out);
        }
        self.epochs.push((epoch, payload));
    }

    /// Ends the open segment: smooths it and hands every output to `out`, in time order.
    pub fn close(&mut self, out: &mut impl FnMut(Smoothed<T>)) {
        self.close_from(None, out);
    }

    /// Smooths the open segment from its last epoch (smoothed = filtered, as at a close) and
    /// hands `out` the outputs of the epochs whose output time is before `before_s`, in time
    /// order; the later epochs stay in the segment, as the forward pass made them, and are
    /// smoothed again with the inputs still to come. (A fixed lag: the epochs handed on
    /// have had every input up to the last epoch.)
    pub fn flush_before(&mut self, before_s: f64, out: &mut impl FnMut(Smoothed<T>)) {
        let done = self.epochs.partition_point(|(e, _)| e.at.t_s < before_s);
        if done == 0 {
            return;
        }
        let smoothed = self.backward(None);
        for ((epoch, payload), at_epoch) in self.epochs.drain(..done).zip(smoothed) {
            out(Smoothed {
                state: to_output_time(&epoch, &at_epoch),
                forward: epoch.at,
                payload,
            });
        }
    }

    /// [`close`](Self::close), the last epoch's smoothed state `last` (its filtered state
    /// without it).
    fn close_from(&mut self, last: Option<State>, out: &mut impl FnMut(Smoothed<T>)) {
        let smoothed = self.backward(last);
        for ((epoch, payload), at_epoch) in self.epochs.drain(..).zip(smoothed) {
            out(Smoothed {
                state: to_output_time(&epoch, &at_epoch),
                forward: epoch.at,
                payload,
            });
        }
    }

    /// The smoothed states at the epochs' own times, in time order, from the last epoch's
    /// smoothed state `last` (its filtered state without it).
    fn backward(&self, last: Option<State>) -> Vec<State> {
        let n = self.epochs.len();
        if n == 0 {
            return Vec::new();
        }
        let mut smoothed: Vec<State> = Vec::with_capacity(n);
        smoothed.push(last.unwrap_or(self.epochs[n - 1].0.filtered));
        for j in (1..n).rev() {
            let later = smoothed
                .last()
                .copied()
                .unwrap_or(self.epochs[j].0.filtered);
            smoothed.push(step_back(&self.epochs[j].0, &later));
        }
        smoothed.reverse();
        smoothed
    }
}

/// One step of the backward pass: the previous epoch's smoothed state from `later`, the
/// smoothed state at `e`'s own time. Where `P_j|j` cannot be factorised the previous epoch
/// keeps its state given the inputs up to `e` (no worse than the forward pass).
fn step_back(e: &SmoothingEpoch, later: &State) -> State {
    let mut out = e.previous;
    let Some(chol) = Cholesky::new(e.filtered.p) else {
        return out;
    };
    // C = Cov(x_k, x_j) P_j⁻¹, i.e. Cᵀ = P_j⁻¹ Cov(x_j, x_k) (P_j symmetric).
    let c: Matrix = chol.solve(&e.cross.transpose()).transpose();
    let dx = difference(&later.x, &e.filtered.x);
    out.x += c * dx;
    wrap_angles(&mut out.x);
    out.p += c * (later.p - e.filtered.p) * c.transpose();
    symmetrise(&mut out.p);
    out
}

/// The smoothed state at the epoch's output time from the smoothed state at its own time.
fn to_output_time(e: &SmoothingEpoch, at_epoch: &State) -> State {
    let dt = e.at.t_s - e.filtered.t_s;
    let f = jacobian(&e.filtered.x, dt.max(0.0));
    let dx = difference(&at_epoch.x, &e.filtered.x);
    let mut out = e.at;
    out.x += f * dx;
    wrap_angles(&mut out.x);
    out.p += f * (at_epoch.p - e.filtered.p) * f.transpose();
    symmetrise(&mut out.p);
    out
}

/// `a − b`, the angles on the circle.
fn difference(a: &Vector, b: &Vector) -> Vector {
    let mut d = a - b;
    wrap_angles(&mut d);
    d
}

fn wrap_angles(x: &mut Vector) {
    x[PSI] = wrap_rad_pi(x[PSI]);
    x[A] = wrap_rad_pi(x[A]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::ekf::cross::Cross;
    use crate::filter::ekf::cross::tests::{q, start};
    use crate::filter::ekf::predict::predict;
    use crate::filter::ekf::state::{E, N, NO};
    use crate::filter::ekf::update::apply;
    use crate::filter::ekf::update_gnss::position;
    use crate::filter::ekf::update_speed::speed;

    /// A forward run of 40 steps with an epoch every `per_epoch` steps (and at the start), a
    /// speed every step and a fix every fourth step outside steps 12..28 (an outage). Returns
    /// the smoothed outputs, the forward states at the epochs, and the first epoch tracked to
    /// the end without a restart (the fixed-point smoother's `x_0|N`, `P_0|N`).
    fn run(per_epoch: usize) -> (Vec<Smoothed<usize>>, Vec<State>, Cross) {
        let q = q();
        let mut st = start();
        let mut cross = Cross::start(&st);
        let mut first = Cross::start(&st);
        let mut smoother = Smoother::default();
        let mut out = Vec::new();
        let mut forward = vec![st];
        smoother.push(cross.close(&st, &st), 0, &mut |s| out.push(s));
        for step in 1..=40 {
            let x_before = st.x;
            predict(&mut st, 0.25, &q);
            cross.predict(&x_before, 0.25);
            first.predict(&x_before, 0.25);
            let p_before = st.p;
            let m = speed(&st.x, 12.0 + 0.01 * f64::from(step), 0.04);
            apply(&mut st, &m, f64::INFINITY).expect("speed");
            cross.update(&p_before, &m);
            first.update(&p_before, &m);
            if step % 4 == 0 && !(12..28).contains(&step) {
                let p_before = st.p;
                let m = position(&st.x, st.x[E] + 0.7, st.x[NO] - 0.4, 1.0, 0.0);
                apply(&mut st, &m, f64::INFINITY).expect("fix");
                cross.update(&p_before, &m);
                first.update(&p_before, &m);
            }
            if step as usize % per_epoch == 0 {
                smoother.push(cross.close(&st, &st), step as usize, &mut |s| out.push(s));
                forward.push(st);
            }
        }
        smoother.close(&mut |s| out.push(s));
        (out, forward, first)
    }

    #[test]
    fn the_backward_pass_gives_the_fixed_point_smoother_at_the_first_epoch() {
        for per_epoch in [1, 2, 5] {
            let (out, forward, first) = run(per_epoch);
            assert_eq!(out.len(), forward.len());
            assert_eq!(out[0].payload, 0);
            let s = &out[0].state;
            for i in 0..N {
                let tol = 1e-7 * (1.0 + first.epoch.x[i].abs());
                assert!(
                    (s.x[i] - first.epoch.x[i]).abs() < tol,
                    "x[{i}] every {per_epoch}"
                );
                for j in 0..N {
                    let b = first.epoch.p[(i, j)];
                    let tol = 1e-7 * (1.0 + b.abs());
                    assert!(
                        (s.p[(i, j)] - b).abs() < tol,
                        "P[{i},{j}] every {per_epoch}"
                    );
                }
            }
        }
    }

    #[test]
    fn smoothing_shrinks_the_covariance_most_inside_the_outage() {
        let (out, forward, _) = run(1);
        let last = out.len() - 1;
        for (k, (s, f)) in out.iter().zip(&forward).enumerate() {
            let d = f.p - s.state.p;
            let min_eig = d.symmetric_eigenvalues().min();
            assert!(
                min_eig > -1e-9 * f.p.norm(),
                "epoch {k}: P_s > P_f by {min_eig}"
            );
            assert!(s.state.is_healthy(), "epoch {k}");
            if k == last {
                assert!((f.p - s.state.p).norm() < 1e-12 * f.p.norm());
            }
        }
        // Mid-outage (step 20) the position variance falls by more than half: both ends
        // of the outage pin it.
        let (ee_f, ee_s) = (forward[20].p[(E, E)], out[20].state.p[(E, E)]);
        assert!(
            ee_s < 0.5 * ee_f,
            "east variance {ee_s} against forward {ee_f}"
        );
    }

    #[test]
    fn a_flush_hands_on_the_early_epochs_and_keeps_the_rest_as_a_chain() {
        // The run of `run(1)`, into one smoother closed at the end and one also flushed
        // before epoch 15 at epoch 30 (a fix comes at 32, 36 and 40).
        let q = q();
        let mut st = start();
        let mut cross = Cross::start(&st);
        let (mut whole, mut flushed) = (Smoother::default(), Smoother::default());
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let first = cross.close(&st, &st);
        whole.push(first, 0, &mut |s| a.push(s));
        flushed.push(first, 0, &mut |s| b.push(s));
        for step in 1..=40 {
            let x_before = st.x;
            predict(&mut st, 0.25, &q);
            cross.predict(&x_before, 0.25);
            let p_before = st.p;
            let m = speed(&st.x, 12.0 + 0.01 * f64::from(step), 0.04);
            apply(&mut st, &m, f64::INFINITY).expect("speed");
            cross.update(&p_before, &m);
            if step % 4 == 0 && !(12..28).contains(&step) {
                let p_before = st.p;
                let m = position(&st.x, st.x[E] + 0.7, st.x[NO] - 0.4, 1.0, 0.0);
                apply(&mut st, &m, f64::INFINITY).expect("fix");
                cross.update(&p_before, &m);
            }
            let e = cross.close(&st, &st);
            whole.push(e, step as usize, &mut |s| a.push(s));
            flushed.push(e, step as usize, &mut |s| b.push(s));
            if step == 30 {
                flushed.flush_before(15.0 * 0.25 - 1e-9, &mut |s| b.push(s));
                assert_eq!(b.len(), 15, "epochs 0..15 handed on");
                assert_eq!(flushed.len(), 16, "epochs 15..=30 kept");
            }
        }
        whole.close(&mut |s| a.push(s));
        flushed.close(&mut |s| b.push(s));
        assert_eq!(a.len(), 41);
        assert_eq!(b.len(), 41);
        assert!(b.iter().enumerate().all(|(k, s)| s.payload == k));
        // The kept epochs were smoothed again with every input: as in one pass.
        assert_eq!(a[15..], b[15..]);
        // The flushed ones lack the fixes after epoch 30: mid-outage, less certain.
        let (ee_a, ee_b) = (a[14].state.p[(E, E)], b[14].state.p[(E, E)]);
        assert!(ee_b > ee_a * (1.0 + 1e-6), "{ee_b} against {ee_a}");
        assert!(b[14].state.is_healthy());
    }

    #[test]
    fn a_broken_chain_starts_a_new_segment() {
        let st = start();
        let mut cross = Cross::start(&st);
        let mut smoother = Smoother::default();
        let mut out = Vec::new();
        smoother.push(cross.close(&st, &st), 0, &mut |s| out.push(s));
        cross.break_chain();
        smoother.push(cross.close(&st, &st), 1, &mut |s| out.push(s));
        // The first segment was smoothed when the chain broke.
        assert_eq!(out.len(), 1);
        smoother.close(&mut |s| out.push(s));
        assert_eq!(out.len(), 2);
        assert_eq!(out[1].state, st);
    }
}
