//! `softdyn.shear`, `softdyn.resume`, `softdyn.Run` (a run folder) and `softdyn.analyze`: the
//! shear run of `softdyn_experiment::shear::ShearRun` in its folder, driven in chunks of steps
//! with the GIL released, Ctrl-C checked between chunks.

use super::convert::{experiment_error, json_to_py, run_error, to_py};
use super::progress::Bar;
use super::scene::{PyScene, kwargs_keys, warn_all};
use super::state::{PyPacking, read_state};
use crate::keys::Scope;
use numpy::IntoPyArray;
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use softdyn_analysis::plot::{PlotOptions, gamma_figure};
use softdyn_analysis::{DeltaOptions, Series, t_sep_eq5};
use softdyn_experiment::shear::{RunRecord, ShearProtocol, ShearRun, StopReason};
use softdyn_experiment::{ExperimentError, interrupt};
use softdyn_scene::run_folder as files;
use softdyn_scene::{ContactScheme, Snapshot};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Wall time of one chunk of steps between two looks at Python's signals and the progress bar.
const CHUNK_TARGET: Duration = Duration::from_millis(200);
/// Steps of the first chunk (the next ones are sized to [`CHUNK_TARGET`]).
const FIRST_CHUNK: u64 = 32;

/// The keys `shear` may set, and why the others are refused.
const SHEAR_SCOPE: Scope<'static> = Scope {
    sections: Some(&["numerics", "protocol"]),
    refusal: "the material, modes, system and prepare keys belong to the packing (a shear runs \
              under the packing's own scene, as `softdyn shear` does): prepare a new packing \
              from scene.replace(...)",
};

/// The name of a stop reason as in `run.json`.
fn reason_name(r: StopReason) -> &'static str {
    match r {
        StopReason::TimeLimit => "time-limit",
        StopReason::StrainReached => "strain-reached",
        StopReason::Arrested => "arrested",
        StopReason::StepLimit => "step-limit",
    }
}

/// Runs `run` to its end in chunks of steps (each on the pool, the GIL released), looking at
/// Python's signals and moving the bar between chunks. On Ctrl-C (or a stop requested through
/// `softdyn_experiment::interrupt`) a checkpoint of the state reached is written and
/// `KeyboardInterrupt` raised: the folder is resumable (`softdyn.resume`, `softdyn shear
/// --resume`).
fn drive(py: Python<'_>, run: &mut ShearRun, progress: Option<bool>) -> PyResult<StopReason> {
    let mut bar = Bar::new(py, "shear", progress, true)?;
    let result = drive_chunks(py, run, &mut bar);
    bar.close(py);
    result
}

fn drive_chunks(py: Python<'_>, run: &mut ShearRun, bar: &mut Bar) -> PyResult<StopReason> {
    let mut chunk = FIRST_CHUNK;
    loop {
        let t0 = Instant::now();
        let result = py
            .detach(|| super::pool().install(|| run.run(Some(chunk), f64::INFINITY, &mut |_| {})));
        let elapsed = t0.elapsed();
        match result {
            Err(e) => return Err(failure(py, run, &e)),
            Ok(StopReason::StepLimit) => {}
            Ok(reason) => {
                bar.set(py, 1.0, reason_name(reason))?;
                return Ok(reason);
            }
        }
        let (t, strain) = (run.simulation().time(), run.simulation().cell().strain());
        let p = run.protocol();
        let done = (t / p.t_max).max(strain / p.stop_strain);
        bar.set(py, done, &format!("t={t:.2}/{} gamma={strain:.4}", p.t_max))?;
        let signal = py.check_signals().err();
        let requested = interrupt::requested();
        if signal.is_some() || requested {
            interrupt::clear();
            run.checkpoint().map_err(|e| experiment_error(py, &e))?;
            let dir = run.dir().display().to_string();
            let msg = format!(
                "shear interrupted at t = {t} t_St (strain {strain}): a checkpoint of this state \
                 is in '{dir}', which softdyn.resume('{dir}') or `softdyn shear --resume {dir}` \
                 continues"
            );
            return Err(match signal {
                Some(e) if !e.is_instance_of::<PyKeyboardInterrupt>(py) => e,
                _ => PyKeyboardInterrupt::new_err(msg),
            });
        }
        // The next chunk sized to the target wall time, growing at most 4x at a time.
        let secs = elapsed.as_secs_f64().max(1e-6);
        let scaled = (chunk as f64 * CHUNK_TARGET.as_secs_f64() / secs) as u64;
        chunk = scaled.clamp(8, chunk.saturating_mul(4)).min(1 << 24);
    }
}

