//! `softdyn shear`: the creep test on a packing, in a run folder that can be resumed.

use super::CmdResult;
use crate::output::{BoxError, num};
use crate::progress;
use crate::scene_args::{NumericsFlags, ProtocolFlags, overrides, print_warnings};
use softdyn_experiment::shear::{
    RunRecord, ShearProgress, ShearProtocol, ShearRun, StopReason, files,
};
use softdyn_scene::{Scene, Snapshot};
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
///   run.json         scene, protocol, softdyn version, wall time, steps, stop reason
///   vtk/             with --vtk-every: particles with radius, velocity, spin, for ParaView
///
/// The run stops at --t-max, when the strain reaches --stop-strain, or when the material has
/// arrested (after the ramp, t > 5 beta, the mean strain rate over protocol.arrest_window is
/// below protocol.arrest_rate; both scene keys, defaults 20 t_St and 1e-5 / t_St).
///
/// A killed run continues with `softdyn shear --resume DIR`: series.csv is cut back to the last
/// checkpoint and the run goes on to the same series.csv and final state, bit for bit, as an
/// uninterrupted run. A progress bar on stderr (terminals only) shows simulated time, strain,
/// steps/s and ETA.
///
/// Example: softdyn shear --packing packing.json --tau 0.5 --out runs/h0-2e-3_tau-0.5/
#[derive(Debug, clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// The packing (state file) to shear.
    #[arg(long, value_name = "FILE", required_unless_present = "resume")]
    pub packing: Option<PathBuf>,
    /// The run folder (created; one that already holds a run is refused).
    #[arg(long, value_name = "DIR", required_unless_present = "resume")]
    pub out: Option<PathBuf>,
    /// Continue the killed run in this folder from its last checkpoint, with its own scene
    /// and protocol (no other flag may be given).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["packing", "out"])]
    pub resume: Option<PathBuf>,
    #[command(flatten)]
    pub protocol: ProtocolFlags,
    #[command(flatten)]
    pub numerics: NumericsFlags,
    /// Write a VTK snapshot (vtk/state_NNNNNN.vtk) every this many t_St.
    #[arg(long, value_name = "T_ST", allow_hyphen_values = true)]
    pub vtk_every: Option<f64>,
    /// Stop after this many steps of this session without finishing the run, as if killed
    /// (for tests of --resume).
    #[arg(long, hide = true)]
    pub max_steps: Option<u64>,
}

/// Runs `softdyn shear`.
pub fn run(args: &Args) -> CmdResult {
    let mut run = match &args.resume {
        Some(dir) => {
            let o = overrides(None, Some(&args.numerics), Some(&args.protocol));
            if !o.is_empty() || args.vtk_every.is_some() {
                return Err(format!(
                    "--resume continues the run with the scene and protocol of its run.json; \
                     it cannot be combined with {}",
                    flags_given(&o, args.vtk_every.is_some())
                )
                .into());
            }
            resume(dir)?
        }
        None => {
            let (Some(packing), Some(out)) = (&args.packing, &args.out) else {
                return Err("give --packing FILE and --out DIR, or --resume DIR".into());
            };
            let snap = Snapshot::read(packing)?;
            let o = overrides(None, Some(&args.numerics), Some(&args.protocol));
            let scene = o.apply(&snap.scene)?;
            print_warnings(&scene);
            start(packing, &snap, &scene, args.vtk_every, out)?
        }
    };
    let (reason, wall) = drive(&mut run, args.max_steps)?;
    report(run.dir(), reason, wall)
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

/// Starts a new run in `out` from the packing `snap` (read from `packing`) under `scene`.
pub fn start(
    packing: &Path,
    snap: &Snapshot,
    scene: &Scene,
    vtk_every: Option<f64>,
    out: &Path,
) -> Result<ShearRun, BoxError> {
    if let Some(v) = vtk_every
        && !(v.is_finite() && v > 0.0)
    {
        return Err(format!("--vtk-every must be a positive number of t_St, got {v}").into());
    }
    let mut protocol = ShearProtocol::from_scene(scene);
    protocol.vtk_every = vtk_every;
    Ok(ShearRun::start(
        out,
        &packing.display().to_string(),
        snap,
        scene,
        protocol,
    )?)
}

/// Re-attaches to the run in `dir`, refusing a folder without a run and a finished run.
pub fn resume(dir: &Path) -> Result<ShearRun, BoxError> {
    if !dir.is_dir() {
        return Err(format!("--resume '{}': no such folder", dir.display()).into());
    }
    let record = read_record(dir)?;
    if record.stop_reason.is_none() && !dir.join(files::CHECKPOINT).exists() {
        return Err(format!(
            "'{}' has no checkpoint yet: the run stopped before its first one (at t = {} t_St), \
             so there is nothing to resume; remove the folder and start the run again",
            dir.display(),
            num(record.protocol.checkpoint_every)
        )
        .into());
    }
    if let Some(reason) = record.stop_reason {
        return Err(format!(
            "'{}' holds a finished run ({}, t = {} t_St, strain {}): nothing to resume",
            dir.display(),
            reason_name(reason),
            num(record.time),
            num(record.strain)
        )
        .into());
    }
    Ok(ShearRun::resume(dir)?)
}

/// Reads `dir/run.json`.
pub fn read_record(dir: &Path) -> Result<RunRecord, BoxError> {
    let path = dir.join(files::RUN);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "'{}' holds no shear run: cannot read {}: {e}",
            dir.display(),
            path.display()
        )
    })?;
    serde_json::from_str(&text)
        .map_err(|e| format!("{}: not a softdyn run record: {e}", path.display()).into())
}

