//! Particle schemes and mode switches: Gear against Verlet, the normal-only kernel.

mod common;

use common::{Fcc, bits, material, max_diff, max_norm, numerics, randomise_velocities};
use nalgebra::{Matrix3, Vector3};
use softdyn_contact::{ContactModel, FullModel, Modes, NormalModel, NormalState, Scheme};
use softdyn_integrator::{CellDrive, ParticleScheme, System};

/// Relaxation of a compressed 72-sphere packing (`h0 = 1.5e-2`, nearest gaps 0.5 h0 ... 4 h0,
/// at rest, fresh pairs, fixed cell) over `t = 0.1 t_St`; returns the displacements from the
/// start and the final stress.
fn relax<M: ContactModel>(
    model: M,
    scheme: ParticleScheme,
    dt_over_tm: f64,
) -> (Vec<Vector3<f64>>, Matrix3<f64>) {
    let mut spec = Fcc::dense(31);
    spec.cells = [2, 3, 3];
    let (p, cell) = spec.build();
    let x0 = p.position.clone();
    let dt = dt_over_tm * model.material().maxwell_time();
    let mut s = System::new(
        model,
        p,
        cell.clone(),
        CellDrive::fixed(),
        numerics(scheme, Scheme::Explicit, dt, 0.1),
    )
    .unwrap();
    s.run((0.1 / dt).round() as u64).unwrap();
    let disp = x0
        .iter()
        .zip(&s.particles.position)
        .map(|(a, b)| cell.min_image(a, b).l)
        .collect();
    (disp, s.observables().sigma)
}

/// `(max |x_Gear - x_Verlet| / max |x - x0|, |sigma_Gear - sigma_Verlet| / |sigma|)`.
fn disagreement<M: ContactModel>(model: M, dt_over_tm: f64) -> (f64, f64) {
    let (dv, sv) = relax(model, ParticleScheme::Verlet, dt_over_tm);
    let (dg, sg) = relax(model, ParticleScheme::Gear, dt_over_tm);
    let scale = max_norm(&dv);
    assert!(
        scale > 1e-4,
        "the packing must relax: max displacement {scale}"
    );
    (max_diff(&dv, &dg) / scale, (sv - sg).norm() / sv.norm())
}

/// Gear and Verlet agree on the relaxation at the paper's `dt = 0.2 t_M`.
///
/// Tolerance: particle positions within `1e-6` (normal mode) and `1e-5` (all modes) of the
/// largest displacement, stress within `1e-7` and `2e-6` relative; ~3x the measured
/// `4.0e-7`, `3.3e-6`, `3.3e-8`, `5.8e-7`. Both schemes share the contact update, so what is
/// left is the particle schemes' own error: second order in the normal mode (the normal
/// deflection follows the positions exactly), first order with sliding and rotation (Gear
/// advances `delta_t` and `theta` with the predicted end-of-step velocities, Verlet with the
/// half-step ones); see the release test for the orders.
#[test]
fn gear_and_verlet_agree_on_a_short_relaxation() {
    let m = material(1e-3, 1.5e-2);
    let (x, s) = disagreement(NormalModel::new(m).unwrap(), 0.2);
    assert!(
        x <= 1e-6 && s <= 1e-7,
        "normal mode: positions {x:e}, stress {s:e}"
    );
    let (x, s) = disagreement(FullModel::new(m, Modes::ALL).unwrap(), 0.2);
    assert!(
        x <= 1e-5 && s <= 2e-6,
        "all modes: positions {x:e}, stress {s:e}"
    );
}

/// The disagreement is a time-discretisation error of the stated order: halving `dt` divides
/// it by ~4 in the normal mode (measured 4.0), by ~2 with all modes (measured 2.0).
#[test]
#[ignore = "release-mode physics test: cargo test --release -- --ignored"]
fn gear_verlet_disagreement_shrinks_with_dt_at_the_stated_order() {
    let m = material(1e-3, 1.5e-2);
    let n = NormalModel::new(m).unwrap();
    let (a, b) = (disagreement(n, 0.2).0, disagreement(n, 0.1).0);
    assert!(a / b > 3.0, "normal mode: {a:e} -> {b:e}");
    let f = FullModel::new(m, Modes::ALL).unwrap();
    let (a, b) = (disagreement(f, 0.2).0, disagreement(f, 0.1).0);
    assert!(a / b > 1.6 && a / b < 2.6, "all modes: {a:e} -> {b:e}");
}

