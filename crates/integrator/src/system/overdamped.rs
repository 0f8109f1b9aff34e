//! The overdamped (massless) particle scheme, [`ParticleScheme::Overdamped`]: the
//! force balance of every particle at the end of each step, solved by Newton's method whose
//! linear systems are solved by preconditioned conjugate gradients (`docs/model.md`,
//! "Overdamped particles").
//!
//! Unknowns: the peculiar velocities `v'_i`, the spins `Omega_i` (rotation modelled) and the
//! driven cell rates `(gamma_dot, epsilon_dot = H_dot / H)`. Given them, the step moves the
//! particles and the cell over `dt` and advances the pair states (implicitly); the residuals
//! at `t + dt` are
//!
//! - particle `i`: `R_i = F_i + F_ext,i - xi_i v'_i`, torque `T_i - xi_r,i Omega_i`,
//! - shear: `V (tau(t + dt) - sigma_xy) - xi_c gamma_dot`,
//! - height: `V (-sigma_yy - P) - xi_c epsilon_dot`,
//!
//! with the regularising drags `xi_i = c 3 pi eta d_i`, `xi_r,i = c pi eta d_i^3`
//! (`c` = [`OVERDAMPED_DRAG`], the one-body Stokes drag and torque times `c`, relative to
//! the liquid's affine flow) and `xi_c = V P t_cell` (the drive's `response_time`).
//! Newton: `A dX = R`, `A = sum_pairs B_p^T K_p B_p + diag(xi)`, `B_p` the map from the
//! unknowns to the pair's relative surface velocity `u = v'_j - v'_i + L l - (R_i Omega_i +
//! R_j Omega_j) x n` and relative spin, `K_p` its stiffness over the step ([`ContactModel::linearise`]).

use super::{ParticleScheme, Slot, System};
use crate::error::{StepError, StepErrorKind};
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use softdyn_contact::{ContactModel, StepLinearisation};
use std::time::Instant;

mod precondition;

/// Regularising drag of the overdamped scheme, relative to the one-body Stokes drag
/// `3 pi eta d_i` (units `P d t_St`; `d_i` in reduced units, since `3 pi eta = P t_St`) and
/// torque `pi eta d_i^3`: every particle feels `-xi_i v'_i` with `xi_i = OVERDAMPED_DRAG
/// 3 pi eta d_i`. It makes the balance non-singular for particles without a load-bearing
/// pair (rattlers, the loose box of a compaction, the rigid translation of the whole
/// packing) and biases a pair force by `xi v'`, `1e-3` of `P d^2` at `v' = d / t_St`.
pub const OVERDAMPED_DRAG: f64 = 1e-3;

/// Tolerance of the force balance (units `P d^2`): a step is accepted when every particle's
/// force residual `|R_i|` (and torque residual, `P d^3`) is below it and the cell's stress
/// residuals `|R_c| / V` are below it times `P`. Not met after
/// [`OVERDAMPED_MAX_ITERATIONS`] Newton iterations, the step is accepted if the residual is
/// below [`OVERDAMPED_LOOSE_TOLERANCE`], else it fails with [`StepErrorKind::Balance`] (the
/// state is restored). `1e-6`: a thousandth of the force by which the regularising drag
/// ([`OVERDAMPED_DRAG`]) biases a pair at a velocity of `d / t_St`; the strain curve of an
/// N = 1000 creep moves by 3e-8 relative against `1e-8`, for 2.4x less CPU
/// (`docs/performance.md`, "The adaptive step and the balance tolerance").
pub const OVERDAMPED_TOLERANCE: f64 = 1e-6;

/// Residual (units `P d^2`) below which a step whose Newton iterations stalled above
/// [`OVERDAMPED_TOLERANCE`] is still accepted (and counted in
/// [`BalanceStats::loose_steps`]): the pair law's force jumps by `F_dir(cutoff)` where a pair
/// enters the cut-off (`F_conf (cutoff/h0)^-alpha`, 7e-4 at `h0 = 0.1 d`), and a balance
/// across that jump cannot be met more closely than the jump.
pub const OVERDAMPED_LOOSE_TOLERANCE: f64 = 1e-3;

