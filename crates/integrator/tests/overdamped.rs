//! The overdamped (massless) particle scheme: two spheres pulled apart separate as
//! in the quasi-static two-body run, a packing is balanced at every step, the results do not
//! depend on the thread count nor on a restart, and massless particles are refused by the
//! inertial schemes.

mod common;

use common::{Fcc, bits, massless_packing, material, numerics, on_threads, pulled_pair, restarted};
use softdyn_contact::{
    ContactModel, FullModel, Modes, NormalModel, PairState, Scheme, TwoBodyConfig, run_two_body,
};
use softdyn_integrator::{CellDrive, OVERDAMPED_TOLERANCE, ParticleScheme, ShearStress, System};

/// The quasi-static separation of `softdyn_contact::two_body` (`ti = 0`: the spring carries
/// the load `force` from `t = 0`) rebuilt inside the integrator: two massless spheres of
/// diameter 1 in a fixed periodic box, starting in the static compression under `F_conf`,
/// pulled apart by `+-force` along the line of centres from `t = 0`; the overdamped scheme
/// balances the forces at every step. Returns `t_sep` (gap reaching `h_sep`, interpolated
/// within the step).
fn overdamped_t_sep(cfg: TwoBodyConfig, drag: f64) -> f64 {
    let mut s = pulled_pair(&cfg, cfg.dt());
    s.set_overdamped_drag(drag).unwrap();
    let dt = cfg.dt();
    let mut h = s.pairs()[0].state.gap();
    loop {
        let t_prev = s.time();
        s.step().unwrap();
        let st = s.balance_stats();
        assert!(
            st.residual <= OVERDAMPED_TOLERANCE,
            "residual {}",
            st.residual
        );
        // The balance holds: the pair carries the applied load, less the drag.
        let f = s.forces()[1].x + cfg.force;
        let drag_force = drag * s.particles.velocity[1].x;
        assert!((f - drag_force).abs() <= 10.0 * OVERDAMPED_TOLERANCE);
        let pairs = s.pairs();
        assert_eq!(pairs.len(), 1, "the pair left the cut-off before h_sep");
        let h_new = pairs[0].state.gap();
        if h_new >= cfg.h_sep {
            return t_prev + dt * ((cfg.h_sep - h) / (h_new - h)).clamp(0.0, 1.0);
        }
        h = h_new;
        assert!(s.time() < 100.0, "no separation");
    }
}

/// The acceptance test of the overdamped scheme: `t_sep` within 1e-4 of `softdyn two-body --ti 0`
/// at `h0 = 1e-2` and `2e-3` (implicit pair update at 10 t_M in both). The integrator's step is
/// the same backward Euler of the gap as the two-body run's, under the load the balance
/// gives (the applied force less the drag `xi v`), so with a drag of 1e-6 Stokes drags they
/// agree to the balance's tolerance. With the default drag (1e-3 of the Stokes drag) the
/// separation is slowed by the drag's share of the pair force, `xi v / force`, below 1e-3.
#[test]
fn massless_spheres_separate_as_in_the_quasi_static_two_body_run() {
    for h0 in [1e-2, 2e-3] {
        let cfg = TwoBodyConfig {
            h0,
            kappa: 1e-3,
            ti: 0.0,
            force: 1.0,
            scheme: Scheme::Implicit,
            dt_over_tm: 10.0,
            ..TwoBodyConfig::default()
        };
        let reference = run_two_body(&cfg).unwrap().t_sep;
        let got = overdamped_t_sep(cfg, 1e-6);
        let rel = (got - reference).abs() / reference;
        eprintln!("h0 {h0}: t_sep {got} vs two-body {reference} ({rel:.2e})");
        assert!(rel <= 1e-4, "h0 {h0}: {got} vs {reference}: {rel:e}");
        let with_drag = overdamped_t_sep(cfg, softdyn_integrator::OVERDAMPED_DRAG);
        let rel = (with_drag - reference) / reference;
        eprintln!("h0 {h0}, default drag: t_sep {with_drag} ({rel:.2e})");
        assert!(rel > 0.0 && rel <= 1e-3, "default drag: {rel:e}");
    }
}

