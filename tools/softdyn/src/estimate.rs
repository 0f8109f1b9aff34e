//! Before a long job: an estimate of its memory and wall time, from the number of particles N,
//! the time step, how long the protocol runs and a measured cost per particle-step.
//!
//! The model is deliberately plain: `seconds = steps * N * cost / (0.95 threads)` and
//! `bytes = BASE_BYTES + N * BYTES_PER_PARTICLE`. The costs are medians measured on the 2-core
//! development machine (24 GiB, release build, one thread; `docs/performance.md`, "Threads and
//! scale", and the timed runs there): a second thread gives 1.8-1.96x from N = 1000 up, hence
//! the 0.95 per thread. Small systems cost more per particle (the fixed cost of a step), but
//! they are not long jobs. A job whose estimate exceeds [`ANNOUNCE_SECONDS`] or
//! [`ANNOUNCE_BYTES`] is announced on stderr before any work.

use crate::progress::duration_text;
use softdyn_scene::{ParticleScheme, Scene};

/// Wall seconds per particle and step of the stiffness-scaled Verlet with implicit contacts
/// (the `fast` preset), all modes, one thread: 2.14-2.35 us at N = 1e3 .. 1e5 on an idle box,
/// 2.55 us measured in a shear at N = 1000 on a loaded one.
pub const FAST_SECONDS: f64 = 2.3e-6;
/// The same for the Gear and plain Verlet schemes with explicit contacts (the `faithful`
/// preset), all modes, one thread: 1.26 ms a step at N = 1000 (1.45 ms in a loaded shear).
pub const FAITHFUL_SECONDS: f64 = 1.3e-6;
/// The same for the overdamped scheme (the force balance of massless particles): 12-14.5 ms a
/// step at N = 1000 in creep runs.
pub const OVERDAMPED_SECONDS: f64 = 13e-6;
/// The cost of the normal-mode kernel (no sliding, no rotation) over all modes: 0.54-0.64.
pub const NORMAL_ONLY_FACTOR: f64 = 0.6;
/// Memory per particle: the step's state, pairs and work buffers (3.4 kB at N = 1e5) and the
/// records of a state file being written.
pub const BYTES_PER_PARTICLE: f64 = 4000.0;
/// Memory of the process before any particle (binary, thread stacks, allocator).
pub const BASE_BYTES: f64 = 10e6;
/// The compaction of `prepare` typically runs `COMPACTION_T_ST_PER_CBRT_N * N^(1/3)` t_St
/// before its thresholds hold: 58, 87 and 162 t_St measured at N = 60, 150 and 1000 (the box
/// closes from a height that grows as N^(1/3)).
pub const COMPACTION_T_ST_PER_CBRT_N: f64 = 16.0;
/// A job estimated to take longer (wall seconds) is announced before its work.
pub const ANNOUNCE_SECONDS: f64 = 60.0;
/// A job estimated to need more memory (bytes) is announced before its work.
pub const ANNOUNCE_BYTES: f64 = 1024.0 * 1024.0 * 1024.0;

/// What a job is expected to cost.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Time steps.
    pub steps: f64,
    /// Wall seconds.
    pub seconds: f64,
    /// Peak memory, in bytes.
    pub bytes: f64,
    /// Whether `steps` and `seconds` are only an upper bound (the adaptive step, counted at
    /// its first step, grows in slow phases).
    pub at_most: bool,
}

/// Seconds per particle-step of the particle scheme `scheme` with the modes of `scene`.
fn cost(scene: &Scene, scheme: ParticleScheme) -> f64 {
    let base = match scheme {
        ParticleScheme::Scaled => FAST_SECONDS,
        ParticleScheme::Gear | ParticleScheme::Verlet => FAITHFUL_SECONDS,
        ParticleScheme::Overdamped => OVERDAMPED_SECONDS,
    };
    if scene.modes.sliding || scene.modes.rotation {
        base
    } else {
        base * NORMAL_ONLY_FACTOR
    }
}

/// The threads the steps run on (rayon's pool: `RAYON_NUM_THREADS`, else one per core).
fn threads() -> f64 {
    rayon::current_num_threads().max(1) as f64
}

/// Memory of a system of `n` particles.
fn memory(n: usize) -> f64 {
    BASE_BYTES + n as f64 * BYTES_PER_PARTICLE
}