/// The second-order adaptive step's balance tolerance per unit of its step tolerance
/// (`P d^2` per `d`): a residual `R` moves a particle by about `R / k` over the step (`k`,
/// the pairs' stiffness, `~ 10-100 P d` per `d`), far below the step's own error `tol` at
/// `R = 0.1 tol`.
pub const BALANCE_PER_TOLERANCE: f64 = 0.1;

/// Most Newton iterations of one overdamped step.
pub const OVERDAMPED_MAX_ITERATIONS: usize = 30;

/// The conjugate gradients on a Newton system `A dX = R` stop when the residual `r`, in the
/// norm of the balance ([`OVERDAMPED_TOLERANCE`]: largest force, torque and cell stress
/// residual), is below `max(CG_FLOOR tol, min(CG_RELATIVE |R|, NEWTON_QUADRATIC |R|^2))`
/// (inexact Newton, after Eisenstat and Walker): no more accurate than the residual
/// `C |R|^2` that the Newton step leaves by the nonlinearity of the pair law, and never less
/// than a fall by `CG_RELATIVE`.
const CG_RELATIVE: f64 = 1e-2;
/// The constant `C` of the quadratic convergence of Newton's iterations (units `1 / (P d^2)`),
/// measured on the sweep's N = 1000 packings (`h0 = 2e-3`, normal mode: `|R| = 3e-2 ->
/// 1e-4` after one nearly exact Newton step).
const NEWTON_QUADRATIC: f64 = 0.1;
/// Floor of the linear tolerance, relative to [`OVERDAMPED_TOLERANCE`].
const CG_FLOOR: f64 = 0.3;
/// Most conjugate-gradient iterations per Newton system.
const CG_MAX_ITERATIONS: usize = 2000;
/// Fixed chunk of the parallel dot products (their partial sums are added in chunk order:
/// bit-identical whatever the thread count).
const CHUNK: usize = 1024;

/// What the force balance of the last overdamped step took, and cumulative counts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BalanceStats {
    /// Newton iterations of the last step (linear solves).
    pub newton_iterations: usize,
    /// Conjugate-gradient iterations of the last step (all its Newton systems).
    pub cg_iterations: usize,
    /// Largest residual of the last step at acceptance (`P d^2`, see [`OVERDAMPED_TOLERANCE`]).
    pub residual: f64,
    /// Steps accepted at [`OVERDAMPED_LOOSE_TOLERANCE`] only (cumulative).
    pub loose_steps: u64,
    /// Steps whose warm start failed (a pair driven through contact) and that were solved
    /// again from rest relative to the affine flow (cumulative).
    pub cold_starts: u64,
    /// Steps taken so far with this system (cumulative).
    pub steps: u64,
    /// Newton iterations so far (cumulative).
    pub total_newton: u64,
    /// Pair evaluations so far (cumulative; at least one per Newton iteration plus one).
    pub total_evaluations: u64,
    /// Conjugate-gradient iterations so far (cumulative).
    pub total_cg: u64,
    /// Newton systems on which the conjugate gradients met a direction of non-positive
    /// curvature (the geometric stiffness of compressed pairs outweighing the rest) and that
    /// were solved again without the geometric term (cumulative).
    pub indefinite_solves: u64,
    /// Wall time spent in the conjugate gradients so far (seconds; diagnostics only).
    pub cg_seconds: f64,
    /// Wall time of the overdamped steps so far (seconds; diagnostics only).
    pub step_seconds: f64,
}

/// One pair's response over a step, linearised in the unknowns: the pair law's
/// [`StepLinearisation`] and where the cell's rates enter it.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PairLin {
    /// The pair law's stiffness over the step ([`ContactModel::linearise`]).
    pub(crate) law: StepLinearisation,
    /// `l_y` of the branch (the cell's rates move it by `l_y (gamma_dot, epsilon_dot, 0) dt`).
    pub(crate) ly: f64,
}

/// A vector of unknowns: velocities, spins (empty without rotation), cell rates.
#[derive(Clone, Debug, Default)]
pub(crate) struct Unknowns {
    v: Vec<Vector3<f64>>,
    w: Vec<Vector3<f64>>,
    c: [f64; 2],
}

impl Unknowns {
    fn zeros_like(&mut self, n: usize, rotation: bool) {
        self.v.clear();
        self.v.resize(n, Vector3::zeros());
        self.w.clear();
        self.w
            .resize(if rotation { n } else { 0 }, Vector3::zeros());
        self.c = [0.0; 2];
    }

