//! The stress-controlled cell: relaxation to the confining stress, the response time, and
//! the shear acceleration of a stress-free gas.

mod common;

use common::{Fcc, material, numerics, randomise_velocities};
use softdyn_contact::{ContactModel, NormalModel, Scheme};
use softdyn_integrator::{CellDrive, Observables, ParticleScheme, ShearStress, System};

/// `t_i` of the tests (the paper's `t_i / t_St = 0.1`).
const TI: f64 = 0.1;

/// A compressed 48-sphere packing (fresh pairs, gaps `0.8 h0 ... 6 h0`, `h0 = 1e-2`) under
/// the confining stress `P = 1` (only `H` moves), cell time `t_cell`.
fn confined(scheme: ParticleScheme, t_cell: f64) -> System<NormalModel> {
    let m = material(1e-3, 1e-2);
    let mut spec = Fcc::dense(3);
    spec.cells = [2, 3, 2];
    spec.ti = TI;
    let (p, cell) = spec.build();
    let drive = CellDrive {
        pressure: Some(1.0),
        shear: None,
        response_time: t_cell,
    };
    let dt = 0.2 * m.maxwell_time();
    System::new(
        NormalModel::new(m).unwrap(),
        p,
        cell,
        drive,
        numerics(scheme, Scheme::Explicit, dt, 0.1),
    )
    .unwrap()
}

/// Runs until `t` and returns the mean of `-sigma_yy` over the last `window` (sampled each step).
fn mean_pressure<M: ContactModel>(s: &mut System<M>, t: f64, window: f64) -> f64 {
    let (mut sum, mut n) = (0.0, 0);
    while s.time() < t {
        s.step().unwrap();
        if s.time() > t - window {
            sum += -s.observables().sigma[(1, 1)];
            n += 1;
        }
    }
    sum / n as f64
}

/// Under `P = 1` the cell height relaxes until `-sigma_yy = P`: the packing (initially
/// stress-free: fresh pairs carry no elastic force) is squeezed, the springs along y take the
/// load within a few `t_cell`, and `-sigma_yy` then stays within 1 % of `P` while the gaps
/// drain and the height creeps down. The small deficit left is the cell's damping during
/// that creep, `P t_cell |H_dot / H| ~ 0.05 x 0.03`.
#[test]
fn confining_stress_is_reached_by_moving_the_height() {
    for scheme in [ParticleScheme::Verlet, ParticleScheme::Gear] {
        let mut s = confined(scheme, 0.5 * TI);
        let h_start = s.cell().h();
        assert_eq!(s.observables().sigma[(1, 1)], 0.0);
        let p = mean_pressure(&mut s, 0.4, 0.05);
        assert!(
            (p - 1.0).abs() <= 0.01,
            "{scheme:?}: -sigma_yy = {p} after 0.4 t_St"
        );
        let o = s.observables();
        assert!(
            o.height < h_start && o.h_dot < 0.0,
            "{scheme:?}: the packing must creep down"
        );
        assert!(
            (-o.sigma[(1, 1)] - 1.0).abs() <= 0.01 + 2.0 * 0.5 * TI * (o.h_dot / o.height).abs(),
            "{scheme:?}: {}",
            -o.sigma[(1, 1)]
        );
    }
}

/// The cell's response time: after relaxing to `P`, the strain rate `H_dot / H` is kicked by
/// `+0.05 / t_St` and compared with an unperturbed copy; the response time is the last time
/// the difference exceeds `1/e` of the kick. For an underdamped cell (a stiff packing) the
/// envelope decays as `exp(-t / (2 t_cell))` (the damping rate of the height equation is
/// `1/t_cell`), so the bound is `2 t_cell`; with `t_cell = 0.5 t_i` (what the experiment crate
/// uses) it must come out below `t_i`. Measured (Verlet and Gear alike): 0.066 for
/// `t_cell = 0.05`, 0.034 for `t_cell = 0.02` (`t_i = 0.1`).
#[test]
#[ignore = "release-mode physics test: cargo test --release -- --ignored"]
fn cell_response_time_is_below_ti() {
    for scheme in [ParticleScheme::Verlet, ParticleScheme::Gear] {
        for t_cell in [0.5 * TI, 0.2 * TI] {
            let mut s = confined(scheme, t_cell);
            let p = mean_pressure(&mut s, 0.6, 0.05);
            assert!((p - 1.0).abs() <= 0.01, "{scheme:?}: not relaxed: {p}");
            let mut reference = s.clone();
            let kick = 0.05;
            let h = s.cell().h();
            let eps = s.cell().h_dot() / h;
            s.cell_mut().set_rates(0.0, (eps + kick) * h).unwrap();
            let (t0, mut last_above) = (s.time(), s.time());
            while s.time() < t0 + 0.4 {
                s.step().unwrap();
                reference.step().unwrap();
                let (a, b) = (s.observables(), reference.observables());
                if (a.h_dot / a.height - b.h_dot / b.height).abs() > kick / std::f64::consts::E {
                    last_above = a.time;
                }
            }
            let response = last_above - t0;
            eprintln!("{scheme:?} t_cell {t_cell}: response time {response:.4}");
            assert!(
                response > 0.0 && response <= 2.0 * t_cell,
                "{scheme:?} t_cell {t_cell}: {response}"
            );
            assert!(
                response < TI,
                "{scheme:?} t_cell {t_cell}: response {response} >= t_i"
            );
        }
    }
}

