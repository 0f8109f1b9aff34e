//! `softdyn shear`: the creep test on a packing, in a run folder that can be resumed.

use super::CmdResult;
use crate::lock::RunLock;
use crate::output::{BoxError, num, print_stdout, short};
use crate::record::{read_packing, read_record, warn_if_packing_changed};
use crate::scene_args::{NumericsFlags, ProtocolFlags, overrides, print_warnings};
use crate::signals::Interrupted;
use crate::{estimate, progress, ramp, replace};
use softdyn_experiment::ExperimentError;
use softdyn_experiment::shear::{
    RunFailure, RunRecord, ShearProgress, ShearProtocol, ShearRun, StopReason,
};
use softdyn_experiment::vtk;
use softdyn_scene::run_folder as files;
use softdyn_scene::{ContactScheme, ProtocolKind, Scene, Snapshot};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Shear a packing under a step of shear stress at constant normal stress (the creep test)
///
/// Applies tau(t) = tau_f (1 - exp(-t/(beta t_St))) with tau_f = --tau P at constant normal
/// stress P, starting from --packing (a `softdyn prepare` packing, or the final.json of an
/// earlier run). The scene is the packing's own, with the numerics and protocol flags below
/// applied on top (its material and system belong to the packing and cannot change here).
///
/// The run folder --out gets:
///   series.csv       one row every --sample-every t_St: t, gamma, gamma_dot, height,
///                    tau_applied, sigma_xy, p_yy, p_xx, p_zz, pairs, kinetic_energy,
///                    stored_energy, dissipation_rate (t in t_St, stresses in P, lengths in d,
///                    energies in P d^3; a header line), then how the pairs load-bearing at
///                    t = 0 (the set S0) separate, checked every step: open_2h0, open_10h0,
///                    open_cutoff (fractions of S0 whose gap has exceeded 2 h0, 10 h0, the
///                    cut-off), bearing_fraction, tension_fraction, hertz_fraction (fractions
///                    of S0 now load-bearing, pulled, with |delta_n| > h), gap_median (median
///                    h / h0 of S0 within the cut-off), coordination (2 load-bearing pairs / N)
///   checkpoint.json  the full state every --checkpoint-every simulated t_St (atomic)
///   final.json       the state at the end (same format as a packing: it can be sheared again)
///   run.json         scene, protocol, softdyn version, wall time, steps, stop reason (or
///                    the failure of a step, with its cause and remedy)
///   vtk/             with --vtk-every: ParaView files, one state_NNNNNN.vtu per snapshot
///                    (XML VTK, binary appended data: one vertex per particle with radius,
///                    velocity, spin, force), cell_NNNNNN.vtu (the cell box) and
///                    particles.pvd and cell.pvd, the time series with the simulated times
///
/// The run stops at --t-max, when the strain reaches --stop-strain, or when the material has
/// arrested (after the ramp, t > 5 beta, the mean strain rate over protocol.arrest_window is
/// below protocol.arrest_rate; both scene keys, defaults 20 t_St and 1e-5 / t_St).
///
/// A killed run continues with `softdyn shear --resume DIR`: series.csv is cut back to the last
/// checkpoint and the run goes on to the same series.csv and final state, bit for bit, as an
/// uninterrupted run. Progress on stderr: a bar with simulated time, strain, steps/s and ETA on
/// a terminal; otherwise (logs, pipes) a line with the same every 10 % of the run or 30 s. A run
/// estimated to take over a minute is announced first with its estimate of time and memory.
/// SIGINT or SIGTERM stops the run at a step boundary: it writes a checkpoint there, removes
/// its lock and prints the `softdyn shear --resume` command that continues it.
///
/// A folder is worked on by one process at a time: a second `shear` (or `--resume`) into it is
/// refused with the process that holds it (a lock left by a killed process is taken over).
/// --force replaces a run already in --out, but only once the new run has finished: until then
/// it is written aside (into OUT/.replacement/), and the earlier run stays whole.
///
/// Example: softdyn shear --packing packing.json --tau 0.5 --out runs/h0-2e-3_tau-0.5/
#[derive(Debug, clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// The packing (state file) to shear.
    #[arg(long, value_name = "FILE", required_unless_present = "resume")]
    pub packing: Option<PathBuf>,
    /// The run folder (created; one that already holds a run is refused unless --force).
    #[arg(long, value_name = "DIR", required_unless_present = "resume")]
    pub out: Option<PathBuf>,
    /// Replace the run already in --out (finished, failed or killed); the earlier run is kept
    /// whole until the new one has finished.
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// Continue the killed run in this folder from its last checkpoint, with its own scene
    /// and protocol (no other flag may be given).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["packing", "out"])]
    pub resume: Option<PathBuf>,
    #[command(flatten)]
    pub protocol: ProtocolFlags,
    #[command(flatten)]
    pub numerics: NumericsFlags,
    /// Shear the packing with massless particles (`material.ti = 0`, the overdamped limit,
    /// where the paper's inertia is negligible): needs the overdamped particle scheme
    /// (--preset overdamped, or --preset adaptive for the step set by an error estimate).
    #[arg(long, conflicts_with = "resume")]
    pub massless: bool,
    /// Write a ParaView snapshot (vtk/state_NNNNNN.vtu, listed with its time in
    /// vtk/particles.pvd) every this many t_St.
    #[arg(long, value_name = "T_ST", allow_hyphen_values = true)]
    pub vtk_every: Option<f64>,
    /// Stop after this many steps of this session without finishing the run, as if killed
    /// (for tests of --resume).
    #[arg(long, hide = true)]
    pub max_steps: Option<u64>,
}