    /// `self += a x`.
    fn axpy(&mut self, a: f64, x: &Unknowns) {
        self.v
            .par_iter_mut()
            .zip(x.v.par_iter())
            .with_min_len(CHUNK)
            .for_each(|(s, x)| *s += x * a);
        self.w
            .par_iter_mut()
            .zip(x.w.par_iter())
            .with_min_len(CHUNK)
            .for_each(|(s, x)| *s += x * a);
        self.c[0] += a * x.c[0];
        self.c[1] += a * x.c[1];
    }

    /// `self = x + b self`.
    fn xpby(&mut self, x: &Unknowns, b: f64) {
        self.v
            .par_iter_mut()
            .zip(x.v.par_iter())
            .with_min_len(CHUNK)
            .for_each(|(s, x)| *s = x + *s * b);
        self.w
            .par_iter_mut()
            .zip(x.w.par_iter())
            .with_min_len(CHUNK)
            .for_each(|(s, x)| *s = x + *s * b);
        self.c[0] = x.c[0] + b * self.c[0];
        self.c[1] = x.c[1] + b * self.c[1];
    }

    /// Dot product, in fixed chunks added in order.
    fn dot(&self, o: &Unknowns) -> f64 {
        fn part(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
            let parts: Vec<f64> = a
                .par_chunks(CHUNK)
                .zip(b.par_chunks(CHUNK))
                .map(|(x, y)| x.iter().zip(y).map(|(x, y)| x.dot(y)).sum::<f64>())
                .collect();
            parts.iter().sum()
        }
        part(&self.v, &o.v) + part(&self.w, &o.w) + self.c[0] * o.c[0] + self.c[1] * o.c[1]
    }

    /// The norm of the balance: the largest force (`P d^2`) and torque (`P d^3`) component
    /// and cell stress residual `|R_c| / V` (`P`).
    fn balance_norm(&self, volume: f64) -> f64 {
        let m = |a: &[Vector3<f64>]| a.iter().fold(0.0f64, |m, x| m.max(x.amax()));
        m(&self.v)
            .max(m(&self.w))
            .max(self.c[0].abs() / volume)
            .max(self.c[1].abs() / volume)
    }
}

/// Buffers, drag and statistics of the overdamped scheme.
#[derive(Clone, Debug)]
pub(crate) struct OverdampedWork {
    /// Drag factor `c` (default [`OVERDAMPED_DRAG`]).
    pub(crate) drag: f64,
    pub(crate) stats: BalanceStats,
    /// Whether the products with `A` include the pairs' geometric stiffness.
    geometric: bool,
    /// The Newton right-hand side `R` (the conjugate gradients overwrite `r`).
    rhs: Unknowns,
    xi_v: Vec<f64>,
    xi_w: Vec<f64>,
    ext: Vec<Vector3<f64>>,
    x: Unknowns,
    prev: Unknowns,
    r: Unknowns,
    z: Unknowns,
    p: Unknowns,
    q: Unknowns,
    dx: Unknowns,
    pre_v: Vec<Matrix3<f64>>,
    pre_w: Vec<Matrix3<f64>>,
    pre_c: [f64; 2],
    /// Per pair, the force `K_p B_p p` of the last product, and its torque (rotation only).
    buf_f: Vec<Vector3<f64>>,
    buf_t: Vec<Vector3<f64>>,
}

impl Default for OverdampedWork {
    fn default() -> Self {
        OverdampedWork {
            drag: OVERDAMPED_DRAG,
            stats: BalanceStats::default(),
            geometric: true,
            rhs: Unknowns::default(),
            xi_v: Vec::new(),
            xi_w: Vec::new(),
            ext: Vec::new(),
            x: Unknowns::default(),
            prev: Unknowns::default(),
            r: Unknowns::default(),
            z: Unknowns::default(),
            p: Unknowns::default(),
            q: Unknowns::default(),
            dx: Unknowns::default(),
            pre_v: Vec::new(),
            pre_w: Vec::new(),
            pre_c: [0.0; 2],
            buf_f: Vec::new(),
            buf_t: Vec::new(),
        }
    }
}

