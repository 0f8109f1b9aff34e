//! The second-order overdamped step (BDF2): its error falls like `dt^2` where backward
//! Euler's falls like `dt`, it is bit-identical across threads and restarts, its adaptive
//! step takes fewer steps than the first order's at the same tolerance, and it refuses the
//! modes it does not integrate to second order.

mod common;

use common::{bits, massless_packing, material, on_threads, restarted};
use softdyn_contact::{FullModel, Modes, NormalModel};
use softdyn_integrator::{OverdampedOrder, ShearStress, StepControl, System};

fn ramp() -> Option<ShearStress> {
    Some(ShearStress::Ramp {
        tau_f: 0.5,
        beta: 0.1,
    })
}

/// 108 massless spheres (normal mode, `h0 = 1e-2`) under the creep drive, at `dt_over_tm`,
/// with the given order.
fn packed(dt_over_tm: f64, order: OverdampedOrder) -> System<NormalModel> {
    let m = material(1e-3, 1e-2);
    let mut s = massless_packing(NormalModel::new(m).unwrap(), dt_over_tm, ramp());
    s.set_overdamped_order(order).unwrap();
    s
}

/// The strain and the sum of the gaps after `steps` steps of `dt_over_tm`.
fn reading(dt_over_tm: f64, steps: u64, order: OverdampedOrder) -> (f64, f64) {
    let mut s = packed(dt_over_tm, order);
    s.run(steps).unwrap();
    let gaps: f64 = s.pairs().iter().map(|p| p.state.gap).sum();
    (s.cell().strain(), gaps)
}

/// Over the shear-stress ramp (to `t = 0.17 t_St`), halving the step halves backward Euler's
/// error of the strain and of the gaps and quarters BDF2's, against a BDF2 run at a step 16x
/// finer; at the finest step compared BDF2 is at least 10x closer.
#[test]
fn the_second_order_step_converges_like_dt_squared() {
    let (base, steps) = (200.0, 8u64);
    let reference = reading(base / 16.0, steps * 16, OverdampedOrder::Second);
    let errors = |order| -> Vec<(f64, f64)> {
        [1.0, 2.0, 4.0]
            .iter()
            .map(|&k| {
                let (strain, gaps) = reading(base / k, steps * k as u64, order);
                ((strain - reference.0).abs(), (gaps - reference.1).abs())
            })
            .collect()
    };
    let (first, second) = (
        errors(OverdampedOrder::First),
        errors(OverdampedOrder::Second),
    );
    eprintln!("reference {reference:?}\nfirst {first:?}\nsecond {second:?}");
    // Each halving of the step divides the strain's and the gaps' errors by a ratio in
    // `(lo, hi)`.
    let falls_by = |errors: &[(f64, f64)], lo: f64, hi: f64, order: &str| {
        for w in errors.windows(2) {
            let ratio = (w[0].0 / w[1].0, w[0].1 / w[1].1);
            assert!(ratio.0 > lo && ratio.0 < hi, "{order}, strain: {ratio:?}");
            assert!(ratio.1 > lo && ratio.1 < hi, "{order}, gaps: {ratio:?}");
        }
    };
    falls_by(&first, 1.6, 2.6, "first order");
    falls_by(&second, 3.0, 5.5, "second order");
    assert!(second[2].0 * 10.0 < first[2].0, "{second:?} vs {first:?}");
}