fn creep_drive() -> CellDrive {
    CellDrive {
        pressure: Some(1.0),
        shear: Some(ShearStress::Ramp {
            tau_f: 0.5,
            beta: 1.0,
        }),
        response_time: 1e-3,
    }
}

/// 108 massless spheres pressed together (`kappa = 1e-3`, `h0 = 1e-2`), under the creep
/// test's cell drive, at `dt = dt_over_tm t_M` with the given modes.
fn packed<M: ContactModel>(model: M, dt_over_tm: f64) -> System<M> {
    massless_packing(model, dt_over_tm, creep_drive().shear)
}

/// At every step of a sheared packing (all modes, 100 t_M) every particle's force and
/// torque balance within the tolerance, and the cell's stresses are the applied ones less
/// the cell drag: `sigma_xy = tau(t) - P t_cell gamma_dot`, `-sigma_yy = P + P t_cell
/// epsilon_dot`.
#[test]
fn every_step_balances_forces_torques_and_stresses() {
    let m = material(1e-3, 1e-2);
    let mut s = packed(FullModel::new(m, Modes::ALL).unwrap(), 100.0);
    for _ in 0..30 {
        s.step().unwrap();
        let st = s.balance_stats();
        assert!(st.residual <= OVERDAMPED_TOLERANCE);
        let xi = softdyn_integrator::OVERDAMPED_DRAG * 1.0;
        for i in 0..s.particles.len() {
            let d = 2.0 * s.particles.radius[i];
            let drag = s.particles.velocity[i] * (xi * d);
            assert!((s.forces()[i] - drag).amax() <= OVERDAMPED_TOLERANCE);
            let drag_t = s.particles.spin[i] * (xi * d * d * d / 3.0);
            assert!((s.torques()[i] - drag_t).amax() <= OVERDAMPED_TOLERANCE);
        }
        let o = *s.observables();
        let tau = 0.5 * (1.0 - (-o.time).exp());
        let sxy = tau - 1e-3 * o.gamma_dot;
        // epsilon_dot = H_dot / H at the start of the step.
        let dt = s.numerics().dt;
        let syy = 1.0 + 1e-3 * o.h_dot / (o.height - o.h_dot * dt);
        assert!((o.sigma[(0, 1)] - sxy).abs() <= 2.0 * OVERDAMPED_TOLERANCE);
        let e = -o.sigma[(1, 1)] - syy;
        assert!(
            e.abs() <= 2.0 * OVERDAMPED_TOLERANCE,
            "syy {} vs {syy}: {e:e}, gd {} hd {}",
            -o.sigma[(1, 1)],
            o.gamma_dot,
            o.h_dot
        );
    }
    let st = s.balance_stats();
    eprintln!(
        "30 steps: {} Newton iterations, {} CG iterations, {} pair evaluations",
        st.total_newton, st.total_cg, st.total_evaluations
    );
    // The packing responds to the shear stress: it shears forward.
    assert!(s.observables().strain > 0.0);
}

/// Newton's iterations converge quadratically when `A` is the true Jacobian of the balance:
/// on the packing sheared with the normal mode only (no tangential friction, so the
/// transverse stiffness of a compressed pair is its geometric term `k delta_n dt / r`
/// alone, negative, against the drag `1e-3 3 pi eta d`), a step takes at most 2.4 Newton
/// iterations on average: the bound lies between the quadratic convergence's ~2.0 and the ~2.9
/// of the linear convergence with the geometric term left out of `A`, and larger packings widen
/// the gap.
#[test]
fn newton_converges_quadratically_with_the_geometric_stiffness() {
    let m = material(1e-3, 1e-2);
    let mut s = packed(NormalModel::new(m).unwrap(), 100.0);
    s.run(10).unwrap();
    let before = s.balance_stats();
    let steps = 30;
    s.run(steps).unwrap();
    let after = s.balance_stats();
    let newton = (after.total_newton - before.total_newton) as f64 / steps as f64;
    eprintln!(
        "normal mode, 30 steps: {newton} Newton iterations per step, {} CG iterations, {} \
         indefinite solves",
        after.total_cg - before.total_cg,
        after.indefinite_solves
    );
    assert!(newton <= 2.4, "{newton} Newton iterations per step");
    assert!(newton >= 1.0);
}

