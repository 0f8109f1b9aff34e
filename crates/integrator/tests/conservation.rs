//! Balances: momentum in the periodic box, energy against the integrated dissipation.

mod common;

use common::{Fcc, material, numerics, randomise_velocities};
use softdyn_contact::{ContactModel, FullModel, Modes, NormalModel, Scheme};
use softdyn_integrator::{CellDrive, ParticleScheme, System};

const SCHEMES: [ParticleScheme; 2] = [ParticleScheme::Verlet, ParticleScheme::Gear];

fn packing(seed: u64) -> Fcc {
    let mut spec = Fcc::dense(seed);
    spec.cells = [2, 3, 3]; // 72 spheres
    spec
}

/// Total peculiar momentum `sum m v'` after 1500 steps of a randomly agitated packing in a
/// fixed periodic box (no shear: `L = 0`, pair forces equal and opposite) equals the initial
/// one to rounding. Rounding bound: each step changes every velocity by `F dt / m` and the
/// momentum by a sum of `N` such terms, each exact to `eps |m v|`; `1e-13 sum m |v'|` is
/// ~`1500 x 72 x eps` relative, ~20 times the worst case of the accumulated rounding seen.
fn momentum<M: ContactModel>(model: M, scheme: ParticleScheme, contact: Scheme) {
    let spec = packing(11);
    let (mut p, cell) = spec.build();
    let w = if model.modes().rotation { 20.0 } else { 0.0 };
    randomise_velocities(&mut p, 2.0, w, 5);
    let dt = 0.2 * model.material().maxwell_time();
    let mut s = System::new(
        model,
        p,
        cell,
        CellDrive::fixed(),
        numerics(scheme, contact, dt, 0.1),
    )
    .unwrap();
    let p0 = s.particles.momentum();
    let scale: f64 = s
        .particles
        .mass
        .iter()
        .zip(&s.particles.velocity)
        .map(|(m, v)| m * v.norm())
        .sum();
    let ke0 = s.particles.kinetic_energy();
    let mut worst = 0.0_f64;
    for _ in 0..15 {
        s.run(100).unwrap();
        worst = worst.max((s.particles.momentum() - p0).norm());
    }
    // The dynamics did something: the pairs took kinetic energy.
    let ke = s.particles.kinetic_energy();
    assert!(
        ke < 0.9 * ke0,
        "{scheme:?}: kinetic energy {ke} of {ke0}: no interaction?"
    );
    assert!(
        worst <= 1e-13 * scale,
        "{scheme:?} {contact:?}: momentum drift {worst:e} (scale {scale:e})"
    );
}

#[test]
fn momentum_is_conserved_in_a_fixed_periodic_box() {
    let m = material(1e-3, 1e-2);
    for scheme in SCHEMES {
        momentum(NormalModel::new(m).unwrap(), scheme, Scheme::Explicit);
        momentum(
            FullModel::new(m, Modes::ALL).unwrap(),
            scheme,
            Scheme::Explicit,
        );
        momentum(
            FullModel::new(m, Modes::ALL).unwrap(),
            scheme,
            Scheme::Implicit,
        );
    }
}

/// Energy balance of a run without driving: `E(T) - E(0) = -D + W_k - L_c` with
/// `E = kinetic + elastic + steric`, `D` the integrated dissipation, `W_k` the stiffness work,
/// `L_c` the cut-off losses. Returns `(residual / throughput, dissipated / E(0))`.
fn energy_residual<M: ContactModel>(
    model: M,
    scheme: ParticleScheme,
    dt_over_tm: f64,
    t_end: f64,
) -> (f64, f64) {
    let spec = packing(21);
    let (mut p, cell) = spec.build();
    let w = if model.modes().rotation { 20.0 } else { 0.0 };
    randomise_velocities(&mut p, 2.0, w, 8);
    let dt = dt_over_tm * model.material().maxwell_time();
    let mut s = System::new(
        model,
        p,
        cell,
        CellDrive::fixed(),
        numerics(scheme, Scheme::Explicit, dt, 0.1),
    )
    .unwrap();
    let e0 = s.observables().kinetic_energy + s.observables().stored_energy;
    let steps = (t_end / dt).round() as u64;
    s.run(steps).unwrap();
    let o = s.observables();
    let e1 = o.kinetic_energy + o.stored_energy;
    let l = s.ledger();
    let residual = (e1 - e0) + l.dissipated - l.stiffness_work + l.cutoff_loss;
    let throughput =
        e0.abs() + e1.abs() + l.dissipated + l.stiffness_work.abs() + l.cutoff_loss.abs();
    eprintln!(
        "{scheme:?} dt/tM {dt_over_tm}: e0 {e0:.6e} e1 {e1:.6e} D {:.6e} Wk {:.6e} Lc {:.3e} residual {residual:.3e} rel {:.3e}",
        l.dissipated,
        l.stiffness_work,
        l.cutoff_loss,
        residual / throughput
    );
    (residual / throughput, l.dissipated / e0)
}

