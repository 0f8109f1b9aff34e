//! The run record `run.json` of a run folder: what ran (scene, protocol, version), how far it
//! got, why it stopped, and (where they apply) the failure of a step, the overdamped scheme's
//! counts and the first inertial transient.

use crate::shear::ShearProtocol;
use serde::{Deserialize, Serialize};
use softdyn_scene::Scene;

/// Why a shear run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// `t` reached `t_max`.
    TimeLimit,
    /// `gamma` reached `stop_strain`.
    StrainReached,
    /// The strain rate stayed below `arrest_rate` over `arrest_window`.
    Arrested,
    /// Stopped on request after a number of steps (tests, kill simulation).
    StepLimit,
}

/// The `run.json` record of a run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunRecord {
    /// softdyn version.
    pub softdyn_version: String,
    /// The scene.
    pub scene: Scene,
    /// The protocol.
    pub protocol: ShearProtocol,
    /// The packing the run started from.
    pub packing: String,
    /// SHA-256 of the packing file, lowercase hex, as the run read it (absent in runs of
    /// earlier versions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub packing_sha256: Option<String>,
    /// Size of the packing file in bytes, as the run read it (absent in runs of earlier
    /// versions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub packing_bytes: Option<u64>,
    /// Why it stopped (`None` while running).
    pub stop_reason: Option<StopReason>,
    /// Simulated time reached, in `t_St`.
    pub time: f64,
    /// Strain reached.
    pub strain: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of all sessions of this run, in seconds.
    pub wall_seconds: f64,
    /// Rows in `series.csv`.
    pub rows: u64,
    /// How the run failed (`None` unless a step failed: absent from `run.json` then).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<RunFailure>,
    /// What the force balance took, with the overdamped particle scheme (`None`, absent from
    /// `run.json`, with the inertial schemes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub balance: Option<BalanceRecord>,
    /// The first row at which the kinetic energy exceeded [`INERTIAL_TRANSIENT_RATIO`] times
    /// the stored energy in a run with the stiffness-scaled particle scheme, whose kick masses
    /// do not follow such a transient (`None`, absent from `run.json`, otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertial_transient: Option<InertialTransient>,
    /// The adaptive step's counts and last step (`numerics.tolerance`; `None`, absent from
    /// `run.json`, with a fixed step).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_control: Option<softdyn_scene::StepControlRecord>,
}

/// Kinetic over stored energy above which a row counts as an inertial transient
/// ([`RunRecord::inertial_transient`]). A creep test stays below 3e-3 (N = 1000, tau = 0.5,
/// h0 = 5e-2 and 2e-3; the 69 stored sweep runs of N = 1000 all stay below 0.02); a cell
/// collapsing onto a half-empty packing reaches 11.
pub const INERTIAL_TRANSIENT_RATIO: f64 = 0.1;

/// A row where the motion was inertial (`E_kin > INERTIAL_TRANSIENT_RATIO E_stored`) in a run
/// with the stiffness-scaled particle scheme (`ParticleScheme::Scaled`, the `fast` preset):
/// its kick masses exceed the physical ones where the pairs are stiff, so its transient
/// depends on the time step (`docs/accuracy.md`). Energies in `P d^3`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InertialTransient {
    /// Simulated time of the row, in `t_St`.
    pub time: f64,
    /// Kinetic energy of the particles (and the cell) at that row.
    pub kinetic_energy: f64,
    /// Energy stored in the pairs at that row.
    pub stored_energy: f64,
}

impl InertialTransient {
    /// What a user reads about it: the row, and which schemes follow inertia.
    pub fn describe(&self) -> String {
        format!(
            "at t = {:.4} t_St the kinetic energy ({:.3e} P d^3) exceeded {} of the energy stored \
             in the pairs ({:.3e} P d^3): an inertial transient, which the stiffness-scaled \
             particle scheme (the `fast` preset) does not follow (its kick masses exceed the \
             physical ones, so the transient depends on dt); for such a scene use \
             --preset custom --particle-scheme verlet (or gear) --dt-over-tm 10",
            self.time, self.kinetic_energy, INERTIAL_TRANSIENT_RATIO, self.stored_energy
        )
    }
}

