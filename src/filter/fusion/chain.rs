//! A chain of mutually consistent GNSS fixes (policy only): the evidence behind
//! initialisation, reacquisition after an outage and a reset after persistent disagreement.

use crate::math::sqrt;

/// A chain of GNSS fixes whose offsets from the filter's prediction (or from each other,
/// before initialisation) agree: the evidence behind initialisation, reacquisition after an
/// outage and a reset after persistent disagreement.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Chain {
    /// First fix of the chain, s; `None` when empty.
    pub start_t_s: Option<f64>,
    /// Last fix of the chain, s.
    pub last_t_s: f64,
    /// Last fix's offset east, m.
    pub off_e_m: f64,
    /// Last fix's offset north, m.
    pub off_n_m: f64,
    /// Last fix's per-axis sigma, m.
    pub sigma_m: f64,
    /// Fixes in the chain.
    pub len: u32,
}

impl Chain {
    /// Empties the chain.
    pub(crate) fn clear(&mut self) {
        *self = Chain::default();
    }

    /// Offers a fix with offset `(off_e, off_n)` and sigma; `drift_mps` is how fast the
    /// offset may legitimately change (the vehicle's motion before initialisation, the DR
    /// drift after). Extends the chain when consistent with its last fix, else restarts it
    /// at this fix. Returns the chain length after the offer.
    pub(crate) fn offer(
        &mut self,
        t_s: f64,
        off_e_m: f64,
        off_n_m: f64,
        sigma_m: f64,
        drift_mps: f64,
        max_age_s: f64,
    ) -> u32 {
        let consistent = match self.start_t_s {
            Some(_) => {
                let dt = t_s - self.last_t_s;
                let de = off_e_m - self.off_e_m;
                let dn = off_n_m - self.off_n_m;
                let tol = 4.0 * sqrt(sigma_m * sigma_m + self.sigma_m * self.sigma_m)
                    + drift_mps * dt.max(0.0);
                (0.0..=max_age_s).contains(&dt) && de * de + dn * dn <= tol * tol
            }
            None => false,
        };
        if consistent {
            self.len = self.len.saturating_add(1);
        } else {
            self.start_t_s = Some(t_s);
            self.len = 1;
        }
        self.last_t_s = t_s;
        self.off_e_m = off_e_m;
        self.off_n_m = off_n_m;
        self.sigma_m = sigma_m;
        self.len
    }

    /// How long the chain has lasted, s (0 when empty).
    pub(crate) fn duration_s(&self) -> f64 {
        self.start_t_s.map_or(0.0, |t0| self.last_t_s - t0)
    }
}
