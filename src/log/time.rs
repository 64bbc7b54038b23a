//! Reconstructing UTC from NMEA times of day.
//!
//! - The date comes from RMC or ZDA, else a `# Date: yyyy-mm-dd` header line, else the
//!   caller ([`TimeOptions::date`]). Until any date is known, epochs are placed on a
//!   stand-in day (1970-01-01, advancing at each midnight) and carry no UTC.
//! - Midnight rollover: a time of day more than 12 h earlier than the last one, with no
//!   date of its own, is on the next day (gpsd's `merge_hhmmss` rule).
//! - Time going backwards (any other decrease) is rejected by the caller.
//! - GPS week rollover: a receiver date before [`TimeOptions::rollover_floor`] is moved
//!   forward by 1024 weeks (counted by the caller).
//! - A leap second `23:59:60.f` is kept in UTC (chrono's leap-second representation) and
//!   placed on the seconds clock at `23:59:59.5 + f/2`, so the clock never decreases and has
//!   no hole; POSIX seconds cannot represent it otherwise.

use super::sentence::{DAY_NS, Tod};
use chrono::{DateTime, Days, NaiveDate, NaiveTime, Utc};

/// 1024 GPS weeks, days.
pub(crate) const WEEK_ROLLOVER_DAYS: u64 = 1024 * 7;

/// Time reconstruction settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeOptions {
    /// The date to assume when the input gives none (the CLI's `--date`).
    pub date: Option<NaiveDate>,
    /// Receiver dates before this are corrected by +1024 weeks. Default 2000-01-01: the
    /// 2019-04-06 rollover makes buggy receivers report 1999-08-22 onwards; a user who knows
    /// the receiver's firmware date should set it higher.
    pub rollover_floor: NaiveDate,
}

impl Default for TimeOptions {
    fn default() -> Self {
        Self {
            date: None,
            rollover_floor: NaiveDate::from_ymd_opt(2000, 1, 1).unwrap_or(NaiveDate::MIN),
        }
    }
}

/// Where a stamp's date comes from, weakest first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) enum DateSource {
    /// No date known: a stand-in day (1970-01-01 onwards); no UTC is reported.
    StandIn,
    /// A `# Date:` header or the caller's date: used until the receiver says otherwise.
    Assumed,
    /// The receiver's own date (RMC, ZDA), possibly rollover-corrected.
    Receiver,
}

/// A point in reconstructed time: a day and a time of day. Orders chronologically.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Stamp {
    /// The day (a stand-in day when `source` is [`DateSource::StandIn`]).
    pub date: NaiveDate,
    /// Time of day.
    pub tod: Tod,
    /// Where the date comes from.
    pub source: DateSource,
}

fn epoch_day() -> NaiveDate {
    NaiveDate::from_ymd_opt(1970, 1, 1).unwrap_or(NaiveDate::MIN)
}

impl Stamp {
    /// Seconds since 1970-01-01T00:00:00 UTC (POSIX, leap seconds smeared as above).
    pub(crate) fn t_s(&self) -> f64 {
        let days = self.date.signed_duration_since(epoch_day()).num_days() as f64;
        let tod_s = if self.tod.is_leap() {
            86_399.5 + (self.tod.0 - DAY_NS) as f64 * 0.5e-9
        } else {
            self.tod.0 as f64 * 1e-9
        };
        days * 86_400.0 + tod_s
    }

    /// UTC, when the date is known.
    pub(crate) fn utc(&self) -> Option<DateTime<Utc>> {
        if self.source == DateSource::StandIn {
            return None;
        }
        let ns = self.tod.0;
        let t = if self.tod.is_leap() {
            NaiveTime::from_hms_nano_opt(23, 59, 59, (1_000_000_000 + ns - DAY_NS) as u32)?
        } else {
            let s = ns / 1_000_000_000;
            NaiveTime::from_hms_nano_opt(
                (s / 3600) as u32,
                ((s / 60) % 60) as u32,
                (s % 60) as u32,
                (ns % 1_000_000_000) as u32,
            )?
        };
        Some(self.date.and_time(t).and_utc())
    }
}

