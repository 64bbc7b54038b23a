//! The bounded reorder window's storage: a fixed-capacity ring, and the order records are
//! fused in.
//!
//! Records are fused in the order of their [`Key`]: time, then the stream's rank (so that
//! samples of different streams stamped with the same time are fused in one order whatever
//! order they arrived in), then arrival. No allocation: every ring is an array.

use crate::sample::Record;
use core::cmp::Ordering;

/// Where a record stands in the fusion order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Key {
    /// Time, s.
    pub t_s: f64,
    /// The stream's rank among records of the same time ([`rank`]).
    pub rank: u8,
    /// Arrival number: records of one stream with the same time keep their order.
    pub seq: u64,
}

impl Key {
    /// Before every record.
    pub(crate) const FIRST: Key = Key {
        t_s: f64::NEG_INFINITY,
        rank: 0,
        seq: 0,
    };
}

impl Eq for Key {}

// Inlined: a key is compared a few times per record (against the last one fused, the
// oldest one held, the oldest checkpoint), and a call costs more than the comparison.
impl PartialOrd for Key {
    #[inline]
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
    #[inline]
    fn lt(&self, other: &Self) -> bool {
        self.cmp(other).is_lt()
    }
    #[inline]
    fn le(&self, other: &Self) -> bool {
        self.cmp(other).is_le()
    }
    #[inline]
    fn gt(&self, other: &Self) -> bool {
        self.cmp(other).is_gt()
    }
    #[inline]
    fn ge(&self, other: &Self) -> bool {
        self.cmp(other).is_ge()
    }
}

impl Ord for Key {
    #[inline]
    fn cmp(&self, other: &Self) -> Ordering {
        self.t_s
            .total_cmp(&other.t_s)
            .then(self.rank.cmp(&other.rank))
            .then(self.seq.cmp(&other.seq))
    }
}

/// The rank of a record's stream among records of the same time: the motion sensors first
/// (speed, gyroscope, accelerometer), then the magnetometer, which is levelled with the
/// accelerometer sample of its own time and corrected with the speed and turn rate of it,
/// then heading sentences, then fixes; truth last. The readers emit a CSV row in this order,
/// so that well-ordered input is never fused twice.
// Its callers outside tests are the std-only smoothing and replay code.
#[cfg_attr(not(feature = "std"), allow(dead_code))]
pub(crate) fn rank(r: &Record) -> u8 {
    match r {
        Record::Spd { .. } => 0,
        Record::Gyr { .. } => 1,
        Record::Acc { .. } => 2,
        Record::Mag { .. } => 3,
        Record::Heading { .. } => 4,
        Record::Fix(_) => 5,
        Record::Truth(_) => 6,
    }
}

/// A record's time and [`rank`] in one look at its kind; `None` for ground truth, which is
/// never fused.
#[inline]
pub(crate) fn time_and_rank(r: &Record) -> Option<(f64, u8)> {
    Some(match r {
        Record::Spd { t_s, .. } => (*t_s, 0),
        Record::Gyr { t_s, .. } => (*t_s, 1),
        Record::Acc { t_s, .. } => (*t_s, 2),
        Record::Mag { t_s, .. } => (*t_s, 3),
        Record::Heading { t_s, .. } => (*t_s, 4),
        Record::Fix(f) => (f.t_s, 5),
        Record::Truth(_) => return None,
    })
}

/// The slots of a ring: inline without `std` (a [`DeadReckoner`](super::DeadReckoner) is then
/// one fixed block of memory, for a `static`), on the heap with it (allocated once, so that
/// the structure is small to move).
#[cfg(not(feature = "std"))]
type Slots<T, const CAP: usize> = [Option<T>; CAP];
#[cfg(feature = "std")]
type Slots<T, const CAP: usize> = std::boxed::Box<[Option<T>]>;

#[cfg(not(feature = "std"))]
fn slots<T, const CAP: usize>() -> Slots<T, CAP> {
    [const { None }; CAP]
}
#[cfg(feature = "std")]
fn slots<T, const CAP: usize>() -> Slots<T, CAP> {
    (0..CAP).map(|_| None).collect()
}

