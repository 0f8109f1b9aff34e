//! Two-body experiment tests: separation times against independent integrations, the paper's
//! Eq. (5) and its scalings, energy balance, scheme agreement and stability, extremes.

use super::common::{close, eq5, inertial_t_sep, quasi_static_t_sep};
use crate::*;

const KAPPA: f64 = 1e-3;
const H_SEP: f64 = 0.2;

fn t_m(kappa: f64) -> f64 {
    kappa / (3.0 * std::f64::consts::PI)
}

fn run(cfg: TwoBodyConfig) -> TwoBodyOutcome {
    run_two_body(&cfg).unwrap_or_else(|e| panic!("{cfg:?}: {e}"))
}

fn separation(h0: f64, ti: f64, scheme: Scheme) -> TwoBodyConfig {
    TwoBodyConfig {
        h0,
        kappa: KAPPA,
        ti,
        scheme,
        ..TwoBodyConfig::default()
    }
}

/// t_sep of both schemes at the paper's step (t_M/5) against the independent reference.
fn check_against_reference(h0: f64, ti: f64) {
    let reference = if ti == 0.0 {
        quasi_static_t_sep(KAPPA, h0, 8.0, 1.0, H_SEP, 4000)
    } else {
        let cfg = separation(h0, ti, Scheme::Explicit);
        let a = inertial_t_sep(&cfg, t_m(KAPPA) / 2.0);
        let b = inertial_t_sep(&cfg, t_m(KAPPA) / 4.0);
        assert!(
            close(a, b, 1e-6, 0.0),
            "reference not converged: {a} vs {b}"
        );
        b
    };
    for scheme in [Scheme::Explicit, Scheme::Implicit] {
        let out = run(separation(h0, ti, scheme));
        let err = out.t_sep / reference - 1.0;
        println!(
            "h0 {h0:e} ti {ti} {scheme}: t_sep {:.6} reference {reference:.6} error {err:+.2e}",
            out.t_sep
        );
        assert!(
            err.abs() < 5e-3,
            "h0 {h0} ti {ti} {scheme}: {} vs {reference}",
            out.t_sep
        );
    }
}

#[test]
fn quasi_static_t_sep_matches_the_quadrature_reference() {
    for h0 in [2e-3, 1e-2, 1e-1] {
        check_against_reference(h0, 0.0);
    }
}

#[test]
fn inertial_t_sep_matches_the_rk4_reference() {
    for h0 in [1e-2, 1e-1] {
        check_against_reference(h0, 0.1);
    }
}

#[test]
#[ignore = "release-mode physics test: cargo test --release -- --ignored"]
fn t_sep_matches_the_references_at_small_steric_lengths() {
    check_against_reference(8e-4, 0.0);
    check_against_reference(8e-4, 0.1);
    check_against_reference(2e-3, 0.1);
}

#[test]
fn t_sep_against_eq5_is_printed_and_bounded() {
    // Eq. (5) ignores F_dir, takes a = sqrt(d h) or sqrt(d |delta|) and a constant force;
    // the massless run obeys the same assumptions up to those, the inertial one adds the ramp.
    for ti in [0.0, 0.1] {
        for h0 in [8e-4, 2e-3, 1e-2, 1e-1] {
            let out = run(TwoBodyConfig {
                dt_over_tm: 2.0,
                ..separation(h0, ti, Scheme::Implicit)
            });
            let predicted = eq5(KAPPA, h0, H_SEP);
            let ratio = out.t_sep / predicted;
            println!(
                "ti {ti} h0 {h0:e}: t_sep {:.4} Eq.(5) {predicted:.4} ratio {ratio:.3}",
                out.t_sep
            );
            let (lo, hi) = if ti == 0.0 { (0.75, 1.5) } else { (0.75, 5.0) };
            assert!(ratio > lo && ratio < hi, "ti {ti} h0 {h0}: ratio {ratio}");
        }
    }
}

