//! A step that fails names the time, the pair, the values and the hint, and leaves the state
//! exactly as it was before the step.

mod common;

use common::{Fcc, material, numerics, randomise_velocities};
use nalgebra::Vector3;
use softdyn_cell::{Cell, CellError};
use softdyn_contact::{ContactError, ContactModel, FullModel, Modes, NormalModel, Scheme};
use softdyn_integrator::{CellDrive, ParticleScheme, Particles, StepErrorKind, System};

const SCHEMES: [ParticleScheme; 2] = [ParticleScheme::Verlet, ParticleScheme::Gear];

/// Everything of the state, printed exactly.
fn fingerprint<M: ContactModel>(s: &System<M>) -> String {
    format!(
        "{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{}\n{}",
        s.particles,
        s.cell(),
        s.pairs(),
        s.continuation(),
        s.observables(),
        s.forces(),
        s.torques(),
        s.time(),
        s.step_count()
    )
}

/// Steps until the first error (at most `max` steps); returns the error and checks that the
/// state after it is bit for bit the state before the failed step, and that stepping again
/// fails the same way (the last good state was kept).
fn fail_and_check<M: ContactModel>(s: &mut System<M>, max: u64) -> softdyn_integrator::StepError {
    for _ in 0..max {
        let before = fingerprint(s);
        let t = s.time();
        match s.step() {
            Ok(()) => continue,
            Err(e) => {
                assert_eq!(fingerprint(s), before, "a failed step changed the state");
                assert_eq!(e.time, t, "the error names the time of the failed step");
                let again = s.step().unwrap_err();
                assert_eq!(again, e, "the restored state fails again the same way");
                assert_eq!(fingerprint(s), before);
                return e;
            }
        }
    }
    panic!("no step failed in {max} steps");
}

/// Checks the error of a gap that went non-positive: kind, pair, dt, and a message naming
/// the time, the pair, the gap values, the cause and the remedy. Returns `(h, h_previous)`.
fn check_gap_error(e: &softdyn_integrator::StepError, dt: f64, dt_over_tm: f64) -> (f64, f64) {
    let (i, j) = e.pair.expect("the error names the pair");
    assert!(i < j);
    assert_eq!(e.dt.0, dt, "dt in t_St");
    assert!(
        (e.dt.1 - dt_over_tm).abs() < 1e-9 * dt_over_tm,
        "dt / t_M = {}",
        e.dt.1
    );
    let (h, h_previous) = match &e.kind {
        StepErrorKind::Contact(ContactError::NonPositiveGap { h, h_previous, .. }) => {
            (*h, *h_previous)
        }
        other => panic!("expected a non-positive gap, got {other:?}"),
    };
    assert!(h <= 0.0, "{e}");
    let text = e.to_string();
    let mut needles = vec![
        format!("at t = {:.6e} t_St", e.time),
        format!("in pair ({i}, {j})"),
        format!("h = {h:e}"),
        format!("{dt_over_tm:.3} t_M"),
        "lower numerics.dt_over_tm".to_string(),
    ];
    let overshoot = matches!(
        e.kind,
        StepErrorKind::Contact(ContactError::NonPositiveGap { dt, .. }) if dt > 0.0
    );
    if overshoot {
        // The explicit update of a live pair's gap went through zero.
        needles.extend([
            format!("was {h_previous:e}"),
            "the explicit update of the gap overshot zero".to_string(),
            "implicit".to_string(),
        ]);
    } else {
        // A pair found already overlapping: the particles moved too far in one step.
        needles.extend([
            "interpenetrate".to_string(),
            "moved through each other's surfaces within one step".to_string(),
            "the motion is unstable at this time step".to_string(),
        ]);
    }
    for needle in needles {
        assert!(text.contains(&needle), "`{needle}` missing from: {text}");
    }
    assert!(!text.contains("dt = 0e0"), "{text}");
    assert!(e.smaller_dt_helps());
    if overshoot {
        // The remedy offers only what can help: no switch to implicit when it is already so.
        let implicit = e.remedy(Some(true));
        assert!(implicit.contains("already implicit"), "{implicit}");
        assert!(!implicit.contains("switch to"), "{implicit}");
        let explicit = e.remedy(Some(false));
        assert!(explicit.contains("--contact-scheme implicit"), "{explicit}");
    }
    (h, h_previous)
}

