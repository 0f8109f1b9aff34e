//! State files: the packing written by `softdyn prepare`, the checkpoints and the final state of
//! `softdyn shear`. One JSON format for all three, so that any of them can be sheared again.
//!
//! The JSON is written by serde_json with `float_roundtrip`, so every f64 reads back bit for bit
//! (`-0.0`, subnormals and `1e-300` included); the writer refuses non-finite numbers (JSON has
//! none: serde_json would write `null`). Files are replaced atomically ([`write_atomic_with`]).
//!
//! This module holds the records of a state file; reading and writing the JSON is `io`, the
//! checks of a state's content `validate`, and the precise errors for a malformed file
//! `diagnose`.

use serde::{Deserialize, Serialize};

use crate::scene::Scene;
// Named in the doc comments only.
#[cfg(doc)]
use crate::atomic::write_atomic_with;

mod diagnose;
mod io;
mod validate;

/// Value of the `format` field of every state file.
pub const STATE_FORMAT: &str = "softdyn-state";

/// Version of the state-file layout this build writes and reads (`format_version`).
pub const STATE_FORMAT_VERSION: u32 = 1;

/// The softdyn version recorded in the files written by this build.
pub const SOFTDYN_VERSION: &str = env!("CARGO_PKG_VERSION");

/// What a state file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StateKind {
    /// A static packing from `softdyn prepare`.
    Packing,
    /// A checkpoint of a running shear, for `softdyn shear --resume`.
    Checkpoint,
    /// The state at the end of a shear run.
    Final,
}

/// A complete simulation state, as stored in a state file.
///
/// Positions are stored wrapped into the primary cell, `0 <= x <= lx`, `0 <= y <= height`,
/// `0 <= z <= lz` (both ends allowed: wrapping can round onto the upper face). Reduced units of
/// `docs/model.md` throughout. No wall-clock time or host name is stored, so a deterministic run
/// writes identical bytes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Snapshot {
    /// Always [`STATE_FORMAT`] (`"softdyn-state"`).
    pub format: String,
    /// Always [`STATE_FORMAT_VERSION`] when written by this build.
    pub format_version: u32,
    /// softdyn version that wrote the file ([`SOFTDYN_VERSION`]).
    pub softdyn_version: String,
    /// Packing, checkpoint or final state.
    pub kind: StateKind,
    /// The full scene the state was produced with (overrides applied).
    pub scene: Scene,
    /// Seed of the random initial configuration of this state's history.
    pub seed: u64,
    /// Simulated time, in `t_St` (0 at the start of the current run).
    pub time: f64,
    /// Number of time steps taken to reach `time`.
    pub step: u64,
    /// The Lees-Edwards cell and its controller state.
    pub cell: CellRecord,
    /// The particles, `scene.system.n` of them.
    pub particles: Vec<ParticleRecord>,
    /// The pairs within the cut-off, with their contact states.
    pub pairs: Vec<PairRecord>,
    /// Where a shear run stands, for resuming; `None` for packings and final states.
    pub progress: Option<ProgressRecord>,
    /// What the second-order massless step (`numerics.order = 2`) needs of the last step;
    /// absent otherwise (and before its first step).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub multistep: Option<MultistepRecord>,
}

/// The second-order massless step's history (twin of `softdyn_integrator::MultistepHistory`,
/// the file's form): the last accepted step and the secant rates over it, so that a resumed
/// run takes the very steps of an uninterrupted one (the pairs' own secants are in
/// [`PairRecord::gap_secant`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MultistepRecord {
    /// The last accepted step, in `t_St`.
    pub dt: f64,
    /// Per particle (in the order of `particles`), the secant rate of its peculiar position
    /// over the last step, in `d / t_St`.
    pub secant: Vec<[f64; 3]>,
    /// The secant rates of the cell's strain and of `ln H` over the last step, in `1 / t_St`.
    pub cell_secant: [f64; 2],
}

/// The Lees-Edwards periodic cell `lx x height x lz` (`docs/model.md`, "The cell").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellRecord {
    /// Length along the flow direction x, in `d` (fixed).
    pub lx: f64,
    /// Length along the vorticity direction z, in `d` (fixed).
    pub lz: f64,
    /// Height `H` along the gradient direction y, in `d`.
    pub height: f64,
    /// Lees-Edwards offset `s` of the image one cell above, in `d` (`ds/dt = gamma_dot H`).
    pub offset: f64,
    /// Nominal shear strain `gamma` since the start of the run.
    pub strain: f64,
    /// Shear rate `gamma_dot`, in `1/t_St`.
    pub gamma_dot: f64,
    /// Rate of the height `dH/dt`, in `d/t_St`.
    pub height_rate: f64,
    /// Free controller state of the integrator's cell (e.g. predictor-corrector derivatives of
    /// `H` and `gamma`); its meaning belongs to the integrator.
    pub extra: Vec<f64>,
}