/// The same 40 steps in pools of 1 and 2 threads, and split by a restart from the saved
/// state, give the same bits.
#[test]
fn overdamped_steps_are_bit_identical_across_threads_and_restarts() {
    let m = material(1e-3, 1e-2);
    let run = |threads: usize| {
        on_threads(threads, || {
            let mut s = packed(FullModel::new(m, Modes::ALL).unwrap(), 100.0);
            s.run(40).unwrap();
            (
                bits(&s.particles.position),
                bits(&s.particles.velocity),
                s.cell().strain(),
            )
        })
    };
    let a = run(1);
    let b = run(2);
    assert_eq!(a, b);
    let mut s = packed(FullModel::new(m, Modes::ALL).unwrap(), 100.0);
    s.run(20).unwrap();
    let mut r = restarted(&s, None);
    s.run(20).unwrap();
    r.run(20).unwrap();
    assert_eq!(bits(&s.particles.position), bits(&r.particles.position));
    assert_eq!(bits(&s.particles.velocity), bits(&r.particles.velocity));
    assert_eq!(s.cell().strain().to_bits(), r.cell().strain().to_bits());
    assert_eq!(a.2.to_bits(), s.cell().strain().to_bits());
}

/// Massless particles are refused by the inertial schemes, with the reason.
#[test]
fn inertial_schemes_refuse_massless_particles() {
    let m = material(1e-3, 1e-2);
    let mut spec = Fcc::dense(4);
    spec.ti = 0.0;
    let (p, cell) = spec.build();
    for scheme in [
        ParticleScheme::Verlet,
        ParticleScheme::Gear,
        ParticleScheme::Scaled,
    ] {
        let num = numerics(scheme, Scheme::Implicit, 10.0 * m.maxwell_time(), 0.1);
        let e = System::new(
            NormalModel::new(m).unwrap(),
            p.clone(),
            cell.clone(),
            creep_drive(),
            num,
        )
        .unwrap_err();
        assert!(e.to_string().contains("overdamped"), "{e}");
    }
}

/// The regularising drag (`OVERDAMPED_DRAG`, 1e-3 of the one-body Stokes drag) barely moves
/// the creep: 100 steps of the 108-sphere creep packing (1.06 t_St at 100 t_M, the stress
/// ramping up) give a strain within 1e-4 (relative) of the run with a drag ten times smaller.
#[test]
#[ignore = "release-mode physics test: cargo test --release -- --ignored"]
fn the_regularising_drag_changes_the_creep_by_little() {
    let m = material(1e-3, 1e-2);
    let strain = |drag: f64| {
        let mut s = packed(FullModel::new(m, Modes::ALL).unwrap(), 100.0);
        s.set_overdamped_drag(drag).unwrap();
        for _ in 0..100 {
            s.step().unwrap();
        }
        s.observables().strain
    };
    let default = strain(softdyn_integrator::OVERDAMPED_DRAG);
    let smaller = strain(0.1 * softdyn_integrator::OVERDAMPED_DRAG);
    let rel = (default - smaller).abs() / smaller.abs();
    eprintln!("strain at 1.06 t_St: drag 1e-3 {default:e}, 1e-4 {smaller:e}: {rel:.2e}");
    assert!(smaller > 0.0);
    // Measured 4.1e-6; the bound stated in docs/accuracy.md.
    assert!(rel < 1e-4, "the drag moves the strain by {rel:e}");
}
