//! `softdyn`: the command line of the softdyn workspace, one thin subcommand per step.
//!
//! Every subcommand parses its arguments (clap derive), calls the library crates, and formats
//! the result. Errors are printed as `error: ...` on stderr with a non-zero exit status.

#![forbid(unsafe_code)]

mod cmd;
mod estimate;
mod lock;
mod output;
mod progress;
mod ramp;
mod record;
mod replace;
mod scene_args;
mod signals;

use clap::{Parser, Subcommand};
use std::io::Write;
use std::process::ExitCode;

/// Soft Dynamics of dense suspensions of elastic particles in a viscous liquid.
///
/// Reduced units everywhere unless a subcommand says otherwise: lengths in particle
/// diameters d, stresses in the confining stress P, times in Stokes times t_St = 3 pi eta / P.
/// The model is that of Rognon, Einav and Gay, "Internal relaxation time in immersed
/// particulate materials" (see docs/model.md).
#[derive(Debug, Parser)]
#[command(name = "softdyn", version, about, long_about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    Run(cmd::run::Args),
    Scene(cmd::scene::Args),
    Prepare(cmd::prepare::Args),
    Shear(cmd::shear::Args),
    Tile(cmd::tile::Args),
    Analyze(cmd::analyze::Args),
    Timescales(cmd::timescales::Args),
    TwoBody(cmd::two_body::Args),
}

/// Stack of the worker threads that run a subcommand (the main thread's usual 8 MiB).
const WORKER_STACK_BYTES: usize = 8 << 20;

fn main() -> ExitCode {
    let cli = Cli::parse();
    if matches!(
        cli.command,
        Command::Prepare(_) | Command::Shear(_) | Command::Run(_)
    ) {
        // These stop at a step boundary on SIGINT or SIGTERM, keeping what they made.
        signals::install();
    }
    // The subcommand runs on a worker of its own rayon pool (RAYON_NUM_THREADS threads, or one
    // per core), so that the parallel loops of every step start on a worker: from the main
    // thread each loop is a hand-over to the pool and back, and with one thread that put the
    // worker to sleep and woke it again several times a step (at the paper's step a fifth to a
    // third of a one-thread shear's CPU went to context switches and rayon's idle spinning,
    // docs/performance.md). The same loops are split the same way, so results are unchanged.
    // If no pool can be built, the work runs here.
    let pool = rayon::ThreadPoolBuilder::new()
        .stack_size(WORKER_STACK_BYTES)
        .build();
    let result = match pool {
        Ok(pool) => pool.install(|| run_command(&cli.command)),
        Err(_) => run_command(&cli.command),
    };
    match result.and_then(|text| output::print_stdout(&text)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            if let Some(i) = err.downcast_ref::<signals::Interrupted>() {
                let _ = writeln!(std::io::stderr(), "{i}");
                return ExitCode::from(u8::try_from(signals::exit_status(i.signal)).unwrap_or(1));
            }
            let mut msg = format!("error: {err}");
            let mut source = err.source();
            while let Some(cause) = source {
                msg.push_str(&format!("\n  caused by: {cause}"));
                source = cause.source();
            }
            // stderr may be closed too; nothing more to do then.
            let _ = writeln!(std::io::stderr(), "{msg}");
            ExitCode::FAILURE
        }
    }
}

/// Runs one subcommand: its text for stdout, or its error.
fn run_command(command: &Command) -> cmd::CmdResult {
    match command {
        Command::Run(args) => cmd::run::run(args),
        Command::Scene(args) => cmd::scene::run(args),
        Command::Prepare(args) => cmd::prepare::run(args),
        Command::Shear(args) => cmd::shear::run(args),
        Command::Tile(args) => cmd::tile::run(args),
        Command::Analyze(args) => cmd::analyze::run(args),
        Command::Timescales(args) => cmd::timescales::run(args),
        Command::TwoBody(args) => cmd::two_body::run(args),
    }
}
