//! `softdyn.Packing` (a state file: packing, checkpoint or final state), `softdyn.Cell`,
//! `softdyn.load` and `softdyn.prepare`.

use super::convert::{experiment_error, run_error, scene_error, state_error, to_py};
use super::progress::Bar;
use super::scene::{PyScene, warn_all};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use softdyn_experiment::{ExperimentError, Simulation, drive, interrupt, numerics};
use softdyn_packing::{PackingSummary, Progress, Stage};
use softdyn_scene::{ContactScheme, ParticleScheme, Scene, Snapshot, StateKind};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Condvar, Mutex, OnceLock};
use std::time::{Duration, Instant};

/// How often a call that runs in the pool looks at Python's signals (Ctrl-C) and progress.
const POLL: Duration = Duration::from_millis(100);

/// A simulation state: a packing from `prepare`, or the checkpoint or final state of a shear
/// run (`softdyn.load` reads any). Arrays are copies, in the reduced units of `docs/model.md`
/// (lengths in d, times in t_St).
#[pyclass(module = "softdyn", name = "Packing", frozen)]
pub struct PyPacking {
    /// The state.
    pub snap: Snapshot,
    /// The file it was read from or last saved to.
    pub path: Mutex<Option<PathBuf>>,
    /// What `prepare` reported (for a packing prepared in this session).
    pub preparation: Option<serde_json::Value>,
    summary: OnceLock<PackingSummary>,
}

impl PyPacking {
    /// A state read from, or written to, `path` (`None`: in memory only).
    pub fn new(snap: Snapshot, path: Option<PathBuf>) -> Self {
        PyPacking {
            snap,
            path: Mutex::new(path),
            preparation: None,
            summary: OnceLock::new(),
        }
    }

    /// The file it came from, as a label for `run.json` (`(python)` for a packing never saved).
    pub fn label(&self) -> String {
        self.path
            .lock()
            .ok()
            .and_then(|p| p.as_ref().map(|p| p.display().to_string()))
            .unwrap_or_else(|| "(python)".to_owned())
    }

    fn vectors<'py>(
        &self,
        py: Python<'py>,
        pick: impl Fn(&softdyn_scene::ParticleRecord) -> [f64; 3],
    ) -> Bound<'py, PyArray2<f64>> {
        rows(py, self.snap.particles.iter().map(pick))
    }
}

/// An `(n, 3)` array of the rows.
fn rows<'py>(py: Python<'py>, it: impl Iterator<Item = [f64; 3]>) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = it.flat_map(|r| r.into_iter()).collect();
    let n = flat.len() / 3;
    Array2::from_shape_vec((n, 3), flat)
        .unwrap_or_else(|_| Array2::zeros((0, 3)))
        .into_pyarray(py)
}

/// Reads the state file `path` (packing, checkpoint or final state).
pub fn read_state(py: Python<'_>, path: &Path) -> PyResult<PyPacking> {
    let snap = Snapshot::read(path).map_err(|e| state_error(py, &e.to_string()))?;
    Ok(PyPacking::new(snap, Some(path.to_path_buf())))
}