#[test]
fn hertz_and_poiseuille_scalings() {
    // Hertz: t_sep(1e-3)/t_sep(2e-3) near Eq. (5)'s ratio (3.50 at kappa = 1e-3). Eq. (5)
    // takes a^4 = d^2 |delta|^2 while the model's a^4 = d^2 (h + |delta|)^2 still feels h at
    // h0 = 2e-3 (|delta| ~ 0.01): the measured ratio is lower, and closes on Eq. (5) (and on
    // the h0^-2 law, ratio 4) deeper in the Hertz regime.
    let t = |h0: f64, kappa: f64, dt_over_tm: f64| {
        run(TwoBodyConfig {
            kappa,
            dt_over_tm,
            ..separation(h0, 0.0, Scheme::Implicit)
        })
        .t_sep
    };
    let mut previous = 0.0;
    for (h_small, h_large, tolerance) in
        [(1e-3, 2e-3, 0.2), (5e-4, 1e-3, 0.15), (2.5e-4, 5e-4, 0.1)]
    {
        let measured = t(h_small, KAPPA, 5.0) / t(h_large, KAPPA, 5.0);
        let predicted = eq5(KAPPA, h_small, H_SEP) / eq5(KAPPA, h_large, H_SEP);
        println!(
            "Hertz ratio t_sep({h_small:e})/t_sep({h_large:e}): measured {measured:.3}, Eq.(5) {predicted:.3}"
        );
        assert!(
            close(measured, predicted, tolerance, 0.0),
            "{measured} vs {predicted}"
        );
        assert!(measured > previous && measured < 4.0);
        previous = measured;
    }
    // Poiseuille (h0 >> kappa^(2/3) = 4.6e-4 at kappa = 1e-5): t_sep is linear in ln(1/h0)
    // with slope 1/2 (units of t_St). Step 1e-3 t_St.
    let kappa = 1e-5;
    let step = 1e-3 / t_m(kappa);
    let points: Vec<(f64, f64)> = [1e-2f64, 2e-2, 5e-2, 1e-1]
        .iter()
        .map(|&h0| ((1.0 / h0).ln(), t(h0, kappa, step)))
        .collect();
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let slope = sxy / sxx;
    let worst = points
        .iter()
        .map(|p| (p.1 - (my + slope * (p.0 - mx))).abs())
        .fold(0.0, f64::max);
    println!(
        "Poiseuille: slope of t_sep against ln(1/h0) = {slope:.4} (Eq. 5: 0.5), worst misfit {worst:.2e}"
    );
    assert!(close(slope, 0.5, 0.05, 0.0), "slope {slope}");
    assert!(worst < 0.02 * my, "not linear in ln(1/h0): misfit {worst}");
}

#[test]
fn energy_balance_closes() {
    // Stated tolerance: |residual| <= 1e-4 of the energy throughput at dt = t_M/5, and the
    // residual is a first-order discretisation error (halves with dt).
    for ti in [0.0, 0.1] {
        for approach in [false, true] {
            let cfg = TwoBodyConfig {
                approach,
                ..separation(1e-2, ti, Scheme::Explicit)
            };
            let a = run(cfg);
            let b = run(TwoBodyConfig {
                dt_over_tm: 0.1,
                ..cfg
            });
            let e = a.energy;
            let ratio = e.residual / b.energy.residual;
            println!(
                "ti {ti} approach {approach}: work {:.4e} dissipated {:.4e} stiffness {:.4e} stored {:.4e} -> {:.4e}, residual {:.2e} ({:.1e} of throughput), halving dt divides it by {ratio:.2}",
                e.external_work,
                e.dissipated,
                e.stiffness_work,
                e.stored_initial,
                e.stored_final,
                e.residual,
                e.residual / e.scale()
            );
            assert!(e.residual.abs() <= 1e-4 * e.scale());
            assert!(
                ratio > 1.7 && ratio < 2.3,
                "residual not first order: ratio {ratio}"
            );
            assert!(e.dissipated > 0.0);
        }
    }
    // Independent pieces for the massless separation: the constant load's work is
    // F (r_end - r_start) and the stored energies are those of the first and last rows.
    let out = run(separation(1e-2, 0.0, Scheme::Explicit));
    let rows = &out.trajectory;
    let (first, last) = (rows[1], rows[rows.len() - 1]);
    let r = |s: &TwoBodySample| 1.0 + s.h + s.delta_n;
    assert!(close(
        out.energy.external_work,
        1.0 * (r(&last) - r(&first)),
        1e-10,
        0.0
    ));
    let stored = |s: &TwoBodySample| 0.5 * s.f_elastic * s.delta_n + s.f_dir * s.h / 7.0;
    assert!(close(out.energy.stored_initial, stored(&first), 1e-12, 0.0));
    assert!(close(out.energy.stored_final, stored(&last), 1e-12, 0.0));
}

