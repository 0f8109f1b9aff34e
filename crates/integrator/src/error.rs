//! Why a step failed, as a value that names the time, the pair and the values involved.

use softdyn_cell::CellError;
use softdyn_contact::ContactError;
use std::fmt;

/// What went wrong in a step.
#[derive(Clone, Debug, PartialEq)]
pub enum StepErrorKind {
    /// The pair law refused the step (gap `h <= 0`, a non-finite value, no implicit root).
    Contact(ContactError),
    /// The cell refused the step (box too small, non-finite rate) or a neighbour search failed.
    Cell(CellError),
    /// A particle quantity became non-finite.
    NonFiniteParticle {
        /// Particle index.
        particle: usize,
        /// Which quantity (`"position"`, `"velocity"`, `"spin"`).
        quantity: &'static str,
    },
    /// The overdamped scheme's force balance was not met within its Newton iterations
    /// (`docs/model.md`, "Overdamped particles").
    Balance {
        /// Largest residual reached (`P d^2`, or `P` for the cell's stresses).
        residual: f64,
        /// The tolerance it had to meet.
        tolerance: f64,
        /// Newton iterations taken.
        iterations: usize,
    },
    /// Invalid system set-up (lengths, parameters).
    Setup(String),
}

/// A failed step: the state is left as it was before the step (the last good state).
#[derive(Clone, Debug, PartialEq)]
pub struct StepError {
    /// Simulated time at the start of the failed step (units of `t_St`).
    pub time: f64,
    /// Index of the failed step.
    pub step: u64,
    /// The pair `(i, j)` involved, if any.
    pub pair: Option<(usize, usize)>,
    /// Time step `dt` (units of `t_St`) and `dt / t_M`.
    pub dt: (f64, f64),
    /// What happened.
    pub kind: StepErrorKind,
}

impl StepError {
    /// A set-up error (no step taken).
    pub fn setup(message: impl Into<String>) -> StepError {
        StepError {
            time: 0.0,
            step: 0,
            pair: None,
            dt: (0.0, 0.0),
            kind: StepErrorKind::Setup(message.into()),
        }
    }
}

impl StepError {
    /// What failed, with its values: the step, the time, the pair, what happened and the time
    /// step, without the remedy ([`StepError::remedy`]). A time step of zero (a pair checked
    /// outside the update, a set-up error) is not printed.
    pub fn description(&self) -> String {
        if let StepErrorKind::Setup(m) = &self.kind {
            return format!("invalid system: {m}");
        }
        let mut s = format!("step {} at t = {:.6e} t_St failed", self.step, self.time);
        if let Some((i, j)) = self.pair {
            s.push_str(&format!(" in pair ({i}, {j})"));
        }
        let what = match &self.kind {
            StepErrorKind::Contact(ContactError::NonPositiveGap { h, r, dt, .. }) if *dt == 0.0 => {
                format!(
                    "the pair has a non-positive gap h = {h:e} at centre distance r = {r:e}: \
                     the two surfaces interpenetrate"
                )
            }
            StepErrorKind::Contact(ContactError::NonFinite {
                quantity,
                value,
                h,
                delta_n,
                r,
                dt,
            }) if *dt == 0.0 => format!(
                "non-finite {quantity} = {value} at h = {h:e}, delta_n = {delta_n:e}, r = {r:e}"
            ),
            StepErrorKind::Contact(e) => e.to_string(),
            StepErrorKind::Cell(e) => e.to_string(),
            StepErrorKind::NonFiniteParticle { particle, quantity } => {
                format!("particle {particle} has a non-finite {quantity}")
            }
            StepErrorKind::Balance {
                residual,
                tolerance,
                iterations,
            } => format!(
                "the force balance of the massless particles was not met: residual {residual:.3e}                  above the tolerance {tolerance:.1e} P d^2 after {iterations} Newton iterations"
            ),
            StepErrorKind::Setup(_) => String::new(),
        };
        s.push_str(": ");
        s.push_str(&what);
        if self.dt.0 > 0.0 {
            s.push_str(&format!("; dt = {:.3e} t_St", self.dt.0));
            if self.dt.1 > 0.0 {
                s.push_str(&format!(" = {:.3} t_M", self.dt.1));
            }
        }
        s
    }

    /// Whether a smaller time step can cure this failure of a step (it cannot for a cell too
    /// small for the interaction range, invalid parameters or an internal error; a state that
    /// fails before any step is [`StepError::initial_state_remedy`]'s).
    pub fn smaller_dt_helps(&self) -> bool {
        match &self.kind {
            StepErrorKind::Contact(ContactError::InvalidParameter { .. }) => false,
            StepErrorKind::Contact(_) => true,
            StepErrorKind::Cell(CellError::BoxTooSmall { .. })
            | StepErrorKind::Cell(CellError::StaleList { .. })
            | StepErrorKind::Cell(CellError::ReachExceedsCell { .. })
            | StepErrorKind::Cell(CellError::ListSizeMismatch { .. })
            | StepErrorKind::Cell(CellError::LengthMismatch { .. })
            | StepErrorKind::Cell(CellError::TooManyParticles { .. }) => false,
            StepErrorKind::Cell(_) => true,
            StepErrorKind::NonFiniteParticle { .. } => true,
            StepErrorKind::Balance { .. } => true,
            StepErrorKind::Setup(_) => false,
        }
    }