impl<M: ContactModel> System<M> {
    /// Sets the regularising drag of the overdamped scheme, relative to the one-body Stokes
    /// drag ([`OVERDAMPED_DRAG`] by default; must be finite and positive). Not saved in the
    /// [`Continuation`](crate::Continuation): a run and its resumption use the default unless
    /// both set it.
    pub fn set_overdamped_drag(&mut self, factor: f64) -> Result<(), StepError> {
        if !(factor.is_finite() && factor > 0.0) {
            return Err(StepError::setup(format!(
                "overdamped drag factor {factor} must be finite and > 0"
            )));
        }
        self.od.drag = factor;
        Ok(())
    }

    /// What the force balance of the overdamped scheme took (last step and cumulative;
    /// zeros with the inertial schemes).
    pub fn balance_stats(&self) -> BalanceStats {
        self.od.stats
    }

    /// The residual at which the force balance of a step is met (`P d^2`):
    /// [`OVERDAMPED_TOLERANCE`], or with the second-order adaptive step
    /// `max(OVERDAMPED_TOLERANCE, BALANCE_PER_TOLERANCE tol)`.
    pub(super) fn balance_tolerance(&self) -> f64 {
        match (&self.adaptive, self.multistep.order) {
            (Some(a), super::OverdampedOrder::Second) => {
                OVERDAMPED_TOLERANCE.max(BALANCE_PER_TOLERANCE * a.control.tolerance)
            }
            _ => OVERDAMPED_TOLERANCE,
        }
    }

    /// The overdamped step: Newton on the force balance at `t + dt` (module docs).
    pub(super) fn step_overdamped(&mut self) -> Result<(), StepError> {
        let started = Instant::now();
        let mut od = std::mem::take(&mut self.od);
        let result = self.balance(&mut od);
        od.stats.step_seconds += started.elapsed().as_secs_f64();
        self.od = od;
        result
    }

    /// The drags `xi_i = c 3 pi eta d_i`, `xi_r,i = c pi eta d_i^3`, the external forces at
    /// `t + dt`, and the warm start of the unknowns (the last step's velocities, spins and
    /// cell rates) of an overdamped step.
    fn start_balance(&self, od: &mut OverdampedWork) {
        let dt = self.numerics.dt;
        let t0 = self.time;
        let n = self.particles.len();
        let rotation = self.model.modes().rotation;
        let eta = self.model.material().viscosity;
        let pi = std::f64::consts::PI;
        od.xi_v.clear();
        od.xi_w.clear();
        for &r in &self.particles.radius {
            let d = 2.0 * r;
            od.xi_v.push(od.drag * 3.0 * pi * eta * d);
            od.xi_w.push(od.drag * pi * eta * d * d * d);
        }
        od.ext.clear();
        if let Some(e) = &self.external {
            od.ext.extend((0..n).map(|i| e.at(t0 + dt, i)));
        }
        // Warm start: the last step's velocities, spins and rates.
        od.x.v.clone_from(&self.particles.velocity);
        if rotation {
            od.x.w.clone_from(&self.particles.spin);
        } else {
            od.x.w.clear();
        }
        od.x.c = [self.cell.gamma_dot(), self.cell.h_dot() / self.cell.h()];
    }