#[pymethods]
impl PyPacking {
    /// Particle centres, an `(N, 3)` array, in d, inside the primary cell.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.vectors(py, |p| p.position)
    }

    /// Particle velocities, `(N, 3)`, in d / t_St.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.vectors(py, |p| p.velocity)
    }

    /// Particle spins, `(N, 3)`, in 1 / t_St.
    #[getter]
    fn spins<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.vectors(py, |p| p.spin)
    }

    /// Particle radii, `(N,)`, in d.
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let r: Vec<f64> = self.snap.particles.iter().map(|p| p.radius).collect();
        r.into_pyarray(py)
    }

    /// The pairs within the cut-off and their states: a dict of arrays, `i`, `j` (particle
    /// indices, `i < j`), `gap` (h, d), `delta_t`, `theta`, `branch` (`(M, 3)`), `gap_rate`.
    #[getter]
    fn pairs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let p = &self.snap.pairs;
        let d = pyo3::types::PyDict::new(py);
        let ints = |f: fn(&softdyn_scene::PairRecord) -> usize| -> Vec<i64> {
            p.iter().map(|x| f(x) as i64).collect()
        };
        d.set_item("i", ints(|x| x.i).into_pyarray(py))?;
        d.set_item("j", ints(|x| x.j).into_pyarray(py))?;
        d.set_item(
            "gap",
            p.iter().map(|x| x.gap).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item("delta_t", rows(py, p.iter().map(|x| x.delta_t)))?;
        d.set_item("theta", rows(py, p.iter().map(|x| x.theta)))?;
        d.set_item("branch", rows(py, p.iter().map(|x| x.branch)))?;
        d.set_item(
            "gap_rate",
            p.iter()
                .map(|x| x.gap_rate)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        Ok(d)
    }

    /// The Lees-Edwards cell: sides, offset, strain and rates.
    #[getter]
    fn cell(&self) -> PyCell {
        let c = &self.snap.cell;
        PyCell {
            lx: c.lx,
            height: c.height,
            lz: c.lz,
            offset: c.offset,
            strain: c.strain,
            gamma_dot: c.gamma_dot,
            height_rate: c.height_rate,
        }
    }

    /// What `softdyn prepare` prints of a packing (packing fraction, cell, coordination, mean
    /// gap of the load-bearing pairs, residual stresses, kinetic energy), computed by
    /// `softdyn_packing::summarize` from the state.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        if self.summary.get().is_none() {
            let scene = &self.snap.scene;
            let sim = Simulation::from_snapshot(
                &self.label(),
                &self.snap,
                scene,
                drive(scene, None),
                numerics(scene).map_err(|e| experiment_error(py, &e))?,
            )
            .map_err(|e| experiment_error(py, &e))?;
            let _ = self.summary.set(softdyn_packing::summarize(&sim));
        }
        to_py(py, &self.summary.get())
    }

    /// For a packing prepared in this session, how the preparation went (simulated times,
    /// steps, wall time); `None` otherwise.
    #[getter]
    fn preparation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        super::convert::json_to_py(
            py,
            self.preparation
                .as_ref()
                .unwrap_or(&serde_json::Value::Null),
        )
    }

    /// The full scene the state was made with.
    #[getter]
    fn scene(&self) -> PyScene {
        PyScene {
            inner: self.snap.scene.clone(),
        }
    }

    /// `"packing"`, `"checkpoint"` or `"final"`.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.snap.kind {
            StateKind::Packing => "packing",
            StateKind::Checkpoint => "checkpoint",
            StateKind::Final => "final",
        }
    }

    /// Number of particles N.
    #[getter]
    fn n(&self) -> usize {
        self.snap.particles.len()
    }

    /// Simulated time, in t_St (0 for a packing).
    #[getter]
    fn time(&self) -> f64 {
        self.snap.time
    }

    /// Steps taken to reach `time`.
    #[getter]
    fn step(&self) -> u64 {
        self.snap.step
    }

    /// Seed of the random loose configuration of this state's history.
    #[getter]
    fn seed(&self) -> u64 {
        self.snap.seed
    }

    /// The softdyn version that wrote the state.
    #[getter]
    fn softdyn_version(&self) -> String {
        self.snap.softdyn_version.clone()
    }

    /// The file the state was read from or last saved to (`None`: in memory only).
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        self.path.lock().ok().and_then(|p| p.clone())
    }

    /// Writes the state file (JSON, every number bit for bit, atomically), as `softdyn
    /// prepare --out` does; `softdyn shear --packing PATH` and `softdyn.load` read it.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| state_error(py, &format!("cannot create '{}': {e}", dir.display())))?;
        }
        self.snap
            .write_atomic(&path)
            .map_err(|e| state_error(py, &e.to_string()))?;
        if let Ok(mut p) = self.path.lock() {
            *p = Some(path);
        }
        Ok(())
    }

    /// The `copies x copies x copies` periodic replica of this state in a cell `copies` times
    /// as large in each direction, every pair's contact state copied (`softdyn tile`): the same
    /// packing fraction, stress and gaps at `copies^3` times the particles. In memory until
    /// saved; a checkpoint cannot be tiled (a `StateError` says so).
    fn tile(&self, py: Python<'_>, copies: usize) -> PyResult<PyPacking> {
        let big = softdyn_packing::tile(&self.snap, copies)
            .map_err(|e| state_error(py, &format!("{}: {e}", self.label())))?;
        Ok(PyPacking::new(big, None))
    }

    fn __repr__(&self) -> String {
        let c = &self.snap.cell;
        let path = self
            .path()
            .map_or(String::new(), |p| format!(", path='{}'", p.display()));
        format!(
            "Packing(kind='{}', n={}, cell=({:.4}, {:.4}, {:.4}), strain={}, time={}{path})",
            self.kind(),
            self.n(),
            c.lx,
            c.height,
            c.lz,
            c.strain,
            self.snap.time
        )
    }
}