/// Runs `softdyn shear`.
pub fn run(args: &Args) -> CmdResult {
    if let Some(dir) = &args.resume {
        let o = overrides(None, Some(&args.numerics), Some(&args.protocol));
        if !o.is_empty() || args.vtk_every.is_some() {
            return Err(format!(
                "--resume continues the run with the scene and protocol of its run.json; \
                 it cannot be combined with {}",
                flags_given(&o, args.vtk_every.is_some())
            )
            .into());
        }
        if !dir.is_dir() {
            return Err(format!("--resume '{}': no such folder", dir.display()).into());
        }
        let _lock = RunLock::acquire(dir)?;
        replace::check_no_interrupted_swap(dir)?;
        // A killed `--force` replacement is continued in its staging folder, and swapped in
        // at its end.
        let staging = dir.join(replace::STAGING);
        let staged = staging.join(files::RUN).is_file();
        let mut run = if staged {
            crate::output::warn(&format!(
                "resuming the replacement run that `shear --force` started in '{}' (the earlier \
                 run in '{}' is replaced once it has finished)",
                staging.display(),
                dir.display()
            ));
            resume_at(&staging, dir)?
        } else {
            resume(dir)?
        };
        print_stdout(&header(run.record(), dir))?;
        let (reason, wall) = drive(&mut run, args.max_steps, dir, staged, None)?;
        return finish(&run, dir, staged, reason, wall);
    }
    let (Some(packing), Some(out)) = (&args.packing, &args.out) else {
        return Err("give --packing FILE and --out DIR, or --resume DIR".into());
    };
    let (snap, sha256, bytes) = read_packing(packing)?;
    let mut o = overrides(None, Some(&args.numerics), Some(&args.protocol));
    if args.massless {
        o.ti = Some(0.0);
    }
    let scene = o.apply(&snap.scene)?;
    check_vtk_every(args.vtk_every)?;
    print_warnings(&scene);
    ramp::warn_before(&scene);
    // A folder that holds a run is refused before its lock is looked at (a stale lock would be
    // taken over first, for nothing); checked again once the lock is held.
    if !args.force && !earlier_run(out).is_empty() {
        return Err(holds_a_run(out, &earlier_run(out)));
    }
    let _lock = RunLock::acquire(out)?;
    replace::check_no_interrupted_swap(out)?;
    let earlier = earlier_run(out);
    let target = if earlier.is_empty() {
        out.clone()
    } else if args.force {
        replace::stage(out)?
    } else {
        return Err(holds_a_run(out, &earlier));
    };
    let staged = target != *out;
    let label = packing.display().to_string();
    let mut run = start(&label, &snap, &scene, args.vtk_every, &target)?;
    run.set_packing_digest(sha256, bytes)?;
    print_stdout(&header(run.record(), out))?;
    let (reason, wall) = drive(&mut run, args.max_steps, out, staged, None)?;
    finish(&run, out, staged, reason, wall)
}