#[test]
fn explicit_and_implicit_agree_at_the_papers_step() {
    for ti in [0.0, 0.1] {
        for h0 in [2e-3, 1e-2, 1e-1] {
            let a = run(separation(h0, ti, Scheme::Explicit)).t_sep;
            let b = run(separation(h0, ti, Scheme::Implicit)).t_sep;
            assert!(close(a, b, 1e-3, 0.0), "ti {ti} h0 {h0}: {a} vs {b}");
        }
    }
}

#[test]
fn trajectory_is_decimated_and_balanced() {
    for (ti, max_samples) in [(0.0, 4000), (0.1, 4000), (0.0, 50), (0.1, 50)] {
        let cfg = TwoBodyConfig {
            max_samples,
            ..separation(2e-3, ti, Scheme::Explicit)
        };
        let out = run(cfg);
        let rows = &out.trajectory;
        assert!(rows.len() <= max_samples && rows.len() >= 2.min(max_samples));
        assert!(rows.windows(2).all(|w| w[1].t >= w[0].t));
        let first = rows[0];
        // At rest in static compression under F_conf: spring -1, steric +1, no flow.
        assert_eq!(first.t, 0.0);
        assert!(close(first.h, 2e-3, 1e-12, 0.0));
        assert!(close(first.f_elastic, -1.0, 1e-12, 0.0) && close(first.f_dir, 1.0, 1e-12, 0.0));
        assert!(close(first.f_external, -1.0, 1e-12, 0.0));
        assert!(first.f_viscous.abs() < 1e-9);
        let last = rows[rows.len() - 1];
        assert!(last.h >= H_SEP && out.h_final == last.h);
        assert!(out.t_sep <= last.t && out.t_sep > last.t - out.dt);
        for s in rows {
            for v in [
                s.t,
                s.h,
                s.delta_n,
                s.a,
                s.f_elastic,
                s.f_dir,
                s.f_viscous,
                s.f_external,
            ] {
                assert!(v.is_finite());
            }
            // The series balance: the viscous force is the elastic plus the steric one.
            assert!(close(s.f_viscous, s.f_elastic + s.f_dir, 1e-9, 1e-12));
            assert!(close(s.a, (s.h + s.delta_n.abs()).sqrt(), 1e-12, 0.0));
        }
        if max_samples == 4000 {
            assert!(rows.len() > 500, "too few rows: {}", rows.len());
        }
    }
}

#[test]
fn approach_shows_the_exponential_then_the_flat_disc_regime_then_stops_at_the_steric_gap() {
    // Poiseuille limit (|delta_n| << h, a^2 = h): zeta = 1/(2h), dh/dt = -2 Q h: ln h falls
    // linearly at rate 2Q. kappa = 1e-5 keeps |delta_n| ~ 5e-4 << h over 0.01 < h < 0.1.
    let slope =
        |rows: &[TwoBodySample], x: fn(&TwoBodySample) -> f64, y: fn(&TwoBodySample) -> f64| {
            let n = rows.len() as f64;
            let mx = rows.iter().map(x).sum::<f64>() / n;
            let my = rows.iter().map(y).sum::<f64>() / n;
            let sxy: f64 = rows.iter().map(|r| (x(r) - mx) * (y(r) - my)).sum();
            let sxx: f64 = rows.iter().map(|r| (x(r) - mx).powi(2)).sum();
            sxy / sxx
        };
    let kappa = 1e-5;
    let out = run(TwoBodyConfig {
        approach: true,
        kappa,
        h0: 1e-4,
        dt_over_tm: 1e-3 / t_m(kappa),
        ..TwoBodyConfig::default()
    });
    let band: Vec<TwoBodySample> = out
        .trajectory
        .iter()
        .copied()
        .filter(|r| r.h > 0.01 && r.h < 0.1)
        .collect();
    assert!(band.len() > 20);
    let rate = slope(&band, |r| r.t, |r| r.h.ln());
    println!("approach, Poiseuille limit: d ln h / dt = {rate:.4} (expected -2)");
    assert!(close(rate, -2.0, 0.03, 0.0), "{rate}");
    // Hertz limit (|delta_n| ~ kappa^(2/3) = 0.046 >> h at kappa = 1e-2): a is set by the
    // flattening, dh/dt = -2 Q h^3 / a^4, so h ~ t^(-1/2).
    let kappa = 1e-2;
    let q = 1.0;
    let out = run(TwoBodyConfig {
        approach: true,
        kappa,
        h0: 1e-4,
        force: q,
        dt_over_tm: 1e-2 / t_m(kappa),
        settle_tolerance: 14.0,
        ..TwoBodyConfig::default()
    });
    let band: Vec<TwoBodySample> = out
        .trajectory
        .iter()
        .copied()
        .filter(|r| r.h > 2e-3 && r.h < 5e-3)
        .collect();
    assert!(band.len() > 20);
    let exponent = slope(&band, |r| r.t.ln(), |r| r.h.ln());
    println!("approach, Hertz limit: d ln h / d ln t = {exponent:.4} (expected -0.5)");
    assert!(close(exponent, -0.5, 0.1, 0.0), "{exponent}");
    // And the full run stops at the steric gap h0 (Q/F_conf)^(-1/alpha).
    for ti in [0.0, 0.1] {
        let cfg = TwoBodyConfig {
            approach: true,
            ti,
            force: 2.0,
            settle_tolerance: 1e-3,
            ..TwoBodyConfig::default()
        };
        let out = run(cfg);
        let h_static = 2e-3 * 2f64.powf(-1.0 / 8.0);
        assert!(
            out.h_final <= h_static * 1.001 && out.h_final > h_static * 0.99,
            "ti {ti}: {}",
            out.h_final
        );
        assert!(out.trajectory.iter().all(|r| r.f_external == -2.0));
    }
}

