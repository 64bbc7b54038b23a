//! One epoch in progress: its values so far and how a sentence merges into them (the
//! source priorities, the conflict checks).

use super::EpochAssembler;
use super::cycle::{CYCLE_KINDS, CycleKey};
use crate::gnss::FixKind;
use crate::log::sentence::Sentence;
use crate::log::stats::RejectReason;
use crate::log::time::Stamp;
use chrono::NaiveDate;

/// Source priority, lower wins.
pub(super) const P_GGA: u8 = 0;
pub(super) const P_GNS: u8 = 1;
pub(super) const P_RMC: u8 = 2;
pub(super) const P_GLL: u8 = 3;
pub(super) const P_NONE: u8 = u8::MAX;

#[derive(Debug, Clone)]
pub(super) struct Partial {
    pub(super) stamp: Option<Stamp>,
    /// The clock's last stamp before this epoch began (to check a late date).
    pub(super) before: Option<Stamp>,
    pub(super) own_date: Option<NaiveDate>,
    pub(super) t_log: Option<f64>,
    pub(super) pos: Option<(f64, f64)>,
    pub(super) pos_p: u8,
    pub(super) alt_m: Option<f64>,
    /// The geoid separation of the sentence `alt_m` came from.
    pub(super) geoid_sep_m: Option<f64>,
    pub(super) kind: Option<FixKind>,
    pub(super) kind_p: u8,
    pub(super) dr: bool,
    pub(super) sats: Option<u8>,
    pub(super) hdop: Option<f64>,
    pub(super) hdop_from_gsa: bool,
    pub(super) speed_mps: Option<f64>,
    pub(super) speed_from_rmc: bool,
    pub(super) course_deg: Option<f64>,
    pub(super) course_from_rmc: bool,
    pub(super) sigma_gst: Option<f64>,
    pub(super) mag_var_deg: Option<f64>,
    pub(super) has_vtg: bool,
    /// Sentences of each cycle kind merged so far ([`CycleKey::kind`]).
    pub(super) counts: [u8; CYCLE_KINDS],
    /// The last sentence merged, and whether it carried this epoch's time of day.
    pub(super) last_key: Option<CycleKey>,
    pub(super) last_timed: bool,
}

impl Default for Partial {
    fn default() -> Self {
        Self {
            stamp: None,
            before: None,
            own_date: None,
            t_log: None,
            pos: None,
            pos_p: P_NONE,
            alt_m: None,
            geoid_sep_m: None,
            kind: None,
            kind_p: P_NONE,
            dr: false,
            sats: None,
            hdop: None,
            hdop_from_gsa: false,
            speed_mps: None,
            speed_from_rmc: false,
            course_deg: None,
            course_from_rmc: false,
            sigma_gst: None,
            mag_var_deg: None,
            has_vtg: false,
            counts: [0; CYCLE_KINDS],
            last_key: None,
            last_timed: false,
        }
    }
}

impl Partial {
    /// Counts a merged sentence of `kind`: its place in the cycle.
    pub(super) fn note(&mut self, kind: u8, timed: bool) -> CycleKey {
        let n = &mut self.counts[usize::from(kind)];
        *n = n.saturating_add(1);
        let k = CycleKey { kind, nth: *n };
        self.last_key = Some(k);
        self.last_timed = timed;
        k
    }

    /// Whether `o` would make the same fix.
    pub(super) fn same_values(&self, o: &Partial) -> bool {
        self.pos == o.pos
            && self.alt_m == o.alt_m
            && self.geoid_sep_m == o.geoid_sep_m
            && self.kind == o.kind
            && self.dr == o.dr
            && self.sats == o.sats
            && self.hdop == o.hdop
            && self.speed_mps == o.speed_mps
            && self.course_deg == o.course_deg
            && self.sigma_gst == o.sigma_gst
            && self.mag_var_deg == o.mag_var_deg
    }

    /// Whether a VTG now belongs to the next cycle: the epoch has one already, and the
    /// sentence before is not one of its own timed sentences (a plotter re-sending the
    /// epoch's RMC and VTG pair sends RMC, VTG, RMC, VTG: one epoch).
    pub(super) fn vtg_starts_next(&self) -> bool {
        self.has_vtg && !(self.last_timed && self.stamp.is_some())
    }
}

pub(super) fn distance_m(a: (f64, f64), b: (f64, f64)) -> f64 {
    let m_per_deg = 111_320.0;
    let dn = (a.0 - b.0) * m_per_deg;
    let de = (a.1 - b.1) * m_per_deg * (a.0.to_radians()).cos();
    (dn * dn + de * de).sqrt()
}