/// The refusal of a new run in `out`, which holds the entries `earlier` of a run.
fn holds_a_run(out: &Path, earlier: &[&str]) -> BoxError {
    format!(
        "'{}' already holds a run ({}): continue it with `softdyn shear --resume {}`, replace it \
         with --force (the earlier run is kept until the new one has finished), or choose \
         another --out",
        out.display(),
        earlier.join(", "),
        out.display()
    )
    .into()
}

/// The entries of a run that `dir` holds already (empty: none).
pub fn earlier_run(dir: &Path) -> Vec<&'static str> {
    files::RUN_ENTRIES
        .iter()
        .copied()
        .filter(|f| dir.join(f).exists())
        .collect()
}

/// After the run: a finished replacement is swapped into `dir`; then the report.
fn finish(run: &ShearRun, dir: &Path, staged: bool, reason: StopReason, wall: f64) -> CmdResult {
    if staged && reason != StopReason::StepLimit {
        let replaced = replace::swap_in(dir, run.dir(), &files::RUN_ENTRIES)?;
        let mut s = report(dir, dir, reason, wall)?;
        if !replaced.is_empty() {
            s.push_str(&format!(
                "replaced the earlier run's {} (--force)\n",
                replaced.join(", ")
            ));
        }
        return Ok(s);
    }
    report(run.dir(), dir, reason, wall)
}

fn flags_given(o: &softdyn_scene::Overrides, vtk: bool) -> String {
    let mut names: Vec<&str> = o
        .set_keys()
        .iter()
        .filter_map(|k| softdyn_scene::Overrides::option_for(k))
        .collect();
    if vtk {
        names.push("--vtk-every");
    }
    names.join(" ")
}

/// Refuses a `--vtk-every` that is not a positive number of t_St.
fn check_vtk_every(vtk_every: Option<f64>) -> Result<(), BoxError> {
    match vtk_every {
        Some(v) if !(v.is_finite() && v > 0.0) => {
            Err(format!("--vtk-every must be a positive number of t_St, got {v}").into())
        }
        _ => Ok(()),
    }
}

/// Starts a new run in `out` from the packing `snap` (read from the file `packing`, as run.json
/// records it) under `scene`.
pub fn start(
    packing: &str,
    snap: &Snapshot,
    scene: &Scene,
    vtk_every: Option<f64>,
    out: &Path,
) -> Result<ShearRun, BoxError> {
    check_vtk_every(vtk_every)?;
    let mut protocol = ShearProtocol::from_scene(scene);
    protocol.vtk_every = vtk_every;
    let run = ShearRun::start(out, packing, snap, scene, protocol).map_err(|e| match e {
        // The forces of the first state are computed at the start: a state that cannot
        // even be evaluated (two particles at one place) fails here.
        ExperimentError::Step(e) => {
            let implicit = scene.numerics.contact_scheme == ContactScheme::Implicit;
            format!(
                "cannot start a shear run from '{packing}': {}\n  {}\n  Nothing was written.",
                e.description(),
                e.initial_state_remedy(Some(implicit))
            )
            .into()
        }
        other => BoxError::from(other),
    })?;
    estimate::announce(
        &format!(
            "shear N = {} to t_max = {} t_St",
            scene.system.n,
            short(scene.protocol.t_max)
        ),
        &estimate::shear(scene, 0.0),
    );
    Ok(run)
}

/// Re-attaches to the run in `dir`, refusing a folder without a run, a finished run, a failed
/// run (with what to change) and a run whose checkpoint is missing.
pub fn resume(dir: &Path) -> Result<ShearRun, BoxError> {
    resume_at(dir, dir)
}