/// A live pair whose gap the step drives below zero: two heavy spheres (`ti = 10`) 0.1 d
/// apart, approaching at 2 d/t_St, `dt = 1000 t_M`. The spring takes the approach (the gap
/// cannot move at once: `delta_n = -0.14` after the first step), and the explicit gap update
/// of the second step overshoots zero.
#[test]
fn too_large_a_step_drives_a_gap_negative_and_names_pair_values_and_hint() {
    let m = material(1e-3, 1e-2);
    for scheme in SCHEMES {
        let cell = Cell::new(5.0, 5.0, 5.0, 1.0 + 0.25 + 0.1).unwrap();
        let xi = Vector3::new(1.5, 2.5, 2.5);
        let mut p = Particles::spheres(
            vec![xi, xi + Vector3::new(1.1, 0.0, 0.0)],
            vec![0.5, 0.5],
            10.0,
        );
        p.velocity[0].x = 1.0;
        p.velocity[1].x = -1.0;
        let dt = 1000.0 * m.maxwell_time();
        let num = numerics(scheme, Scheme::Explicit, dt, 0.1);
        let mut s = System::new(
            NormalModel::new(m).unwrap(),
            p,
            cell,
            CellDrive::fixed(),
            num,
        )
        .unwrap();
        let e = fail_and_check(&mut s, 50);
        assert_eq!(e.pair, Some((0, 1)));
        assert_eq!(e.step, 1, "{scheme:?}: the second step fails");
        let (_, h_previous) = check_gap_error(&e, dt, 1000.0);
        assert!(
            h_previous > 0.0,
            "{scheme:?}: the live pair had a positive gap before: {e}"
        );
    }
}

/// `dt = 50 t_M` in an agitated packing: the particles' oscillation on the springs is
/// unstable at that step, velocities blow up and a pair crosses the cut-off already
/// overlapping. The same error names it.
#[test]
fn an_unstable_packing_fails_with_the_pair_the_values_and_the_hint() {
    let m = material(1e-3, 1e-2);
    for scheme in SCHEMES {
        let (mut p, cell) = Fcc::dense(2).build();
        randomise_velocities(&mut p, 1.0, 0.0, 6);
        let dt = 50.0 * m.maxwell_time();
        let num = numerics(scheme, Scheme::Explicit, dt, 0.1);
        let mut s = System::new(
            NormalModel::new(m).unwrap(),
            p,
            cell,
            CellDrive::fixed(),
            num,
        )
        .unwrap();
        let e = fail_and_check(&mut s, 200);
        check_gap_error(&e, dt, 50.0);
    }
}