/// A sheared, agitated packing with random initial spins, run with `model`.
fn agitated<M: ContactModel>(model: M, scheme: ParticleScheme) -> (System<M>, Vec<Vector3<f64>>) {
    let mut spec = Fcc::dense(8);
    spec.cells = [2, 2, 3];
    let (mut p, mut cell) = spec.build();
    randomise_velocities(&mut p, 1.0, 10.0, 4);
    cell.set_rates(0.5, 0.0).unwrap();
    let spins = p.spin.clone();
    let dt = 0.2 * model.material().maxwell_time();
    let mut s = System::new(
        model,
        p,
        cell,
        CellDrive::fixed(),
        numerics(scheme, Scheme::Explicit, dt, 0.1),
    )
    .unwrap();
    s.run(400).unwrap();
    (s, spins)
}

/// Mode switches end to end: with rotation off no spin is integrated (the initial spins stay
/// bit for bit, no torque) and with sliding off no tangential deflection exists; the normal
/// model's state is the gap, the branch and the gap rate of the implicit update's start (no
/// tangential storage at all), and the full model with both switches off follows the same
/// trajectory as the normal model.
#[test]
fn mode_switches_are_respected_end_to_end() {
    let m = material(1e-3, 1e-2);
    assert_eq!(
        std::mem::size_of::<NormalState>(),
        5 * 8,
        "gap + branch + gap rate, nothing tangential"
    );
    for scheme in [ParticleScheme::Verlet, ParticleScheme::Gear] {
        let (normal, spins) = agitated(NormalModel::new(m).unwrap(), scheme);
        assert!(normal.observables().pairs > 50);
        assert_eq!(
            bits(&normal.particles.spin),
            bits(&spins),
            "{scheme:?}: spins moved with rotation off"
        );
        assert!(normal.torques().iter().all(|t| *t == Vector3::zeros()));

        let (off, _) = agitated(FullModel::new(m, Modes::NORMAL).unwrap(), scheme);
        assert_eq!(bits(&off.particles.spin), bits(&spins));
        assert!(
            off.pairs()
                .iter()
                .all(|p| p.state.delta_t == Vector3::zeros() && p.state.theta == Vector3::zeros())
        );
        let dx = max_diff(&normal.particles.position, &off.particles.position);
        let dv = max_diff(&normal.particles.velocity, &off.particles.velocity);
        assert!(
            dx <= 1e-12 && dv <= 1e-9 * max_norm(&normal.particles.velocity),
            "{scheme:?}: {dx:e} {dv:e}"
        );

        let (sliding, _) = agitated(
            FullModel::new(
                m,
                Modes {
                    sliding: true,
                    rotation: false,
                },
            )
            .unwrap(),
            scheme,
        );
        assert_eq!(
            bits(&sliding.particles.spin),
            bits(&spins),
            "{scheme:?}: spins moved with rotation off"
        );
        assert!(sliding.torques().iter().all(|t| *t == Vector3::zeros()));
        assert!(
            sliding
                .pairs()
                .iter()
                .all(|p| p.state.theta == Vector3::zeros())
        );
        assert!(
            sliding
                .pairs()
                .iter()
                .any(|p| p.state.delta_t != Vector3::zeros())
        );

        let (rolling, _) = agitated(
            FullModel::new(
                m,
                Modes {
                    sliding: false,
                    rotation: true,
                },
            )
            .unwrap(),
            scheme,
        );
        assert!(
            rolling
                .pairs()
                .iter()
                .all(|p| p.state.delta_t == Vector3::zeros())
        );
        assert!(
            rolling
                .pairs()
                .iter()
                .any(|p| p.state.theta != Vector3::zeros())
        );
        assert_ne!(
            bits(&rolling.particles.spin),
            bits(&spins),
            "{scheme:?}: spins must move with rotation on"
        );
    }
}
