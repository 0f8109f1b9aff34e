//! The adaptive step of the overdamped scheme: its error follows the tolerance (two spheres
//! pulled apart separate at the time of a fine fixed step, closer the tighter the tolerance,
//! in far fewer steps), the step grows to its bound at rest, a rejected attempt leaves no
//! trace, a restart and the thread count change no bit, and what it cannot do is refused.

mod common;

use common::{Fcc, bits, massless_packing, material, numerics, on_threads, pulled_pair, restarted};
use softdyn_contact::{
    ContactModel, FullModel, Modes, NormalModel, PairState, Scheme, TwoBodyConfig,
};
use softdyn_integrator::{CellDrive, ParticleScheme, ShearStress, StepControl, System};

/// Two massless spheres of diameter 1 in the static compression under `F_conf`, pulled apart
/// by `+-force` from `t = 0` (the quasi-static two-body run inside the integrator), stepped
/// by `step` until the gap reaches `h_sep`: `(t_sep, steps)` (`t_sep` interpolated within the
/// last step).
fn separation(
    cfg: &TwoBodyConfig,
    dt: f64,
    control: Option<StepControl>,
) -> (f64, u64, System<NormalModel>) {
    let mut s = pulled_pair(cfg, dt);
    s.set_step_control(control, None).unwrap();
    let mut h = s.pairs()[0].state.gap();
    loop {
        let t_prev = s.time();
        s.step().unwrap();
        let h_new = s.pairs()[0].state.gap();
        if h_new >= cfg.h_sep {
            let dt = s.time() - t_prev;
            let t = t_prev + dt * ((cfg.h_sep - h) / (h_new - h)).clamp(0.0, 1.0);
            return (t, s.step_count(), s);
        }
        h = h_new;
        assert!(s.time() < 100.0, "no separation");
    }
}

/// The separation time of the adaptive step against a fine fixed step (`t_M / 2`) at the
/// paper's Hertz end (`h0 = 2e-3`, `F = 0.5 F_conf`): the deviation falls with the tolerance
/// (by at least 5x for 100x), stays within 2e-3 at `1e-6 d`, and the steps are at least 10x
/// fewer than the fine run's.
#[test]
fn two_spheres_separate_on_time_with_far_fewer_steps() {
    let cfg = TwoBodyConfig {
        h0: 2e-3,
        kappa: 1e-3,
        force: 0.5,
        ti: 0.0,
        scheme: Scheme::Implicit,
        dt_over_tm: 0.5,
        ..TwoBodyConfig::default()
    };
    let tm = cfg.material().unwrap().maxwell_time();
    let (reference, fine_steps, _) = separation(&cfg, 0.5 * tm, None);
    let mut deviations = Vec::new();
    for tolerance in [1e-4, 1e-5, 1e-6] {
        let control = StepControl {
            tolerance,
            dt_min: 0.5 * tm,
            dt_max: 1e4 * tm,
        };
        let (t, steps, s) = separation(&cfg, 10.0 * tm, Some(control));
        let (_, state) = s.step_control().unwrap();
        let rel = (t - reference).abs() / reference;
        eprintln!(
            "tolerance {tolerance:e}: t_sep {t} against {reference} ({rel:.2e}), {steps} steps \
             ({} rejected) against {fine_steps}",
            state.rejected
        );
        assert_eq!(state.accepted, steps);
        assert!(state.last_error <= 1.0);
        assert!(steps * 10 <= fine_steps, "{steps} steps");
        deviations.push(rel);
    }
    assert!(deviations[2] <= 2e-3, "{deviations:?}");
    assert!(deviations[2] * 5.0 <= deviations[0], "{deviations:?}");
}

/// The massless packing of `common::massless_packing` (`kappa = 1e-3`, `h0 = 1e-2` by the
/// model's material), first step `100 t_M`.
fn packed<M: ContactModel>(model: M, shear: Option<ShearStress>) -> System<M> {
    massless_packing(model, 100.0, shear)
}

fn creep() -> Option<ShearStress> {
    Some(ShearStress::Ramp {
        tau_f: 0.5,
        beta: 1.0,
    })
}

fn control(tolerance: f64, tm: f64) -> StepControl {
    StepControl {
        tolerance,
        dt_min: tm,
        dt_max: 1e4 * tm,
    }
}

/// A packing relaxing under its pressure (no shear stress) changes ever more slowly: the step
/// grows from its first `100 t_M` to more than 5x that within 40 steps, none rejected, and
/// with a bound of `300 t_M` it stays at the bound.
#[test]
fn in_a_slow_phase_the_step_grows_to_its_bound() {
    let m = material(1e-3, 1e-2);
    let tm = m.maxwell_time();
    let mut s = packed(NormalModel::new(m).unwrap(), Some(ShearStress::Zero));
    // Let the packing settle under its pressure first.
    s.run(200).unwrap();
    let mut bounded = s.clone();
    s.set_step_control(Some(control(1e-4, tm)), None).unwrap();
    s.run(40).unwrap();
    let (_, state) = s.step_control().unwrap();
    assert!(state.last_dt > 500.0 * tm, "{state:?}");
    assert_eq!(state.rejected, 0);
    let c = StepControl {
        dt_max: 300.0 * tm,
        ..control(1e-4, tm)
    };
    bounded.set_step_control(Some(c), None).unwrap();
    bounded.run(40).unwrap();
    let (_, state) = bounded.step_control().unwrap();
    assert_eq!(state.last_dt, c.dt_max, "{state:?}");
}

