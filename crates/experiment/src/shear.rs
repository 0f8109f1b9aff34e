//! The creep experiment (paper, Sec. IV): a step of shear stress at constant normal stress.
//!
//! A run folder holds:
//! - `series.csv`: one row every `sample_every` (at `t = k sample_every`), columns
//!   [`SERIES_COLUMNS`], then the separation columns of the pairs load-bearing at `t = 0`
//!   ([`crate::separation::SEPARATION_COLUMNS`], updated after every step; absent in runs
//!   started before they existed, which resume without them);
//! - `checkpoint.json`: the full state every `checkpoint_every` of simulated time (atomic), with
//!   the length of `series.csv` it matches; `--resume` cuts `series.csv` back to that length and
//!   continues bit for bit;
//! - `final.json`: the state at the end (a packing that can be sheared again);
//! - `run.json`: scene, protocol, softdyn version, wall time, steps, why the run stopped;
//! - optional ParaView snapshots in `vtk/` ([`crate::vtk`]: `.vtu` files and `.pvd`
//!   collections with the simulated times).
//!
//! The run stops at `t_max`, when `gamma >= stop_strain`, or when the material has arrested:
//! after the ramp (`t > 5 beta`), the mean strain rate over the last `arrest_window`
//! (`(gamma(t) - gamma(t - arrest_window)) / arrest_window`) is below `arrest_rate`.

use crate::error::ExperimentError;
use crate::separation::{SEPARATION_COLUMNS, SeparationTracker};
use crate::simulation::{Simulation, drive, numerics};
use crate::vtk;
use serde::{Deserialize, Serialize};
use softdyn_integrator::ShearStress;
use softdyn_scene::{
    ContactScheme, ParticleScheme, ProgressRecord, Scene, Snapshot, StateKind, write_atomic_bytes,
};
use std::collections::VecDeque;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Columns of `series.csv`, in order (units of `MODEL.md`: `t` in `t_St`, stresses in `P`,
/// lengths in `d`, energies in `P d^3`).
pub const SERIES_COLUMNS: [&str; 13] = [
    "t",
    "gamma",
    "gamma_dot",
    "height",
    "tau_applied",
    "sigma_xy",
    "p_yy",
    "p_xx",
    "p_zz",
    "pairs",
    "kinetic_energy",
    "stored_energy",
    "dissipation_rate",
];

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

/// The protocol of a shear run (from the scene's `[protocol]`, possibly overridden).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShearProtocol {
    /// Final shear stress `tau_f / P`.
    pub tau: f64,
    /// Rise time `beta` in `t_St`.
    pub beta: f64,
    /// Longest simulated time, in `t_St`.
    pub t_max: f64,
    /// Interval between rows of `series.csv`, in `t_St`.
    pub sample_every: f64,
    /// Strain at which the run stops.
    pub stop_strain: f64,
    /// Arrest threshold on the mean strain rate, in `1/t_St` (0 disables).
    pub arrest_rate: f64,
    /// Arrest window, in `t_St`.
    pub arrest_window: f64,
    /// Checkpoint interval, in simulated `t_St`.
    pub checkpoint_every: f64,
    /// VTK snapshot interval in `t_St` (`None`: no snapshots).
    pub vtk_every: Option<f64>,
}

impl ShearProtocol {
    /// The protocol of a scene.
    pub fn from_scene(scene: &Scene) -> ShearProtocol {
        let p = &scene.protocol;
        ShearProtocol {
            tau: p.tau,
            beta: p.beta,
            t_max: p.t_max,
            sample_every: p.sample_every,
            stop_strain: p.stop_strain,
            arrest_rate: p.arrest_rate,
            arrest_window: p.arrest_window,
            checkpoint_every: p.checkpoint_every,
            vtk_every: None,
        }
    }

    fn validate(&self) -> Result<(), ExperimentError> {
        let check = |name: &str, v: f64, ok: bool| {
            if v.is_finite() && ok {
                Ok(())
            } else {
                Err(ExperimentError::Scene(format!(
                    "protocol.{name} = {v} is out of range"
                )))
            }
        };
        check("tau", self.tau, true)?;
        check("beta", self.beta, self.beta > 0.0)?;
        check("t_max", self.t_max, self.t_max > 0.0)?;
        check("sample_every", self.sample_every, self.sample_every > 0.0)?;
        check("stop_strain", self.stop_strain, self.stop_strain > 0.0)?;
        check("arrest_rate", self.arrest_rate, self.arrest_rate >= 0.0)?;
        check(
            "arrest_window",
            self.arrest_window,
            self.arrest_window > 0.0,
        )?;
        check(
            "checkpoint_every",
            self.checkpoint_every,
            self.checkpoint_every > 0.0,
        )?;
        if let Some(v) = self.vtk_every {
            check("vtk_every", v, v > 0.0)?;
        }
        Ok(())
    }