/// Largest `dt_over_tm` on a grid of factor sqrt(2) from 0.2 at which the run completes, and
/// the error just past it.
fn stable_limit(cfg: TwoBodyConfig) -> (f64, Option<ContactError>) {
    let mut f = 0.2;
    let mut last_ok = f64::NAN;
    while f < 1e6 {
        match run_two_body(&TwoBodyConfig {
            dt_over_tm: f,
            ..cfg
        }) {
            Ok(out) => {
                assert!(out.t_sep.is_finite() && out.t_sep > 0.0);
                last_ok = f;
            }
            Err(e) => return (last_ok, Some(e)),
        }
        f *= std::f64::consts::SQRT_2;
    }
    (last_ok, None)
}

#[test]
#[ignore = "release-mode physics test: cargo test --release -- --ignored"]
fn stability_limits_are_measured_and_past_them_runs_stop_with_an_error() {
    println!("largest completing dt (units of t_M, grid factor sqrt 2), default energy check:");
    for ti in [0.0, 0.1] {
        for approach in [false, true] {
            for h0 in [2e-3, 1e-1] {
                let mut line = format!(
                    "ti {ti} {:>10} h0 {h0:e}:",
                    if approach { "approach" } else { "separation" }
                );
                for scheme in [Scheme::Explicit, Scheme::Implicit] {
                    let cfg = TwoBodyConfig {
                        approach,
                        ..separation(h0, ti, scheme)
                    };
                    let (limit, err) = stable_limit(cfg);
                    let kind = match &err {
                        Some(ContactError::EnergyDrift { .. }) => "energy drift",
                        Some(ContactError::NonPositiveGap { .. }) => "h <= 0",
                        Some(ContactError::ImplicitNoSolution { .. }) => "no implicit root",
                        Some(ContactError::DegenerateBranch { .. }) => "centres crossed",
                        Some(ContactError::NonFinite { .. }) => "non-finite",
                        Some(_) => "other",
                        None => "none up to 1e6",
                    };
                    line += &format!("  {scheme} {limit:.3e} ({kind})");
                    assert!(limit >= 0.2, "{line}");
                    if ti > 0.0 {
                        // Inertia (velocity Verlet of the centres) limits both schemes.
                        assert!(limit > 20.0 && limit < 400.0, "{line}");
                    }
                    if ti == 0.0 && !approach && scheme == Scheme::Implicit {
                        // Backward Euler of an opening gap has a root only for dt < t_St/(2 F)
                        // (the energy check may stop it a little earlier).
                        assert!(
                            matches!(
                                err,
                                Some(
                                    ContactError::ImplicitNoSolution { .. }
                                        | ContactError::EnergyDrift { .. }
                                )
                            ),
                            "{line}"
                        );
                        assert!(limit * t_m(KAPPA) < 0.5);
                    }
                    if let Some(e) = err {
                        assert!(!e.to_string().is_empty());
                    }
                }
                println!("{line}");
            }
        }
    }
}