/// The error of a run that stopped on `e`: a failed step with its cause and remedy, and where
/// the last good state is.
fn failure(py: Python<'_>, run: &ShearRun, e: &ExperimentError) -> PyErr {
    let dir = run.dir().display();
    let (ExperimentError::Step(_), Some(f)) = (e, run.record().failure.as_ref()) else {
        return experiment_error(py, e);
    };
    let last = match f.checkpoint_time {
        Some(t) => format!(
            "the last good state on disk is '{}' (t = {t} t_St)",
            run.dir().join(files::CHECKPOINT).display()
        ),
        None => "no state of this run was written before the failure".to_owned(),
    };
    run_error(
        py,
        &format!(
            "shear run in '{dir}' stopped at t = {} t_St (step {}): {}\n  {}\n  {last}; \
             series.csv holds the rows up to the failure and run.json records it. Resuming would \
             repeat the failure: start the run again with the change.",
            f.time, f.step, f.message, f.remedy
        ),
    )
}

/// The entries of a run that `dir` holds already.
fn earlier_run(dir: &Path) -> Vec<&'static str> {
    files::RUN_ENTRIES
        .iter()
        .copied()
        .filter(|f| dir.join(f).exists())
        .collect()
}

/// The state a shear starts from: a `Packing`, or the path of a state file.
fn start_state(py: Python<'_>, packing: &Bound<'_, PyAny>) -> PyResult<(Snapshot, String)> {
    if let Ok(p) = packing.cast::<PyPacking>() {
        let p = p.get();
        return Ok((p.snap.clone(), p.label()));
    }
    let path: PathBuf = packing.extract().map_err(|_| {
        PyValueError::new_err("packing: a softdyn.Packing or the path of a state file")
    })?;
    let p = read_state(py, &path)?;
    Ok((p.snap, path.display().to_string()))
}

