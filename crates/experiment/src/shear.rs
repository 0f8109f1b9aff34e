//! The creep experiment (paper, Sec. IV): a step of shear stress at constant normal stress.
//!
//! A run folder holds:
//! - `series.csv`: one row every `sample_every` (at `t = k sample_every`), the columns of the
//!   protocol's observables ([`crate::protocol::Protocol::observables`]), then the separation
//!   columns of the pairs load-bearing at `t = 0` ([`crate::separation::SeparationTracker`],
//!   updated after every step; absent in runs started before they existed, which resume
//!   without them);
//! - `checkpoint.json`: the full state every `checkpoint_every` of simulated time (atomic), with
//!   the length of `series.csv` it matches; `--resume` cuts `series.csv` back to that length and
//!   continues bit for bit;
//! - `final.json`: the state at the end (a packing that can be sheared again);
//! - `run.json`: scene, protocol, softdyn version, wall time, steps, why the run stopped;
//! - optional ParaView snapshots in `vtk/` ([`crate::vtk`]: `.vtu` files and `.pvd`
//!   collections with the simulated times).
//!
//! The file names are [`softdyn_scene::run_folder`]'s. The run stops at `t_max` or when its
//! protocol says so ([`crate::protocol::Protocol::stop`]; the creep test: at `stop_strain`, or
//! when the material has arrested).

use crate::error::ExperimentError;
use crate::observe::{self, Observable};
use crate::protocol::{Creep, ImposedRate, Oscillation, Protocol, StressRamp};
pub use crate::record::{
    BalanceRecord, INERTIAL_TRANSIENT_RATIO, InertialTransient, RunFailure, RunRecord, StopReason,
};
use crate::separation::SeparationTracker;
use crate::simulation::{Simulation, numerics};
use crate::vtk;
use serde::{Deserialize, Serialize};
use softdyn_scene::run_folder as files;
use softdyn_scene::{
    ContactScheme, ParticleScheme, ProgressRecord, ProtocolKind, Scene, Snapshot, StateKind,
    write_atomic_bytes,
};
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The protocol of a shear run as its `run.json` records it: the scene's `[protocol]`
/// (`softdyn_scene::Protocol`, possibly overridden) plus the run's own output settings
/// (`vtk_every`). A second type rather than the scene's because the record must read every
/// `run.json` written so far and carries keys that are not the scene's; a creep record is
/// written exactly as before the other protocols existed (no `kind`, no other kind's keys).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShearProtocol {
    /// Creep: final shear stress `tau_f / P`.
    pub tau: f64,
    /// Creep: rise time `beta` in `t_St`.
    pub beta: f64,
    /// Longest simulated time, in `t_St`.
    pub t_max: f64,
    /// Interval between rows of `series.csv`, in `t_St`.
    pub sample_every: f64,
    /// Creep and rate: the strain at which the run stops.
    pub stop_strain: f64,
    /// Creep: arrest threshold on the mean strain rate, in `1/t_St` (0 disables).
    pub arrest_rate: f64,
    /// Creep: arrest window, in `t_St`.
    pub arrest_window: f64,
    /// Checkpoint interval, in simulated `t_St`.
    pub checkpoint_every: f64,
    /// VTK snapshot interval in `t_St` (`None`: no snapshots).
    pub vtk_every: Option<f64>,
    /// The experiment (absent in `run.json`: the creep test).
    #[serde(default, skip_serializing_if = "ProtocolKind::is_creep")]
    pub kind: ProtocolKind,
    /// Rate: the imposed shear rate, `1/t_St`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_rate: Option<f64>,
    /// Rate: at constant volume (the height held) instead of constant `P`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub constant_volume: bool,
    /// Stress ramp: the lowest shear stress, `P`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau_min: Option<f64>,
    /// Stress ramp: the highest shear stress, `P`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau_max: Option<f64>,
    /// Stress ramp: the duration of each half of the ramp, `t_St`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ramp_time: Option<f64>,
    /// Oscillatory: the strain amplitude `gamma0`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<f64>,
    /// Oscillatory: the angular frequency, `1/t_St`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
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
            kind: p.kind,
            shear_rate: p.shear_rate,
            constant_volume: p.constant_volume,
            tau_min: p.tau_min,
            tau_max: p.tau_max,
            ramp_time: p.ramp_time,
            amplitude: p.amplitude,
            omega: p.omega,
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
        let required = |name: &str, v: Option<f64>| {
            let v = v.ok_or_else(|| {
                ExperimentError::Scene(format!(
                    "protocol.{name} is required by protocol.kind = \"{}\"",
                    self.kind
                ))
            })?;
            check(name, v, v > 0.0)
        };
        match self.kind {
            ProtocolKind::Creep => Ok(()),
            ProtocolKind::Rate => required("shear_rate", self.shear_rate),
            ProtocolKind::StressRamp => {
                required("tau_min", self.tau_min)?;
                required("tau_max", self.tau_max)?;
                required("ramp_time", self.ramp_time)
            }
            ProtocolKind::Oscillatory => {
                required("amplitude", self.amplitude)?;
                required("omega", self.omega)
            }
        }
    }

    /// The experiment this record describes.
    pub fn experiment(&self) -> Box<dyn Protocol> {
        let value = |v: Option<f64>| v.unwrap_or(f64::NAN);
        match self.kind {
            ProtocolKind::Creep => Box::new(Creep::new(self)),
            ProtocolKind::Rate => Box::new(ImposedRate {
                shear_rate: value(self.shear_rate),
                constant_volume: self.constant_volume,
                stop_strain: self.stop_strain,
            }),
            ProtocolKind::StressRamp => Box::new(StressRamp {
                tau_min: value(self.tau_min),
                tau_max: value(self.tau_max),
                ramp_time: value(self.ramp_time),
            }),
            ProtocolKind::Oscillatory => Box::new(Oscillation {
                amplitude: value(self.amplitude),
                omega: value(self.omega),
            }),
        }
    }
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
    /// Rows written so far.
    next_sample: u64,
    /// With the adaptive step: the time of the next row (the first row at or after each
    /// multiple of `sample_every`; steps longer than `sample_every` skip the multiples they
    /// cross). `None` with a fixed step, whose `k`-th row is due at `k sample_every`.
    next_sample_time: Option<f64>,
    next_checkpoint: f64,
    next_vtk: f64,
    vtk_count: u64,
    /// The experiment: what drives the cell, when the run stops.
    experiment: Box<dyn Protocol>,
    /// The columns of `series.csv` before the separation columns, chosen by the experiment.
    observables: Vec<Box<dyn Observable>>,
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