/// How far time of day `later` is ahead of `earlier`, s (negative when behind), with the
/// midnight rule of [`Clock::is_backwards`] (more than 12 h earlier is the next day), so the
/// result lies in `[-12 h, 24 h)`. Dates are left out: a receiver's first date after a
/// stand-in or header date, or its clock moving from a battery-backed date to the real one,
/// is not a jump of the time of day.
pub(crate) fn tod_ahead_s(earlier: Tod, later: Tod) -> f64 {
    let day = DAY_NS as i64;
    let mut d_ns = later.0 as i64 - earlier.0 as i64;
    if d_ns < -day / 2 {
        d_ns += day;
    }
    d_ns as f64 / 1e9
}

/// The reconstructed clock of one NMEA stream.
#[derive(Debug, Clone)]
pub(crate) struct Clock {
    opts: TimeOptions,
    date: NaiveDate,
    source: DateSource,
    last: Option<Stamp>,
    /// The last ZDA: its date at its time of day.
    hint: Option<(NaiveDate, Tod)>,
}

impl Clock {
    /// A clock starting from the caller's date, if any.
    pub(crate) fn new(opts: TimeOptions) -> Self {
        Self {
            opts,
            date: opts.date.unwrap_or_else(epoch_day),
            source: if opts.date.is_some() {
                DateSource::Assumed
            } else {
                DateSource::StandIn
            },
            last: None,
            hint: None,
        }
    }

    /// A date from a header line: used while no better date is known.
    pub(crate) fn set_header_date(&mut self, d: NaiveDate) {
        if self.source == DateSource::StandIn {
            self.date = d;
            self.source = DateSource::Assumed;
            if let Some(l) = &mut self.last {
                l.date = d;
                l.source = DateSource::Assumed;
            }
        }
    }

    /// A receiver date valid at time of day `tod` (ZDA): later time-only sentences take
    /// their date from it (across midnight as needed).
    pub(crate) fn set_receiver_date(&mut self, d: NaiveDate, tod: Tod) {
        self.hint = Some((d, tod));
    }

    /// The last ZDA's date, carried to time of day `tod`, when that ZDA was within 2 s of
    /// it (a date that takes precedence over RMC's two-digit year).
    pub(crate) fn zda_date_near(&self, tod: Tod) -> Option<NaiveDate> {
        let (d, ht) = self.hint?;
        let near = 2_000_000_000;
        let diff = tod.0.abs_diff(ht.0);
        if diff <= near {
            Some(d)
        } else if DAY_NS - diff.min(DAY_NS) <= near {
            // Across midnight.
            if tod.0 < ht.0 {
                d.succ_opt()
            } else {
                d.pred_opt()
            }
        } else {
            None
        }
    }

    /// Applies the week-rollover floor to a receiver date. Returns the date and whether it
    /// was corrected.
    pub(crate) fn correct_rollover(&self, d: NaiveDate) -> (NaiveDate, bool) {
        if d < self.opts.rollover_floor {
            match d.checked_add_days(Days::new(WEEK_ROLLOVER_DAYS)) {
                Some(c) => (c, true),
                None => (d, false),
            }
        } else {
            (d, false)
        }
    }

    /// Where a time of day falls, given the sentence's own (already corrected) date, if any.
    /// Does not change the clock.
    pub(crate) fn place(&self, tod: Tod, own_date: Option<NaiveDate>) -> Stamp {
        if let Some(d) = own_date {
            return Stamp {
                date: d,
                tod,
                source: DateSource::Receiver,
            };
        }
        if let Some((d, ht)) = self.hint {
            let date = if tod.0 + DAY_NS / 2 < ht.0 {
                d.succ_opt().unwrap_or(d)
            } else if tod.0 > ht.0 + DAY_NS / 2 {
                d.pred_opt().unwrap_or(d)
            } else {
                d
            };
            return Stamp {
                date,
                tod,
                source: DateSource::Receiver,
            };
        }
        self.place_inferred(tod)
    }

    /// Where a time of day falls from the clock's own date alone (no sentence date, no ZDA):
    /// what a receiver date is compared with to move held epochs.
    pub(crate) fn place_inferred(&self, tod: Tod) -> Stamp {
        let mut date = self.date;
        if let Some(last) = self.last {
            date = last.date;
            if tod.0 + DAY_NS / 2 < last.tod.0 {
                date = date.succ_opt().unwrap_or(date);
            }
        }
        Stamp {
            date,
            tod,
            source: self.source,
        }
    }

    /// The last committed stamp.
    pub(crate) fn last(&self) -> Option<Stamp> {
        self.last
    }