/// Shears a packing (`softdyn shear`): the creep test of the paper, or the protocol the scene
/// names, under the packing's own scene with the numerics and protocol keys given set
/// (`tau=0.3`, `t_max=50`, `checkpoint_every=5`, `kind="rate", shear_rate=0.01`, ...). Writes
/// the run folder `out` (series.csv, checkpoint.json, final.json, run.json) and returns its
/// `Run`. Releases the GIL; Ctrl-C stops it with `KeyboardInterrupt` after writing a
/// checkpoint (the folder then resumes with `softdyn.resume(out)` or `softdyn shear --resume`).
#[pyfunction]
#[pyo3(signature = (packing, out, *, tau = None, t_max = None, vtk_every = None, progress = None, massless = false, **protocol))]
#[allow(clippy::too_many_arguments)]
pub fn shear(
    py: Python<'_>,
    packing: &Bound<'_, PyAny>,
    out: PathBuf,
    tau: Option<f64>,
    t_max: Option<f64>,
    vtk_every: Option<f64>,
    progress: Option<bool>,
    massless: bool,
    protocol: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyRun> {
    let (mut snap, label) = start_state(py, packing)?;
    if massless {
        // `softdyn shear --massless`: the packing sheared with material.ti = 0.
        snap.scene.material.ti = 0.0;
    }
    let mut keys = Vec::new();
    if let Some(v) = tau {
        keys.push(("tau".to_owned(), toml::Value::Float(v)));
    }
    if let Some(v) = t_max {
        keys.push(("t_max".to_owned(), toml::Value::Float(v)));
    }
    keys.extend(kwargs_keys(protocol)?);
    let scene = PyScene::with_keys(py, &snap.scene, &keys, SHEAR_SCOPE, "shear")?;
    if let Some(v) = vtk_every
        && !(v.is_finite() && v > 0.0)
    {
        return Err(PyValueError::new_err(format!(
            "vtk_every must be a positive number of t_St, got {v}"
        )));
    }
    warn_all(py, &scene.warnings())?;
    let earlier = earlier_run(&out);
    if !earlier.is_empty() {
        return Err(run_error(
            py,
            &format!(
                "'{}' already holds a run ({}): continue it with softdyn.resume('{0}') (or \
                 `softdyn shear --resume {0}`), or choose another folder",
                out.display(),
                earlier.join(", ")
            ),
        ));
    }
    let mut protocol = ShearProtocol::from_scene(&scene);
    protocol.vtk_every = vtk_every;
    let mut run = ShearRun::start(&out, &label, &snap, &scene, protocol).map_err(|e| match &e {
        // The forces of the first state are computed at the start: a state that cannot even
        // be evaluated (two particles at one place) fails here.
        ExperimentError::Step(s) => {
            let implicit = scene.numerics.contact_scheme == ContactScheme::Implicit;
            run_error(
                py,
                &format!(
                    "cannot start a shear run from '{label}': {}\n  {}\n  Nothing was written.",
                    s.description(),
                    s.initial_state_remedy(Some(implicit))
                ),
            )
        }
        other => experiment_error(py, other),
    })?;
    drive(py, &mut run, progress)?;
    Ok(PyRun { dir: out })
}

/// Reads `dir/run.json`.
fn read_record(py: Python<'_>, dir: &Path) -> PyResult<RunRecord> {
    let path = dir.join(files::RUN);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        run_error(
            py,
            &format!(
                "'{}' holds no shear run: cannot read {}: {e}",
                dir.display(),
                path.display()
            ),
        )
    })?;
    serde_json::from_str(&text).map_err(|e| {
        run_error(
            py,
            &format!("{}: not a softdyn run record: {e}", path.display()),
        )
    })
}

/// Continues the killed or interrupted run in `out` from its last checkpoint, with its own
/// scene and protocol (`softdyn shear --resume`), to the same series.csv and final.json, byte
/// for byte, as an uninterrupted run. A finished run, a failed one (with its remedy) and a
/// folder without a checkpoint are refused.
#[pyfunction]
#[pyo3(signature = (out, *, progress = None))]
pub fn resume(py: Python<'_>, out: &Bound<'_, PyAny>, progress: Option<bool>) -> PyResult<PyRun> {
    let dir = run_dir(out)?;
    let record = read_record(py, &dir)?;
    if let Some(f) = &record.failure {
        return Err(run_error(
            py,
            &format!(
                "'{}' holds a run that failed at t = {} t_St (step {}): {}. {} Resuming it would \
                 repeat the failure; start it again with the change",
                dir.display(),
                f.time,
                f.step,
                f.message,
                f.remedy
            ),
        ));
    }
    if let Some(r) = record.stop_reason {
        return Err(run_error(
            py,
            &format!(
                "'{}' holds a finished run (stopped: {}); there is nothing to resume",
                dir.display(),
                reason_name(r)
            ),
        ));
    }
    if dir.join(".replacement").join(files::RUN).is_file() {
        return Err(run_error(
            py,
            &format!(
                "'{}' holds a replacement run that `softdyn shear --force` started: continue it \
                 with `softdyn shear --resume {}`",
                dir.display(),
                dir.display()
            ),
        ));
    }
    if !dir.join(files::CHECKPOINT).is_file() {
        return Err(run_error(
            py,
            &format!(
                "'{}' has no checkpoint to resume from: the run stopped before its first \
                 checkpoint (protocol.checkpoint_every = {} t_St); start it again in another \
                 folder",
                dir.display(),
                record.protocol.checkpoint_every
            ),
        ));
    }
    let mut run = ShearRun::resume(&dir).map_err(|e| experiment_error(py, &e))?;
    drive(py, &mut run, progress)?;
    Ok(PyRun { dir })
}

