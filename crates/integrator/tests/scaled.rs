//! The stiffness-scaled Verlet scheme (`ParticleScheme::Scaled`): it runs where plain
//! Verlet's spins go unstable, keeps the results independent of the thread count and of a
//! restart, changes nothing where the pairs are soft, and the optional velocity damping.

mod common;

use common::{Fcc, material, numerics, on_threads, randomise_velocities, restarted};
use nalgebra::Vector3;
use softdyn_cell::Cell;
use softdyn_contact::{ContactModel, FullModel, Modes, Scheme};
use softdyn_integrator::{CellDrive, ParticleScheme, Particles, ShearStress, System};

fn creep_drive() -> CellDrive {
    CellDrive {
        pressure: Some(1.0),
        shear: Some(ShearStress::Ramp {
            tau_f: 0.5,
            beta: 1.0,
        }),
        response_time: 0.025,
    }
}

/// 108 spheres of the paper's material (`kappa = 1e-3`, `t_i = 0.1`) pressed together, under
/// the creep test's cell drive, all modes, implicit contacts at `dt = dt_over_tm t_M`.
fn packed(scheme: ParticleScheme, dt_over_tm: f64) -> System<FullModel> {
    let m = material(1e-3, 1e-2);
    let mut spec = Fcc::dense(4);
    spec.cells = [3, 3, 3];
    spec.skin = 0.15;
    let (mut p, cell) = spec.build();
    randomise_velocities(&mut p, 1e-3, 1e-2, 5);
    let num = numerics(
        scheme,
        Scheme::Implicit,
        dt_over_tm * m.maxwell_time(),
        0.15,
    );
    System::new(
        FullModel::new(m, Modes::ALL).unwrap(),
        p,
        cell,
        creep_drive(),
        num,
    )
    .unwrap()
}

/// At 30 t_M plain Verlet's spins blow up within a few dozen steps (`omega dt > 2` for the
/// spins turned by the tangential springs); the scaled scheme runs 300 steps with spins and
/// velocities of the order of the creep's.
#[test]
fn scaled_verlet_runs_where_plain_verlet_spins_blow_up() {
    let mut plain = packed(ParticleScheme::Verlet, 30.0);
    let failed = (0..300)
        .any(|_| plain.step().is_err() || plain.particles.spin.iter().any(|w| w.norm() > 10.0));
    assert!(failed, "plain Verlet at 30 t_M was expected to go unstable");
    let mut scaled = packed(ParticleScheme::Scaled, 30.0);
    scaled.run(300).unwrap();
    let w = scaled
        .particles
        .spin
        .iter()
        .map(|w| w.norm())
        .fold(0.0, f64::max);
    let v = scaled
        .particles
        .velocity
        .iter()
        .map(|v| v.norm())
        .fold(0.0, f64::max);
    assert!(w < 1.0 && v < 1.0, "spins up to {w}, velocities up to {v}");
}

/// With soft pairs (a small step: every bound far below the thresholds) the kicks use the true
/// masses, so the scaled scheme is plain Verlet bit for bit (the cell's mass too).
#[test]
fn with_soft_pairs_scaled_is_plain_verlet_bit_for_bit() {
    let mut a = packed(ParticleScheme::Verlet, 0.5);
    let mut b = packed(ParticleScheme::Scaled, 0.5);
    a.run(100).unwrap();
    b.run(100).unwrap();
    assert!(
        a.particles == b.particles,
        "positions, velocities or spins differ"
    );
    assert!(a.cell() == b.cell());
    assert!(a.pairs() == b.pairs());
}

fn fingerprint<M: ContactModel>(s: &System<M>) -> String {
    format!(
        "{:?}\n{:?}\n{:?}\n{:?}\n{:?}",
        s.particles,
        s.cell(),
        s.pairs(),
        s.continuation(),
        s.observables()
    )
}

/// 1 and 2 threads give the same bits, and a restart from the saved state and
/// [`softdyn_integrator::Continuation`] continues bit for bit (the kick masses are recomputed
/// from the pairs at the saved state, as the step had them).
#[test]
fn scaled_is_bit_identical_across_threads_and_restarts() {
    let run = |threads: usize| {
        on_threads(threads, || {
            let mut s = packed(ParticleScheme::Scaled, 30.0);
            s.run(200).unwrap();
            fingerprint(&s)
        })
    };
    assert!(run(1) == run(2), "1 and 2 threads differ");
    let mut a = packed(ParticleScheme::Scaled, 30.0);
    a.run(100).unwrap();
    let mut b = restarted(&a, None);
    a.run(100).unwrap();
    b.run(100).unwrap();
    assert!(
        fingerprint(&a) == fingerprint(&b),
        "the restart changed the state"
    );
}

/// The drag multiplies a free particle's velocity and spin by `exp(-rate dt)` per step, and
/// refuses a negative rate.
#[test]
fn velocity_damping_decays_a_free_particle_exactly() {
    let m = material(1e-3, 1e-2);
    let cell = Cell::new(6.0, 6.0, 6.0, 1.0 + 0.25 + 0.1).unwrap();
    let mut p = Particles::spheres(vec![Vector3::new(3.0, 3.0, 3.0)], vec![0.5], 0.1);
    p.velocity[0] = Vector3::new(1.0, 0.0, 0.0);
    p.spin[0] = Vector3::new(0.0, 0.0, 2.0);
    for scheme in [
        ParticleScheme::Verlet,
        ParticleScheme::Scaled,
        ParticleScheme::Gear,
    ] {
        let dt = m.maxwell_time();
        let num = numerics(scheme, Scheme::Implicit, dt, 0.1);
        let mut s = System::new(
            FullModel::new(m, Modes::ALL).unwrap(),
            p.clone(),
            cell.clone(),
            CellDrive::fixed(),
            num,
        )
        .unwrap();
        assert!(s.set_velocity_damping(-1.0).is_err());
        assert!(s.set_velocity_damping(f64::NAN).is_err());
        s.set_velocity_damping(50.0).unwrap();
        s.run(100).unwrap();
        let expected = (-50.0 * 100.0 * dt).exp();
        let v = s.particles.velocity[0].x;
        let w = s.particles.spin[0].z;
        assert!(
            (v - expected).abs() < 1e-12,
            "{scheme:?}: v {v} vs {expected}"
        );
        assert!((w - 2.0 * expected).abs() < 1e-12, "{scheme:?}: w {w}");
    }
}

/// From 4096 particles on, the kicks, the drift and the wrap run in parallel too: still the
/// same bits with 1 and 2 threads (4096 spheres, all modes, the fast numerics).
#[test]
fn large_systems_are_bit_identical_across_threads() {
    let run = |threads: usize| {
        on_threads(threads, || {
            let m = material(1e-3, 1e-2);
            let mut spec = Fcc::dense(8);
            spec.cells = [8, 8, 16];
            spec.skin = 0.15;
            let (mut p, cell) = spec.build();
            randomise_velocities(&mut p, 1e-3, 1e-2, 7);
            let num = numerics(
                ParticleScheme::Scaled,
                Scheme::Implicit,
                30.0 * m.maxwell_time(),
                0.15,
            );
            let mut s = System::new(
                FullModel::new(m, Modes::ALL).unwrap(),
                p,
                cell,
                creep_drive(),
                num,
            )
            .unwrap();
            s.run(20).unwrap();
            fingerprint(&s)
        })
    };
    assert!(run(1) == run(2), "1 and 2 threads differ at N = 4096");
}