    /// Newton's iterations on the force balance at `t + dt`, each linear system solved by
    /// preconditioned conjugate gradients, from the warm start of [`System::start_balance`].
    fn balance(&mut self, od: &mut OverdampedWork) -> Result<(), StepError> {
        debug_assert_eq!(self.numerics.particle_scheme, ParticleScheme::Overdamped);
        let dt = self.numerics.dt;
        let t0 = self.time;
        let n = self.particles.len();
        let rotation = self.model.modes().rotation;
        let driven = [self.drive.shear.is_some(), self.drive.pressure.is_some()];
        self.multistep.coefficients = self.multistep_coefficients(dt);
        self.start_balance(od);
        let mut have_prev = false;
        let mut stats = BalanceStats {
            newton_iterations: 0,
            cg_iterations: 0,
            residual: f64::INFINITY,
            ..od.stats
        };
        let result = (|| {
            for iter in 0..=OVERDAMPED_MAX_ITERATIONS {
                // Evaluate at od.x, halving the last correction where a pair refuses it.
                let mut halvings = 0;
                loop {
                    stats.total_evaluations += 1;
                    match self.od_evaluate(&od.x, t0, dt) {
                        Ok(()) => break,
                        Err(e) => {
                            if !have_prev && halvings == 0 {
                                // The warm start (the last step's rates) drove a pair through
                                // contact: start again from rest relative to the affine flow.
                                stats.cold_starts += 1;
                                od.x.zeros_like(n, rotation);
                                od.prev.clone_from(&od.x);
                                have_prev = true;
                                halvings = 1;
                                continue;
                            }
                            if halvings >= 12 {
                                return Err(e);
                            }
                            halvings += 1;
                            // x = prev + (x - prev) / 2.
                            od.dx.clone_from(&od.x);
                            od.dx.axpy(-1.0, &od.prev);
                            od.x.clone_from(&od.prev);
                            od.x.axpy(0.5, &od.dx);
                        }
                    }
                }
                let (sxy, syy) = self.od_gather();
                let volume = self.cell.volume();
                // Residuals.
                od.r.zeros_like(n, rotation);
                for i in 0..n {
                    let f = self.force[i] + od.ext.get(i).copied().unwrap_or_else(Vector3::zeros);
                    od.r.v[i] = f - od.x.v[i] * od.xi_v[i];
                    if rotation {
                        od.r.w[i] = self.torque[i] - od.x.w[i] * od.xi_w[i];
                    }
                }
                let xi_c = volume * self.drive.pressure.unwrap_or(1.0) * self.drive.response_time;
                if let Some(tau) = self.drive.shear {
                    od.r.c[0] = volume * tau.at(t0 + dt) - sxy - xi_c * od.x.c[0];
                }
                if let Some(p) = self.drive.pressure {
                    od.r.c[1] = -syy - volume * p - xi_c * od.x.c[1];
                }
                let norm = od.r.balance_norm(volume);
                stats.residual = norm;
                if norm <= self.balance_tolerance() {
                    return Ok(());
                }
                if iter == OVERDAMPED_MAX_ITERATIONS && norm <= OVERDAMPED_LOOSE_TOLERANCE {
                    stats.loose_steps += 1;
                    return Ok(());
                }
                if iter == OVERDAMPED_MAX_ITERATIONS || !norm.is_finite() {
                    return Err(self.fail(
                        None,
                        StepErrorKind::Balance {
                            residual: norm,
                            tolerance: self.balance_tolerance(),
                            iterations: iter,
                        },
                    ));
                }
                // Newton correction.
                let cg_start = Instant::now();
                self.od_preconditioner(od, xi_c, driven, rotation);
                od.geometric = true;
                let (mut its, definite) = self.od_cg(od, xi_c, driven, rotation);
                if !definite {
                    // Without the geometric term `A` is positive definite by construction.
                    stats.indefinite_solves += 1;
                    od.geometric = false;
                    od.r.clone_from(&od.rhs);
                    its += self.od_cg(od, xi_c, driven, rotation).0;
                }
                stats.cg_seconds += cg_start.elapsed().as_secs_f64();
                stats.cg_iterations += its;
                stats.newton_iterations += 1;
                od.prev.clone_from(&od.x);
                have_prev = true;
                od.x.axpy(1.0, &od.dx);
            }
            unreachable!("the loop returns at its last iteration")
        })();
        stats.total_newton += stats.newton_iterations as u64;
        stats.total_cg += stats.cg_iterations as u64;
        result?;
        stats.steps += 1;
        od.stats = stats;
        self.step += 1;
        self.finish_pairs(dt);
        self.check_velocities()?;
        self.refresh_observables();
        self.refresh_rates();
        self.record_multistep(dt);
        Ok(())
    }

