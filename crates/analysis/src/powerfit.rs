//! The fit of `y = c + a x^p` by weighted least squares, with standard errors: the flow
//! curve's `mu = mu_c + a J^n` and `phi = phi_c - b J^m`.
//!
//! For a fixed exponent the model is linear in `(c, a)` and solved exactly; the exponent is the
//! one of least `chi^2`, found by a scan of `p` in `[P_MIN, P_MAX]` (uniform in `ln p`) and a
//! golden-section search around the best scan point. The standard errors of `(c, a, p)` are
//! the square roots of the diagonal of the covariance `(J^T W J)^-1` (`J` the Jacobian in
//! `c, a, p` at the optimum, `W` the weights), scaled by `chi^2 / dof` (the reduced chi-square,
//! as scipy's `curve_fit` does by default), so that they reflect the scatter of the points as
//! well as their stated errors.

use serde::{Deserialize, Serialize};

/// The smallest exponent scanned.
pub const P_MIN: f64 = 0.02;
/// The largest exponent scanned.
pub const P_MAX: f64 = 3.0;
/// The fewest points a fit takes.
pub const MIN_FIT_POINTS: usize = 4;
/// The fewest distinct `x` a fit takes.
pub const MIN_FIT_DISTINCT: usize = 3;
/// Scan intervals of the exponent.
const SCAN_STEPS: usize = 200;
/// Golden-section iterations after the scan (the bracket shrinks 0.618^80 ~ 2e-17 times).
const GOLDEN_ITERATIONS: usize = 80;

/// A fit of `y = c + a x^p`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PowerFit {
    /// The offset `c` (the `x -> 0` limit).
    pub c: f64,
    /// Its standard error.
    pub c_err: f64,
    /// The prefactor `a`.
    pub a: f64,
    /// Its standard error.
    pub a_err: f64,
    /// The exponent `p`.
    pub p: f64,
    /// Its standard error.
    pub p_err: f64,
    /// `chi^2 = sum w (y - c - a x^p)^2` at the optimum.
    pub chi2: f64,
    /// Degrees of freedom, points less 3.
    pub dof: usize,
    /// `chi^2 / dof`.
    pub chi2_red: f64,
    /// Points fitted.
    pub points: usize,
    /// Whether the points were weighted by `1 / err^2` (all had a positive error), or equally.
    pub weighted: bool,
    /// Whether the best exponent of the scan lay at an end of `[P_MIN, P_MAX]`.
    pub at_bound: bool,
}

impl PowerFit {
    /// The fitted curve at `x`: `c + a x^p`.
    pub fn at(&self, x: f64) -> f64 {
        self.c + self.a * x.powf(self.p)
    }
}

/// `(c, a, chi2)` of the weighted least squares of `y = c + a x^p` at a fixed `p`: the 2x2
/// normal equations `[S_w S_f; S_f S_ff] (c, a) = (S_y, S_fy)` with `f = x^p`; `None` when
/// they are singular.
fn linear_part(x: &[f64], y: &[f64], w: &[f64], p: f64) -> Option<(f64, f64, f64)> {
    let (mut sw, mut sf, mut sff, mut sy, mut sfy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for ((&xi, &yi), &wi) in x.iter().zip(y).zip(w) {
        let f = xi.powf(p);
        sw += wi;
        sf += wi * f;
        sff += wi * f * f;
        sy += wi * yi;
        sfy += wi * f * yi;
    }
    let det = sw * sff - sf * sf;
    // Singular (or NaN): the two basis functions 1 and x^p are not independent on the points.
    if det.is_nan() || det.abs() <= 1e-14 * (sw * sff).abs() {
        return None;
    }
    let c = (sy * sff - sf * sfy) / det;
    let a = (sw * sfy - sf * sy) / det;
    let chi2 = x
        .iter()
        .zip(y)
        .zip(w)
        .map(|((&xi, &yi), &wi)| wi * (yi - c - a * xi.powf(p)).powi(2))
        .sum();
    Some((c, a, chi2))
}

/// The inverse of a symmetric 3x3 matrix by cofactors; `None` when singular.
fn inverse3(m: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let cof = |i: usize, j: usize| {
        let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
        let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
        m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]
    };
    let det = m[0][0] * cof(0, 0) + m[0][1] * cof(0, 1) + m[0][2] * cof(0, 2);
    if !(det.is_finite() && det != 0.0) {
        return None;
    }
    let mut inv = [[0.0; 3]; 3];
    for (i, row) in inv.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = cof(j, i) / det;
        }
    }
    Some(inv)
}