/// A fixed-capacity double-ended ring.
#[derive(Debug, Clone)]
pub(crate) struct Ring<T, const CAP: usize> {
    slots: Slots<T, CAP>,
    head: usize,
    len: usize,
}

impl<T, const CAP: usize> Default for Ring<T, CAP> {
    fn default() -> Self {
        Self {
            slots: slots::<T, CAP>(),
            head: 0,
            len: 0,
        }
    }
}

impl<T, const CAP: usize> Ring<T, CAP> {
    /// Whether nothing is held.
    #[inline]
    pub(crate) fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether no more fits.
    #[inline]
    pub(crate) fn is_full(&self) -> bool {
        self.len == CAP
    }

    /// The slot of the `i`-th item, for `i <= CAP` (`head < CAP`): one compare instead of a
    /// division, which matters at a few calls per record.
    #[inline]
    fn slot(&self, i: usize) -> usize {
        let s = self.head + i;
        if s >= CAP { s - CAP } else { s }
    }

    /// The `i`-th item from the front.
    #[inline]
    pub(crate) fn get(&self, i: usize) -> Option<&T> {
        if i < self.len {
            self.slots[self.slot(i)].as_ref()
        } else {
            None
        }
    }

    /// The front item.
    #[inline]
    pub(crate) fn first(&self) -> Option<&T> {
        if self.len > 0 {
            self.slots[self.head].as_ref()
        } else {
            None
        }
    }

    /// The last item.
    #[inline]
    pub(crate) fn last(&self) -> Option<&T> {
        self.len.checked_sub(1).and_then(|i| self.get(i))
    }

    /// Appends at the back; when full, the front item is dropped and returned.
    #[inline]
    pub(crate) fn push_back(&mut self, v: T) -> Option<T> {
        if CAP == 0 {
            return Some(v);
        }
        let dropped = if self.is_full() {
            self.pop_front()
        } else {
            None
        };
        let s = self.slot(self.len);
        self.slots[s] = Some(v);
        self.len += 1;
        dropped
    }

    /// Takes the front item.
    #[inline]
    pub(crate) fn pop_front(&mut self) -> Option<T> {
        if self.len == 0 {
            return None;
        }
        let v = self.slots[self.head].take();
        self.advance_head();
        v
    }

    /// Drops the front item, if any (as [`Ring::pop_front`], without moving it out).
    #[inline]
    pub(crate) fn drop_front(&mut self) {
        if self.len > 0 {
            self.slots[self.head] = None;
            self.advance_head();
        }
    }

    /// Drops the `n` front items (all of them when fewer are held).
    pub(crate) fn drop_front_n(&mut self, n: usize) {
        for _ in 0..n.min(self.len) {
            self.slots[self.head] = None;
            self.advance_head();
        }
    }

    #[inline]
    fn advance_head(&mut self) {
        self.head = if self.head + 1 >= CAP {
            0
        } else {
            self.head + 1
        };
        self.len -= 1;
    }

    /// Inserts at position `i` (0 = front), moving the later items back by one. When full,
    /// the front item is dropped first and returned (then `i` counts from the new front).
    pub(crate) fn insert(&mut self, i: usize, v: T) -> Option<T> {
        let mut i = i.min(self.len);
        let dropped = if self.is_full() && CAP > 0 {
            i = i.saturating_sub(1);
            self.pop_front()
        } else {
            None
        };
        if CAP == 0 {
            return Some(v);
        }
        let mut k = self.len;
        while k > i {
            let (to, from) = (self.slot(k), self.slot(k - 1));
            self.slots[to] = self.slots[from].take();
            k -= 1;
        }
        let s = self.slot(i);
        self.slots[s] = Some(v);
        self.len += 1;
        dropped
    }

    /// Keeps the first `len` items and drops the rest.
    pub(crate) fn truncate(&mut self, len: usize) {
        while self.len > len {
            let s = self.slot(self.len - 1);
            self.slots[s] = None;
            self.len -= 1;
        }
    }

