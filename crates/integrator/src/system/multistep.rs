//! The second-order overdamped step (`docs/model.md`, "The second-order massless step"):
//! the two-step backward differentiation formula (BDF2) with a variable step, for the
//! particles' positions, the cell's strain and height and the pairs' gaps.
//!
//! With `omega = dt / dt_prev` (this step over the last accepted one) and the secant rates of
//! the last step `s_n = (x_n - x_{n-1}) / dt_prev`, every coordinate `x` with rate `v` moves by
//!
//! `x_{n+1} = x_n + dt (a s_n + b v_{n+1})`, `a = omega / (1 + 2 omega)`,
//! `b = (1 + omega) / (1 + 2 omega)`
//!
//! (`a = 1/3`, `b = 2/3` at a constant step; `a = 0`, `b = 1` is backward Euler): the same
//! force balance as the first-order step, over a step of `b dt` from the start
//! `x_n + a dt s_n`. The step's secant rate is `s_{n+1} = a s_n + b v_{n+1}`. The first step of
//! a run, and a pair's first step in the cut-off, are backward Euler (no secant yet).
//!
//! Its local error is estimated against the quadratic through `x_{n-1}`, `x_n` with slope
//! `v_n` at `t_n`, extrapolated to `t_{n+1}`:
//!
//! `e = (1 + omega) / (2 + 3 omega) dt |s_{n+1} - v_n - omega (v_n - s_n)|`
//!
//! (the ratio of BDF2's error constant `(1 + omega)^2 / (6 omega (1 + 2 omega))` to that of
//! the difference, both times `dt^3 x'''`): it falls like `dt^3`, and the adaptive step sizes
//! the next step by `e^-1/3`.

use super::*;
use softdyn_contact::PairState;

/// The order of the overdamped scheme's time discretisation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OverdampedOrder {
    /// Backward Euler (the default): error of a step `~ dt^2`.
    #[default]
    First,
    /// BDF2 with a variable step (module docs): error of a step `~ dt^3`. The normal mode
    /// only (the tangential deflections' exact relaxation is first order in the step).
    Second,
}

/// What a second-order step needs of the last accepted one (saved with a checkpoint).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MultistepHistory {
    /// The last accepted step (`t_St`).
    pub dt: f64,
    /// Per particle, the secant rate of its peculiar position over the last step
    /// (`d / t_St`).
    pub secant: Vec<Vector3<f64>>,
    /// The secant rates of the cell's strain and of `ln H` over the last step (`1 / t_St`).
    pub cell_secant: [f64; 2],
}

/// The BDF2 coefficients `(a, b)` of a step `dt` after one of `dt_prev` (module docs).
pub(super) fn bdf2_coefficients(dt: f64, dt_prev: f64) -> (f64, f64) {
    let omega = dt / dt_prev;
    let denominator = 1.0 + 2.0 * omega;
    (omega / denominator, (1.0 + omega) / denominator)
}

/// The error constant of the BDF2 estimate, `(1 + omega) / (2 + 3 omega)` (module docs).
pub(super) fn bdf2_error_constant(omega: f64) -> f64 {
    (1.0 + omega) / (2.0 + 3.0 * omega)
}

/// The second-order step's state in a system.
#[derive(Clone, Debug, Default)]
pub(super) struct Multistep {
    pub(super) order: OverdampedOrder,
    /// The last accepted step's history (`None` before the first, and with the first order).
    pub(super) history: Option<MultistepHistory>,
    /// The history the step just taken would leave, made current when it is accepted.
    pub(super) pending: Option<MultistepHistory>,
    /// The coefficients `(a, b)` of the step being taken (`None`: backward Euler).
    pub(super) coefficients: Option<(f64, f64)>,
}

impl<M: ContactModel> System<M> {
    /// Sets the order of the overdamped scheme ([`OverdampedOrder`]; the first by default).
    /// The second needs the overdamped particle scheme, the implicit contact update and the
    /// normal mode alone; an error (nothing changed) otherwise. The first order drops the
    /// second's history; the second keeps one that a [`Continuation`] brought (a resumed run
    /// goes on with the same steps), else its first step is backward Euler.
    pub fn set_overdamped_order(&mut self, order: OverdampedOrder) -> Result<(), StepError> {
        if order == OverdampedOrder::Second {
            let modes = self.model.modes();
            if self.numerics.particle_scheme != ParticleScheme::Overdamped {
                return Err(StepError::setup(format!(
                    "the second-order step needs the overdamped particle scheme, not {:?}",
                    self.numerics.particle_scheme
                )));
            }
            if self.numerics.contact_scheme != Scheme::Implicit {
                return Err(StepError::setup(
                    "the second-order step needs the implicit contact update".to_string(),
                ));
            }
            if modes.sliding || modes.rotation {
                return Err(StepError::setup(
                    "the second-order step models the normal mode alone (sliding and rotation \
                     off): the tangential deflections' relaxation is first order in the step"
                        .to_string(),
                ));
            }
        }
        self.multistep.order = order;
        if order == OverdampedOrder::First {
            self.multistep.history = None;
            self.multistep.pending = None;
        }
        Ok(())
    }