/// [`resume`] of the run in `dir`, named `shown` in the messages (the target folder of a
/// replacement staged inside it).
fn resume_at(dir: &Path, shown: &Path) -> Result<ShearRun, BoxError> {
    let record = read_record(dir)?;
    warn_if_packing_changed(shown, &record);
    if let Some(f) = &record.failure {
        return Err(format!(
            "'{}' holds a run that failed at t = {} t_St (step {}): {}. {} Resuming it would \
             repeat the failure (the same state and numerics); start it again with the change: {}",
            shown.display(),
            num(f.time),
            f.step,
            f.message,
            f.remedy,
            restart_command(&record, f, shown, None)
        )
        .into());
    }
    if let Some(reason) = record.stop_reason {
        return Err(format!(
            "'{}' holds a finished run ({}, t = {} t_St, strain {}): nothing to resume",
            shown.display(),
            reason_name(reason),
            num(record.time),
            num(record.strain)
        )
        .into());
    }
    if !dir.join(files::CHECKPOINT).exists() {
        // A run writes its first checkpoint as soon as t reaches checkpoint_every: one that got
        // that far had one, and it is gone.
        let why = if record.time >= record.protocol.checkpoint_every {
            format!(
                "its checkpoint.json is missing, although the run reached t = {} t_St and wrote \
                 checkpoints (every {} t_St): the file was deleted or moved",
                num(record.time),
                num(record.protocol.checkpoint_every)
            )
        } else {
            let at = if record.time > 0.0 {
                format!(" at t = {} t_St", num(record.time))
            } else {
                String::new()
            };
            format!(
                "the run stopped{at}, before its first checkpoint (due at t = {} t_St)",
                num(record.protocol.checkpoint_every)
            )
        };
        return Err(format!(
            "'{}' has no checkpoint to resume from: {why}; start the run again with `softdyn \
             shear --packing {} --out {} --force`",
            shown.display(),
            record.packing,
            shown.display()
        )
        .into());
    }
    let run = ShearRun::resume(dir)?;
    estimate::announce(
        &format!(
            "shear {} from t = {} to t_max = {} t_St",
            shown.display(),
            num(run.simulation().time()),
            short(record.protocol.t_max)
        ),
        &estimate::shear(&record.scene, run.simulation().time()),
    );
    Ok(run)
}

/// The command that starts a failed run again with the change its remedy names: half the time
/// step where a smaller one helps. `rerun` is the command without the change (default: the
/// `softdyn shear --force` of the run in `dir`).
fn restart_command(record: &RunRecord, f: &RunFailure, dir: &Path, rerun: Option<&str>) -> String {
    let mut cmd = rerun.map_or_else(
        || {
            format!(
                "softdyn shear --packing {} --out {} --force",
                record.packing,
                dir.display()
            )
        },
        str::to_owned,
    );
    if f.smaller_dt_helps {
        let n = &record.scene.numerics;
        cmd.push_str(&format!(" --dt-over-tm {}", short(n.dt_over_tm / 2.0)));
        if n.contact_scheme == ContactScheme::Explicit {
            cmd.push_str(" (or --contact-scheme implicit)");
        }
    } else {
        cmd.push_str(" (after the change above)");
    }
    cmd
}

/// Runs `run` to its end (or `max_steps` steps) with a progress bar; returns why it stopped and
/// the wall time of this session in seconds. `dir` is the run folder as the user named it
/// (`staged`: the run is a replacement written aside in it). A failed step is reported with
/// its cause and remedy, where the last good state is on disk, and the command to start it
/// again with the change (`rerun` without the change; default: `softdyn shear ... --force`).
pub fn drive(
    run: &mut ShearRun,
    max_steps: Option<u64>,
    dir: &Path,
    staged: bool,
    rerun: Option<&str>,
) -> Result<(StopReason, f64), BoxError> {
    let bar = progress::fraction_bar("shear");
    let mut lines = progress::LogLines::new("shear");
    let start = Instant::now();
    let every = run.protocol().t_max / 1000.0;
    let result = run.run(max_steps, every, &mut |p: &ShearProgress| {
        let done = (p.time / p.t_max).max(p.strain / p.stop_strain);
        bar.set_position(progress::units(done));
        let rate = if p.session_seconds > 0.0 {
            p.session_steps as f64 / p.session_seconds
        } else {
            0.0
        };
        // Two decimals below 10 steps/s (large systems), whole numbers above.
        let rate = if rate < 10.0 {
            format!("{rate:.2}")
        } else {
            format!("{rate:.0}")
        };
        bar.set_message(format!(
            "t = {:.2}/{} t_St  gamma = {:.4}/{}  {rate} steps/s",
            p.time, p.t_max, p.strain, p.stop_strain
        ));
        lines.update(Some(done), || {
            format!(
                "t = {:.3} / {} t_St, strain {:.4} / {}, {rate} steps/s",
                p.time, p.t_max, p.strain, p.stop_strain
            )
        });
    });
    bar.finish_and_clear();
    let reason = result.map_err(|e| failure_text(run, dir, staged, rerun, &e))?;
    if reason == StopReason::StepLimit && softdyn_experiment::interrupt::requested() {
        // Stopped by a signal at a step boundary: a checkpoint of here, so nothing is lost.
        run.checkpoint()
            .map_err(|e| format!("shear run in '{}': {e}", run.dir().display()))?;
        return Err(Box::new(Interrupted::new(interrupted_text(
            run, dir, staged, rerun,
        ))));
    }
    Ok((reason, start.elapsed().as_secs_f64()))
}