/// The fit of `y = c + a x^p` to the points `(x, y, err)` with `x > 0` and finite `y` (others
/// are left out); the points are weighted by `1 / err^2` when every error is positive and
/// finite, equally otherwise. Errors (the reason, for a table) with fewer than
/// [`MIN_FIT_POINTS`] points at [`MIN_FIT_DISTINCT`] distinct `x`.
pub fn fit_power(points: &[(f64, f64, Option<f64>)]) -> Result<PowerFit, String> {
    let pts: Vec<(f64, f64, Option<f64>)> = points
        .iter()
        .copied()
        .filter(|&(x, y, _)| x > 0.0 && x.is_finite() && y.is_finite())
        .collect();
    let mut xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    if pts.len() < MIN_FIT_POINTS || xs.len() < MIN_FIT_DISTINCT {
        return Err(format!(
            "{} points at {} distinct J: the fit needs {MIN_FIT_POINTS} points at \
             {MIN_FIT_DISTINCT} distinct J",
            pts.len(),
            xs.len()
        ));
    }
    let x: Vec<f64> = pts.iter().map(|p| p.0).collect();
    let y: Vec<f64> = pts.iter().map(|p| p.1).collect();
    let weighted = pts
        .iter()
        .all(|p| p.2.is_some_and(|e| e > 0.0 && e.is_finite()));
    let w: Vec<f64> = if weighted {
        pts.iter()
            .map(|p| 1.0 / p.2.unwrap_or(1.0).powi(2))
            .collect()
    } else {
        vec![1.0; pts.len()]
    };
    let chi2 = |p: f64| linear_part(&x, &y, &w, p).map_or(f64::INFINITY, |r| r.2);
    let grid: Vec<f64> = (0..=SCAN_STEPS)
        .map(|i| P_MIN * (P_MAX / P_MIN).powf(i as f64 / SCAN_STEPS as f64))
        .collect();
    let values: Vec<f64> = grid.iter().map(|&p| chi2(p)).collect();
    let best = (0..grid.len())
        .min_by(|&i, &j| values[i].total_cmp(&values[j]))
        .unwrap_or(0);
    if !values[best].is_finite() {
        return Err("the least squares are singular at every exponent".into());
    }
    // Golden-section search in the scan cells either side of the best point.
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut lo, mut hi) = (
        grid[best.saturating_sub(1)],
        grid[(best + 1).min(SCAN_STEPS)],
    );
    let (mut c1, mut d1) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut fc, mut fd) = (chi2(c1), chi2(d1));
    for _ in 0..GOLDEN_ITERATIONS {
        if fc < fd {
            (hi, d1, fd) = (d1, c1, fc);
            c1 = hi - g * (hi - lo);
            fc = chi2(c1);
        } else {
            (lo, c1, fc) = (c1, d1, fd);
            d1 = lo + g * (hi - lo);
            fd = chi2(d1);
        }
    }
    let p = [(values[best], grid[best]), (fc, c1), (fd, d1)]
        .into_iter()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map_or(grid[best], |m| m.1);
    let (c, a, chi2_min) =
        linear_part(&x, &y, &w, p).ok_or("the least squares are singular at the optimum")?;
    // Covariance from the Jacobian rows (1, x^p, a x^p ln x) at the optimum.
    let mut jtj = [[0.0; 3]; 3];
    for (&xi, &wi) in x.iter().zip(&w) {
        let f = xi.powf(p);
        let row = [1.0, f, a * f * xi.ln()];
        for i in 0..3 {
            for j in 0..3 {
                jtj[i][j] += wi * row[i] * row[j];
            }
        }
    }
    let dof = x.len() - 3;
    let chi2_red = chi2_min / dof as f64;
    let cov = inverse3(&jtj);
    let err = |i: usize| {
        cov.map_or(f64::NAN, |m| {
            if m[i][i] >= 0.0 {
                (m[i][i] * chi2_red).sqrt()
            } else {
                f64::NAN
            }
        })
    };
    Ok(PowerFit {
        c,
        c_err: err(0),
        a,
        a_err: err(1),
        p,
        p_err: err(2),
        chi2: chi2_min,
        dof,
        chi2_red,
        points: x.len(),
        weighted,
        at_bound: best == 0 || best == SCAN_STEPS,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic normal deviate per index (Box-Muller on a linear congruential stream).
    fn gauss(state: &mut u64) -> f64 {
        let mut uniform = || {
            *state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((*state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (u, v) = (uniform(), uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }

    /// Points made from known parameters with noise of a stated size give the parameters back
    /// within four of their standard errors, with errors that are finite and small.
    #[test]
    fn known_parameters_are_recovered_within_their_errors() {
        let mut state = 12345u64;
        let j: Vec<f64> = (0..27)
            .map(|k| 10f64.powf(-5.0 + (k % 9) as f64 / 2.0))
            .collect();
        for (c, a, p, sigma) in [(0.30, 1.2, 0.45, 0.005), (0.64, -0.5, 0.40, 0.001)] {
            let pts: Vec<(f64, f64, Option<f64>)> = j
                .iter()
                .map(|&x| {
                    (
                        x,
                        c + a * x.powf(p) + sigma * gauss(&mut state),
                        Some(sigma),
                    )
                })
                .collect();
            let f = fit_power(&pts).unwrap();
            assert!(f.weighted && !f.at_bound && f.dof == 24, "{f:?}");
            for (got, err, want) in [(f.c, f.c_err, c), (f.a, f.a_err, a), (f.p, f.p_err, p)] {
                assert!(
                    err.is_finite() && err > 0.0 && err < 0.1 * want.abs(),
                    "{f:?}"
                );
                assert!(
                    (got - want).abs() < 4.0 * err,
                    "{got} +- {err}, made with {want}"
                );
            }
        }
    }

    /// Exact points give the parameters to rounding, with vanishing errors.
    #[test]
    fn exact_points_are_fitted_exactly() {
        let pts: Vec<(f64, f64, Option<f64>)> = (0..6)
            .map(|k| {
                let x = 1e-4 * 3f64.powi(k);
                (x, 0.1 + 2.0 * x.powf(0.5), None)
            })
            .collect();
        let f = fit_power(&pts).unwrap();
        assert!(!f.weighted);
        assert!(
            (f.c - 0.1).abs() < 1e-7 && (f.p - 0.5).abs() < 1e-6,
            "{f:?}"
        );
        assert!((f.at(1e-2) - 0.3).abs() < 1e-6);
    }

    /// Too few points, or too few distinct J, are refused with the reason.
    #[test]
    fn too_few_points_are_refused() {
        let three = [(1e-3, 1.0, None), (1e-2, 2.0, None), (1e-1, 3.0, None)];
        assert!(fit_power(&three).unwrap_err().contains("needs 4 points"));
        let repeated = [
            (1e-3, 1.0, None),
            (1e-3, 1.1, None),
            (1e-2, 2.0, None),
            (1e-2, 2.1, None),
        ];
        assert!(fit_power(&repeated).unwrap_err().contains("2 distinct J"));
    }
}