    /// The order of the overdamped scheme.
    pub fn overdamped_order(&self) -> OverdampedOrder {
        self.multistep.order
    }

    /// The coefficients of the step about to be taken over `dt`: BDF2's after an accepted
    /// step with a history for these particles, else `None` (backward Euler).
    pub(super) fn multistep_coefficients(&self, dt: f64) -> Option<(f64, f64)> {
        if self.multistep.order != OverdampedOrder::Second {
            return None;
        }
        let h = self.multistep.history.as_ref()?;
        (h.secant.len() == self.particles.len() && h.dt > 0.0).then(|| bdf2_coefficients(dt, h.dt))
    }

    /// After a converged second-order step of `dt`: the history it leaves (pending until
    /// the step is accepted), the secants `s_{n+1} = a s_n + b v_{n+1}` (`a = 0`, `b = 1`
    /// after a backward Euler step).
    pub(super) fn record_multistep(&mut self, dt: f64) {
        if self.multistep.order != OverdampedOrder::Second {
            return;
        }
        let v = &self.particles.velocity;
        let rates = [self.cell.gamma_dot(), self.cell.h_dot() / self.cell.h()];
        let mut pending = self.multistep.pending.take().unwrap_or(MultistepHistory {
            dt,
            secant: Vec::new(),
            cell_secant: [0.0; 2],
        });
        pending.dt = dt;
        match (self.multistep.coefficients, &self.multistep.history) {
            (Some((a, b)), Some(h)) => {
                pending.secant.clear();
                pending
                    .secant
                    .extend(h.secant.iter().zip(v).map(|(s, v)| s * a + v * b));
                pending.cell_secant = [
                    a * h.cell_secant[0] + b * rates[0],
                    a * h.cell_secant[1] + b * rates[1],
                ];
            }
            _ => {
                pending.secant.clone_from(v);
                pending.cell_secant = rates;
            }
        }
        self.multistep.pending = Some(pending);
    }

    /// Makes the history of the step just accepted the current one.
    pub(super) fn accept_multistep(&mut self) {
        if let Some(p) = self.multistep.pending.take() {
            self.multistep.pending = self.multistep.history.replace(p);
        }
    }

    /// The local error estimate of the second-order step of `dt` just taken (module docs;
    /// before the division by the tolerance), or `None` where the step was backward Euler.
    /// Root mean square over the particles' components and over the pairs' gaps relative to
    /// the gap (pairs with a secant before and after), and the cell's rates, as the first
    /// order's estimate.
    pub(super) fn multistep_error(&self, dt: f64) -> Option<f64> {
        self.multistep.coefficients?;
        let (Some(h), Some(p), Some(b)) = (
            &self.multistep.history,
            &self.multistep.pending,
            &self.backup,
        ) else {
            return None;
        };
        let omega = dt / h.dt;
        let mut sum = 0.0;
        for ((s_new, v_old), s_old) in p.secant.iter().zip(&b.velocity).zip(&h.secant) {
            sum += bdf2_defect(*s_new, *v_old, *s_old, omega).norm_squared();
        }
        let particles = (sum / (3 * p.secant.len()).max(1) as f64).sqrt();
        let rates_old = [b.cell.gamma_dot(), b.cell.h_dot() / b.cell.h()];
        let cell = (0..2)
            .map(|k| bdf2_defect(p.cell_secant[k], rates_old[k], h.cell_secant[k], omega).abs())
            .fold(0.0f64, f64::max);
        // The gaps: relative to the gap, over the pairs with a secant before and after the
        // step (`v_n` the gap rate at the step's start).
        let gaps = self.rms_over_pairs(|new, old| {
            let (s_new, s_old) = (new.gap_secant?, old.gap_secant?);
            let v_old = old.state.gap_rate();
            Some(bdf2_defect(s_new, v_old, s_old, omega) / new.state.gap())
        });
        Some(bdf2_error_constant(omega) * dt * particles.max(cell).max(gaps))
    }
}

/// The defect `s_{n+1} - v_n - omega (v_n - s_n)` of a step against the quadratic through
/// `x_{n-1}`, `x_n` with slope `v_n` (module docs), of a rate or a vector of rates.
fn bdf2_defect<T>(s_new: T, v_old: T, s_old: T, omega: f64) -> T
where
    T: Copy + std::ops::Sub<Output = T> + std::ops::Mul<f64, Output = T>,
{
    s_new - v_old - (v_old - s_old) * omega
}