/// The Lees-Edwards periodic cell `lx x height x lz` of a state (lengths in d).
#[pyclass(module = "softdyn", name = "Cell", frozen, get_all)]
pub struct PyCell {
    /// Length along the flow direction x.
    pub lx: f64,
    /// Height H along the gradient direction y.
    pub height: f64,
    /// Length along the vorticity direction z.
    pub lz: f64,
    /// Lees-Edwards offset of the image one cell above.
    pub offset: f64,
    /// Shear strain gamma since the start of the run.
    pub strain: f64,
    /// Shear rate, 1 / t_St.
    pub gamma_dot: f64,
    /// Rate of the height, d / t_St.
    pub height_rate: f64,
}

#[pymethods]
impl PyCell {
    /// The sides `(lx, height, lz)`.
    #[getter]
    fn sides(&self) -> (f64, f64, f64) {
        (self.lx, self.height, self.lz)
    }

    /// The volume `lx height lz`.
    #[getter]
    fn volume(&self) -> f64 {
        self.lx * self.height * self.lz
    }

    fn __repr__(&self) -> String {
        format!(
            "Cell(lx={}, height={}, lz={}, strain={}, offset={})",
            self.lx, self.height, self.lz, self.strain, self.offset
        )
    }
}

/// Reads a state file: a packing (`softdyn prepare`), or a run's `checkpoint.json` or
/// `final.json`.
#[pyfunction]
pub fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyPacking> {
    read_state(py, &path)
}

/// The lightest particles the compaction can resolve: `softdyn prepare` refuses a scene with
/// `ti < 10 dt_compaction` before any work (the rule of the CLI's `check_compaction_ti`,
/// which lives in the CLI only; the same test here).
fn check_compaction_ti(py: Python<'_>, scene: &Scene) -> PyResult<()> {
    let m = &scene.material;
    if scene.numerics.particle_scheme == ParticleScheme::Overdamped {
        return Ok(());
    }
    let dt = softdyn_packing::COMPACTION_DT_OVER_TM * m.t_m();
    if m.ti < 10.0 * dt {
        return Err(scene_error(
            py,
            &format!(
                "cannot prepare this scene: material.ti = {} is too small: prepare compacts \
                 the loose box with a time step of {} t_M = {dt:e} t_St, and the particles' \
                 inertia needs a time step of at most t_i / 10: raise material.ti to at least \
                 {:e} (the paper: 0.1)",
                m.ti,
                softdyn_packing::COMPACTION_DT_OVER_TM,
                10.0 * dt
            ),
            Some("material.ti"),
        ));
    }
    Ok(())
}

/// The progress line of a preparation (as the CLI's).
fn progress_text(p: &Progress) -> String {
    let stage = match p.stage {
        Stage::Compaction => "compaction",
        Stage::Relaxation => "relaxation",
    };
    format!(
        "{stage} t={:.2} |p_yy-P|/P={:.1e} KE/N={:.1e} phi={:.4}",
        p.time, p.stress_error, p.kinetic_energy, p.packing_fraction
    )
}