    /// Whether `s` is earlier than the last committed stamp. Two receiver dates compare in
    /// full; otherwise (a header date may be wrong) by time of day with the midnight rule.
    pub(crate) fn is_backwards(&self, s: &Stamp) -> bool {
        match self.last {
            Some(l) if l.source == DateSource::Receiver && s.source == DateSource::Receiver => {
                (s.date, s.tod) < (l.date, l.tod)
            }
            Some(l) => s.tod < l.tod && s.tod.0 + DAY_NS / 2 >= l.tod.0,
            None => false,
        }
    }

    /// Forgets the last time (a time-base reset): the next stamp starts a new timeline.
    pub(crate) fn reset(&mut self) {
        self.last = None;
        self.hint = None;
    }

    /// Makes `s` the clock's latest time.
    pub(crate) fn commit(&mut self, s: Stamp) {
        self.date = s.date;
        self.source = self.source.max(s.source);
        self.last = Some(s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tod(h: u64, m: u64, s: u64) -> Tod {
        Tod(((h * 60 + m) * 60 + s) * 1_000_000_000)
    }

    fn d(y: i32, m: u32, day: u32) -> NaiveDate {
        NaiveDate::from_ymd_opt(y, m, day).unwrap()
    }

    #[test]
    fn midnight_rollover_and_backwards() {
        let mut c = Clock::new(TimeOptions {
            date: Some(d(2020, 1, 31)),
            ..Default::default()
        });
        let a = c.place(tod(23, 59, 59), None);
        c.commit(a);
        let b = c.place(tod(0, 0, 0), None);
        assert_eq!(b.date, d(2020, 2, 1));
        assert!((b.t_s() - a.t_s() - 1.0).abs() < 1e-9);
        c.commit(b);
        let back = c.place(tod(0, 0, 0), None);
        assert!(!c.is_backwards(&back));
        c.commit(c.place(tod(12, 0, 1), None));
        let back = c.place(tod(12, 0, 0), None);
        assert!(c.is_backwards(&back));
    }

    #[test]
    fn leap_second_is_monotonic() {
        let day = d(2016, 12, 31);
        let s = |t: Tod| Stamp {
            date: day,
            tod: t,
            source: DateSource::Receiver,
        };
        let t59 = s(tod(23, 59, 59)).t_s();
        let t60 = s(Tod(DAY_NS)).t_s();
        let t00 = Stamp {
            date: d(2017, 1, 1),
            tod: Tod(0),
            source: DateSource::Receiver,
        }
        .t_s();
        assert!(t59 < t60 && t60 < t00);
        let u = s(Tod(DAY_NS + 500_000_000)).utc().unwrap();
        assert_eq!(
            u.to_rfc3339_opts(chrono::SecondsFormat::Millis, true),
            "2016-12-31T23:59:60.500Z"
        );
    }

    #[test]
    fn tod_ahead_follows_the_midnight_rule() {
        assert_eq!(tod_ahead_s(tod(12, 0, 0), tod(12, 0, 2)), 2.0);
        assert_eq!(tod_ahead_s(tod(12, 0, 1), tod(12, 0, 0)), -1.0);
        assert_eq!(tod_ahead_s(tod(23, 59, 59), tod(0, 0, 0)), 1.0);
        assert_eq!(tod_ahead_s(tod(12, 0, 0), tod(21, 0, 0)), 9.0 * 3600.0);
        // 20:00 → 07:00 is 11 h later (the next day), as the clock places it.
        assert_eq!(tod_ahead_s(tod(20, 0, 0), tod(7, 0, 0)), 11.0 * 3600.0);
        // Backwards exactly when the clock says so.
        let mut c = Clock::new(TimeOptions::default());
        for (a, b) in [
            (tod(12, 0, 0), tod(0, 0, 0)),
            (tod(12, 0, 0), tod(0, 0, 1)),
            (tod(12, 0, 1), tod(12, 0, 0)),
            (tod(0, 0, 5), tod(23, 59, 0)),
        ] {
            c.reset();
            c.commit(c.place(a, None));
            let back = c.is_backwards(&c.place(b, None));
            assert_eq!(back, tod_ahead_s(a, b) < 0.0, "{a:?} {b:?}");
        }
    }

    #[test]
    fn week_rollover() {
        let c = Clock::new(TimeOptions::default());
        let (fixed, corrected) = c.correct_rollover(d(1999, 8, 22));
        assert!(corrected);
        assert_eq!(fixed, d(2019, 4, 7));
        assert_eq!(c.correct_rollover(d(2005, 6, 19)), (d(2005, 6, 19), false));
    }
}