    /// Moves the start-of-step state over `dt` with the unknowns `x` and evaluates the pairs.
    fn od_evaluate(&mut self, x: &Unknowns, t0: f64, dt: f64) -> Result<(), StepError> {
        if let Some(b) = &self.backup {
            self.particles.position.clone_from(&b.position);
            self.cell.clone_from(&b.cell);
        }
        self.time = t0;
        self.particles.velocity.clone_from(&x.v);
        if !x.w.is_empty() {
            self.particles.spin.clone_from(&x.w);
        }
        let gamma_dot = if self.drive.shear.is_some() {
            x.c[0]
        } else {
            self.cell.gamma_dot()
        };
        let eps = if self.drive.pressure.is_some() {
            x.c[1]
        } else {
            self.cell.h_dot() / self.cell.h()
        };
        match self.multistep.coefficients {
            None => {
                self.set_cell_rates(gamma_dot, eps)?;
                self.drift(dt, |s, i| s.particles.velocity[i] * dt)?;
            }
            Some((a, b)) => {
                // BDF2 (`system/multistep.rs`): every coordinate moves by
                // `dt (a s_n + b v_{n+1})`; the cell's rates are the unknowns again after.
                let cell_secant = match &self.multistep.history {
                    Some(h) => h.cell_secant,
                    None => unreachable!("BDF2 coefficients come with a history"),
                };
                let h_dot = eps * self.cell.h();
                self.set_cell_rates(
                    a * cell_secant[0] + b * gamma_dot,
                    a * cell_secant[1] + b * eps,
                )?;
                self.drift(dt, |s, i| {
                    let secant = s
                        .multistep
                        .history
                        .as_ref()
                        .map_or(Vector3::zeros(), |h| h.secant[i]);
                    (secant * a + s.particles.velocity[i] * b) * dt
                })?;
                self.cell
                    .set_rates(gamma_dot, h_dot)
                    .map_err(|e| self.fail(None, StepErrorKind::Cell(e)))?;
            }
        }
        self.update_list()?;
        self.time = t0 + dt;
        self.evaluate_pairs(Some(dt))
    }

    /// Forces and torques of the evaluated pairs (the CSR gather of the commit, same order),
    /// and `(sum F_i,x l_y, sum F_i,y l_y)` = `V (sigma_xy, sigma_yy)` (contact part).
    fn od_gather(&mut self) -> (f64, f64) {
        let rotation = self.model.modes().rotation;
        let n = self.particles.len();
        if self.incidence.start.len() != n + 1 {
            self.incidence = super::Incidence::new(n, self.list.pairs());
        }
        super::pairs::gather_forces(
            &mut self.force,
            &mut self.torque,
            &self.slots,
            &self.incidence,
            rotation,
        );
        let slots = &self.slots;
        let (mut sxy, mut syy) = (0.0, 0.0);
        for slot in slots {
            if let Slot::Active(out) = slot {
                sxy += out.force_i.x * out.branch.y;
                syy += out.force_i.y * out.branch.y;
            }
        }
        (sxy, syy)
    }