/// A gas of particles at rest beyond each other's cut-off carries no stress; a constant shear
/// stress `tau` then accelerates the cell at `d gamma_dot / dt = tau / M`, `M = P t_cell^2`
/// (`P = 1` with no pressure applied): `gamma_dot = tau t / M` to rounding, in both schemes;
/// the particles follow the homogeneous deformation (`x - x0 = gamma (y - H/2)`, `v' = 0`).
#[test]
fn constant_shear_stress_accelerates_a_stress_free_gas_at_tau_over_m() {
    let m = material(1e-3, 1e-2);
    let mut spec = Fcc::small(4);
    spec.a_nn = 1.4; // gaps > 0.3: nothing within the cut-off
    for scheme in [ParticleScheme::Verlet, ParticleScheme::Gear] {
        let (p, cell) = spec.build();
        let (x0, h) = (p.position.clone(), cell.h());
        let tau = 0.3;
        let drive = CellDrive {
            pressure: None,
            shear: Some(ShearStress::Constant { tau }),
            response_time: 0.05,
        };
        let mass = drive.mass();
        assert_eq!(mass, 0.05 * 0.05);
        let dt = 0.2 * m.maxwell_time();
        let mut s = System::new(
            NormalModel::new(m).unwrap(),
            p,
            cell,
            drive,
            numerics(scheme, Scheme::Explicit, dt, 0.1),
        )
        .unwrap();
        for n in 1..=2000u32 {
            s.step().unwrap();
            let o = s.observables();
            assert_eq!(o.sigma.norm(), 0.0);
            let expected = tau * f64::from(n) * dt / mass;
            assert!(
                (o.gamma_dot - expected).abs() <= 1e-12 * expected,
                "{scheme:?} step {n}: {} vs {expected}",
                o.gamma_dot
            );
            assert_eq!(
                s.cell().gamma_dot(),
                o.gamma_dot,
                "observables carry the end-of-step rate"
            );
        }
        assert_eq!(s.cell().h(), h, "no pressure applied: the height is held");
        let gamma = s.cell().strain();
        assert!(gamma > 0.1, "strain {gamma}");
        for (i, x) in s.particles.position.iter().enumerate() {
            let mut affine = x0[i];
            affine.x += gamma * (x0[i].y - 0.5 * h);
            let d = s.cell().min_image(&affine, x).l.norm();
            assert!(
                d <= 1e-12,
                "{scheme:?} particle {i} left the affine motion by {d}"
            );
            assert_eq!(s.particles.velocity[i].norm(), 0.0);
        }
    }
}

/// With a kinetic stress (an agitated gas) the rates follow the stress imbalance over the
/// cell mass: `d gamma_dot/dt = (tau - sigma_xy) / M` and, for the height, the kicks of
/// `epsilon_dot = H_dot / H` are `((-sigma_yy) - P) / M - epsilon_dot / t_cell` per unit time,
/// with `H_dot` held during the drift (so `epsilon_dot` is `H_dot / H` of the moved cell when
/// the next kick comes). Verlet kicks with the stresses at the start and at the end of the
/// step (half a step each), Gear once with the new stress (symplectic Euler).
#[test]
fn cell_accelerates_at_the_stress_imbalance_over_its_mass() {
    let m = material(1e-3, 1e-2);
    let mut spec = Fcc::small(6);
    spec.a_nn = 1.4;
    let (mut p, cell) = spec.build();
    randomise_velocities(&mut p, 30.0, 0.0, 1);
    let (pressure, t_cell) = (1.0, 0.05);
    let ramp = ShearStress::Ramp {
        tau_f: 0.3,
        beta: 1.0,
    };
    let drive = CellDrive {
        pressure: Some(pressure),
        shear: Some(ramp),
        response_time: t_cell,
    };
    let mass = drive.mass();
    let dt = 0.2 * m.maxwell_time();
    for scheme in [ParticleScheme::Verlet, ParticleScheme::Gear] {
        let num = numerics(scheme, Scheme::Explicit, dt, 0.1);
        let mut s = System::new(
            NormalModel::new(m).unwrap(),
            p.clone(),
            cell.clone(),
            drive,
            num,
        )
        .unwrap();
        s.run(100).unwrap();
        let a = *s.observables();
        assert!(
            a.sigma[(0, 1)].abs() > 1e-3,
            "the gas must carry a kinetic shear stress"
        );
        s.step().unwrap();
        let b = *s.observables();
        let shear = |o: &Observables| (ramp.at(o.time) - o.sigma[(0, 1)]) / mass;
        let normal =
            |o: &Observables, eps: f64| (-o.sigma[(1, 1)] - pressure) / mass - eps / t_cell;
        let eps_a = a.h_dot / a.height;
        let moved = a.height / b.height; // H_dot held over the drift
        let (gamma_dot, eps) = match scheme {
            ParticleScheme::Verlet | ParticleScheme::Scaled => {
                let eps_half = (eps_a + 0.5 * dt * normal(&a, eps_a)) * moved;
                (
                    a.gamma_dot + 0.5 * dt * (shear(&a) + shear(&b)),
                    eps_half + 0.5 * dt * normal(&b, eps_half),
                )
            }
            ParticleScheme::Gear => {
                let eps = eps_a * moved;
                (a.gamma_dot + dt * shear(&b), eps + dt * normal(&b, eps))
            }
            ParticleScheme::Overdamped => unreachable!("inertial cells only"),
        };
        assert!(
            (b.gamma_dot - gamma_dot).abs() <= 1e-12 * gamma_dot.abs(),
            "{scheme:?}: gamma_dot {} vs {gamma_dot}",
            b.gamma_dot
        );
        let eps_b = b.h_dot / b.height;
        assert!(
            (eps_b - eps).abs() <= 1e-12 * eps.abs(),
            "{scheme:?}: H_dot/H {eps_b} vs {eps}"
        );
        assert!(
            (eps_b - eps_a).abs() > 1e-3 * eps_a.abs(),
            "the height rate must change"
        );
    }
}