/// The folder of a `Run` or a path.
fn run_dir(obj: &Bound<'_, PyAny>) -> PyResult<PathBuf> {
    if let Ok(r) = obj.cast::<PyRun>() {
        return Ok(r.get().dir.clone());
    }
    obj.extract()
        .map_err(|_| PyValueError::new_err("a softdyn.Run or the path of a run folder"))
}

/// A shear run's folder (`softdyn shear --out`): its series, record, states and analysis.
#[pyclass(module = "softdyn", name = "Run", frozen)]
pub struct PyRun {
    dir: PathBuf,
}

#[pymethods]
impl PyRun {
    /// The run in the folder `path`.
    #[new]
    fn new(path: PathBuf) -> Self {
        PyRun { dir: path }
    }

    /// The run folder.
    #[getter]
    fn path(&self) -> PathBuf {
        self.dir.clone()
    }

    fn __fspath__(&self) -> String {
        self.dir.display().to_string()
    }

    /// `series.csv` as a dict of numpy arrays, one per column, in file order (read each time:
    /// a resumed run's grows).
    #[getter]
    fn series<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let cols =
            crate::series::read(&self.dir.join(files::SERIES)).map_err(|e| run_error(py, &e))?;
        let d = PyDict::new(py);
        for (name, values) in cols.names.into_iter().zip(cols.values) {
            d.set_item(name, values.into_pyarray(py))?;
        }
        Ok(d)
    }

    /// `series.csv` as a pandas DataFrame (pandas must be installed).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas")?;
        pandas.getattr("DataFrame")?.call1((self.series(py)?,))
    }

    /// `run.json` as a dict: scene, protocol, softdyn version, wall time, steps, rows, stop
    /// reason or failure.
    #[getter]
    fn record<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let path = self.dir.join(files::RUN);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| run_error(py, &format!("cannot read '{}': {e}", path.display())))?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| run_error(py, &format!("{}: {e}", path.display())))?;
        json_to_py(py, &v)
    }

    /// Why the run stopped (`"time-limit"`, `"strain-reached"`, `"arrested"`, ...), `None` for
    /// a run that has not finished (killed, interrupted, failed).
    #[getter]
    fn stop_reason(&self, py: Python<'_>) -> PyResult<Option<&'static str>> {
        Ok(read_record(py, &self.dir)?.stop_reason.map(reason_name))
    }

    /// Whether the run has finished (it has a stop reason).
    #[getter]
    fn finished(&self, py: Python<'_>) -> PyResult<bool> {
        Ok(read_record(py, &self.dir)?.stop_reason.is_some())
    }

    /// The run's scene (the packing's, with the run's keys).
    #[getter]
    fn scene(&self, py: Python<'_>) -> PyResult<PyScene> {
        Ok(PyScene {
            inner: read_record(py, &self.dir)?.scene,
        })
    }

    /// The state at the end (`final.json`), `None` before the run has finished.
    #[getter]
    fn final_state(&self, py: Python<'_>) -> PyResult<Option<PyPacking>> {
        let p = self.dir.join(files::FINAL);
        p.is_file().then(|| read_state(py, &p)).transpose()
    }

    /// The last checkpoint (`checkpoint.json`), `None` before the first one.
    #[getter]
    fn checkpoint(&self, py: Python<'_>) -> PyResult<Option<PyPacking>> {
        let p = self.dir.join(files::CHECKPOINT);
        p.is_file().then(|| read_state(py, &p)).transpose()
    }

    /// `softdyn.analyze(self, ...)`.
    #[pyo3(signature = (*, h_sep = softdyn_analysis::DEFAULT_H_SEP, skip_ramp = None, max_strain = None, beta = None, transient_strain = 1.0, write = true, plot = false))]
    #[allow(clippy::too_many_arguments)]
    fn analyze<'py>(
        &self,
        py: Python<'py>,
        h_sep: f64,
        skip_ramp: Option<f64>,
        max_strain: Option<f64>,
        beta: Option<f64>,
        transient_strain: f64,
        write: bool,
        plot: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let o = AnalyzeOptions {
            h_sep,
            skip_ramp,
            max_strain,
            beta,
            transient_strain,
            write,
            plot,
        };
        analyze_dir(py, &self.dir, &o)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        match read_record(py, &self.dir) {
            Ok(r) => format!(
                "Run('{}', stop_reason={}, t={}, strain={}, rows={})",
                self.dir.display(),
                r.stop_reason
                    .map_or("None".to_owned(), |s| format!("'{}'", reason_name(s))),
                r.time,
                r.strain,
                r.rows
            ),
            Err(_) => format!("Run('{}')", self.dir.display()),
        }
    }
}