/// One particle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleRecord {
    /// Centre `X`, in `d`, inside the primary cell.
    pub position: [f64; 3],
    /// Velocity `V`, in `d/t_St`.
    pub velocity: [f64; 3],
    /// Angular velocity `Omega`, in `1/t_St` (zero when `modes.rotation` is off).
    pub spin: [f64; 3],
    /// Radius `R`, in `d`.
    pub radius: f64,
    /// Higher time derivatives carried by the Gear predictor-corrector (layout defined by the
    /// integrator); empty for Verlet.
    pub higher_derivatives: Vec<[f64; 3]>,
}

/// One pair within the cut-off and its contact state (`docs/model.md`, "Pair geometry and state").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairRecord {
    /// Index of the first particle, `i < j`.
    pub i: usize,
    /// Index of the second particle.
    pub j: usize,
    /// Gap `h` between the surfaces, in `d`: the pair's normal state variable (the normal
    /// deflection follows, `delta_n = |branch| - (R_i + R_j) - gap`, positive in tension).
    pub gap: f64,
    /// Tangential elastic deflection `delta_t` (normal to `branch`), in `d`; zero with sliding
    /// off.
    pub delta_t: [f64; 3],
    /// Elastic relative rotation `theta` of the surfaces, in radians.
    pub theta: [f64; 3],
    /// Branch vector `l = X_j - X_i` (Lees-Edwards minimum image) at the pair's last update, in
    /// `d`: it fixes the pair's image and the orientation its state was carried with.
    pub branch: [f64; 3],
    /// Gap rate `dh/dt` of the pair's last implicit update, in `d / t_St`: the start of the
    /// next update's Newton solve (`h_prev + dt gap_rate`), so that a resumed run repeats the
    /// uninterrupted one to the bit. Optional: absent (written only when nonzero) means 0, a
    /// solve from `h_prev`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub gap_rate: f64,
    /// The gap's secant rate over the last step of the second-order massless step,
    /// `(h_{n+1} - h_n) / dt` in `d / t_St`; absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gap_secant: Option<f64>,
}

/// Whether a stored number is exactly zero (not written: the default).
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// Where a shear run stands, so that `softdyn shear --resume` continues it exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProgressRecord {
    /// Simulated time of the next row of `series.csv`, in `t_St`.
    pub next_sample_time: f64,
    /// Rows of `series.csv` written so far (header excluded).
    pub rows_written: u64,
    /// Length of `series.csv` in bytes at the checkpoint: resume cuts the file back to it.
    pub series_bytes: u64,
    /// Simulated time of the next checkpoint, in `t_St`.
    pub next_checkpoint_time: f64,
    /// Free state of the run driver (e.g. the arrest detector's window of strains).
    pub extra: Vec<f64>,
    /// The pairs load-bearing when the shear run started (the set `S0`), each with the largest
    /// gap it has reached since (`softdyn_experiment::separation`); absent in checkpoints of
    /// runs written before this record existed, which then resume without it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracked_pairs: Option<Vec<TrackedPairRecord>>,
    /// Where the adaptive step stands (`numerics.tolerance`; absent with a fixed step).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_control: Option<StepControlRecord>,
}

/// The adaptive step's state in a checkpoint (twin of `softdyn_integrator::StepControlState`,
/// the file's form), so that a resumed run takes the very steps of an uninterrupted one.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepControlRecord {
    /// The step of the next attempt, in `t_St`.
    pub dt: f64,
    /// The last accepted step, in `t_St`.
    pub last_dt: f64,
    /// The last accepted step's error estimate over the tolerance.
    pub last_error: f64,
    /// Steps accepted.
    pub accepted: u64,
    /// Attempts undone and tried again smaller (error too large, or a failed step).
    pub rejected: u64,
    /// Of `rejected`, those after a failed step.
    pub failed: u64,
}

/// One pair of the set `S0` of a shear run and the largest gap it has reached since `t = 0`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackedPairRecord {
    /// Index of the first particle, `i < j`.
    pub i: usize,
    /// Index of the second particle.
    pub j: usize,
    /// Largest gap reached since `t = 0`, in `d`: the pair's `h` while it is within the
    /// cut-off, the surface distance `|l| - (R_i + R_j)` of the centres once it has left it.
    pub max_gap: f64,
}

impl Snapshot {
    /// An empty state of `kind` for `scene`: header filled, `seed = scene.system.seed`, time and
    /// step zero, no particles, no pairs, no progress; the caller fills the rest.
    pub fn new(kind: StateKind, scene: Scene, cell: CellRecord) -> Snapshot {
        Snapshot {
            format: STATE_FORMAT.to_string(),
            format_version: STATE_FORMAT_VERSION,
            softdyn_version: SOFTDYN_VERSION.to_string(),
            kind,
            seed: scene.system.seed,
            scene,
            time: 0.0,
            step: 0,
            cell,
            particles: Vec::new(),
            pairs: Vec::new(),
            progress: None,
            multistep: None,
        }
    }
}
