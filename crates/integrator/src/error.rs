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

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let StepErrorKind::Setup(m) = &self.kind {
            return write!(f, "invalid system: {m}");
        }
        write!(f, "step {} at t = {:.6e} t_St failed", self.step, self.time)?;
        if let Some((i, j)) = self.pair {
            write!(f, " in pair ({i}, {j})")?;
        }
        match &self.kind {
            StepErrorKind::Contact(e) => write!(f, ": {e}")?,
            StepErrorKind::Cell(e) => write!(f, ": {e}")?,
            StepErrorKind::NonFiniteParticle { particle, quantity } => {
                write!(f, ": particle {particle} has a non-finite {quantity}")?
            }
            StepErrorKind::Setup(_) => {}
        }
        write!(
            f,
            "; dt = {:.3e} t_St = {:.3} t_M. Hint: lower dt_over_tm, or use contact_scheme = \"implicit\". The last good state was kept.",
            self.dt.0, self.dt.1
        )
    }
}

impl std::error::Error for StepError {}