/// The reading of a run (`softdyn analyze RUN_DIR`), what `analysis.json` holds, as a dict.
/// The creep test: the creep time Delta (the two-line fit of the strain curve after the ramp),
/// its state and quality, the rate-rise, dilation and pair-opening readings, and t_sep of
/// Eq. (5) for `h_sep` (d); `beta` defaults to the run's, `skip_ramp` and `max_strain` to the
/// CLI's. The other protocols: the steady state of an imposed rate (after
/// `transient_strain`), the moduli of an oscillation, the flow curve of a stress ramp. With
/// `write` (default) `analysis.json` is written into the run folder, with `plot` also
/// `gamma.png` (creep runs).
#[pyfunction]
#[pyo3(signature = (run, *, h_sep = softdyn_analysis::DEFAULT_H_SEP, skip_ramp = None, max_strain = None, beta = None, transient_strain = 1.0, write = true, plot = false))]
#[allow(clippy::too_many_arguments)]
pub fn analyze<'py>(
    py: Python<'py>,
    run: &Bound<'py, PyAny>,
    h_sep: f64,
    skip_ramp: Option<f64>,
    max_strain: Option<f64>,
    beta: Option<f64>,
    transient_strain: f64,
    write: bool,
    plot: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let dir = run_dir(run)?;
    let o = AnalyzeOptions {
        h_sep,
        skip_ramp,
        max_strain,
        beta,
        transient_strain,
        write,
        plot,
    };
    analyze_dir(py, &dir, &o)
}

/// The options of [`analyze`].
struct AnalyzeOptions {
    h_sep: f64,
    skip_ramp: Option<f64>,
    max_strain: Option<f64>,
    beta: Option<f64>,
    transient_strain: f64,
    write: bool,
    plot: bool,
}

/// An analysis error as `softdyn.AnalysisError`.
fn analysis_error(py: Python<'_>, message: &str) -> PyErr {
    super::convert::error(py, "AnalysisError", message, None)
}