/// Prepares a dense static packing under the normal stress P (`softdyn prepare`): a random
/// loose configuration of the scene, compressed by P alone, relaxed under the scene's
/// parameters until static. With `out`, the packing is also written there (the state file
/// `softdyn shear --packing` reads). Releases the GIL; Ctrl-C stops it at the next step
/// (`KeyboardInterrupt`, nothing written); `progress`: a tqdm bar (None: when tqdm is
/// installed).
#[pyfunction]
#[pyo3(signature = (scene, out = None, *, progress = None))]
pub fn prepare(
    py: Python<'_>,
    scene: PyRef<'_, PyScene>,
    out: Option<PathBuf>,
    progress: Option<bool>,
) -> PyResult<PyPacking> {
    let scene = scene.inner.clone();
    scene.check_preparable().map_err(|e| {
        scene_error(
            py,
            &format!("cannot prepare this scene: {e}"),
            Some(e.key.as_str()),
        )
    })?;
    check_compaction_ti(py, &scene)?;
    let mut warnings = scene.warnings();
    warnings.extend(scene.prepare_warnings());
    warn_all(py, &warnings)?;
    if let Some(dir) = out
        .as_ref()
        .and_then(|o| o.parent())
        .filter(|d| !d.as_os_str().is_empty())
    {
        std::fs::create_dir_all(dir)
            .map_err(|e| state_error(py, &format!("cannot create '{}': {e}", dir.display())))?;
    }
    let mut bar = Bar::new(py, "prepare", progress, false)?;
    let latest: Arc<Mutex<Option<String>>> = Arc::new(Mutex::new(None));
    let start = Instant::now();
    let mut interrupted: Option<PyErr> = None;
    let result = std::thread::scope(|s| {
        // Set when the worker is done (and notified), so the wait below ends at once.
        let done = Arc::new((Mutex::new(false), Condvar::new()));
        let seen = Arc::clone(&latest);
        let finished = Arc::clone(&done);
        let scene = &scene;
        let worker = s.spawn(move || {
            let r = super::pool().install(|| {
                softdyn_packing::prepare(scene, &mut |p: &Progress| {
                    if let Ok(mut l) = seen.lock() {
                        *l = Some(progress_text(p));
                    }
                })
            });
            let (flag, cv) = &*finished;
            if let Ok(mut f) = flag.lock() {
                *f = true;
            }
            cv.notify_all();
            r
        });
        loop {
            let over = py.detach(|| {
                let (flag, cv) = &*done;
                let Ok(f) = flag.lock() else { return true };
                match cv.wait_timeout_while(f, POLL, |f| !*f) {
                    Ok((f, _)) => *f,
                    Err(_) => true,
                }
            });
            if over || worker.is_finished() {
                break;
            }
            if interrupted.is_none()
                && let Err(e) = py.check_signals()
            {
                // Stop at the next step boundary; the worker then returns.
                interrupt::request();
                interrupted = Some(e);
            }
            let text = latest.lock().ok().and_then(|l| l.clone());
            if let Some(t) = text {
                bar.set(py, 0.0, &t)?;
            }
        }
        Ok::<_, PyErr>(py.detach(|| worker.join()))
    });
    bar.close(py);
    if interrupted.is_some() {
        interrupt::clear();
    }
    let result = result?.map_err(|_| run_error(py, "the preparation panicked"))?;
    if let Some(e) = interrupted {
        return Err(if e.is_instance_of::<PyKeyboardInterrupt>(py) {
            PyKeyboardInterrupt::new_err(match &result {
                Err(ExperimentError::Interrupted(m)) => format!("{m}; nothing was written"),
                _ => "the preparation was interrupted; nothing was written".to_owned(),
            })
        } else {
            e
        });
    }
    let prepared = result.map_err(|e| prepare_failure(py, &scene, &e))?;
    let wall = start.elapsed().as_secs_f64();
    let snap = prepared.simulation.to_snapshot(&scene, StateKind::Packing);
    if let Some(path) = &out {
        snap.write_atomic(path)
            .map_err(|e| state_error(py, &e.to_string()))?;
    }
    let mut packing = PyPacking::new(snap, out);
    packing.preparation = Some(serde_json::json!({
        "compaction_time": prepared.compaction_time,
        "relaxation_time": prepared.relaxation_time,
        "steps": prepared.steps,
        "compaction_dt_over_tm": prepared.compaction_dt_over_tm,
        "wall_seconds": wall,
    }));
    let _ = packing.summary.set(prepared.summary);
    Ok(packing)
}

/// The error of a failed preparation (a failed step with its cause and remedy, as the CLI
/// gives it).
fn prepare_failure(py: Python<'_>, scene: &Scene, e: &ExperimentError) -> PyErr {
    match e {
        ExperimentError::Step(step) => {
            let implicit =
                (scene.numerics.contact_scheme == ContactScheme::Implicit).then_some(true);
            run_error(
                py,
                &format!(
                    "preparation failed: {}\n  {}\n  Nothing was written: prepare again with \
                     the change.",
                    step.description(),
                    step.remedy(implicit)
                ),
            )
        }
        other => experiment_error(py, other),
    }
}