fn io_err(path: &Path, e: impl std::fmt::Display) -> ExperimentError {
    ExperimentError::Io {
        file: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The observables of a run's series before the tracker's: the experiment's, then the step
/// taken when the step is adaptive.
fn run_observables(experiment: &dyn Protocol, scene: &Scene) -> Vec<Box<dyn Observable>> {
    let mut v = experiment.observables();
    if scene.numerics.tolerance.is_some() {
        v.push(Box::new(observe::TimeStep));
    }
    v
}

/// The columns of a series: the experiment's observables, then the tracker's.
fn columns<'a>(
    observables: &'a [Box<dyn Observable>],
    tracker: Option<&'a SeparationTracker>,
) -> impl Iterator<Item = &'a dyn Observable> {
    observables
        .iter()
        .map(|o| o.as_ref())
        .chain(tracker.map(|t| t as &dyn Observable))
}

/// Opens the `series.csv` of a resumed run at `path` for appending, cut back to the
/// `series_bytes` its checkpoint recorded, after checking that its header is
/// `expected_header` (the separation columns present exactly when the checkpoint `checkpoint`
/// tracks them, `tracked`) and that it is not shorter than the checkpoint says: a folder that
/// mixes two runs is refused before anything is cut.
fn reopen_series(
    path: &Path,
    expected_header: &str,
    checkpoint: &Path,
    tracked: bool,
    series_bytes: u64,
) -> Result<File, ExperimentError> {
    // The series must be this run's (its header has the separation columns exactly when the
    // checkpoint tracks them): checked before anything is cut.
    let mut header = String::new();
    {
        use std::io::BufRead;
        let f = File::open(path).map_err(|e| io_err(path, e))?;
        std::io::BufReader::new(f)
            .read_line(&mut header)
            .map_err(|e| io_err(path, e))?;
    }
    if header != expected_header {
        return Err(io_err(
            path,
            format!(
                "has the header '{}', which does not match its checkpoint {} (which {} \
                 the separation columns): the folder mixes two runs; start the run again",
                header.trim_end(),
                checkpoint.display(),
                if tracked { "has" } else { "lacks" }
            ),
        ));
    }
    let file = OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .map_err(|e| io_err(path, e))?;
    let len = file.metadata().map_err(|e| io_err(path, e))?.len();
    if len < series_bytes {
        return Err(io_err(
            path,
            format!(
                "holds {len} bytes, fewer than the {} the checkpoint recorded",
                series_bytes
            ),
        ));
    }
    file.set_len(series_bytes).map_err(|e| io_err(path, e))?;
    let mut file = file;
    use std::io::Seek;
    file.seek(std::io::SeekFrom::End(0))
        .map_err(|e| io_err(path, e))?;
    Ok(file)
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
        let experiment = protocol.experiment();
        let mut sim = Simulation::from_snapshot(
            packing,
            &start,
            scene,
            experiment.drive(scene),
            numerics(scene)?,
        )?;
        sim.set_step_control(scene, None)?;
        experiment.start(&mut sim)?;
        // The folder is created only once the packing has been accepted.
        std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
        let tracker = SeparationTracker::start(&sim);
        let path = dir.join(files::SERIES);
        let observables = run_observables(experiment.as_ref(), scene);
        let header = observe::header(columns(&observables, Some(&tracker)));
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
            packing_sha256: None,
            packing_bytes: None,
            step_control: None,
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
            next_sample_time: scene.numerics.tolerance.map(|_| 0.0),
            vtk_count: 0,
            experiment,
            observables,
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
        let mut experiment = protocol.experiment();
        let mut sim = Simulation::from_snapshot(
            &checkpoint.display().to_string(),
            &snap,
            &scene,
            experiment.drive(&scene),
            numerics(&scene)?,
        )?;
        sim.set_step_control(&scene, progress.step_control)?;
        let tracker = match &progress.tracked_pairs {
            Some(records) => Some(
                SeparationTracker::from_records(&sim, records)
                    .map_err(|e| io_err(&checkpoint, e))?,
            ),
            None => None,
        };
        let observables = run_observables(experiment.as_ref(), &scene);
        let path = dir.join(files::SERIES);
        let file = reopen_series(
            &path,
            &observe::header(columns(&observables, tracker.as_ref())),
            &checkpoint,
            tracker.is_some(),
            progress.series_bytes,
        )?;
        // What the experiment notes of the rows (the creep's arrest window) is rebuilt from
        // the series itself.
        let text = std::fs::read_to_string(&path).map_err(|e| io_err(&path, e))?;
        let rows: Vec<(f64, f64)> = text
            .lines()
            .skip(1)
            .map(|line| {
                let mut it = line.split(',');
                let t: f64 = it.next().and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
                let g: f64 = it.next().and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
                (t, g)
            })
            .collect();
        experiment.on_resume(&rows, sim.time());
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
        // The row schedule: the saved time of the next row with the adaptive step.
        let next_sample_time = scene.numerics.tolerance.map(|_| progress.next_sample_time);
        let run = ShearRun {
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
            next_sample_time,
            experiment,
            observables,
            tracker,
            last_checkpoint,
            vtk_times,
            // The checkpoint was written after its state's row and snapshot.
            outputs_done_step: Some(checkpoint_step),
            balance_before,
        };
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

    /// Records the SHA-256 (lowercase hex) and the size in bytes of the packing file the run
    /// started from, beside its path in `run.json` (written at once), so that a later look can
    /// tell whether that file has changed since.
    pub fn set_packing_digest(
        &mut self,
        sha256: String,
        bytes: u64,
    ) -> Result<(), ExperimentError> {
        self.record.packing_sha256 = Some(sha256);
        self.record.packing_bytes = Some(bytes);
        self.write_record()
    }

    /// The tracker of the pairs load-bearing at `t = 0` (`None` for a run resumed from a
    /// checkpoint written before it existed).
    pub fn separation(&self) -> Option<&SeparationTracker> {
        self.tracker.as_ref()
    }

    /// Brings the record's progress to the current state (`wall_seconds`: all sessions).
    fn update_record(&mut self, wall_seconds: f64) {
        self.record.time = self.sim.time();
        self.record.strain = self.sim.cell().strain();
        self.record.steps = self.sim.step_count();
        self.record.rows = self.next_sample;
        self.record.wall_seconds = wall_seconds;
        self.record.balance = self.balance_now();
        self.record.step_control = self.sim.step_control_record();
    }

    /// The time the next row is due at (see [`ShearRun::next_sample_time`]).
    fn sample_due(&self) -> f64 {
        self.next_sample_time
            .unwrap_or(self.next_sample as f64 * self.protocol.sample_every)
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
        if t >= self.sample_due() {
            self.sample()?;
            if self.next_sample_time.is_some() {
                let every = self.protocol.sample_every;
                self.next_sample_time = Some(((t / every).floor() + 1.0) * every);
            }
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
        let row = observe::row(&self.sim, columns(&self.observables, self.tracker.as_ref()));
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
        self.experiment.on_row(o.time, o.strain, self.sim.time());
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
            next_sample_time: self.sample_due(),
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
            step_control: self.sim.step_control_record(),
        });
        snap.write_atomic(self.dir.join(files::CHECKPOINT))?;
        self.last_checkpoint = Some(self.sim.time());
        Ok(())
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
            if let Some(reason) = self.experiment.stop(t, self.sim.cell().strain()) {
                break reason;
            }
            // A stop requested from outside (a signal) ends the session here, as a step limit.
            if max_steps.is_some_and(|m| session_steps >= m) || crate::interrupt::requested() {
                break StopReason::StepLimit;
            }
            self.experiment.before_step(&mut self.sim);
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
