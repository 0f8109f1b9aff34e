//! Least-squares straight lines `gamma = slope * t + intercept`, one at a time or as the best
//! two-line split of a series in O(n) with prefix sums.

use serde::{Deserialize, Serialize};

/// A straight line fitted by least squares to the rows `t_start ..= t_end` of a series:
/// `gamma(t) = slope * t + intercept` (slope in 1/t_St, intercept dimensionless, t in t_St).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitLine {
    /// Slope d gamma / dt, 1/t_St.
    pub slope: f64,
    /// Strain of the line at t = 0.
    pub intercept: f64,
    /// Time of the first row fitted, t_St.
    pub t_start: f64,
    /// Time of the last row fitted, t_St.
    pub t_end: f64,
    /// Number of rows fitted.
    pub points: usize,
    /// Root-mean-square residual `sqrt(sum (gamma_i - line(t_i))^2 / points)`.
    pub rms: f64,
}

impl FitLine {
    /// The line's strain at time `t`: `slope * t + intercept`.
    pub fn at(&self, t: f64) -> f64 {
        self.slope * t + self.intercept
    }

    /// Sum of squared residuals, `points * rms^2`.
    pub fn sse(&self) -> f64 {
        self.points as f64 * self.rms * self.rms
    }

    /// The time where two lines meet, `(b2 - b1) / (s1 - s2)`; `None` when they are parallel
    /// (or the result is not finite).
    pub fn intersection(&self, other: &FitLine) -> Option<f64> {
        let ds = self.slope - other.slope;
        let t = (other.intercept - self.intercept) / ds;
        (ds != 0.0 && t.is_finite()).then_some(t)
    }
}

/// Fit one line to `(t[i], g[i])` by ordinary least squares, two-pass (means first) for
/// accuracy: `slope = sum (t-tm)(g-gm) / sum (t-tm)^2`, `intercept = gm - slope tm`.
/// `None` unless the slices have the same length, at least two rows and two distinct times.
pub fn fit_line(t: &[f64], g: &[f64]) -> Option<FitLine> {
    let n = t.len();
    if n < 2 || g.len() != n {
        return None;
    }
    let nf = n as f64;
    let tm = t[..n].iter().sum::<f64>() / nf;
    let gm = g[..n].iter().sum::<f64>() / nf;
    let (mut stt, mut stg) = (0.0, 0.0);
    for i in 0..n {
        let (u, v) = (t[i] - tm, g[i] - gm);
        stt += u * u;
        stg += u * v;
    }
    if stt.is_nan() || stt <= 0.0 {
        return None;
    }
    let slope = stg / stt;
    let intercept = gm - slope * tm;
    let mut sse = 0.0;
    for i in 0..n {
        let r = g[i] - (slope * (t[i] - tm) + gm);
        sse += r * r;
    }
    let line = FitLine {
        slope,
        intercept,
        t_start: t[0],
        t_end: t[n - 1],
        points: n,
        rms: (sse / nf).sqrt(),
    };
    [line.slope, line.intercept, line.rms]
        .iter()
        .all(|x| x.is_finite())
        .then_some(line)
}

/// The best split of a series into two least-squares lines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoLineFit {
    /// Index (into the slices given) of the first row of the second line.
    pub split: usize,
    /// Line fitted to rows `..split`.
    pub first: FitLine,
    /// Line fitted to rows `split..`.
    pub second: FitLine,
    /// Total sum of squared residuals of the two lines.
    pub sse: f64,
}

/// Prefix sums `[Su, Sv, Suu, Suv, Svv]` of the centred data `u = t - mean t`,
/// `v = gamma - mean gamma` (centred so the sums do not cancel catastrophically), one array per
/// row boundary, for O(1) least-squares residuals of any row range.
struct Prefix(Vec<[f64; 5]>);

impl Prefix {
    fn new(t: &[f64], g: &[f64]) -> Prefix {
        let nf = t.len() as f64;
        let tm = t.iter().sum::<f64>() / nf;
        let gm = g.iter().sum::<f64>() / nf;
        let mut p = Vec::with_capacity(t.len() + 1);
        let mut acc = [0.0f64; 5];
        p.push(acc);
        for (&ti, &gi) in t.iter().zip(g) {
            let (u, v) = (ti - tm, gi - gm);
            acc[0] += u;
            acc[1] += v;
            acc[2] += u * u;
            acc[3] += u * v;
            acc[4] += v * v;
            p.push(acc);
        }
        Prefix(p)
    }

