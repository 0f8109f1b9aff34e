//! The adaptive time step: each step's local error estimated from the step itself, the step
//! rejected and retried smaller when the estimate exceeds the tolerance, and the next step
//! sized from it (`docs/model.md`, "The adaptive step").
//!
//! The overdamped scheme moves the particles by backward Euler, `x_{n+1} = x_n + dt v_{n+1}`.
//! The trapezoidal rule `x_n + dt (v_n + v_{n+1}) / 2` is one order higher, and their
//! difference estimates the local error of the step taken:
//!
//! `e = dt/2 max( rms_i,k (v'_i,k(n+1) - v'_i,k(n), R_i (Omega_i,k(n+1) - Omega_i,k(n))),
//!                rms_p |h_dot_p(n+1) - h_dot_p(n)| / h_p(n+1),
//!                |gamma_dot(n+1) - gamma_dot(n)|, |eps_dot(n+1) - eps_dot(n)| ) / tol`
//!
//! (the root mean square over the particles' velocity components, and spins at the surface
//! when rotation is modelled, and over the interacting pairs' gap rates relative to their
//! gaps, the pair law's own backward Euler: a rattler's jump does not set every particle's
//! step; `tol` in units of `d` for the particles, relative for the gaps, of strain for the
//! cell). A step with `e <= 1` is accepted;
//! the next is `dt_new = dt clamp(SAFETY e^-1/2, SHRINK_LIMIT, GROWTH_LIMIT)` (the estimate
//! grows like `dt^2`), within `[dt_min, dt_max]`, and not larger than the step taken right
//! after a rejection. A step with `e > 1`, or one that failed in a way a smaller step cures,
//! is undone and tried again with `dt_new`.

use super::*;
use softdyn_contact::PairState;

/// Safety factor of the step-size update (`dt_new = SAFETY dt e^-1/2`): aims a little under
/// the tolerance so that the next step is seldom rejected.
const SAFETY: f64 = 0.9;
/// Largest growth of the step from one step to the next.
const GROWTH_LIMIT: f64 = 2.0;
/// Largest cut of the step on a rejection by the error estimate.
const SHRINK_LIMIT: f64 = 0.2;
/// The cut of the step after a step that failed (a pair driven through contact, a balance
/// not met).
const FAILURE_SHRINK: f64 = 0.25;

/// Bounds and tolerance of the adaptive step ([`System::set_step_control`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepControl {
    /// Largest local error of an accepted step: of a particle's displacement (units of `d`,
    /// the surface of a spinning one included) and of the cell's strain and `ln H`.
    pub tolerance: f64,
    /// Smallest step (`t_St`): a step at it is accepted whatever its error estimate.
    pub dt_min: f64,
    /// Largest step (`t_St`).
    pub dt_max: f64,
}

/// Where the adaptive step stands: the step the next attempt takes and the counts so far
/// (saved with a checkpoint for a bit-identical resume).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepControlState {
    /// The step of the next attempt (`t_St`).
    pub dt: f64,
    /// The step of the last accepted step (`t_St`; 0 before the first).
    pub last_dt: f64,
    /// The error estimate of the last accepted step, over the tolerance.
    pub last_error: f64,
    /// Steps accepted so far.
    pub accepted: u64,
    /// Attempts undone and tried again smaller: by the error estimate or by a failure that
    /// a smaller step cures.
    pub rejected: u64,
    /// Of [`StepControlState::rejected`], those undone after a failure of the step.
    pub failed: u64,
}

/// The adaptive step of a system: its bounds and its state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Adaptive {
    pub(super) control: StepControl,
    pub(super) state: StepControlState,
}