/// The second-order steps are the same bits with 1 and 2 threads, and a system rebuilt from
/// a saved state (its continuation carries the secants) goes on with the same steps, adaptive
/// or not.
#[test]
fn second_order_steps_are_bit_identical_across_threads_and_restarts() {
    let tm = material(1e-3, 1e-2).maxwell_time();
    let control = StepControl {
        tolerance: 1e-5,
        dt_min: tm,
        dt_max: 1e4 * tm,
    };
    for adaptive in [false, true] {
        let start = || {
            let mut s = packed(100.0, OverdampedOrder::Second);
            if adaptive {
                s.set_step_control(Some(control), None).unwrap();
            }
            s
        };
        let run = |threads: usize| {
            on_threads(threads, || {
                let mut s = start();
                s.run(20).unwrap();
                (bits(&s.particles.position), s.time().to_bits())
            })
        };
        let (a, b) = (run(1), run(2));
        assert_eq!(a, b, "adaptive {adaptive}");
        let mut s = start();
        s.run(10).unwrap();
        let mut r = restarted(&s, None);
        r.set_overdamped_order(OverdampedOrder::Second).unwrap();
        if adaptive {
            let (c, state) = s.step_control().unwrap();
            r.set_step_control(Some(c), Some(state)).unwrap();
        }
        s.run(10).unwrap();
        r.run(10).unwrap();
        assert_eq!(bits(&s.particles.position), bits(&r.particles.position));
        assert_eq!(s.time().to_bits(), r.time().to_bits());
        assert_eq!(a.0, bits(&s.particles.position), "adaptive {adaptive}");
        // Without the secants the restart's first step is backward Euler, and differs.
        let mut c = s.continuation();
        c.multistep = None;
        let mut fresh = System::with_pairs(
            *s.model(),
            s.particles.clone(),
            s.cell().clone(),
            s.drive,
            *s.numerics(),
            s.pairs(),
            Some(c),
        )
        .unwrap();
        fresh.set_overdamped_order(OverdampedOrder::Second).unwrap();
        let mut again = restarted(&s, None);
        again.set_overdamped_order(OverdampedOrder::Second).unwrap();
        fresh.run(1).unwrap();
        again.run(1).unwrap();
        assert_ne!(
            bits(&fresh.particles.position),
            bits(&again.particles.position)
        );
    }
}

/// At one tolerance the adaptive BDF2 step crosses the ramp and the creep after it in fewer
/// steps than backward Euler (its error estimate falls like `dt^3`, the first order's like
/// `dt^2`), both ending within 1e-3 of a fine fixed-step reference (the strain at `t_end`,
/// read off the last step with the rate: the convergence itself is the fixed-step test's).
#[test]
fn the_adaptive_second_order_step_takes_longer_steps() {
    let tm = material(1e-3, 1e-2).maxwell_time();
    let t_end = 0.6;
    let run = |order, tolerance: Option<f64>| {
        let mut s = packed(100.0, order);
        if let Some(tolerance) = tolerance {
            s.set_step_control(
                Some(StepControl {
                    tolerance,
                    dt_min: tm,
                    dt_max: 1e4 * tm,
                }),
                None,
            )
            .unwrap();
        } else {
            let mut n = *s.numerics();
            n.dt = 10.0 * tm;
            s = restarted(&s, Some(n));
            s.set_overdamped_order(order).unwrap();
        }
        let mut steps = 0;
        while s.time() < t_end {
            s.step().unwrap();
            steps += 1;
        }
        let strain = s.cell().strain() - s.cell().gamma_dot() * (s.time() - t_end);
        (steps, strain)
    };
    let (_, reference) = run(OverdampedOrder::Second, None);
    for tolerance in [1e-4, 1e-5] {
        let (n1, g1) = run(OverdampedOrder::First, Some(tolerance));
        let (n2, g2) = run(OverdampedOrder::Second, Some(tolerance));
        let (e1, e2) = ((g1 / reference - 1.0).abs(), (g2 / reference - 1.0).abs());
        eprintln!("tol {tolerance}: first {n1} steps ({e1:.2e}), second {n2} steps ({e2:.2e})");
        assert!(3 * n2 < 2 * n1, "tol {tolerance}: {n2} vs {n1} steps");
        assert!(e1 < 1e-3 && e2 < 1e-3, "tol {tolerance}: {e1:e}, {e2:e}");
    }
}

/// The second order needs the overdamped scheme and the normal mode alone: sliding or
/// rotation is refused, naming why, and the order stays the first.
#[test]
fn the_second_order_refuses_the_tangential_modes() {
    let m = material(1e-3, 1e-2);
    let mut s = massless_packing(FullModel::new(m, Modes::ALL).unwrap(), 100.0, ramp());
    let e = s.set_overdamped_order(OverdampedOrder::Second).unwrap_err();
    assert!(e.to_string().contains("normal mode alone"), "{e}");
    assert_eq!(s.overdamped_order(), OverdampedOrder::First);
}