#[test]
#[ignore = "release-mode physics test: cargo test --release -- --ignored"]
fn implicit_is_stable_at_five_times_the_explicit_limit_in_quasi_static_runs() {
    // The massless approach has a true explicit stability limit (the gap oscillates about the
    // steric equilibrium and crosses zero). Without the energy check, to see stability alone:
    for h0 in [8e-4, 2e-3, 1e-2, 1e-1] {
        let cfg = TwoBodyConfig {
            approach: true,
            h0,
            energy_tolerance: None,
            settle_tolerance: 0.02,
            ..TwoBodyConfig::default()
        };
        let (limit, err) = stable_limit(cfg);
        assert!(
            matches!(err, Some(ContactError::NonPositiveGap { .. })),
            "h0 {h0}: {err:?}"
        );
        let dt5 = 5.0 * limit;
        assert!(
            run_two_body(&TwoBodyConfig {
                dt_over_tm: dt5,
                ..cfg
            })
            .is_err()
        );
        let implicit = TwoBodyConfig {
            scheme: Scheme::Implicit,
            dt_over_tm: dt5,
            ..cfg
        };
        let out = run(implicit);
        let h_static = h0; // under Q = F_conf
        // Settled within 2 % of the static gap, monotonically, never below it.
        assert!(out.h_final <= 1.02 * h_static && out.h_final >= h_static);
        assert!(out.trajectory.windows(2).all(|w| w[1].h <= w[0].h));
        let reference = run(TwoBodyConfig {
            scheme: Scheme::Implicit,
            dt_over_tm: 0.2,
            ..cfg
        });
        println!(
            "approach h0 {h0:e}: explicit limit {limit:.0} t_M; implicit at {dt5:.0} t_M settles in {:.3} (reference {:.3}, {:+.0} %)",
            out.t_sep,
            reference.t_sep,
            100.0 * (out.t_sep / reference.t_sep - 1.0)
        );
    }
    // In the massless separation the explicit scheme has no stability limit (the opening rate
    // grows with h, forward Euler only lags); accuracy limits both. At 1000 times the paper's
    // step (200 t_M) both schemes stay within 2 % of the quadrature reference.
    for h0 in [8e-4, 2e-3, 1e-2, 1e-1] {
        let reference = quasi_static_t_sep(KAPPA, h0, 8.0, 1.0, H_SEP, 4000);
        for scheme in [Scheme::Explicit, Scheme::Implicit] {
            let out = run(TwoBodyConfig {
                dt_over_tm: 200.0,
                ..separation(h0, 0.0, scheme)
            });
            let err = out.t_sep / reference - 1.0;
            println!("separation h0 {h0:e} {scheme} at 200 t_M: error {err:+.2e}");
            assert!(err.abs() < 0.02);
        }
    }
}

#[test]
fn past_the_limit_runs_stop_with_a_clear_error() {
    let cases = [
        // Massless approach, explicit, far beyond its limit: the gap crosses zero.
        TwoBodyConfig {
            approach: true,
            dt_over_tm: 2e4,
            ..TwoBodyConfig::default()
        },
        // Massless separation, implicit, dt > t_St / (2 F): backward Euler has no root.
        TwoBodyConfig {
            scheme: Scheme::Implicit,
            dt_over_tm: 2e4,
            ..TwoBodyConfig::default()
        },
        // Inertial runs beyond the inertial limit, both schemes.
        TwoBodyConfig {
            ti: 0.1,
            dt_over_tm: 500.0,
            ..TwoBodyConfig::default()
        },
        TwoBodyConfig {
            ti: 0.1,
            dt_over_tm: 500.0,
            scheme: Scheme::Implicit,
            ..TwoBodyConfig::default()
        },
        TwoBodyConfig {
            ti: 0.1,
            h0: 0.1,
            dt_over_tm: 200.0,
            scheme: Scheme::Implicit,
            ..TwoBodyConfig::default()
        },
    ];
    for cfg in cases {
        match run_two_body(&cfg) {
            Ok(out) => panic!("{cfg:?} should fail, got t_sep {}", out.t_sep),
            Err(e) => {
                let text = e.to_string();
                assert!(text.contains("dt") || text.contains("r ="), "{text}");
            }
        }
    }
    let e = run_two_body(&TwoBodyConfig {
        approach: true,
        dt_over_tm: 2e4,
        ..TwoBodyConfig::default()
    })
    .unwrap_err();
    assert!(
        matches!(
            e,
            ContactError::NonPositiveGap { .. } | ContactError::EnergyDrift { .. }
        ),
        "{e}"
    );
    let e = run_two_body(&TwoBodyConfig {
        scheme: Scheme::Implicit,
        dt_over_tm: 2e4,
        energy_tolerance: None,
        ..TwoBodyConfig::default()
    })
    .unwrap_err();
    assert!(matches!(e, ContactError::ImplicitNoSolution { .. }), "{e}");
    // A step budget too small is reported, not silently truncated.
    let e = run_two_body(&TwoBodyConfig {
        max_steps: 10,
        ..TwoBodyConfig::default()
    })
    .unwrap_err();
    assert!(
        matches!(e, ContactError::NotFinished { steps: 10, .. }),
        "{e}"
    );
}

