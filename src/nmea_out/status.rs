//! What an output epoch's position is, and the flags each sentence carries for it (policy
//! only). The flags are those of u-blox ADR receivers, which gpsd reads as dead reckoning:
//!
//! | solution | GGA quality | RMC status | RMC/VTG mode | GSA mode |
//! |---|---|---|---|---|
//! | no position | 0 | V | N | 1 |
//! | GNSS fix (differential) | 1 (2) | A | A (D) | 3, or 2 without altitude |
//! | dead reckoning | 6 | A | E | 3, or 2 without altitude |
//! | degraded dead reckoning | 6 | V | E | 1 |
//! | degraded GNSS | 1 (2) | V | A (D) | 1 |
//!
//! An epoch is a GNSS fix when the navigator is not dead reckoning and its newest fused fix
//! is at most `max_fix_age_s` old: a receiver reports dead reckoning from the first cycle
//! without a solution, not after the navigator's longer `gnss_timeout_s`. It is degraded
//! when the navigator says so (its 95 % radius beyond the configured limit).

use crate::filter::{Estimate, Mode};

/// What an epoch's position is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solution {
    /// No position: not initialised, or past the dead-reckoning horizon.
    NoFix,
    /// Backed by a recent GNSS fix.
    Gnss {
        /// The fix was differential (DGPS, SBAS, RTK).
        differential: bool,
    },
    /// Dead reckoning within the degraded limit.
    DeadReckoning,
    /// A 95 % radius beyond the degraded limit.
    Degraded {
        /// Backed by a recent fix (a poor fix) rather than dead reckoning.
        gnss: bool,
        /// That fix was differential.
        differential: bool,
    },
}

impl Solution {
    /// The solution of an estimate. `max_fix_age_s`: the oldest fused fix that still makes
    /// an epoch a GNSS fix; `differential`: whether the newest fused fix was differential.
    pub fn of(est: Option<&Estimate>, max_fix_age_s: f64, differential: bool) -> Self {
        let Some(e) = est else {
            return Solution::NoFix;
        };
        let gnss = e.mode != Mode::Dr && e.since_fix_s <= max_fix_age_s;
        match e.mode {
            Mode::Init => Solution::NoFix,
            Mode::Degraded => Solution::Degraded { gnss, differential },
            _ if gnss => Solution::Gnss { differential },
            _ => Solution::DeadReckoning,
        }
    }

    /// Whether there is a position to write.
    pub fn has_position(self) -> bool {
        self != Solution::NoFix
    }

    /// Whether the position is dead reckoned (not backed by a recent fix).
    pub fn is_dead_reckoning(self) -> bool {
        matches!(
            self,
            Solution::DeadReckoning | Solution::Degraded { gnss: false, .. }
        )
    }

    /// The flags of each sentence.
    pub fn flags(self) -> Flags {
        let gnss = |differential: bool, valid: bool| Flags {
            gga_quality: if differential { b'2' } else { b'1' },
            rmc_status: if valid { b'A' } else { b'V' },
            faa_mode: if differential { b'D' } else { b'A' },
            valid,
        };
        match self {
            Solution::NoFix => Flags {
                gga_quality: b'0',
                rmc_status: b'V',
                faa_mode: b'N',
                valid: false,
            },
            Solution::Gnss { differential } => gnss(differential, true),
            Solution::DeadReckoning => Flags {
                gga_quality: b'6',
                rmc_status: b'A',
                faa_mode: b'E',
                valid: true,
            },
            Solution::Degraded {
                gnss: true,
                differential,
            } => gnss(differential, false),
            Solution::Degraded { gnss: false, .. } => Flags {
                gga_quality: b'6',
                rmc_status: b'V',
                faa_mode: b'E',
                valid: false,
            },
        }
    }
}

/// The flags of one epoch's sentences.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Flags {
    /// GGA fix quality digit.
    pub gga_quality: u8,
    /// RMC status letter (`A` valid, `V` warning).
    pub rmc_status: u8,
    /// FAA mode letter of RMC and VTG (`A`, `D`, `E`, `N`).
    pub faa_mode: u8,
    /// Whether the position is valid for navigation (GSA mode 2 or 3 rather than 1).
    pub valid: bool,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::Counters;

    fn est(mode: Mode, since_fix_s: f64) -> Estimate {
        Estimate {
            t_s: 0.0,
            lat_deg: 48.0,
            lon_deg: 11.0,
            heading_deg: 0.0,
            heading_sigma_deg: 1.0,
            speed_mps: 10.0,
            sigma_e_m: 1.0,
            sigma_n_m: 1.0,
            radius95_m: 2.4,
            mode,
            since_fix_s,
            dist_since_fix_m: 0.0,
            counters: Counters::default(),
        }
    }

    #[test]
    fn the_first_cycle_without_a_fix_is_dead_reckoning() {
        let g = Solution::of(Some(&est(Mode::Gnss, 0.9)), 1.5, false);
        assert_eq!(
            g,
            Solution::Gnss {
                differential: false
            }
        );
        assert_eq!(g.flags().gga_quality, b'1');
        let d = Solution::of(Some(&est(Mode::Gnss, 1.9)), 1.5, true);
        assert_eq!(d, Solution::DeadReckoning);
        let f = d.flags();
        assert_eq!(
            (f.gga_quality, f.rmc_status, f.faa_mode),
            (b'6', b'A', b'E')
        );
        let v = Solution::of(Some(&est(Mode::Degraded, 30.0)), 1.5, false).flags();
        assert_eq!(
            (v.gga_quality, v.rmc_status, v.faa_mode),
            (b'6', b'V', b'E')
        );
        assert_eq!(Solution::of(None, 1.5, false), Solution::NoFix);
        assert_eq!(
            Solution::of(Some(&est(Mode::Gnss, 0.2)), 1.5, true)
                .flags()
                .faa_mode,
            b'D'
        );
        // The navigator's own DR mode wins over a fix age within the limit.
        assert_eq!(
            Solution::of(Some(&est(Mode::Dr, 1.0)), 1.5, false),
            Solution::DeadReckoning
        );
    }
}