    /// `q = A p`: per pair `f = K_p B_p p`, then per particle the CSR gather of `B_p^T f`
    /// in pair order, plus the drags; the cell rows are sums over the pairs in order.
    fn od_matvec(&self, od: &mut OverdampedWork, xi_c: f64, driven: [bool; 2], rotation: bool) {
        let OverdampedWork {
            p,
            q,
            buf_f,
            buf_t,
            xi_v,
            xi_w,
            ..
        } = od;
        let lin = &self.lin;
        let radius = &self.particles.radius;
        let pairs = self.list.pairs();
        let geometric = if od.geometric { 1.0 } else { 0.0 };
        buf_f.resize(pairs.len(), Vector3::zeros());
        buf_t.resize(if rotation { pairs.len() } else { 0 }, Vector3::zeros());
        // The relative velocity at the interaction point and the pair's force on it.
        let force = |id: &softdyn_cell::PairId, lk: &PairLin| {
            let (i, j) = id.indices();
            let uc = p.v[j] - p.v[i] + Vector3::new(p.c[0] * lk.ly, p.c[1] * lk.ly, 0.0);
            let mut u = uc;
            if rotation {
                u -= (p.w[i] * radius[i] + p.w[j] * radius[j]).cross(&lk.law.normal);
            }
            let un = lk.law.normal.dot(&u);
            let ucn = lk.law.normal.dot(&uc);
            lk.law.normal * (lk.law.cn * un)
                + (u - lk.law.normal * un) * lk.law.ct
                + (uc - lk.law.normal * ucn) * (geometric * lk.law.cgeo)
        };
        if rotation {
            pairs
                .par_iter()
                .zip(lin.par_iter())
                .zip(buf_f.par_iter_mut().zip(buf_t.par_iter_mut()))
                .with_min_len(512)
                .for_each(|((id, lk), (f, tau))| {
                    if !lk.law.active {
                        *f = Vector3::zeros();
                        *tau = Vector3::zeros();
                        return;
                    }
                    *f = force(id, lk);
                    let (i, j) = id.indices();
                    let om = p.w[j] - p.w[i];
                    let on = lk.law.normal.dot(&om);
                    *tau = lk.law.normal * (lk.law.ctwist * on)
                        + (om - lk.law.normal * on) * lk.law.croll;
                });
        } else {
            pairs
                .par_iter()
                .zip(lin.par_iter())
                .zip(buf_f.par_iter_mut())
                .with_min_len(512)
                .for_each(|((id, lk), f)| {
                    *f = if lk.law.active {
                        force(id, lk)
                    } else {
                        Vector3::zeros()
                    };
                });
        }
        let inc = &self.incidence;
        let (buf_f, buf_t) = (&*buf_f, &*buf_t);
        q.v.resize(p.v.len(), Vector3::zeros());
        q.w.resize(p.w.len(), Vector3::zeros());
        q.v.par_iter_mut()
            .enumerate()
            .with_min_len(128)
            .for_each(|(k, out)| {
                let mut s = p.v[k] * xi_v[k];
                for &e in inc.of(k) {
                    let f = buf_f[(e >> 1) as usize];
                    if e & 1 == 0 {
                        s -= f;
                    } else {
                        s += f;
                    }
                }
                *out = s;
            });
        if rotation {
            q.w.par_iter_mut()
                .enumerate()
                .with_min_len(128)
                .for_each(|(k, out)| {
                    let mut s = p.w[k] * xi_w[k];
                    for &e in inc.of(k) {
                        let pk = (e >> 1) as usize;
                        let (f, tau) = (buf_f[pk], buf_t[pk]);
                        let nf = lin[pk].law.normal.cross(&f) * radius[k];
                        if e & 1 == 0 {
                            s -= nf + tau;
                        } else {
                            s += tau - nf;
                        }
                    }
                    *out = s;
                });
        }
        let (mut cx, mut cy) = (xi_c * p.c[0], xi_c * p.c[1]);
        for (lk, f) in lin.iter().zip(buf_f) {
            cx += lk.ly * f.x;
            cy += lk.ly * f.y;
        }
        q.c = [
            if driven[0] { cx } else { 0.0 },
            if driven[1] { cy } else { 0.0 },
        ];
    }

    /// Preconditioned conjugate gradients on `A dx = r` (from `dx = 0`); returns the
    /// iterations and whether `A` showed no direction of non-positive curvature (else `dx`
    /// is the last iterate before it).
    fn od_cg(
        &self,
        od: &mut OverdampedWork,
        xi_c: f64,
        driven: [bool; 2],
        rotation: bool,
    ) -> (usize, bool) {
        let n = self.particles.len();
        if od.geometric {
            od.rhs.clone_from(&od.r);
        }
        od.dx.zeros_like(n, rotation);
        od.z.zeros_like(n, rotation);
        od.q.zeros_like(n, rotation);
        let volume = self.cell.volume();
        let b = od.r.balance_norm(volume);
        // Inexact Newton: the linear residual need not be smaller than the nonlinear one the
        // step leaves (`C |R|^2`), nor than a third of the tolerance, and it must fall by
        // at least `CG_RELATIVE`.
        let target = (NEWTON_QUADRATIC * b * b)
            .min(CG_RELATIVE * b)
            .max(CG_FLOOR * self.balance_tolerance());
        Self::od_precondition(od);
        od.p.clone_from(&od.z);
        let mut rz = od.r.dot(&od.z);
        for it in 1..=CG_MAX_ITERATIONS {
            self.od_matvec(od, xi_c, driven, rotation);
            let pq = od.p.dot(&od.q);
            if pq.is_nan() || pq <= 0.0 {
                return (it, false);
            }
            let alpha = rz / pq;
            od.dx.axpy(alpha, &od.p);
            od.r.axpy(-alpha, &od.q);
            if od.r.balance_norm(volume) <= target {
                return (it, true);
            }
            Self::od_precondition(od);
            let rz_new = od.r.dot(&od.z);
            let beta = rz_new / rz;
            rz = rz_new;
            od.p.xpby(&od.z, beta);
        }
        (CG_MAX_ITERATIONS, true)
    }
}
