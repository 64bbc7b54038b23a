//! Handing fixes on: an epoch's fix, held while it waits for the receiver's date (moved onto
//! it when it comes), and the output clock that never steps back (time-base resets).

use super::cycle::Fate;
use super::partial::Partial;
use super::{EpochAssembler, HOLD_EPOCHS};
use crate::gnss::{FixKind, GnssFix};
use crate::log::sentence::Sentence;
use crate::log::stats::RejectReason;
use crate::log::time::{DateSource, Stamp};
use chrono::NaiveDate;

impl EpochAssembler {
    /// A sentence with a date joining an epoch already stamped.
    pub(super) fn merge_dated(
        &mut self,
        p: &mut Partial,
        s: &Sentence,
        date: Option<NaiveDate>,
    ) -> Result<(), RejectReason> {
        if self.conflicts(p, s) {
            return Err(RejectReason::EpochConflict);
        }
        if let (Some(d), Some(st)) = (date, p.stamp) {
            if let Some(own) = p.own_date {
                if own != d {
                    return Err(RejectReason::EpochConflict);
                }
            } else if st.date != d || st.source != DateSource::Receiver {
                let new = Stamp {
                    date: d,
                    tod: st.tod,
                    source: DateSource::Receiver,
                };
                let back = match p.before {
                    Some(b) if b.source == DateSource::Receiver => {
                        (new.date, new.tod) < (b.date, b.tod)
                    }
                    _ => false,
                };
                if back || self.before_output(&new, p.t_log) {
                    return Err(RejectReason::TimeBackwards);
                }
                self.redate_held(d, st);
                self.merge(p, s)?;
                p.stamp = Some(new);
                p.own_date = Some(d);
                self.clock.commit(new);
                return Ok(());
            }
        }
        self.merge(p, s)?;
        if date.is_some() {
            p.own_date = date;
        }
        Ok(())
    }

    pub(super) fn flush(&mut self, out: &mut impl FnMut(GnssFix)) {
        if let Some(p) = self.cur.take() {
            self.hand_on_partial(&p, out);
        }
    }

    /// Hands on (or holds for a date) the fix of epoch `p`, if it has one.
    pub(super) fn hand_on_partial(&mut self, p: &Partial, out: &mut impl FnMut(GnssFix)) -> Fate {
        let (Some((lat, lon)), Some(stamp)) = (p.pos, p.stamp) else {
            return Fate::Nothing;
        };
        let kind = if p.dr {
            FixKind::Dr
        } else {
            p.kind.unwrap_or(FixKind::Gps)
        };
        let sigma_m = p.sigma_gst.or_else(|| {
            p.hdop
                .map(|h| h * self.opts.uere_m / core::f64::consts::SQRT_2)
        });
        let t_s = p.t_log.unwrap_or_else(|| stamp.t_s() + self.offset_s);
        let fix = GnssFix {
            t_s,
            utc: stamp.utc(),
            lat_deg: lat,
            lon_deg: lon,
            alt_m: p.alt_m,
            geoid_sep_m: p.geoid_sep_m,
            kind,
            sats: p.sats,
            hdop: p.hdop,
            speed_mps: p.speed_mps,
            course_deg: p.course_deg,
            sigma_m,
            mag_var_deg: p.mag_var_deg,
        };
        let from_log = p.t_log.is_some();
        // Plain NMEA waits for the receiver's date (its time is the output clock); a timed
        // stream's time is the logger's, so it never waits. The caller's date is trusted:
        // no waiting (a live GGA-only stream with `--date`).
        if !from_log
            && stamp.source != DateSource::Receiver
            && self.opts.time.date.is_none()
            && self.held.len() < HOLD_EPOCHS
        {
            self.held.push_back((fix, stamp, from_log));
            return Fate::Held;
        }
        self.release(out);
        self.hand_on(fix, from_log, out);
        Fate::Out
    }

    pub(super) fn hand_on(&mut self, fix: GnssFix, from_log: bool, out: &mut impl FnMut(GnssFix)) {
        if !from_log {
            if let Some(last) = self.last_out_t {
                let step = fix.t_s - last;
                if step > 0.0 && step <= 10.0 {
                    self.last_step_s = Some(step);
                }
            }
            self.last_out_t = Some(fix.t_s);
        }
        out(fix);
    }

    /// Hands on the held epochs as they are.
    pub(super) fn release(&mut self, out: &mut impl FnMut(GnssFix)) {
        while let Some((f, _, from_log)) = self.held.pop_front() {
            self.hand_on(f, from_log, out);
        }
    }

    /// Counts a backwards epoch start; whether the time base should now be reset.
    pub(super) fn reset_due(&mut self, s: Stamp) -> bool {
        let Some(n) = self.opts.time_reset_after else {
            return false;
        };
        match self.back_last {
            // Another sentence of the same rejected epoch.
            Some(b) if b.tod == s.tod => return false,
            Some(b) if (s.date, s.tod) > (b.date, b.tod) => self.back_run += 1,
            _ => self.back_run = 1,
        }
        self.back_last = Some(s);
        self.back_run >= n.max(1)
    }

    /// Whether a stamp would put a plain-NMEA epoch before one already handed on.
    pub(super) fn before_output(&self, s: &Stamp, t_log: Option<f64>) -> bool {
        t_log.is_none() && self.last_out_t.is_some_and(|t| s.t_s() + self.offset_s < t)
    }

    /// The receiver's date `d` replaces the date `inferred.date` this epoch would have had:
    /// move the held epochs by the same number of days.
    pub(super) fn redate_held(&mut self, d: NaiveDate, inferred: Stamp) {
        if inferred.source == DateSource::Receiver {
            return;
        }
        let shift = d.signed_duration_since(inferred.date).num_days();
        for (f, st, from_log) in self.held.iter_mut() {
            let date = if shift >= 0 {
                st.date.checked_add_days(chrono::Days::new(shift as u64))
            } else {
                st.date
                    .checked_sub_days(chrono::Days::new(shift.unsigned_abs()))
            };
            if let Some(date) = date {
                st.date = date;
                st.source = DateSource::Receiver;
                f.utc = st.utc();
                if !*from_log {
                    f.t_s = st.t_s() + self.offset_s;
                }
            }
        }
    }

    /// Hands on the epoch in progress and any held epochs now (before a fix from another
    /// source, so that fixes stay in time order), or at the end of the input.
    pub(crate) fn finish(&mut self, out: &mut impl FnMut(GnssFix)) {
        if self.cur.as_ref().is_some_and(|p| p.stamp.is_some()) {
            self.cycle.at_finish = self.cycle.at_finish.saturating_add(1);
        }
        if let Some(p) = self.cur.take() {
            let fate = self.hand_on_partial(&p, out);
            self.closed = Some((p, fate));
        }
        self.release(out);
        if let Some((_, fate)) = self.closed.as_mut() {
            if *fate == Fate::Held {
                *fate = Fate::Out;
            }
        }
    }
}