/// A rejected attempt is undone completely: a step that the controller first tries too long,
/// rejects and retries shorter gives the very bits of one fixed step of the accepted length
/// from the same state.
#[test]
fn a_rejected_attempt_leaves_no_trace() {
    let m = material(1e-3, 1e-2);
    let tm = m.maxwell_time();
    let mut a = packed(FullModel::new(m, Modes::ALL).unwrap(), creep());
    a.run(5).unwrap();
    let mut b = a.clone();
    // A tolerance tight enough that the first attempt (100 t_M in the ramp) is rejected.
    a.set_step_control(Some(control(1e-8, tm)), None).unwrap();
    a.step().unwrap();
    let (_, state) = a.step_control().unwrap();
    assert!(state.rejected >= 1, "{state:?}");
    let mut fixed = *b.numerics();
    fixed.dt = state.last_dt;
    b = restarted(&b, Some(fixed));
    b.step().unwrap();
    assert_eq!(bits(&a.particles.position), bits(&b.particles.position));
    assert_eq!(bits(&a.particles.velocity), bits(&b.particles.velocity));
    assert_eq!(bits(a.forces()), bits(b.forces()));
    assert_eq!(a.cell().strain().to_bits(), b.cell().strain().to_bits());
    assert_eq!(a.time().to_bits(), b.time().to_bits());
}

/// The adaptive steps of a sheared packing (all modes) are the same bits with 1 and 2
/// threads, and a system rebuilt from a saved state with the controller's saved state goes
/// on with the same steps as the uninterrupted one.
#[test]
fn adaptive_steps_are_bit_identical_across_threads_and_restarts() {
    let m = material(1e-3, 1e-2);
    let tm = m.maxwell_time();
    let start = || {
        let mut s = packed(FullModel::new(m, Modes::ALL).unwrap(), creep());
        s.set_step_control(Some(control(1e-4, tm)), None).unwrap();
        s
    };
    let run = |threads: usize| {
        on_threads(threads, || {
            let mut s = start();
            s.run(30).unwrap();
            (
                bits(&s.particles.position),
                s.time().to_bits(),
                s.step_control(),
            )
        })
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a, b);
    let mut s = start();
    s.run(15).unwrap();
    let (c, state) = s.step_control().unwrap();
    let mut r = restarted(&s, None);
    r.set_step_control(Some(c), Some(state)).unwrap();
    s.run(15).unwrap();
    r.run(15).unwrap();
    assert_eq!(bits(&s.particles.position), bits(&r.particles.position));
    assert_eq!(s.time().to_bits(), r.time().to_bits());
    assert_eq!(s.step_control(), r.step_control());
    assert_eq!(a.0, bits(&s.particles.position));
    // The steps did vary: the ramp is followed with shorter steps than the creep after it.
    let (_, end) = s.step_control().unwrap();
    assert!(end.last_dt != 100.0 * tm, "{end:?}");
}

/// What the adaptive step cannot do is refused, with the reason: an inertial scheme, bounds
/// out of order, a tolerance that is not positive, a saved step outside the bounds.
#[test]
fn adaptive_step_refuses_what_it_cannot_do() {
    let m = material(1e-3, 1e-2);
    let tm = m.maxwell_time();
    let mut s = packed(NormalModel::new(m).unwrap(), creep());
    for bad in [
        StepControl {
            tolerance: 0.0,
            dt_min: tm,
            dt_max: 10.0 * tm,
        },
        StepControl {
            tolerance: 1e-4,
            dt_min: 10.0 * tm,
            dt_max: tm,
        },
        StepControl {
            tolerance: f64::NAN,
            dt_min: tm,
            dt_max: 10.0 * tm,
        },
    ] {
        let e = s.set_step_control(Some(bad), None).unwrap_err();
        assert!(e.to_string().contains("adaptive step"), "{e}");
        assert!(s.step_control().is_none());
    }
    let c = control(1e-4, tm);
    let mut state = {
        let mut t = s.clone();
        t.set_step_control(Some(c), None).unwrap();
        t.step_control().unwrap().1
    };
    state.dt = 2.0 * c.dt_max;
    let e = s.set_step_control(Some(c), Some(state)).unwrap_err();
    assert!(e.to_string().contains("outside"), "{e}");
    // An inertial scheme.
    let mut spec = Fcc::dense(4);
    spec.cells = [3, 3, 3];
    spec.skin = 0.15;
    let (p, cell) = spec.build();
    let num = numerics(ParticleScheme::Scaled, Scheme::Implicit, 40.0 * tm, 0.15);
    let mut inertial = System::new(
        NormalModel::new(m).unwrap(),
        p,
        cell,
        CellDrive::fixed(),
        num,
    )
    .unwrap();
    let e = inertial.set_step_control(Some(c), None).unwrap_err();
    assert!(e.to_string().contains("overdamped"), "{e}");
}