#[test]
fn extremes_give_a_finite_result_or_a_clear_error() {
    let mut ok = 0;
    let mut failed = 0;
    let mut kinds = std::collections::BTreeMap::new();
    for h0 in [1e-4, 0.2] {
        for kappa in [1e-5, 1e-1] {
            for alpha in [4.0, 16.0] {
                for force in [1e-2, 1e2] {
                    for ti in [0.0, 0.1] {
                        for approach in [false, true] {
                            for scheme in [Scheme::Explicit, Scheme::Implicit] {
                                for dt_over_tm in [0.2, 1e-3 / t_m(kappa)] {
                                    let cfg = TwoBodyConfig {
                                        h0,
                                        kappa,
                                        alpha,
                                        force,
                                        ti,
                                        approach,
                                        scheme,
                                        dt_over_tm,
                                        h_sep: 0.25,
                                        h_start: 0.25,
                                        max_steps: 50_000,
                                        ..TwoBodyConfig::default()
                                    };
                                    match run_two_body(&cfg) {
                                        Ok(out) => {
                                            ok += 1;
                                            assert!(out.t_sep.is_finite() && out.t_sep >= 0.0);
                                            let e = out.energy;
                                            for v in [
                                                e.residual,
                                                e.dissipated,
                                                e.external_work,
                                                e.stored_final,
                                            ] {
                                                assert!(v.is_finite(), "{cfg:?}");
                                            }
                                            for s in &out.trajectory {
                                                for v in [
                                                    s.t,
                                                    s.h,
                                                    s.delta_n,
                                                    s.a,
                                                    s.f_elastic,
                                                    s.f_dir,
                                                    s.f_viscous,
                                                    s.f_external,
                                                ] {
                                                    assert!(v.is_finite(), "{cfg:?}: {s:?}");
                                                }
                                            }
                                        }
                                        Err(e) => {
                                            failed += 1;
                                            assert!(!e.to_string().is_empty());
                                            let kind = format!("{e:?}");
                                            let kind =
                                                kind.split(' ').next().unwrap_or("").to_string();
                                            *kinds.entry(kind).or_insert(0) += 1;
                                        }
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    println!("extremes: {ok} finished, {failed} stopped with an error: {kinds:?}");
    assert!(ok > 0);
}

#[test]
fn config_validation_names_the_field() {
    let base = TwoBodyConfig::default();
    let cases: [(TwoBodyConfig, &str); 10] = [
        (TwoBodyConfig { h0: -1.0, ..base }, "h0"),
        (
            TwoBodyConfig {
                kappa: f64::NAN,
                ..base
            },
            "kappa",
        ),
        (TwoBodyConfig { alpha: 0.5, ..base }, "alpha"),
        (TwoBodyConfig { force: 0.0, ..base }, "force"),
        (
            TwoBodyConfig {
                h_sep: 1e-3,
                ..base
            },
            "h_sep",
        ),
        (TwoBodyConfig { ti: -0.1, ..base }, "ti"),
        (
            TwoBodyConfig {
                ti: 0.1,
                beta: 0.0,
                ..base
            },
            "beta",
        ),
        (
            TwoBodyConfig {
                dt_over_tm: f64::INFINITY,
                ..base
            },
            "dt_over_tm",
        ),
        (
            TwoBodyConfig {
                approach: true,
                h_start: 1e-3,
                ..base
            },
            "h_start",
        ),
        (
            TwoBodyConfig {
                max_samples: 1,
                ..base
            },
            "max_samples",
        ),
    ];
    for (cfg, field) in cases {
        match run_two_body(&cfg) {
            Err(ContactError::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
}