/// The four cases of the energy test: scheme, all modes (else normal only), and the constant
/// `C` of the tolerance `|residual| / throughput <= C dt / (0.2 t_M)`.
const ENERGY_CASES: [(ParticleScheme, bool, f64); 4] = [
    (ParticleScheme::Verlet, false, 5e-5),
    (ParticleScheme::Verlet, true, 1e-4),
    (ParticleScheme::Gear, false, 5e-5),
    (ParticleScheme::Gear, true, 1.5e-2),
];

/// Runs the energy-balance case at each `dt / t_M` and checks the tolerance; returns the
/// relative residuals.
///
/// The tolerance, `|residual| / throughput <= C dt / (0.2 t_M)`, shrinks with `dt`: the pair
/// states are advanced by a first-order scheme (forward Euler in the gap, explicit in
/// `delta_t` and `theta`), so over a fixed run time the residual is a time-discretisation
/// error `O(dt)`. A missing or wrong term of the balance would not shrink with `dt` and
/// would break the bound at the smaller steps. The `C` are 2.5 to 3 times the largest
/// `residual / throughput / (dt / 0.2 t_M)` measured over `dt / t_M` in 0.2 ... 0.05 (72
/// spheres, `kappa = 1e-3`, `h0 = 1e-2`, random velocities `|v_a| <= 2`, spins `|w_a| <= 20`,
/// `t = 0.05 t_St`, during which 40 % (normal mode) to 100 % (all modes) of `E(0)` is
/// dissipated): Verlet 1.9e-5 (normal) and 3.4e-5 (all modes: 1.6e-5 at `dt = 0.2 t_M`, the
/// first-order term takes over from a second-order one of opposite sign below 0.1), Gear
/// 1.9e-5 (normal) and 5.5e-3 (all modes). Gear is worse with sliding and rotation because it
/// hands the pair law the *predicted end-of-step* velocities and spins, so `delta_t` and
/// `theta` are advanced like a backward Euler step (numerically dissipative, first order),
/// where Verlet hands it the half-step values (a midpoint rule).
fn energy_cases(dts: &[f64]) -> Vec<Vec<f64>> {
    let m = material(1e-3, 1e-2);
    let normal = NormalModel::new(m).unwrap();
    let full = FullModel::new(m, Modes::ALL).unwrap();
    let mut out = Vec::new();
    for (scheme, all_modes, c) in ENERGY_CASES {
        let mut residuals = Vec::new();
        for &dt in dts {
            let (r, dissipated) = if all_modes {
                energy_residual(full, scheme, dt, 0.05)
            } else {
                energy_residual(normal, scheme, dt, 0.05)
            };
            let minimum = if all_modes { 0.9 } else { 0.3 };
            assert!(
                dissipated > minimum,
                "{scheme:?} all modes {all_modes}: only {dissipated} of E(0) dissipated"
            );
            let bound = c * dt / 0.2;
            assert!(
                r.abs() <= bound,
                "{scheme:?} all modes {all_modes}, dt = {dt} t_M: residual {r:e} > {bound:e}"
            );
            residuals.push(r.abs());
        }
        out.push(residuals);
    }
    out
}

#[test]
fn energy_balance_closes_within_a_tolerance_that_shrinks_with_dt() {
    energy_cases(&[0.2, 0.1]);
}

#[test]
#[ignore = "release-mode physics test: cargo test --release -- --ignored"]
fn energy_balance_residual_decreases_steadily_with_dt() {
    for residuals in energy_cases(&[0.2, 0.1, 0.05]) {
        assert!(
            residuals.windows(2).all(|w| w[1] < w[0]),
            "the residual must decrease as dt is halved: {residuals:?}"
        );
    }
}