impl<M: ContactModel> System<M> {
    /// Switches the adaptive step on (`Some`) or off (`None`, the fixed `numerics.dt`). With
    /// `state` (a resumed run's), the run goes on where it was; without it, the first attempt
    /// takes `numerics.dt` (clamped to the bounds). Only the overdamped scheme, whose steps
    /// are implicit and stable at any size, can be made adaptive; an error (nothing changed)
    /// for another scheme or for bounds that are not finite, positive and ordered.
    pub fn set_step_control(
        &mut self,
        control: Option<StepControl>,
        state: Option<StepControlState>,
    ) -> Result<(), StepError> {
        let Some(c) = control else {
            self.adaptive = None;
            return Ok(());
        };
        if self.numerics.particle_scheme != ParticleScheme::Overdamped {
            return Err(StepError::setup(format!(
                "the adaptive step needs the overdamped particle scheme (implicit, stable at any \
                 step), not {:?}: the explicit schemes are bound by the stiffest mode",
                self.numerics.particle_scheme
            )));
        }
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !(positive(c.tolerance) && positive(c.dt_min) && positive(c.dt_max))
            || c.dt_min > c.dt_max
        {
            return Err(StepError::setup(format!(
                "adaptive step: tolerance {} and bounds dt_min {} <= dt_max {} must be finite \
                 and > 0",
                c.tolerance, c.dt_min, c.dt_max
            )));
        }
        let state = match state {
            Some(s) => {
                if !(positive(s.dt) && s.dt >= c.dt_min && s.dt <= c.dt_max) {
                    return Err(StepError::setup(format!(
                        "adaptive step: the saved next step {} t_St is outside [{}, {}]",
                        s.dt, c.dt_min, c.dt_max
                    )));
                }
                s
            }
            None => StepControlState {
                dt: self.numerics.dt.clamp(c.dt_min, c.dt_max),
                last_dt: 0.0,
                last_error: 0.0,
                accepted: 0,
                rejected: 0,
                failed: 0,
            },
        };
        self.adaptive = Some(Adaptive { control: c, state });
        self.numerics.dt = state.dt;
        Ok(())
    }

    /// The adaptive step's bounds and state (`None` with a fixed step).
    pub fn step_control(&self) -> Option<(StepControl, StepControlState)> {
        self.adaptive.map(|a| (a.control, a.state))
    }

    /// The step of the last accepted step (`t_St`): the fixed `numerics.dt`, or the adaptive
    /// step's last (0 before the first).
    pub fn last_dt(&self) -> f64 {
        match &self.adaptive {
            Some(a) => a.state.last_dt,
            None => self.numerics.dt,
        }
    }

    /// One adaptive step: attempts at the controller's step until one is accepted (module
    /// docs). On a failure at the smallest step, or one a smaller step does not cure, the
    /// state is that before the step and the error is returned.
    pub(super) fn step_adaptive(&mut self) -> Result<(), StepError> {
        let Some(Adaptive { control, mut state }) = self.adaptive else {
            unreachable!("step_adaptive runs with a step control")
        };
        let mut after_rejection = false;
        let result = loop {
            let dt = state.dt;
            self.numerics.dt = dt;
            match self.step_fixed() {
                Err(e) => {
                    if dt <= control.dt_min || !e.smaller_dt_helps() {
                        break Err(e);
                    }
                    state.rejected += 1;
                    state.failed += 1;
                    after_rejection = true;
                    state.dt = (dt * FAILURE_SHRINK).max(control.dt_min);
                }
                Ok(()) => {
                    // The second-order step's error falls like dt^3, the first's like dt^2.
                    let (error, second) = match self.multistep_error(dt) {
                        Some(e) => (e / control.tolerance, true),
                        None => (self.local_error(dt) / control.tolerance, false),
                    };
                    let growth = if after_rejection { 1.0 } else { GROWTH_LIMIT };
                    let factor = if error > 0.0 {
                        let scale = if second { error.cbrt() } else { error.sqrt() };
                        (SAFETY / scale).clamp(SHRINK_LIMIT, growth)
                    } else {
                        growth
                    };
                    let next = (dt * factor).clamp(control.dt_min, control.dt_max);
                    if error <= 1.0 || dt <= control.dt_min {
                        state.accepted += 1;
                        state.last_dt = dt;
                        state.last_error = error;
                        state.dt = next;
                        self.accept_multistep();
                        break Ok(());
                    }
                    self.undo_step();
                    state.rejected += 1;
                    after_rejection = true;
                    state.dt = next;
                }
            }
        };
        self.adaptive = Some(Adaptive { control, state });
        self.numerics.dt = state.dt;
        result
    }

