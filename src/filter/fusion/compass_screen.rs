//! The compass screen: which compass readings are fused, and with what sigma. A reading
//! waits (ignored) until the heading bias is known, is rejected when its flags rule it out,
//! and is otherwise fused with a sigma grown by its flags, the vehicle's acceleration and the
//! readings' correlation in time; the first one fused starts the heading.

use super::heading_bootstrap::CompassSample;
use super::step::Core;
use super::{Fusion, Outcome, Rejection, gates};
use crate::angle::wrap_rad_pi;
use crate::filter::HeadingObs;
use crate::filter::ekf::reset::set_heading;
use crate::filter::ekf::state::{A, PSI};
use crate::filter::ekf::update_heading;
use crate::filter::settings::{DisturbedHeading, FusionSettings};
use crate::math::hypot;

/// The sigma (degrees) to fuse a compass reading with, or why it must not be fused.
///
/// # Errors
/// `Rejection::Flagged` for an undefined heading, a heading near the magnetic pole, or a
/// disturbed one under [`DisturbedHeading::Skip`].
pub(super) fn heading_sigma_deg(obs: &HeadingObs, s: &FusionSettings) -> Result<f64, Rejection> {
    if obs.flags.heading_undefined || obs.flags.near_magnetic_pole {
        return Err(Rejection::Flagged);
    }
    let own = if obs.sigma_deg.is_finite() && obs.sigma_deg > 0.0 {
        obs.sigma_deg
    } else {
        0.0
    };
    let mut sigma = own.max(s.heading_sigma_floor_deg);
    if obs.flags.tilt_unreliable {
        sigma *= s.tilt_unreliable_sigma_factor;
    }
    if obs.flags.magnetic_disturbance {
        match s.disturbed_heading {
            DisturbedHeading::Skip => return Err(Rejection::Flagged),
            DisturbedHeading::Inflate(k) => sigma *= k,
        }
    }
    Ok(sigma)
}

impl Fusion {
    /// A compass reading is kept for the bias start, and decided on before any state is
    /// touched when it cannot be fused: `Ignored` while the heading bias is unknown,
    /// `Rejected` when its flags rule it out. `None` when it is to be fused.
    pub(super) fn screen_heading(&mut self, obs: &HeadingObs, t_s: f64) -> Option<Outcome> {
        self.remember_compass(obs, t_s);
        if !self.bias_known {
            // Waiting for course/compass pairs to start the bias.
            return Some(Outcome::Ignored);
        }
        heading_sigma_deg(obs, &self.settings)
            .err()
            .map(Outcome::Rejected)
    }

    /// Keeps a compass reading at `t_s` for pairing with a course (the heading bias start).
    pub(super) fn remember_compass(&mut self, obs: &HeadingObs, t_s: f64) {
        self.last_compass = Some(CompassSample {
            t_s,
            heading_rad: obs.heading.deg().to_radians(),
        });
    }

    /// Fuses a compass reading that passed [`Self::screen_heading`].
    pub(super) fn push_heading(
        &mut self,
        core: &mut Core,
        obs: &HeadingObs,
    ) -> Result<Outcome, Rejection> {
        let z = obs.heading.deg().to_radians();
        let sigma = heading_sigma_deg(obs, &self.settings)?.to_radians();
        let a_h = self.horizontal_accel_mps2(core);
        let sigma = hypot(
            sigma,
            (self.settings.heading_sigma_per_accel_deg_per_mps2 * a_h).to_radians(),
        );
        let dt_prev = self.last_heading_t_s.map(|t| obs.t_s - t);
        let tau_s = if Self::recent(self.last_gyro_t_s, obs.t_s) {
            self.settings.heading_correlation_s
        } else {
            self.settings.heading_correlation_no_gyro_s
        };
        let var = gates::correlated_var(sigma * sigma, dt_prev, tau_s);
        if !self.heading_known {
            // Start the heading from the compass and the known bias.
            let psi = wrap_rad_pi(z + core.state.x[A]);
            let var_psi = var + core.state.p[(A, A)];
            set_heading(&mut core.state, psi, var_psi);
            // Independent of the rest (`set_heading`): the chain holds through the others.
            core.forget(&[PSI]);
            self.heading_known = true;
            self.last_heading_t_s = Some(obs.t_s);
            return Ok(Outcome::Accepted);
        }
        let m = update_heading::heading(&core.state.x, z, var);
        let r_gate = nalgebra::SMatrix::<f64, 1, 1>::new(sigma * sigma);
        core.apply_gated(&m, &r_gate, self.gates.one)
            .map_err(gates::rejection)?;
        self.last_heading_t_s = Some(obs.t_s);
        Ok(Outcome::Accepted)
    }
}