/// What the overdamped scheme's force balance took over a run, all its sessions up to the
/// state of the record (`docs/model.md`, "Overdamped particles"): the counts a cost per step
/// is made of.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BalanceRecord {
    /// Overdamped steps taken.
    pub steps: u64,
    /// Newton iterations (one linear solve each).
    pub newton_iterations: u64,
    /// Evaluations of all pairs (at least one per Newton iteration plus one per step).
    pub pair_evaluations: u64,
    /// Conjugate-gradient iterations (one matrix-vector product each).
    pub cg_iterations: u64,
    /// Steps accepted at the loose tolerance only
    /// ([`softdyn_integrator::OVERDAMPED_LOOSE_TOLERANCE`]).
    pub loose_steps: u64,
    /// Steps whose warm start failed and that were solved again from rest.
    pub cold_starts: u64,
    /// Newton systems found indefinite (the compressed pairs' geometric stiffness) and solved
    /// again without the geometric term.
    #[serde(default)]
    pub indefinite_solves: u64,
    /// Wall seconds spent in the conjugate gradients.
    pub cg_seconds: f64,
    /// Wall seconds of the overdamped steps.
    pub step_seconds: f64,
}

impl BalanceRecord {
    /// The counts as numbers, in field order (a checkpoint's `progress.extra[2..9]`; the
    /// seconds stay out, so that a checkpoint holds only what the simulation determines).
    pub(crate) fn to_extra(self) -> [f64; 7] {
        [
            self.steps as f64,
            self.newton_iterations as f64,
            self.pair_evaluations as f64,
            self.cg_iterations as f64,
            self.loose_steps as f64,
            self.cold_starts as f64,
            self.indefinite_solves as f64,
        ]
    }

    /// The counts from [`BalanceRecord::to_extra`]'s numbers (`None` unless there are 7) and
    /// the seconds of `seconds` (`run.json`'s, which count all sessions, as its wall time).
    pub(crate) fn from_extra(x: &[f64], seconds: Option<BalanceRecord>) -> Option<BalanceRecord> {
        let x: &[f64; 7] = x.try_into().ok()?;
        let seconds = seconds.unwrap_or_default();
        Some(BalanceRecord {
            steps: x[0] as u64,
            newton_iterations: x[1] as u64,
            pair_evaluations: x[2] as u64,
            cg_iterations: x[3] as u64,
            loose_steps: x[4] as u64,
            cold_starts: x[5] as u64,
            indefinite_solves: x[6] as u64,
            cg_seconds: seconds.cg_seconds,
            step_seconds: seconds.step_seconds,
        })
    }

    /// `self` plus the counts `s` of one session.
    pub(crate) fn plus(self, s: &softdyn_integrator::BalanceStats) -> BalanceRecord {
        BalanceRecord {
            steps: self.steps + s.steps,
            newton_iterations: self.newton_iterations + s.total_newton,
            pair_evaluations: self.pair_evaluations + s.total_evaluations,
            cg_iterations: self.cg_iterations + s.total_cg,
            loose_steps: self.loose_steps + s.loose_steps,
            cold_starts: self.cold_starts + s.cold_starts,
            indefinite_solves: self.indefinite_solves + s.indefinite_solves,
            cg_seconds: self.cg_seconds + s.cg_seconds,
            step_seconds: self.step_seconds + s.step_seconds,
        }
    }
}

/// A step that failed, as `run.json` records it. The run cannot be resumed as it is: from its
/// last checkpoint, with the same numerics, it would fail the same way.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunFailure {
    /// Simulated time at the start of the failed step, in `t_St`.
    pub time: f64,
    /// Index of the failed step.
    pub step: u64,
    /// What failed, with its values ([`softdyn_integrator::StepError::description`]).
    pub message: String,
    /// Its cause and what to change ([`softdyn_integrator::StepError::remedy`], for the run's
    /// contact scheme).
    pub remedy: String,
    /// Whether a smaller time step can cure it.
    pub smaller_dt_helps: bool,
    /// Simulated time of the last checkpoint written before the failure, in `t_St` (`None`:
    /// the run failed before its first checkpoint).
    pub checkpoint_time: Option<f64>,
}