    /// The cause of this kind of failure and what to change, in one or two sentences.
    /// `implicit` says whether the run's contact update is already implicit (`None`: not
    /// known), so that the remedy offers only what can help. Where the last good state was
    /// written is the caller's to say (the integrator writes nothing).
    pub fn remedy(&self, implicit: Option<bool>) -> String {
        const LOWER_DT: &str = "lower numerics.dt_over_tm (--dt-over-tm)";
        let or_implicit = match implicit {
            Some(true) => " (the contact update is already implicit)".to_owned(),
            Some(false) => {
                " or switch to contact_scheme = \"implicit\" (--contact-scheme implicit)".to_owned()
            }
            None => {
                ", or, if the contact update is explicit, switch to contact_scheme = \"implicit\" \
                     (--contact-scheme implicit)"
                    .to_owned()
            }
        };
        let pair = self.pair.map_or("two particles".to_owned(), |(i, j)| {
            format!("particles {i} and {j}")
        });
        match &self.kind {
            StepErrorKind::Contact(ContactError::NonPositiveGap { dt, .. }) if *dt > 0.0 => {
                format!(
                    "Cause: the explicit update of the gap overshot zero, the time step is too \
                     large for it. Remedy: {LOWER_DT}{or_implicit}."
                )
            }
            StepErrorKind::Contact(ContactError::NonPositiveGap { .. }) => format!(
                "Cause: {pair} moved through each other's surfaces within one step, before their \
                 lubricated gap could resist: the motion is unstable at this time step. Remedy: \
                 {LOWER_DT}{or_implicit}; light particles (small material.ti) need a time step \
                 well below t_i / 10."
            ),
            StepErrorKind::Contact(ContactError::DegenerateBranch { .. }) => format!(
                "Cause: {pair} were driven onto each other: the run became unstable. Remedy: \
                 {LOWER_DT}{or_implicit}."
            ),
            StepErrorKind::Contact(ContactError::ImplicitNoSolution { .. }) => format!(
                "Cause: the implicit contact update found no positive gap for this time step. \
                 Remedy: {LOWER_DT} (the contact update is already implicit)."
            ),
            StepErrorKind::Contact(ContactError::InvalidParameter { .. }) => {
                "Cause: a parameter of the pair law is out of its range. Remedy: fix the scene's \
                 [material] keys; a smaller time step cannot help."
                    .to_owned()
            }
            StepErrorKind::Contact(_) => format!(
                "Cause: the pair law produced a non-finite value: the run became unstable. \
                 Remedy: {LOWER_DT}{or_implicit}."
            ),
            StepErrorKind::Cell(CellError::BoxTooSmall { .. }) => {
                "Cause: the cell has become too small for the interaction range (every side must \
                 exceed 2 (d_max + cutoff + skin)): the packing has too few particles for its cell. \
                 Remedy: use a packing of more particles (prepare --n), or a smaller numerics.skin \
                 (--skin; it costs only speed); a smaller time step cannot help."
                    .to_owned()
            }
            StepErrorKind::Cell(
                CellError::StaleList { .. }
                | CellError::ReachExceedsCell { .. }
                | CellError::ListSizeMismatch { .. }
                | CellError::LengthMismatch { .. }
                | CellError::TooManyParticles { .. },
            ) => "Cause: an internal error of the neighbour search. Remedy: please report it with \
                  the state file and the command; a larger numerics.skin (--skin) may avoid it."
                .to_owned(),
            StepErrorKind::Cell(_) => format!(
                "Cause: a cell quantity or a particle position became non-finite or out of range: \
                 the run became unstable. Remedy: {LOWER_DT}{or_implicit}."
            ),
            StepErrorKind::NonFiniteParticle { .. } => format!(
                "Cause: the run became unstable (numbers grew without bound). Remedy: \
                 {LOWER_DT}{or_implicit}; light particles (small material.ti) need a time step \
                 below t_i / 10."
            ),
            StepErrorKind::Balance { .. } => format!(
                "Cause: Newton's method on the force balance did not converge within the step \
                 (the pair network changed too much over one step). Remedy: {LOWER_DT}."
            ),
            StepErrorKind::Setup(_) => {
                "Remedy: fix the scene or the state file the system was built from.".to_owned()
            }
        }
    }
}

impl StepError {
    /// The cause and remedy of a failure found in a state before any step was taken (building
    /// a system from a state file: the forces of the state itself): overlapping particles, or
    /// two at one place, make the state invalid, and no time step can help; other kinds as
    /// [`StepError::remedy`].
    pub fn initial_state_remedy(&self, implicit: Option<bool>) -> String {
        let pair = self.pair.map_or("two particles".to_owned(), |(i, j)| {
            format!("particles {i} and {j}")
        });
        let what = match &self.kind {
            StepErrorKind::Contact(ContactError::NonPositiveGap { .. }) => "overlap",
            StepErrorKind::Contact(ContactError::DegenerateBranch { .. }) => {
                "are at the same place"
            }
            _ => return self.remedy(implicit),
        };
        format!(
            "Cause: {pair} {what} in the state the run starts from: it is not a valid packing. \
             Remedy: prepare the packing again or fix the state file; a smaller time step cannot \
             help."
        )
    }
}

impl fmt::Display for StepError {
    /// [`StepError::description`], then [`StepError::remedy`] for a run whose contact scheme
    /// is not known.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let StepErrorKind::Setup(_) = &self.kind {
            return write!(f, "{}", self.description());
        }
        write!(f, "{}. {}", self.description(), self.remedy(None))
    }
}

impl std::error::Error for StepError {}
