//! `softdyn run`: prepare, shear and analyze in sequence, the main job in one command.

use super::CmdResult;
use super::analyze::{ANALYSIS, GAMMA_PNG, analyze_run};
use super::prepare::{prepare_and_write, summary_text};
use super::shear;
use crate::output::{BoxError, num, print_stdout};
use crate::scene_args::{
    NumericsFlags, PhysicsFlags, ProtocolFlags, SceneFile, overrides, print_prepare_warnings,
    refuse_unpreparable,
};
use softdyn_analysis::{DEFAULT_H_SEP, DeltaOptions};
use softdyn_experiment::shear::files;
use softdyn_scene::{Scene, Snapshot};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Prepare a packing, shear it and measure Delta: the whole creep experiment in one command
///
/// Runs in sequence, in the folder --out (default softdyn-out/):
///   prepare  -> OUT/packing.json   (as `softdyn prepare`)
///   shear    -> OUT/run/           (as `softdyn shear --packing OUT/packing.json`)
///   analyze  -> OUT/run/analysis.json and OUT/run/gamma.png (as `softdyn analyze --plot`)
///
/// and prints Delta (or the state of a run without one) and where the plot is.
///
/// Without --scene the embedded demo scene is used (Scene::demo(); `softdyn scene --demo`
/// prints every key): a small packing with a large steric length h0 and the `fast` numerics
/// preset, small enough to finish in about a minute on 2 cores; its N, h0, tau and dt are
/// printed first. Flags override single keys of the scene. t_sep of Eq. (5) is quoted for
/// h_sep = d (the paper: "of the order of d").
///
/// A folder that already holds a run is refused unless --force, which deletes the earlier
/// run's files (OUT/run/: series.csv, checkpoint.json, final.json, run.json, analysis.json,
/// gamma.png, vtk/). Units: lengths in d, stresses in P, times in t_St = 3 pi eta / P.
///
/// Example: softdyn run --out softdyn-out/
#[derive(Debug, clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    #[command(flatten)]
    pub scene: SceneFile,
    /// Output folder (created).
    #[arg(long, value_name = "DIR", default_value = "softdyn-out")]
    pub out: PathBuf,
    /// Replace an earlier run in the output folder.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub physics: PhysicsFlags,
    #[command(flatten)]
    pub numerics: NumericsFlags,
    #[command(flatten)]
    pub protocol: ProtocolFlags,
}

/// The files of an earlier run that `--force` removes.
const RUN_FILES: [&str; 6] = [
    files::SERIES,
    files::CHECKPOINT,
    files::FINAL,
    files::RUN,
    ANALYSIS,
    GAMMA_PNG,
];

/// Runs `softdyn run`.
pub fn run(args: &Args) -> CmdResult {
    let total = Instant::now();
    let base = args.scene.load(Scene::demo)?;
    let o = overrides(
        Some(&args.physics),
        Some(&args.numerics),
        Some(&args.protocol),
    );
    let scene = o.apply(&base)?;
    let packing = args.out.join("packing.json");
    let run_dir = args.out.join("run");
    // Refuse a scene that cannot be prepared before touching an earlier run.
    refuse_unpreparable(&scene)?;
    clear_earlier_run(&run_dir, args.force)?;
    print_prepare_warnings(&scene);
    let m = &scene.material;
    print_stdout(&format!(
        "softdyn run: N = {}, h0 = {}, kappa = {}, tau = {} P, beta = {} t_St, dt = {} t_St ({} t_M, preset {}), into {}\n\n[1/3] prepare\n",
        scene.system.n,
        m.h0,
        m.kappa,
        scene.protocol.tau,
        scene.protocol.beta,
        num(scene.dt()),
        scene.numerics.dt_over_tm,
        scene.numerics.preset.name(),
        args.out.display()
    ))?;

    let (prepared, prepare_wall) = prepare_and_write(&scene, &packing)?;
    print_stdout(&summary_text(&scene, &prepared, prepare_wall, &packing))?;

    print_stdout("\n[2/3] shear\n")?;
    let t_shear = Instant::now();
    let snap = Snapshot::read(&packing)?;
    let mut run = shear::start(&packing, &snap, &scene, None, &run_dir)?;
    let (reason, _) = shear::drive(&mut run, None)?;
    let shear_wall = t_shear.elapsed().as_secs_f64();
    print_stdout(&shear::report(&run_dir, reason, shear_wall)?)?;

    print_stdout("\n[3/3] analyze\n")?;
    let t_analyze = Instant::now();
    let done = analyze_run(
        &run_dir,
        None,
        &DeltaOptions::default(),
        DEFAULT_H_SEP,
        &run_dir.join(ANALYSIS),
        true,
    )?;
    let analyze_wall = t_analyze.elapsed().as_secs_f64();
    print_stdout(&super::analyze::report(
        &done.series,
        &done.analysis,
        done.record.as_ref(),
        DEFAULT_H_SEP,
        &done.written,
    ))?;

    let mut s = String::new();
    let a = &done.analysis;
    let result = match a.delta {
        Some(d) => format!("Delta = {} t_St ({})", num(d), a.state),
        None => format!("state {}: no Delta", a.state),
    };
    let _ = writeln!(
        s,
        "\nresult: {result}; N = {}, h0 = {}, tau = {} P, dt = {} t_St",
        scene.system.n,
        m.h0,
        scene.protocol.tau,
        num(scene.dt())
    );
    let _ = writeln!(s, "plot: {}", run_dir.join(GAMMA_PNG).display());
    let _ = writeln!(
        s,
        "wall time: prepare {prepare_wall:.1} s, shear {shear_wall:.1} s, analyze {analyze_wall:.1} s, total {:.1} s",
        total.elapsed().as_secs_f64()
    );
    Ok(s)
}

/// Refuses a run folder that holds a run, or with `force` deletes that run's files.
fn clear_earlier_run(dir: &Path, force: bool) -> Result<(), BoxError> {
    let present: Vec<&str> = RUN_FILES
        .iter()
        .copied()
        .filter(|f| dir.join(f).exists())
        .collect();
    if present.is_empty() {
        return Ok(());
    }
    if !force {
        return Err(format!(
            "'{}' already holds a run ({}): add --force to replace it, or choose another --out",
            dir.display(),
            present.join(", ")
        )
        .into());
    }
    for f in present {
        let p = dir.join(f);
        std::fs::remove_file(&p).map_err(|e| format!("cannot remove '{}': {e}", p.display()))?;
    }
    let vtk = dir.join("vtk");
    if vtk.is_dir() {
        std::fs::remove_dir_all(&vtk)
            .map_err(|e| format!("cannot remove '{}': {e}", vtk.display()))?;
    }
    Ok(())
}