    /// The local error estimate of the step of size `dt` just taken (module docs; before the
    /// division by the tolerance): half a step's change of the peculiar velocities and spins
    /// (at the surface), root-mean-square over the particles' components, of the gap rates
    /// relative to the gaps, root-mean-square over the pairs interacting before and after, and
    /// of the cell rates, times the step.
    fn local_error(&self, dt: f64) -> f64 {
        let Some(b) = &self.backup else {
            return 0.0;
        };
        let p = &self.particles;
        let mut sum = 0.0f64;
        for (v, v0) in p.velocity.iter().zip(&b.velocity) {
            sum += (v - v0).norm_squared();
        }
        let mut components = 3 * p.len();
        if self.model.modes().rotation {
            for ((w, w0), r) in p.spin.iter().zip(&b.spin).zip(&p.radius) {
                sum += (w - w0).norm_squared() * r * r;
            }
            components *= 2;
        }
        let particles = (sum / components.max(1) as f64).sqrt();
        let h = |c: &Cell| c.h_dot() / c.h();
        let cell = (self.cell.gamma_dot() - b.cell.gamma_dot())
            .abs()
            .max((h(&self.cell) - h(&b.cell)).abs());
        0.5 * dt * particles.max(cell).max(self.gap_rate_change())
    }

    /// The root mean square over the pairs interacting before and after the step of
    /// `|dh/dt(n+1) - dh/dt(n)| / h(n+1)` (`1/t_St`).
    fn gap_rate_change(&self) -> f64 {
        self.rms_over_pairs(|new, old| {
            let (new, old) = (&new.state, &old.state);
            Some((new.gap_rate() - old.gap_rate()) / new.gap())
        })
    }

    /// The root mean square of `value(after, before)` over the pairs interacting before and
    /// after the step just taken where it is `Some` (0 over none).
    pub(super) fn rms_over_pairs(
        &self,
        value: impl Fn(&Tracked<M::State>, &Tracked<M::State>) -> Option<f64>,
    ) -> f64 {
        let (mut sum, mut count) = (0.0f64, 0usize);
        self.for_each_pair_before_and_after(|new, old| {
            if let Some(x) = value(new, old) {
                sum += x * x;
                count += 1;
            }
        });
        if count == 0 {
            0.0
        } else {
            (sum / count as f64).sqrt()
        }
    }

    /// Calls `visit(after, before)` for every pair interacting before and after the step just
    /// taken. The states before the step are in the second buffer of the pair states, or,
    /// where the step rebuilt the neighbour list, in the backup with the old list (both lists
    /// sorted by pair: matched by a merge), so that what is visited does not depend on when
    /// the list was built.
    pub(super) fn for_each_pair_before_and_after(
        &self,
        mut visit: impl FnMut(&Tracked<M::State>, &Tracked<M::State>),
    ) {
        let mut add = |new: &Option<Tracked<M::State>>, old: &Option<Tracked<M::State>>| {
            if let (Some(new), Some(old)) = (new, old) {
                visit(new, old);
            }
        };
        match (&self.backup, self.list_stashed) {
            (Some(b), true) => {
                let Some(old_list) = &b.list else {
                    return;
                };
                let (new_ids, old_ids) = (self.list.pairs(), old_list.pairs());
                let (mut i, mut j) = (0, 0);
                while i < new_ids.len() && j < old_ids.len() {
                    match new_ids[i].cmp(&old_ids[j]) {
                        std::cmp::Ordering::Less => i += 1,
                        std::cmp::Ordering::Greater => j += 1,
                        std::cmp::Ordering::Equal => {
                            add(&self.states[i], &b.states[j]);
                            i += 1;
                            j += 1;
                        }
                    }
                }
            }
            _ if self.swapped => {
                for (new, old) in self.states.iter().zip(&self.next_states) {
                    add(new, old);
                }
            }
            _ => {}
        }
    }

    /// Undoes an accepted [`System::step_fixed`] (the backup holds the state before it).
    fn undo_step(&mut self) {
        let (time, step) = (self.backup_time, self.backup_step);
        self.restore_backup();
        self.time = time;
        self.step = step;
    }
}