    /// Residual sum of squares of the least-squares line through rows `lo..hi`:
    /// `SSE = Cvv - Cuv^2 / Cuu` with `Cxy = Sxy - Sx Sy / m` (clamped at 0 against rounding).
    #[inline]
    fn sse(&self, lo: usize, hi: usize) -> f64 {
        let (a, b) = (&self.0[lo], &self.0[hi]);
        let inv_m = 1.0 / (hi - lo) as f64;
        let su = b[0] - a[0];
        let sv = b[1] - a[1];
        let cuu = (b[2] - a[2]) - su * su * inv_m;
        let cuv = (b[3] - a[3]) - su * sv * inv_m;
        let cvv = (b[4] - a[4]) - sv * sv * inv_m;
        let sse = if cuu > 0.0 {
            cvv - cuv * cuv / cuu
        } else {
            cvv
        };
        sse.max(0.0)
    }
}

/// The split `k` (each side at least `min_points` rows, `min_points >= 2`) minimising
/// `SSE(..k) + SSE(k..)` over ALL candidates, in O(n) with prefix sums; ties go to the smallest
/// `k`. The two lines are then refitted directly (two-pass) for accurate coefficients.
/// `None` when fewer than `2 * min_points` rows are given.
pub fn best_two_lines(t: &[f64], g: &[f64], min_points: usize) -> Option<TwoLineFit> {
    let n = t.len();
    let m = min_points.max(2);
    if g.len() != n || n < 2 * m {
        return None;
    }
    let (t, g) = (&t[..n], &g[..n]);
    let p = Prefix::new(t, g);
    let mut best = (usize::MAX, f64::INFINITY);
    for k in m..=n - m {
        let s = p.sse(0, k) + p.sse(k, n);
        if s < best.1 {
            best = (k, s);
        }
    }
    let k = if best.0 == usize::MAX { m } else { best.0 };
    let first = fit_line(&t[..k], &g[..k])?;
    let second = fit_line(&t[k..], &g[k..])?;
    Some(TwoLineFit {
        split: k,
        first,
        second,
        sse: first.sse() + second.sse(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic pseudo-noise in [-0.5, 0.5).
    fn wiggle(i: usize) -> f64 {
        let x = (i as u64)
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((x >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    }

    #[test]
    fn prefix_sums_choose_the_same_split_as_brute_force() {
        // Brute force: fit both lines directly for every candidate split.
        for case in 0..4 {
            let n = 60 + 7 * case;
            let t: Vec<f64> = (0..n).map(|i| 3.0 + 0.37 * i as f64).collect();
            let g: Vec<f64> = t
                .iter()
                .enumerate()
                .map(|(i, &x)| {
                    let kink = 8.0 + 2.0 * case as f64;
                    0.01 * x + 0.2 * (x - kink).max(0.0) + 0.05 * wiggle(i + 100 * case)
                })
                .collect();
            let fast = best_two_lines(&t, &g, 4).unwrap();
            let mut best = (0, f64::INFINITY);
            for k in 4..=n - 4 {
                let s = fit_line(&t[..k], &g[..k]).unwrap().sse()
                    + fit_line(&t[k..], &g[k..]).unwrap().sse();
                if s < best.1 {
                    best = (k, s);
                }
            }
            assert_eq!(fast.split, best.0, "case {case}");
            assert!((fast.sse - best.1).abs() <= 1e-12 * best.1.max(1e-300));
        }
    }

    #[test]
    fn exact_line_is_recovered_with_zero_residual() {
        let t: Vec<f64> = (0..50).map(|i| 1.0 + 0.5 * i as f64).collect();
        let g: Vec<f64> = t.iter().map(|x| 0.3 - 0.02 * x).collect();
        let l = fit_line(&t, &g).unwrap();
        assert!((l.slope + 0.02).abs() < 1e-14);
        assert!((l.intercept - 0.3).abs() < 1e-13);
        assert!(l.rms < 1e-14);
        assert_eq!(l.points, 50);
        assert_eq!((l.t_start, l.t_end), (1.0, 25.5));
    }

    #[test]
    fn intersection_of_two_known_lines() {
        let a = FitLine {
            slope: 0.01,
            intercept: 0.1,
            t_start: 0.0,
            t_end: 1.0,
            points: 2,
            rms: 0.0,
        };
        let b = FitLine {
            slope: 0.11,
            intercept: -0.9,
            ..a
        };
        // 0.1 + 0.01 t = -0.9 + 0.11 t  =>  t = 10.
        assert!((a.intersection(&b).unwrap() - 10.0).abs() < 1e-12);
        assert_eq!(a.intersection(&a), None);
    }

    #[test]
    fn too_few_rows_give_no_split() {
        let t = [1.0, 2.0, 3.0];
        let g = [0.0, 1.0, 3.0];
        assert!(best_two_lines(&t, &g, 2).is_none());
        assert!(fit_line(&t[..1], &g[..1]).is_none());
        assert!(fit_line(&[2.0, 2.0], &[0.0, 1.0]).is_none());
        assert!(fit_line(&t, &g[..2]).is_none());
    }
}