fn analyze_dir<'py>(
    py: Python<'py>,
    dir: &Path,
    o: &AnalyzeOptions,
) -> PyResult<Bound<'py, PyAny>> {
    let AnalyzeOptions {
        h_sep,
        skip_ramp,
        max_strain,
        beta,
        write,
        plot,
        ..
    } = *o;
    if !(h_sep.is_finite() && h_sep > 0.0) {
        return Err(PyValueError::new_err(format!(
            "h_sep must be a positive length in d, got {h_sep}"
        )));
    }
    let record = read_record(py, dir)?;
    if !record.protocol.kind.is_creep() {
        return rheometer(py, dir, &record, o);
    }
    let defaults = DeltaOptions::default();
    let options = DeltaOptions {
        beta: beta.unwrap_or(record.protocol.beta),
        skip_ramp: skip_ramp.unwrap_or(defaults.skip_ramp),
        max_strain,
        ..defaults
    };
    // The series of a run that was killed (or is being written) may end in a partial line.
    let series = live_series(py, dir)?;
    let source = series.source.clone();
    let mut analysis = softdyn_analysis::analyze(&series, &options).map_err(|e| match e {
        softdyn_analysis::AnalysisError::TooShort { .. } => {
            analysis_error(py, &format!("{source}: {e}"))
        }
        other => analysis_error(py, &other.to_string()),
    })?;
    let m = &record.scene.material;
    if let Ok(t_sep) = t_sep_eq5(m.h0, m.kappa, h_sep) {
        analysis.set_t_sep(t_sep, h_sep);
    }
    let t_end = series.t.last().copied().unwrap_or(0.0);
    analysis.unfinished = unfinished(&record, dir, t_end);
    if write {
        analysis
            .write_json(&dir.join(files::ANALYSIS))
            .map_err(|e| analysis_error(py, &e.to_string()))?;
    }
    if plot {
        gamma_figure(
            &series,
            &analysis,
            &dir.join(files::GAMMA_PNG),
            &PlotOptions::default(),
        )
        .map_err(|e| analysis_error(py, &e.to_string()))?;
    }
    to_py(py, &analysis)
}

/// The series of `dir`, without the partial last line a killed run may have left.
fn live_series(py: Python<'_>, dir: &Path) -> PyResult<Series> {
    let path = dir.join(files::SERIES);
    let bytes = std::fs::read(&path)
        .map_err(|e| run_error(py, &format!("cannot read '{}': {e}", path.display())))?;
    let end = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    Series::from_bytes(&path.display().to_string(), &bytes[..end])
        .map_err(|e| analysis_error(py, &e.to_string()))
}

/// The reading of a rheometer run (imposed rate, oscillation, stress ramp) by
/// `softdyn_analysis::rheology`, in the `analysis.json` of `softdyn analyze`
/// (`Reading::analysis_json`, as the CLI writes it).
fn rheometer<'py>(
    py: Python<'py>,
    dir: &Path,
    record: &RunRecord,
    o: &AnalyzeOptions,
) -> PyResult<Bound<'py, PyAny>> {
    use softdyn_analysis::rheology::{RheometerRun, read};
    let series = live_series(py, dir)?;
    let p = &record.protocol;
    let fail = |e: softdyn_analysis::AnalysisError| analysis_error(py, &e.to_string());
    let source = dir.display().to_string();
    let run = RheometerRun::of(
        &source,
        p.kind,
        p.amplitude,
        p.omega,
        p.ramp_time,
        o.transient_strain,
    )
    .map_err(fail)?
    .ok_or_else(|| analysis_error(py, "a creep run has the creep reading, not the rheometer's"))?;
    let t_end = series.t.last().copied().unwrap_or(0.0);
    let unfinished = unfinished(record, dir, t_end);
    let json = read(&series, run).map_err(fail)?.analysis_json(
        &series.source,
        p.kind.name(),
        unfinished.as_deref(),
    );
    if o.write {
        let mut bytes =
            serde_json::to_vec_pretty(&json).map_err(|e| analysis_error(py, &e.to_string()))?;
        bytes.push(b'\n');
        softdyn_analysis::atomic_write(&dir.join(files::ANALYSIS), &bytes)
            .map_err(|e| analysis_error(py, &e.to_string()))?;
    }
    json_to_py(py, &json)
}

/// Why the run is unfinished (`None`: it has finished), as `analysis.json` says it.
fn unfinished(record: &RunRecord, dir: &Path, t_end: f64) -> Option<String> {
    if let Some(f) = &record.failure {
        return Some(format!(
            "the run failed at t = {} t_St (step {}): {}",
            f.time, f.step, f.message
        ));
    }
    if record.stop_reason.is_some() {
        return None;
    }
    Some(format!(
        "the run has not finished (no stop reason in run.json: killed, interrupted or still \
         running; softdyn.resume('{}') continues it); its series ends at t = {t_end} of t_max = \
         {} t_St",
        dir.display(),
        record.protocol.t_max
    ))
}