/// What a run stopped by a signal says: where it stopped, that its checkpoint is there, and
/// the exact command that goes on (`rerun`: the run was started by `softdyn run`).
fn interrupted_text(run: &ShearRun, dir: &Path, staged: bool, rerun: Option<&str>) -> String {
    let sim = run.simulation();
    let mut s = format!(
        "the shear run in '{}' stopped at t = {} t_St (strain {}, step {}) and wrote its \
         checkpoint there; ",
        dir.display(),
        num(sim.time()),
        num(sim.cell().strain()),
        sim.step_count()
    );
    match rerun {
        Some(rerun) if staged => s.push_str(&format!(
            "the earlier run in '{}' is untouched (this replacement was written aside, in \
             '{}'); start it again with: {rerun}",
            dir.display(),
            run.dir().display()
        )),
        Some(_) => s.push_str(&format!(
            "continue it with: softdyn shear --resume {}, then softdyn analyze {} --plot",
            dir.display(),
            dir.display()
        )),
        None => s.push_str(&format!(
            "continue it with: softdyn shear --resume {}",
            dir.display()
        )),
    }
    s
}

/// The error of a run that stopped on `e`: for a failed step its cause, remedy, where the last
/// good state is, and the command that starts it again with the change.
fn failure_text(
    run: &ShearRun,
    dir: &Path,
    staged: bool,
    rerun: Option<&str>,
    e: &ExperimentError,
) -> String {
    let here = run.dir();
    let (ExperimentError::Step(_), Some(f)) = (e, run.record().failure.as_ref()) else {
        return format!("shear run in '{}': {e}", here.display());
    };
    let mut s = format!(
        "shear run in '{}' stopped: {}\n  {}\n  ",
        dir.display(),
        f.message,
        f.remedy
    );
    match f.checkpoint_time {
        Some(t) => s.push_str(&format!(
            "The last good state on disk is '{}' (t = {} t_St); ",
            here.join(files::CHECKPOINT).display(),
            num(t)
        )),
        None => s.push_str(&format!(
            "No state of this run was written before the failure (its first checkpoint was due \
             at t = {} t_St); ",
            num(run.protocol().checkpoint_every)
        )),
    }
    s.push_str(&format!(
        "series.csv holds the rows up to the failure and run.json records it. Resuming would \
         repeat it; start the run again with the change: {}",
        restart_command(run.record(), f, dir, rerun)
    ));
    if rerun.is_some() {
        s.push_str(" (with the other flags you gave)");
    }
    if let Some(i) = &run.record().inertial_transient {
        s.push_str(&format!("\n  Note: {}.", i.describe()));
    }
    if staged {
        s.push_str(&format!(
            "\n  The earlier run in '{}' is untouched (this replacement was written aside, in \
             '{}').",
            dir.display(),
            here.display()
        ));
    }
    s
}

/// The name of a stop reason as in run.json.
pub fn reason_name(r: StopReason) -> &'static str {
    match r {
        StopReason::TimeLimit => "time-limit",
        StopReason::StrainReached => "strain-reached",
        StopReason::Arrested => "arrested",
        StopReason::StepLimit => "step-limit",
    }
}

/// The first line of `shear`'s report, printed (and flushed) before the run: what runs and
/// where (the run of record `r`, in the folder `shown` that the user named).
pub fn header(r: &RunRecord, shown: &Path) -> String {
    let p = &r.protocol;
    let n = &r.scene.numerics;
    let step = match n.adaptive_bounds_over_tm().zip(n.tolerance) {
        Some(((min, max), tol)) => format!(
            "adaptive step (tolerance {}, {} .. {} t_M), first ",
            short(tol),
            short(min),
            short(max)
        ),
        None => String::new(),
    };
    let opt = |x: Option<f64>| x.map_or("-".to_owned(), short);
    let protocol = match p.kind {
        ProtocolKind::Creep => format!("tau = {} P, beta = {} t_St", short(p.tau), short(p.beta)),
        ProtocolKind::Rate => format!(
            "shear rate {} / t_St{}",
            opt(p.shear_rate),
            if p.constant_volume {
                " at constant volume"
            } else {
                ""
            }
        ),
        ProtocolKind::StressRamp => format!(
            "stress ramp {} .. {} P over {} t_St each way",
            opt(p.tau_min),
            opt(p.tau_max),
            opt(p.ramp_time)
        ),
        ProtocolKind::Oscillatory => format!(
            "oscillation gamma0 = {}, omega = {} / t_St",
            opt(p.amplitude),
            opt(p.omega)
        ),
    };
    format!(
        "shear run {}: N = {}, h0 = {}, kappa = {}, {protocol}, {step}dt = {} t_St ({} t_M, preset {})\n",
        shown.display(),
        r.scene.system.n,
        short(r.scene.material.h0),
        short(r.scene.material.kappa),
        num(r.scene.dt()),
        short(r.scene.numerics.dt_over_tm),
        r.scene.numerics.preset.name()
    )
}