    /// The number of leading items for which `pred` holds (the items must be partitioned:
    /// `pred` true, then false).
    pub(crate) fn partition_point(&self, mut pred: impl FnMut(&T) -> bool) -> usize {
        let (mut lo, mut hi) = (0usize, self.len);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            match self.get(mid) {
                Some(v) if pred(v) => lo = mid + 1,
                _ => hi = mid,
            }
        }
        lo
    }

    /// The items, front to back.
    pub(crate) fn iter(&self) -> impl Iterator<Item = &T> {
        (0..self.len).filter_map(move |i| self.get(i))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_keeps_order_through_wraps_inserts_and_truncation() {
        let mut r: Ring<u32, 4> = Ring::default();
        assert!(r.is_empty());
        for v in [1, 2, 3, 4] {
            assert_eq!(r.push_back(v), None);
        }
        assert_eq!(r.push_back(5), Some(1));
        assert_eq!(r.iter().copied().collect::<Vec<_>>(), [2, 3, 4, 5]);
        assert_eq!(r.pop_front(), Some(2));
        assert_eq!(r.insert(1, 9), None);
        assert_eq!(r.iter().copied().collect::<Vec<_>>(), [3, 9, 4, 5]);
        // Full: the front goes, the insert position counts from the new front.
        assert_eq!(r.insert(2, 7), Some(3));
        assert_eq!(r.iter().copied().collect::<Vec<_>>(), [9, 7, 4, 5]);
        assert_eq!(r.partition_point(|v| *v != 4), 2);
        r.truncate(1);
        assert_eq!(r.iter().copied().collect::<Vec<_>>(), [9]);
        assert_eq!(r.last(), Some(&9));
        assert_eq!(r.get(1), None);
    }

    #[test]
    fn time_and_rank_agree_with_t_s_and_rank() {
        use crate::gnss::GnssFix;
        use crate::sample::Truth;
        let records = [
            Record::Spd { t_s: 1.0, mps: 2.0 },
            Record::Gyr {
                t_s: 2.0,
                rad_s: [0.0; 3],
            },
            Record::Acc {
                t_s: 3.0,
                mps2: [0.0; 3],
            },
            Record::Mag {
                t_s: 4.0,
                ut: [0.0; 3],
            },
            Record::Heading {
                t_s: 5.0,
                heading_deg: 1.0,
                is_true: true,
            },
            Record::Fix(GnssFix::new(6.0, 48.0, 11.0)),
        ];
        for r in &records {
            assert_eq!(time_and_rank(r), Some((r.t_s(), rank(r))), "{r:?}");
        }
        let truth = Record::Truth(Truth {
            t_s: 7.0,
            lat_deg: 48.0,
            lon_deg: 11.0,
            heading_deg: None,
            speed_mps: None,
        });
        assert_eq!(time_and_rank(&truth), None);
    }

    #[test]
    fn ring_drops_from_the_front_without_moving_out() {
        let mut r: Ring<u32, 4> = Ring::default();
        for v in [1, 2, 3, 4, 5, 6] {
            r.push_back(v);
        }
        assert_eq!(r.first(), Some(&3));
        r.drop_front();
        assert_eq!(r.first(), Some(&4));
        r.drop_front_n(2);
        assert_eq!(r.iter().copied().collect::<Vec<_>>(), [6]);
        r.drop_front_n(5);
        assert!(r.is_empty() && r.first().is_none());
        r.drop_front();
        assert!(r.is_empty());
        for v in [7, 8, 9] {
            r.push_back(v);
        }
        assert_eq!(r.iter().copied().collect::<Vec<_>>(), [7, 8, 9]);
    }

    #[test]
    fn keys_order_by_time_then_rank_then_arrival() {
        let k = |t_s, rank, seq| Key { t_s, rank, seq };
        assert!(k(1.0, 5, 0) < k(2.0, 0, 0));
        assert!(k(1.0, 1, 9) < k(1.0, 2, 0));
        assert!(k(1.0, 2, 3) < k(1.0, 2, 4));
        assert!(Key::FIRST < k(-1e300, 0, 0));
    }
}
