//! Error-free accumulation of the cell's running sums (Lees-Edwards offset, nominal strain).
//!
//! Each running sum is a pair `hi + lo` updated with Knuth's TwoSum, so the rounding error of
//! every addition is kept in `lo` instead of being lost: after 10^7 steps the sum is as accurate
//! as a single rounding, not as 10^7 of them. The offset is also kept reduced modulo `Lx` in `hi`
//! (the number of whole `Lx` removed is counted in `wraps`), so its precision does not degrade as
//! the unreduced offset `gamma * H` grows with strain.

use serde::{Deserialize, Serialize};

/// Knuth's TwoSum: `a + b = s + e` exactly, with `s = fl(a + b)`.
#[inline]
pub(crate) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bp = s - a;
    let e = (a - (s - bp)) + (b - bp);
    (s, e)
}

/// A compensated running sum `hi + lo` (`|lo| <= ulp(hi)/2` after each update).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct Compensated {
    pub(crate) hi: f64,
    pub(crate) lo: f64,
}

impl Compensated {
    /// A sum holding the single value `x`.
    pub(crate) fn new(x: f64) -> Self {
        Self { hi: x, lo: 0.0 }
    }

    /// The value of the sum, `hi + lo` rounded once.
    #[inline]
    pub(crate) fn value(&self) -> f64 {
        self.hi + self.lo
    }

    /// `self += x` without losing the rounding error.
    #[inline]
    pub(crate) fn add(&mut self, x: f64) {
        let (s, e) = two_sum(self.hi, x);
        let (hi, lo) = two_sum(s, self.lo + e);
        self.hi = hi;
        self.lo = lo;
    }
}

/// A compensated value kept reduced into `[0, period)`, with the count of whole periods removed.
///
/// The unreduced value is `wraps * period + hi + lo`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct Periodic {
    pub(crate) hi: f64,
    pub(crate) lo: f64,
    pub(crate) wraps: i64,
}

impl Periodic {
    /// The value `x` reduced modulo `period` (`period > 0`, finite `x`).
    pub(crate) fn new(x: f64, period: f64) -> Self {
        let mut p = Self {
            hi: x,
            lo: 0.0,
            wraps: 0,
        };
        p.reduce(period);
        p
    }

    /// The reduced value `hi + lo`, in `[0, period)` to within one rounding.
    #[inline]
    pub(crate) fn value(&self) -> f64 {
        self.hi + self.lo
    }

    /// `self += x` (mod `period`) without losing the rounding error.
    pub(crate) fn add(&mut self, x: f64, period: f64) {
        let (s, e) = two_sum(self.hi, x);
        let (hi, lo) = two_sum(s, self.lo + e);
        self.hi = hi;
        self.lo = lo;
        self.reduce(period);
    }

    /// Unreduced difference `self - earlier` (both reduced with the same `period`).
    pub(crate) fn difference(&self, earlier: &Periodic, period: f64) -> f64 {
        // Whole periods first (an exact small integer times period), then the small parts.
        let dw = (self.wraps - earlier.wraps) as f64 * period;
        dw + ((self.hi - earlier.hi) + (self.lo - earlier.lo))
    }

    /// Brings `hi` into `[0, period)`, moving whole periods into `wraps` and every rounding error
    /// into `lo`.
    fn reduce(&mut self, period: f64) {
        if !(self.hi >= 0.0 && self.hi < period) {
            // Bulk reduction: `%` (fmod) is exact; the removed part is a whole number of periods.
            let r = self.hi % period;
            let k = ((self.hi - r) / period).round();
            self.wraps += k as i64;
            self.hi = r;
            if self.hi < 0.0 {
                let (s, e) = two_sum(self.hi, period);
                self.hi = s;
                self.lo += e;
                self.wraps -= 1;
            }
            if self.hi >= period {
                // Only reachable when hi was a tiny negative number: period - period is exact.
                self.hi -= period;
                self.wraps += 1;
            }
        }
        // Keep the represented value inside [0, period) (the cut is below one ulp of hi).
        if self.hi + self.lo < 0.0 {
            self.lo = -self.hi;
        }
        let (hi, lo) = two_sum(self.hi, self.lo);
        if hi < period {
            self.hi = hi;
            self.lo = lo;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_sum_is_exact_on_a_known_cancellation() {
        // 1 + 2^-60 is not representable: the lost part must come back as the error term.
        let (s, e) = two_sum(1.0, 2f64.powi(-60));
        assert_eq!(s, 1.0);
        assert_eq!(e, 2f64.powi(-60));
    }

    #[test]
    fn periodic_reduces_large_and_negative_values() {
        let p = Periodic::new(-25.5, 8.0);
        assert_eq!(p.value(), 6.5);
        assert_eq!(p.wraps, -4);
        let q = Periodic::new(1.0e6 + 0.25, 8.0);
        assert_eq!(q.value(), 0.25);
        assert_eq!(q.wraps, 125_000);
        assert_eq!(q.difference(&p, 8.0), 1.0e6 + 0.25 + 25.5);
        let t = Periodic::new(-1e-300, 3.0);
        assert!(t.value() >= 0.0 && t.value() < 3.0);
    }
}