/// Runs `run` to its end (or `max_steps` steps) with a progress bar; returns why it stopped and
/// the wall time of this session in seconds.
pub fn drive(run: &mut ShearRun, max_steps: Option<u64>) -> Result<(StopReason, f64), BoxError> {
    let bar = progress::fraction_bar("shear");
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
        bar.set_message(format!(
            "t = {:.2}/{} t_St  gamma = {:.4}/{}  {:.0} steps/s",
            p.time, p.t_max, p.strain, p.stop_strain, rate
        ));
    });
    bar.finish_and_clear();
    let dir = run.dir().display().to_string();
    let reason = result.map_err(|e| format!("shear run in '{dir}': {e}"))?;
    Ok((reason, start.elapsed().as_secs_f64()))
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

/// What `shear` prints at the end: why it stopped and where the files are.
pub fn report(dir: &Path, reason: StopReason, session_wall: f64) -> CmdResult {
    let r = read_record(dir)?;
    let p = &r.protocol;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "shear run {}: N = {}, h0 = {}, kappa = {}, tau = {} P, beta = {} t_St, dt = {} t_St ({} t_M, preset {})",
        dir.display(),
        r.scene.system.n,
        r.scene.material.h0,
        r.scene.material.kappa,
        p.tau,
        p.beta,
        num(r.scene.dt()),
        r.scene.numerics.dt_over_tm,
        r.scene.numerics.preset.name()
    );
    let why = match reason {
        StopReason::TimeLimit => format!("reached t_max = {} t_St", p.t_max),
        StopReason::StrainReached => format!("strain reached stop_strain = {}", p.stop_strain),
        StopReason::Arrested => format!(
            "arrested: mean strain rate below {} / t_St over the last {} t_St",
            p.arrest_rate, p.arrest_window
        ),
        StopReason::StepLimit => format!(
            "interrupted after the requested number of steps; continue with: softdyn shear --resume {}",
            dir.display()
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
    let _ = writeln!(s, "files in {}:", dir.display());
    for name in [files::SERIES, files::RUN, files::FINAL, files::CHECKPOINT] {
        if dir.join(name).is_file() {
            let _ = writeln!(s, "  {name}");
        }
    }
    let vtk = dir.join("vtk");
    if let Ok(entries) = std::fs::read_dir(&vtk) {
        let count = entries
            .filter_map(Result::ok)
            .filter(|e| e.path().extension().is_some_and(|x| x == "vtk"))
            .count();
        let _ = writeln!(s, "  vtk/ ({count} snapshots)");
    }
    if reason != StopReason::StepLimit {
        let _ = writeln!(s, "next: softdyn analyze {} --plot", dir.display());
    }
    Ok(s)
}