impl EpochAssembler {
    /// Whether `s` contradicts the epoch `p` (the checks [`Self::merge`] makes, without
    /// changing anything).
    pub(super) fn conflicts(&self, p: &Partial, s: &Sentence) -> bool {
        let pos = |q: Option<(f64, f64)>| matches!((p.pos, q), (Some(a), Some(b)) if distance_m(a, b) > self.opts.conflict_m);
        let speed = |v: Option<f64>| matches!((p.speed_mps, v), (Some(a), Some(b)) if (a - b).abs() > self.opts.conflict_mps);
        match s {
            Sentence::Gga(g) | Sentence::Gns(g) => pos(g.pos),
            Sentence::Gll(g) => pos(g.pos),
            Sentence::Rmc(r) => pos(r.pos) || (r.kind != FixKind::None && speed(r.speed_mps)),
            Sentence::Vtg(v) => !v.invalid && speed(v.speed_mps),
            _ => false,
        }
    }

    /// Merges the values of `s` into `p`, or explains the conflict (then `p` may be
    /// partly changed: callers check [`Self::conflicts`] first).
    pub(super) fn merge(&self, p: &mut Partial, s: &Sentence) -> Result<(), RejectReason> {
        let pos_kind = |p: &mut Partial,
                        pr: u8,
                        pos: Option<(f64, f64)>,
                        kind: FixKind|
         -> Result<(), RejectReason> {
            if let Some(q) = pos {
                if let Some(old) = p.pos {
                    if distance_m(old, q) > self.opts.conflict_m {
                        return Err(RejectReason::EpochConflict);
                    }
                }
                // RMC and GLL positions win over GNS and GGA, the last of equal rank wins:
                // gpsd's choice (receivers repeat one position, sometimes with fewer decimals
                // in RMC; a plotter re-sending several sources may not).
                let rank = if pr == P_RMC || pr == P_GLL { 0 } else { 1 };
                let old_rank = if p.pos_p == P_RMC || p.pos_p == P_GLL {
                    0
                } else {
                    1
                };
                if p.pos.is_none() || rank <= old_rank {
                    p.pos = Some(q);
                    p.pos_p = pr;
                }
            }
            if kind == FixKind::Dr {
                p.dr = true;
            }
            if pr < p.kind_p {
                p.kind = Some(kind);
                p.kind_p = pr;
            }
            Ok(())
        };
        let speed = |p: &mut Partial, v: Option<f64>, rmc: bool| -> Result<(), RejectReason> {
            if let Some(v) = v {
                if let Some(old) = p.speed_mps {
                    if (old - v).abs() > self.opts.conflict_mps {
                        return Err(RejectReason::EpochConflict);
                    }
                }
                p.speed_mps = Some(v);
                p.speed_from_rmc = rmc;
            }
            Ok(())
        };
        let hdop = |p: &mut Partial, h: Option<f64>, gsa: bool| {
            if let Some(h) = h {
                if p.hdop.is_none() || (!gsa && p.hdop_from_gsa) {
                    p.hdop = Some(h);
                    p.hdop_from_gsa = gsa;
                }
            }
        };
        match s {
            Sentence::Gga(g) | Sentence::Gns(g) => {
                // GGA's altitude and satellite count win; GNS's fill in what is missing.
                let (pr, wins) = match s {
                    Sentence::Gga(_) => (P_GGA, true),
                    _ => (P_GNS, false),
                };
                pos_kind(p, pr, g.pos, g.kind)?;
                if g.alt_m.is_some() && (wins || p.alt_m.is_none()) {
                    // The separation goes with the altitude it belongs to.
                    p.geoid_sep_m = g.geoid_sep_m;
                }
                fill(&mut p.alt_m, g.alt_m, wins);
                fill(&mut p.sats, g.sats, wins);
                hdop(p, g.hdop, false);
            }
            Sentence::Rmc(r) => {
                pos_kind(p, P_RMC, r.pos, r.kind)?;
                if r.kind != FixKind::None {
                    speed(p, r.speed_mps, true)?;
                    if let Some(c) = r.course_deg {
                        p.course_deg = Some(c);
                        p.course_from_rmc = true;
                    }
                }
                if r.mag_var_deg.is_some() {
                    p.mag_var_deg = r.mag_var_deg;
                }
            }
            Sentence::Gll(g) => pos_kind(p, P_GLL, g.pos, g.kind)?,
            Sentence::Vtg(v) => {
                p.has_vtg = true;
                if v.dr {
                    p.dr = true;
                }
                if !v.invalid {
                    speed(p, v.speed_mps, false)?;
                    if v.course_deg.is_some() {
                        p.course_deg = v.course_deg;
                    }
                }
            }
            Sentence::Gsa(g) => hdop(p, g.hdop, true),
            Sentence::Gst(g) => {
                if g.sigma_m.is_some() {
                    p.sigma_gst = g.sigma_m;
                }
            }
            Sentence::Zda(_) | Sentence::Heading(_) | Sentence::Other => {}
        }
        Ok(())
    }
}

/// Takes `new` into `old` where `old` has nothing, and where `new` has a value and `wins`.
fn fill<T>(old: &mut Option<T>, new: Option<T>, wins: bool) {
    if old.is_none() || (wins && new.is_some()) {
        *old = new;
    }
}