/// A cell far too light for the step (`t_cell = 2.5e-5 t_St ~ dt`: under the stress
/// imbalance `P` its strain rate reaches `dt / t_cell^2 ~ 1e4`) collapses below `2 reach`
/// within a step: a cell error
/// (`BoxTooSmall` on `H`), no pair named, the state (cell rates included, which Verlet's first
/// half-kick had already changed) restored.
#[test]
fn a_collapsing_cell_fails_and_restores_the_cell() {
    let m = material(1e-3, 1e-2);
    for scheme in SCHEMES {
        let (p, cell) = Fcc::small(5).build();
        let drive = CellDrive {
            pressure: Some(1.0),
            shear: None,
            response_time: 2.5e-5,
        };
        let num = numerics(scheme, Scheme::Explicit, 0.2 * m.maxwell_time(), 0.1);
        let mut s =
            System::new(FullModel::new(m, Modes::ALL).unwrap(), p, cell, drive, num).unwrap();
        let e = fail_and_check(&mut s, 5);
        assert_eq!(e.pair, None);
        assert!(
            matches!(e.kind, StepErrorKind::Cell(CellError::BoxTooSmall { .. })),
            "{scheme:?}: {:?}",
            e.kind
        );
        assert!(e.to_string().contains("H (gradient, y)"), "{e}");
        // Its own cause and remedy: more particles, not a smaller time step.
        let remedy = e.remedy(Some(false));
        for needle in [
            "too small for the interaction range",
            "more particles",
            "cannot help",
        ] {
            assert!(remedy.contains(needle), "`{needle}` missing from: {remedy}");
        }
        assert!(!remedy.contains("dt_over_tm"), "{remedy}");
        assert!(!e.smaller_dt_helps());
    }
}

/// A failure found after the pair forces were committed (a non-finite velocity: a particle of
/// subnormal mass `1e-320` meets a finite force) also restores the forces, stress,
/// observables and energy ledger of the last good state.
#[test]
fn a_failure_after_the_pair_commit_restores_forces_and_ledger_too() {
    let m = material(1e-3, 1e-2);
    for scheme in SCHEMES {
        let (mut p, cell) = Fcc::dense(1).build();
        p.mass[0] = 1e-320;
        p.inertia[0] = 1e-321;
        let num = numerics(scheme, Scheme::Explicit, 0.2 * m.maxwell_time(), 0.1);
        let mut s = System::new(
            NormalModel::new(m).unwrap(),
            p,
            cell,
            CellDrive::fixed(),
            num,
        )
        .unwrap();
        let e = fail_and_check(&mut s, 5);
        match e.kind {
            StepErrorKind::NonFiniteParticle { particle, quantity } => {
                assert_eq!((particle, quantity), (0, "velocity"));
            }
            other => panic!("{scheme:?}: expected a non-finite velocity, got {other:?}"),
        }
        assert!(
            e.to_string()
                .contains("particle 0 has a non-finite velocity"),
            "{e}"
        );
        assert!(e.to_string().contains("became unstable"), "{e}");
    }
}

/// Invalid set-ups are refused with a message naming the field and value: a neighbour
/// cut-off below the pair law's (pairs would be missed), a cell drive without a positive
/// response time, a non-finite external force (refused, nothing changed).
#[test]
fn invalid_setups_are_refused_with_the_field_and_value() {
    let m = material(1e-3, 1e-2);
    let model = NormalModel::new(m).unwrap();
    let (p, cell) = Fcc::small(1).build();
    let mut num = numerics(
        ParticleScheme::Verlet,
        Scheme::Explicit,
        0.2 * m.maxwell_time(),
        0.1,
    );
    num.neighbours.cutoff = 0.1;
    let e = System::new(model, p.clone(), cell.clone(), CellDrive::fixed(), num).unwrap_err();
    assert!(e.to_string().contains("neighbour cut-off 0.1"), "{e}");
    num.neighbours.cutoff = 0.25;
    let mut drive = CellDrive::fixed();
    drive.response_time = 0.0;
    let e = System::new(model, p.clone(), cell.clone(), drive, num).unwrap_err();
    assert!(e.to_string().contains("response_time = 0"), "{e}");
    let mut s = System::new(model, p, cell, CellDrive::fixed(), num).unwrap();
    let before = fingerprint(&s);
    let e = s
        .set_external_forces(Some(softdyn_integrator::ExternalForces::new(|_, i| {
            Vector3::new(if i == 3 { f64::NAN } else { 0.0 }, 0.0, 0.0)
        })))
        .unwrap_err();
    assert!(e.to_string().contains("particle 3"), "{e}");
    assert_eq!(fingerprint(&s), before);
    assert!(s.external_forces().is_empty());
}