    /// The applied shear stress law.
    pub fn stress(&self) -> ShearStress {
        ShearStress::Ramp {
            tau_f: self.tau,
            beta: self.beta,
        }
    }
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
}

/// Kinetic over stored energy above which a row counts as an inertial transient
/// ([`RunRecord::inertial_transient`]). A creep test stays below 3e-3 (N = 1000, tau = 0.5,
/// h0 = 5e-2 and 2e-3; the 69 stored sweep runs of N = 1000 all stay below 0.02); a cell
/// collapsing onto a half-empty packing reaches 11.
pub const INERTIAL_TRANSIENT_RATIO: f64 = 0.1;

/// A row where the motion was inertial (`E_kin > INERTIAL_TRANSIENT_RATIO E_stored`) in a run
/// with the stiffness-scaled particle scheme (`ParticleScheme::Scaled`, the `fast` preset):
/// its kick masses exceed the physical ones where the pairs are stiff, so its transient
/// depends on the time step (`docs/accuracy.md`, issue 12). Energies in `P d^3`.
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
    fn to_extra(self) -> [f64; 7] {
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
    fn from_extra(x: &[f64], seconds: Option<BalanceRecord>) -> Option<BalanceRecord> {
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
    fn plus(self, s: &softdyn_integrator::BalanceStats) -> BalanceRecord {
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

/// Where a run stands, for a progress display.
#[derive(Clone, Copy, Debug)]
pub struct ShearProgress {
    /// Simulated time, in `t_St`.
    pub time: f64,
    /// `t_max`.
    pub t_max: f64,
    /// Strain `gamma`.
    pub strain: f64,
    /// Stop strain.
    pub stop_strain: f64,
    /// Steps taken in this session.
    pub session_steps: u64,
    /// Wall seconds of this session.
    pub session_seconds: f64,
}

/// A shear run attached to its folder.
pub struct ShearRun {
    dir: PathBuf,
    scene: Scene,
    protocol: ShearProtocol,
    sim: Simulation,
    record: RunRecord,
    series: BufWriter<File>,
    series_bytes: u64,
    next_sample: u64,
    next_checkpoint: f64,
    next_vtk: f64,
    vtk_count: u64,
    window: VecDeque<(f64, f64)>,
    /// The pairs load-bearing at `t = 0` and how far they have separated (`None` for a run
    /// resumed from a checkpoint written before the tracker existed).
    tracker: Option<SeparationTracker>,
    /// Simulated time of the last checkpoint on disk (`None` before the first one).
    last_checkpoint: Option<f64>,
    /// Simulated time of each ParaView snapshot written, for the `.pvd` collections.
    vtk_times: Vec<f64>,
    /// Step count whose row, snapshot and checkpoint are already dealt with (the state a
    /// resumed run starts from was checkpointed after them). Without it a run whose time step
    /// exceeds `sample_every` (rows lag one per step) wrote its resume state's row twice.
    outputs_done_step: Option<u64>,
    /// The force-balance counts of the sessions before this one (from `run.json`).
    balance_before: Option<BalanceRecord>,
}

/// File names inside a run folder.
pub mod files {
    /// The sampled time series.
    pub const SERIES: &str = "series.csv";
    /// The latest checkpoint.
    pub const CHECKPOINT: &str = "checkpoint.json";
    /// The final state.
    pub const FINAL: &str = "final.json";
    /// The run record.
    pub const RUN: &str = "run.json";
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> ExperimentError {
    ExperimentError::Io {
        file: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The header line of `series.csv`, with the separation columns when they are tracked.
fn series_header(tracked: bool) -> String {
    let mut header = SERIES_COLUMNS.join(",");
    if tracked {
        for c in SEPARATION_COLUMNS {
            header.push(',');
            header.push_str(c);
        }
    }
    header.push('\n');
    header
}

fn format_row(
    sim: &Simulation,
    protocol: &ShearProtocol,
    tracker: Option<&SeparationTracker>,
) -> String {
    let o = sim.observables();
    let tau = protocol.stress().at(o.time);
    let mut row = format!(
        "{},{},{},{},{},{},{},{},{},{},{},{},{}",
        o.time,
        o.strain,
        o.gamma_dot,
        o.height,
        tau,
        o.sigma[(0, 1)],
        -o.sigma[(1, 1)],
        -o.sigma[(0, 0)],
        -o.sigma[(2, 2)],
        o.pairs,
        o.kinetic_energy,
        o.stored_energy,
        o.dissipation_rate
    );
    if let Some(t) = tracker {
        use std::fmt::Write as _;
        for v in t.row(sim).values() {
            let _ = write!(row, ",{v}");
        }
    }
    row.push('\n');
    row
}

impl ShearRun {
    /// Starts a new run in `dir` (created; an existing run there is refused) from the packing
    /// `snap` (read from `packing`), under `scene` and `protocol`.
    pub fn start(
        dir: &Path,
        packing: &str,
        snap: &Snapshot,
        scene: &Scene,
        protocol: ShearProtocol,
    ) -> Result<ShearRun, ExperimentError> {
        protocol.validate()?;
        if dir.join(files::CHECKPOINT).exists() || dir.join(files::SERIES).exists() {
            return Err(io_err(
                dir,
                "already holds a run (series.csv or checkpoint.json): use --resume to continue it, \
                 or choose another --out folder",
            ));
        }
        let mut start = snap.clone();
        // The shear run starts its own clock and strain.
        start.time = 0.0;
        start.step = 0;
        start.cell.strain = 0.0;
        if start.cell.extra.len() > 3 {
            start.cell.extra[3] = 0.0;
        }
        let sim = Simulation::from_snapshot(
            packing,
            &start,
            scene,
            drive(scene, Some(protocol.stress())),
            numerics(scene)?,
        )?;
        // The folder is created only once the packing has been accepted.
        std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
        let tracker = SeparationTracker::start(&sim);
        let path = dir.join(files::SERIES);
        let header = series_header(true);
        let file = File::create(&path).map_err(|e| io_err(&path, e))?;
        let mut series = BufWriter::new(file);
        series
            .write_all(header.as_bytes())
            .map_err(|e| io_err(&path, e))?;
        let record = RunRecord {
            softdyn_version: softdyn_scene::SOFTDYN_VERSION.to_string(),
            scene: scene.clone(),
            protocol: protocol.clone(),
            packing: packing.to_string(),
            stop_reason: None,
            time: 0.0,
            strain: 0.0,
            steps: 0,
            wall_seconds: 0.0,
            rows: 0,
            failure: None,
            balance: None,
            inertial_transient: None,
        };
        let run = ShearRun {
            dir: dir.to_path_buf(),
            scene: scene.clone(),
            next_checkpoint: protocol.checkpoint_every,
            next_vtk: 0.0,
            protocol,
            sim,
            record,
            series,
            series_bytes: header.len() as u64,
            next_sample: 0,
            vtk_count: 0,
            window: VecDeque::new(),
            tracker: Some(tracker),
            last_checkpoint: None,
            vtk_times: Vec::new(),
            outputs_done_step: None,
            balance_before: None,
        };
        run.write_record()?;
        Ok(run)
    }

    /// Re-attaches to the run in `dir` at its last checkpoint: `series.csv` is cut back to the
    /// length recorded in the checkpoint, so the continued run writes the same bytes as an
    /// uninterrupted one.
    pub fn resume(dir: &Path) -> Result<ShearRun, ExperimentError> {
        let record_path = dir.join(files::RUN);
        let text = std::fs::read_to_string(&record_path).map_err(|e| io_err(&record_path, e))?;
        let record: RunRecord = serde_json::from_str(&text).map_err(|e| io_err(&record_path, e))?;
        let checkpoint = dir.join(files::CHECKPOINT);
        if !checkpoint.exists() {
            return Err(io_err(
                &checkpoint,
                "no checkpoint yet: the run was killed before its first checkpoint; start it again",
            ));
        }
        let snap = Snapshot::read(&checkpoint)?;
        let progress = snap.progress.clone().ok_or_else(|| {
            io_err(
                &checkpoint,
                "is not a shear checkpoint (no progress record)",
            )
        })?;
        let scene = record.scene.clone();
        let protocol = record.protocol.clone();
        let sim = Simulation::from_snapshot(
            &checkpoint.display().to_string(),
            &snap,
            &scene,
            drive(&scene, Some(protocol.stress())),
            numerics(&scene)?,
        )?;
        let tracker = match &progress.tracked_pairs {
            Some(records) => Some(
                SeparationTracker::from_records(&sim, records)
                    .map_err(|e| io_err(&checkpoint, e))?,
            ),
            None => None,
        };
        let path = dir.join(files::SERIES);
        // The series must be this run's (its header has the separation columns exactly when the
        // checkpoint tracks them): checked before anything is cut.
        let mut header = String::new();
        {
            use std::io::BufRead;
            let f = File::open(&path).map_err(|e| io_err(&path, e))?;
            std::io::BufReader::new(f)
                .read_line(&mut header)
                .map_err(|e| io_err(&path, e))?;
        }
        if header != series_header(tracker.is_some()) {
            return Err(io_err(
                &path,
                format!(
                    "has the header '{}', which does not match its checkpoint {} (which {} \
                     the separation columns): the folder mixes two runs; start the run again",
                    header.trim_end(),
                    checkpoint.display(),
                    if tracker.is_some() { "has" } else { "lacks" }
                ),
            ));
        }
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .open(&path)
            .map_err(|e| io_err(&path, e))?;
        let len = file.metadata().map_err(|e| io_err(&path, e))?.len();
        if len < progress.series_bytes {
            return Err(io_err(
                &path,
                format!(
                    "holds {len} bytes, fewer than the {} the checkpoint recorded",
                    progress.series_bytes
                ),
            ));
        }
        file.set_len(progress.series_bytes)
            .map_err(|e| io_err(&path, e))?;
        let mut file = file;
        use std::io::Seek;
        file.seek(std::io::SeekFrom::End(0))
            .map_err(|e| io_err(&path, e))?;
        // The arrest window is rebuilt from the series itself.
        let mut window = VecDeque::new();
        let text = std::fs::read_to_string(&path).map_err(|e| io_err(&path, e))?;
        for line in text.lines().skip(1) {
            let mut it = line.split(',');
            let t: f64 = it.next().and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
            let g: f64 = it.next().and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
            window.push_back((t, g));
        }
        let last_checkpoint = Some(snap.time);
        // The times of the snapshots before the checkpoint, from the collection (those written
        // after it by the killed session are written again); where the collection is missing
        // (a run of an older version), the times they were due at.
        let vtk_count = progress.extra.get(1).copied().unwrap_or(0.0) as u64;
        let mut vtk_times = std::fs::read_to_string(dir.join(vtk::DIR).join(vtk::PARTICLES_PVD))
            .map(|t| vtk::pvd_times(&t))
            .unwrap_or_default();
        let every = protocol.vtk_every.unwrap_or(0.0);
        vtk_times.truncate(vtk_count as usize);
        while (vtk_times.len() as u64) < vtk_count {
            vtk_times.push(vtk_times.len() as f64 * every);
        }
        let checkpoint_step = sim.step_count();
        // The counts at the checkpoint (those of `run.json` may be later, a killed session's).
        let balance_before = progress
            .extra
            .get(2..)
            .and_then(|x| BalanceRecord::from_extra(x, record.balance));
        let mut run = ShearRun {
            dir: dir.to_path_buf(),
            scene,
            next_checkpoint: progress.next_checkpoint_time,
            next_vtk: progress.extra.first().copied().unwrap_or(0.0),
            vtk_count,
            protocol,
            sim,
            record,
            series: BufWriter::new(file),
            series_bytes: progress.series_bytes,
            next_sample: progress.rows_written,
            window,
            tracker,
            last_checkpoint,
            vtk_times,
            // The checkpoint was written after its state's row and snapshot.
            outputs_done_step: Some(checkpoint_step),
            balance_before,
        };
        run.trim_window();
        Ok(run)
    }

    /// The simulation.
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// The run folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The protocol.
    pub fn protocol(&self) -> &ShearProtocol {
        &self.protocol
    }

    /// The `run.json` record as it stands (the failure of a step included).
    pub fn record(&self) -> &RunRecord {
        &self.record
    }

    /// The tracker of the pairs load-bearing at `t = 0` (`None` for a run resumed from a
    /// checkpoint written before it existed).
    pub fn separation(&self) -> Option<&SeparationTracker> {
        self.tracker.as_ref()
    }

    fn trim_window(&mut self) {
        let t = self.sim.time();
        while let Some(&(t0, _)) = self.window.front() {
            if t - t0 > self.protocol.arrest_window + 1e-9 && self.window.len() > 1 {
                self.window.pop_front();
            } else {
                break;
            }
        }
    }

    /// Brings the record's progress to the current state (`wall_seconds`: all sessions).
    fn update_record(&mut self, wall_seconds: f64) {
        self.record.time = self.sim.time();
        self.record.strain = self.sim.cell().strain();
        self.record.steps = self.sim.step_count();
        self.record.rows = self.next_sample;
        self.record.wall_seconds = wall_seconds;
        self.record.balance = self.balance_now();
    }

    /// The force-balance counts of the run so far (`None` with an inertial scheme).
    fn balance_now(&self) -> Option<BalanceRecord> {
        let stats = self.sim.balance_stats();
        (stats.steps > 0 || self.balance_before.is_some())
            .then(|| self.balance_before.unwrap_or_default().plus(&stats))
    }

    fn write_record(&self) -> Result<(), ExperimentError> {
        let path = self.dir.join(files::RUN);
        let mut bytes = serde_json::to_vec_pretty(&self.record).map_err(|e| io_err(&path, e))?;
        bytes.push(b'\n');
        write_atomic_bytes(&path, &bytes).map_err(|e| io_err(&path, e))
    }

    /// The row, ParaView snapshot and checkpoint due at the current state (time `t`), in
    /// that order (a checkpoint so holds the row of its own state).
    fn outputs_at(&mut self, t: f64, wall_seconds: f64) -> Result<(), ExperimentError> {
        let sample_t = self.next_sample as f64 * self.protocol.sample_every;
        if t >= sample_t {
            self.sample()?;
        }
        if let Some(every) = self.protocol.vtk_every
            && t >= self.next_vtk
        {
            self.write_vtk()?;
            self.next_vtk += every;
        }
        if t >= self.next_checkpoint {
            self.next_checkpoint += self.protocol.checkpoint_every;
            self.update_record(wall_seconds);
            self.checkpoint()?;
            self.write_record()?;
        }
        Ok(())
    }

    fn sample(&mut self) -> Result<(), ExperimentError> {
        let row = format_row(&self.sim, &self.protocol, self.tracker.as_ref());
        let path = self.dir.join(files::SERIES);
        self.series
            .write_all(row.as_bytes())
            .map_err(|e| io_err(&path, e))?;
        self.series_bytes += row.len() as u64;
        self.next_sample += 1;
        let o = self.sim.observables();
        if self.record.inertial_transient.is_none()
            && self.scene.numerics.particle_scheme == ParticleScheme::Scaled
            && o.kinetic_energy > INERTIAL_TRANSIENT_RATIO * o.stored_energy
        {
            self.record.inertial_transient = Some(InertialTransient {
                time: o.time,
                kinetic_energy: o.kinetic_energy,
                stored_energy: o.stored_energy,
            });
        }
        self.window.push_back((o.time, o.strain));
        self.trim_window();
        Ok(())
    }

    /// Writes a checkpoint: flushes `series.csv` to disk first, then the state with the
    /// series length it matches (atomically).
    pub fn checkpoint(&mut self) -> Result<(), ExperimentError> {
        let path = self.dir.join(files::SERIES);
        self.series.flush().map_err(|e| io_err(&path, e))?;
        self.series
            .get_ref()
            .sync_data()
            .map_err(|e| io_err(&path, e))?;
        let mut snap = self.sim.to_snapshot(&self.scene, StateKind::Checkpoint);
        snap.progress = Some(ProgressRecord {
            next_sample_time: self.next_sample as f64 * self.protocol.sample_every,
            rows_written: self.next_sample,
            series_bytes: self.series_bytes,
            next_checkpoint_time: self.next_checkpoint,
            extra: {
                // [next ParaView time, snapshots written, then the balance counts, if any].
                let mut extra = vec![self.next_vtk, self.vtk_count as f64];
                if let Some(b) = self.balance_now() {
                    extra.extend(b.to_extra());
                }
                extra
            },
            tracked_pairs: self.tracker.as_ref().map(SeparationTracker::to_records),
        });
        snap.write_atomic(self.dir.join(files::CHECKPOINT))?;
        self.last_checkpoint = Some(self.sim.time());
        Ok(())
    }

    fn arrested(&self) -> bool {
        if self.protocol.arrest_rate <= 0.0 {
            return false;
        }
        let t = self.sim.time();
        if t < 5.0 * self.protocol.beta + self.protocol.arrest_window {
            return false;
        }
        match (self.window.front(), self.window.back()) {
            (Some(&(t0, g0)), Some(&(t1, g1)))
                if t1 - t0 >= self.protocol.arrest_window * 0.999 =>
            {
                (g1 - g0) / (t1 - t0) < self.protocol.arrest_rate
            }
            _ => false,
        }
    }

    /// Writes the ParaView snapshot of now (particles and cell) and the two collections with
    /// every snapshot's time ([`crate::vtk`]).
    fn write_vtk(&mut self) -> Result<(), ExperimentError> {
        let dir = self.dir.join(vtk::DIR);
        std::fs::create_dir_all(&dir).map_err(|e| io_err(&dir, e))?;
        let k = self.vtk_count;
        let write = |name: &str, bytes: &[u8]| {
            let path = dir.join(name);
            write_atomic_bytes(&path, bytes).map_err(|e| io_err(&path, e))
        };
        write(&vtk::state_name(k), &vtk::particles_vtu(&self.sim))?;
        write(&vtk::cell_name(k), &vtk::cell_vtu(&self.sim))?;
        self.vtk_times.truncate(k as usize);
        self.vtk_times.push(self.sim.time());
        let list = |name: fn(u64) -> String| -> Vec<(f64, String)> {
            self.vtk_times
                .iter()
                .enumerate()
                .map(|(i, &t)| (t, name(i as u64)))
                .collect()
        };
        write(vtk::PARTICLES_PVD, &vtk::pvd(&list(vtk::state_name)))?;
        write(vtk::CELL_PVD, &vtk::pvd(&list(vtk::cell_name)))?;
        self.vtk_count += 1;
        Ok(())
    }

    /// Runs until a stop condition (or `max_steps` steps in this session, for tests), calling
    /// `progress` about every `progress_every` simulated `t_St`. Writes the final state and
    /// `run.json` when the run is over; on a failed step the last checkpoint stays valid and
    /// the error is returned.
    pub fn run(
        &mut self,
        max_steps: Option<u64>,
        progress_every: f64,
        progress: &mut dyn FnMut(&ShearProgress),
    ) -> Result<StopReason, ExperimentError> {
        let start = Instant::now();
        let wall_before = self.record.wall_seconds;
        let mut session_steps = 0u64;
        let mut next_progress = self.sim.time();
        let reason = loop {
            let t = self.sim.time();
            let step = self.sim.step_count();
            if self.outputs_done_step != Some(step) {
                self.outputs_at(t, wall_before + start.elapsed().as_secs_f64())?;
                self.outputs_done_step = Some(step);
            }
            if t >= next_progress {
                progress(&ShearProgress {
                    time: t,
                    t_max: self.protocol.t_max,
                    strain: self.sim.cell().strain(),
                    stop_strain: self.protocol.stop_strain,
                    session_steps,
                    session_seconds: start.elapsed().as_secs_f64(),
                });
                next_progress += progress_every;
            }
            if t >= self.protocol.t_max {
                break StopReason::TimeLimit;
            }
            if self.sim.cell().strain() >= self.protocol.stop_strain {
                break StopReason::StrainReached;
            }
            if self.arrested() {
                break StopReason::Arrested;
            }
            if max_steps.is_some_and(|m| session_steps >= m) {
                break StopReason::StepLimit;
            }
            if let Err(e) = self.sim.step() {
                // The failure goes into run.json with the state reached (the last good one,
                // with series.csv flushed up to it), so the folder says what happened.
                let path = self.dir.join(files::SERIES);
                self.series.flush().map_err(|e| io_err(&path, e))?;
                self.update_record(wall_before + start.elapsed().as_secs_f64());
                let implicit = self.scene.numerics.contact_scheme == ContactScheme::Implicit;
                self.record.failure = Some(RunFailure {
                    time: e.time,
                    step: e.step,
                    message: e.description(),
                    remedy: e.remedy(Some(implicit)),
                    smaller_dt_helps: e.smaller_dt_helps(),
                    checkpoint_time: self.last_checkpoint,
                });
                self.write_record()?;
                return Err(e.into());
            }
            if let Some(tracker) = &mut self.tracker {
                tracker.update(&self.sim);
            }
            session_steps += 1;
        };
        let path = self.dir.join(files::SERIES);
        self.series.flush().map_err(|e| io_err(&path, e))?;
        self.update_record(wall_before + start.elapsed().as_secs_f64());
        if reason != StopReason::StepLimit {
            self.record.stop_reason = Some(reason);
            let snap = self.sim.to_snapshot(&self.scene, StateKind::Final);
            snap.write_atomic(self.dir.join(files::FINAL))?;
        }
        self.write_record()?;
        Ok(reason)
    }
}