/// A shear run of `scene` from `t_from` to its `t_max` (t_St): at most this many steps (it may
/// stop earlier, at its stop strain or when arrested). With the adaptive step, counted at its
/// first step (`dt_over_tm`): an upper bound.
pub fn shear(scene: &Scene, t_from: f64) -> Estimate {
    let n = scene.system.n;
    let steps = ((scene.protocol.t_max - t_from).max(0.0) / scene.dt()).ceil();
    Estimate {
        steps,
        seconds: steps * n as f64 * cost(scene, scene.numerics.particle_scheme)
            / (0.95 * threads()),
        bytes: memory(n),
        at_most: scene.numerics.tolerance.is_some(),
    }
}

/// A preparation of `scene`: the compaction (normal mode, the scaled scheme, at
/// `softdyn_packing::compaction_dt_over_tm`) for its typical duration, at most
/// `prepare.max_time`, then the relaxation's shortest time at the scene's own step.
pub fn prepare(scene: &Scene) -> Estimate {
    let n = scene.system.n;
    let t_m = scene.material.t_m();
    let compaction_t = (COMPACTION_T_ST_PER_CBRT_N * (n as f64).cbrt()).min(scene.prepare.max_time);
    let compaction_steps =
        (compaction_t / (softdyn_packing::compaction_dt_over_tm(scene) * t_m)).ceil();
    let relaxation_steps = (softdyn_packing::RELAXATION_MIN_TIME / scene.dt()).ceil();
    let compaction_cost = if scene.numerics.particle_scheme == ParticleScheme::Overdamped {
        OVERDAMPED_SECONDS
    } else {
        FAST_SECONDS
    } * NORMAL_ONLY_FACTOR;
    let per_thread = 0.95 * threads();
    Estimate {
        steps: compaction_steps + relaxation_steps,
        seconds: n as f64
            * (compaction_steps * compaction_cost
                + relaxation_steps * cost(scene, scene.numerics.particle_scheme))
            / per_thread,
        bytes: memory(n),
        at_most: false,
    }
}

/// A number of bytes as `12 MB`, `3.4 GB`.
pub fn bytes_text(bytes: f64) -> String {
    if bytes >= 1e9 {
        format!("{:.1} GB", bytes / 1e9)
    } else {
        format!("{:.0} MB", (bytes / 1e6).max(1.0))
    }
}

/// The estimate as one line: `what` (the job, with its length), then the steps, the wall time
/// and the memory, with the basis of the figures.
pub fn text(what: &str, e: &Estimate) -> String {
    format!(
        "{what}: {} {:.2e} steps, {} of wall time on {} thread{} and {} of memory (from a \
         measured cost per particle-step; a rough guide, not a promise{})",
        if e.at_most { "at most" } else { "about" },
        e.steps,
        duration_text(e.seconds),
        threads(),
        if threads() == 1.0 { "" } else { "s" },
        bytes_text(e.bytes),
        if e.at_most {
            "; the adaptive step, counted at its first step, grows where the motion is slow"
        } else {
            ""
        }
    )
}

/// Announces `e` on stderr (`estimate: ...`) when it is a long or large job.
pub fn announce(what: &str, e: &Estimate) {
    if e.seconds >= ANNOUNCE_SECONDS || e.bytes >= ANNOUNCE_BYTES {
        let _ = std::io::Write::write_all(
            &mut std::io::stderr(),
            format!("estimate: {}\n", text(what, e)).as_bytes(),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_shear_costs_what_was_measured() {
        let scene = Scene::default();
        let e = shear(&scene, 0.0);
        // N = 1000, t_max = 200 t_St at 40 t_M: 47 124 steps of about 2.3 ms on one thread.
        assert_eq!(e.steps, (200.0 / scene.dt()).ceil());
        let one_thread = e.steps * 1000.0 * FAST_SECONDS;
        assert!((e.seconds * 0.95 * threads() - one_thread).abs() < 1e-6 * one_thread);
        assert!(e.bytes > 10e6 && e.bytes < 20e6);
        let mut faithful = scene.clone();
        faithful
            .numerics
            .set_preset(softdyn_scene::Preset::Faithful);
        // The paper's step: 200x the steps at about half the cost each.
        let f = shear(&faithful, 0.0);
        assert!(f.seconds > 80.0 * e.seconds && f.seconds < 150.0 * e.seconds);
    }

    #[test]
    fn a_huge_preparation_is_announced_for_its_memory() {
        let mut scene = Scene::default();
        scene.system.n = 10_000_000;
        let e = prepare(&scene);
        assert!(e.bytes > ANNOUNCE_BYTES && e.seconds > ANNOUNCE_SECONDS);
        assert!(text("prepare", &e).contains("GB of memory"));
        assert_eq!(bytes_text(3.4e9), "3.4 GB");
        assert_eq!(bytes_text(12.3e6), "12 MB");
    }
}
