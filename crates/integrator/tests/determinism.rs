//! Determinism: the same system gives the same bits with 1 or 2 threads, and whatever the
//! neighbour-list rebuild schedule.

mod common;

use common::{Fcc, material, numerics, on_threads, randomise_velocities};
use softdyn_contact::{ContactModel, FullModel, Modes, NormalModel, Scheme};
use softdyn_integrator::{CellDrive, ParticleScheme, System};

/// Everything of the state, printed exactly (`{:?}` of an f64 round-trips and tells -0 from 0).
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

/// 500 agitated spheres in a cell sheared at a held rate (pairs enter and leave the cut-off,
/// the list is rebuilt), `steps` steps in a rayon pool of `threads` threads.
fn run<M: ContactModel>(
    model: M,
    scheme: ParticleScheme,
    skin: f64,
    threads: usize,
    steps: u64,
) -> (String, u64, usize) {
    let mut spec = Fcc::dense(99);
    spec.cells = [5, 5, 5];
    spec.skin = 0.3; // the cell is built for the largest skin used
    let (mut p, mut cell) = spec.build();
    randomise_velocities(&mut p, 1.0, 10.0, 3);
    cell.set_rates(2.0, 0.0).unwrap();
    let dt = 0.2 * model.material().maxwell_time();
    on_threads(threads, || {
        let mut s = System::new(
            model,
            p,
            cell,
            CellDrive::fixed(),
            numerics(scheme, Scheme::Explicit, dt, skin),
        )
        .unwrap();
        let pairs = s.observables().pairs;
        s.run(steps).unwrap();
        (fingerprint(&s), s.list_builds(), pairs)
    })
}

/// 1 and 2 threads: bit-identical states (positions, velocities, spins, pair states, forces,
/// Gear history, stress, energy ledger). The candidate list (thousands of pairs) is split
/// into several parallel chunks, so a reduction in completion order would show.
#[test]
fn one_and_two_threads_give_identical_bits() {
    let m = material(1e-2, 1e-2);
    let full = FullModel::new(m, Modes::ALL).unwrap();
    let (a, builds, pairs) = run(full, ParticleScheme::Verlet, 0.05, 1, 300);
    let (b, _, _) = run(full, ParticleScheme::Verlet, 0.05, 2, 300);
    assert!(pairs > 1500, "too few pairs ({pairs}) to split the work");
    assert!(builds > 1, "the list should be rebuilt during the run");
    assert!(a == b, "Verlet, all modes: 1 and 2 threads differ");
    let normal = NormalModel::new(m).unwrap();
    let (a, _, _) = run(normal, ParticleScheme::Gear, 0.05, 1, 300);
    let (b, _, _) = run(normal, ParticleScheme::Gear, 0.05, 2, 300);
    assert!(a == b, "Gear, normal mode: 1 and 2 threads differ");
}

/// Different skins give different candidate lists and rebuild schedules, but the pairs within
/// the cut-off, their states and the order of every sum are the same: identical bits.
#[test]
fn the_rebuild_schedule_does_not_change_a_bit() {
    let m = material(1e-2, 1e-2);
    let full = FullModel::new(m, Modes::ALL).unwrap();
    for scheme in [ParticleScheme::Verlet, ParticleScheme::Gear] {
        let (a, builds_small, _) = run(full, scheme, 0.02, 2, 300);
        let (b, builds_large, _) = run(full, scheme, 0.3, 2, 300);
        assert!(
            builds_small >= 3 && builds_large == 1,
            "skins must give different schedules: {builds_small} vs {builds_large} builds"
        );
        assert!(
            a == b,
            "{scheme:?}: skins 0.02 and 0.3 give different states"
        );
    }
}

/// A restart from the saved particles, cell, pair states and `Continuation` continues bit for
/// bit: the whole state for Verlet (ledger included); for Gear the dynamics (particles, pair
/// states, forces, Gear history), while its energy ledger may differ in the last bits (the
/// restart re-evaluates the pairs at the corrected positions, the step had evaluated them at
/// the predicted ones).
#[test]
fn a_restart_from_the_continuation_continues_bit_for_bit() {
    let m = material(1e-2, 1e-2);
    let full = FullModel::new(m, Modes::ALL).unwrap();
    for scheme in [ParticleScheme::Verlet, ParticleScheme::Gear] {
        let mut spec = Fcc::dense(5);
        spec.cells = [2, 2, 3];
        let (mut p, mut cell) = spec.build();
        randomise_velocities(&mut p, 1.0, 10.0, 9);
        cell.set_rates(1.0, 0.0).unwrap();
        let num = numerics(scheme, Scheme::Explicit, 0.2 * m.maxwell_time(), 0.1);
        let mut a = System::new(full, p, cell, CellDrive::fixed(), num).unwrap();
        a.run(150).unwrap();
        let mut b = System::with_pairs(
            full,
            a.particles.clone(),
            a.cell().clone(),
            a.drive,
            num,
            a.pairs(),
            Some(a.continuation()),
        )
        .unwrap();
        a.run(150).unwrap();
        b.run(150).unwrap();
        let dynamics = |s: &System<FullModel>| {
            let c = s.continuation();
            format!(
                "{:?}\n{:?}\n{:?}\n{:?}\n{:?}",
                s.particles,
                s.cell(),
                s.pairs(),
                c.force,
                c.gear
            )
        };
        assert!(
            dynamics(&a) == dynamics(&b),
            "{scheme:?}: the restart changed the dynamics"
        );
        if scheme == ParticleScheme::Verlet {
            assert!(
                fingerprint(&a) == fingerprint(&b),
                "Verlet: the restart changed the state"
            );
        }
    }
}