/// What `shear` prints at the end, after its [`header`]: why it stopped and where the files are
/// (those of the run in `dir`, shown as the folder `shown` that the user named).
pub fn report(dir: &Path, shown: &Path, reason: StopReason, session_wall: f64) -> CmdResult {
    let r = read_record(dir)?;
    let p = &r.protocol;
    let mut s = String::new();
    let why = match reason {
        StopReason::TimeLimit => format!("reached t_max = {} t_St", short(p.t_max)),
        StopReason::StrainReached => {
            format!("strain reached stop_strain = {}", short(p.stop_strain))
        }
        StopReason::Arrested => format!(
            "arrested: mean strain rate below {} / t_St over the last {} t_St",
            short(p.arrest_rate),
            short(p.arrest_window)
        ),
        StopReason::StepLimit => format!(
            "interrupted after the requested number of steps; continue with: softdyn shear --resume {}",
            shown.display()
        ),
    };
    let _ = writeln!(s, "stopped: {} ({why})", reason_name(reason));
    let rate = if r.wall_seconds > 0.0 {
        format!(" ({:.0} steps/s)", r.steps as f64 / r.wall_seconds)
    } else {
        String::new()
    };
    let _ = writeln!(
        s,
        "  t = {} t_St, strain gamma = {}, {} steps, {} rows; wall {:.1} s in all{rate}, {session_wall:.1} s this session",
        num(r.time),
        num(r.strain),
        r.steps,
        r.rows,
        r.wall_seconds
    );
    if let Some(b) = &r.balance {
        let per = |x: u64| x as f64 / b.steps.max(1) as f64;
        let _ = writeln!(
            s,
            "  force balance per step: {:.2} Newton iterations, {:.2} pair evaluations, {:.1} CG iterations \
             (CG {:.0} % of the step time); {} loose steps, {} cold starts, {} indefinite solves",
            per(b.newton_iterations),
            per(b.pair_evaluations),
            per(b.cg_iterations),
            100.0 * b.cg_seconds / b.step_seconds.max(f64::MIN_POSITIVE),
            b.loose_steps,
            b.cold_starts,
            b.indefinite_solves
        );
    }
    if let Some(i) = &r.inertial_transient {
        let _ = writeln!(
            s,
            "  warning: {} (run.json: inertial_transient)",
            i.describe()
        );
    }
    if let Some(w) = ramp::ended_inside(&r) {
        let _ = writeln!(s, "  warning: {w}");
    }
    let _ = writeln!(s, "files in {}:", dir.display());
    for name in [files::SERIES, files::RUN, files::FINAL, files::CHECKPOINT] {
        if dir.join(name).is_file() {
            let _ = writeln!(s, "  {name}");
        }
    }
    let vtk_dir = dir.join(vtk::DIR);
    if let Ok(entries) = std::fs::read_dir(&vtk_dir) {
        let count = entries
            .filter_map(Result::ok)
            .filter(|e| {
                e.file_name().to_string_lossy().starts_with("state_")
                    && e.path().extension().is_some_and(|x| x == "vtu")
            })
            .count();
        let _ = writeln!(
            s,
            "  {}/ ({count} snapshots; open {} in ParaView)",
            vtk::DIR,
            vtk_dir.join(vtk::PARTICLES_PVD).display()
        );
    }
    if reason != StopReason::StepLimit {
        let _ = writeln!(s, "next: softdyn analyze {} --plot", shown.display());
    }
    Ok(s)
}
