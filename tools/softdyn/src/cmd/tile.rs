//! `softdyn tile`: a large packing from a small one, as `K x K x K` periodic copies.

use super::CmdResult;
use crate::output::{BoxError, check_writable, num};
use crate::record::read_packing;
use softdyn_experiment::{Simulation, drive, numerics};
use softdyn_packing::{PackingSummary, summarize, tile, without_continuation};
use softdyn_scene::Snapshot;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// Replicate a packing K x K x K times into a cell K times as large in each direction
///
/// Particle i of copy (a, b, c) sits at X_i + (a Lx + b s, b H, c Lz) (s: the Lees-Edwards
/// offset), every pair's contact state (gap, deflections, branch) is copied to the copies of
/// its particles, and the scene's N becomes K^3 N: the replica is the same material state
/// (same stress, packing fraction, coordination and gaps; the summary compares them) at K^3
/// times the size, for the cost of preparing the small one. Its disorder repeats with the
/// small cell's period until the dynamics decorrelate the copies (shearing does); prepare the
/// large packing itself where that matters. The integrator's history (forces, predictor
/// history, kick masses) is not copied: a shear of the replica starts from the positions,
/// velocities and pair states alone. Packings and final states can be tiled, checkpoints not.
///
/// Example: softdyn prepare --n 1000 --out small.json && softdyn tile --packing small.json
///          --copies 10 --out large.json   (N = 1e6)
#[derive(Debug, clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// The packing (or final state) to replicate.
    #[arg(long, value_name = "FILE")]
    pub packing: PathBuf,
    /// Copies along each axis, K (K^3 copies in all).
    #[arg(long, value_name = "K")]
    pub copies: usize,
    /// Where to write the replica (JSON state file; its folder is created if needed).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Replace a file already at --out.
    #[arg(long)]
    pub force: bool,
}

/// The summary of a state as a system: what `softdyn prepare` reports of a packing.
fn summary_of(file: &str, snap: &Snapshot) -> Result<PackingSummary, BoxError> {
    let scene = &snap.scene;
    let sim = Simulation::from_snapshot(file, snap, scene, drive(scene, None), numerics(scene)?)?;
    Ok(summarize(&sim))
}

/// Runs `softdyn tile`.
pub fn run(args: &Args) -> CmdResult {
    if args.out.exists() && !args.force {
        return Err(format!(
            "'{}' exists: choose another --out, or add --force to replace it",
            args.out.display()
        )
        .into());
    }
    check_writable(&args.out, true)?;
    let start = Instant::now();
    let (snap, _, _) = read_packing(&args.packing)?;
    let file = args.packing.display().to_string();
    let large = tile(&snap, args.copies).map_err(|e| format!("{file}: {e}"))?;
    // Both without the integrator's history, so that they are summarised alike.
    let before = summary_of(&file, &without_continuation(&snap))?;
    let after = summary_of(&args.out.display().to_string(), &large)?;
    large.write_atomic(&args.out)?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} copies of {file} ({} x {} x {}): N = {} -> {}",
        args.copies.pow(3),
        args.copies,
        args.copies,
        args.copies,
        before.n,
        after.n
    );
    let row = |name: &str, a: f64, b: f64| format!("  {name:<22}{:>12} {:>12}\n", num(a), num(b));
    let _ = writeln!(s, "  {:<22}{:>12} {:>12}", "", "original", "replica");
    s.push_str(&row("cell H (d)", before.height, after.height));
    s.push_str(&row("cell Lx (d)", before.lx, after.lx));
    s.push_str(&row(
        "packing fraction",
        before.packing_fraction,
        after.packing_fraction,
    ));
    s.push_str(&row(
        "coordination Z",
        before.coordination,
        after.coordination,
    ));
    s.push_str(&row(
        "pairs / particle",
        ratio(before.pairs, before.n),
        ratio(after.pairs, after.n),
    ));
    s.push_str(&row(
        "p_yy - P (P)",
        before.residual_stress,
        after.residual_stress,
    ));
    s.push_str(&row(
        "sigma_xy (P)",
        before.shear_stress,
        after.shear_stress,
    ));
    let _ = writeln!(
        s,
        "written to {} ({} s)",
        args.out.display(),
        num(start.elapsed().as_secs_f64())
    );
    Ok(s)
}

/// `a / b` as a float.
fn ratio(a: usize, b: usize) -> f64 {
    a as f64 / b.max(1) as f64
}
