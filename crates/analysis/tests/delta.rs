//! Delta extraction on synthetic strain histories with known answers.

use softdyn_analysis::synthetic::{CreepFlowCurve, SaturatingCurve};
use softdyn_analysis::{Analysis, AnalysisError, DeltaOptions, Quality, Series, State, analyze};

fn curve(delta: f64, ratio: f64, noise: f64, beta: f64, seed: u64) -> CreepFlowCurve {
    let creep_rate = 2e-3;
    CreepFlowCurve {
        beta,
        elastic_jump: 0.02,
        creep_rate,
        flow_rate: ratio * creep_rate,
        delta,
        knee: 0.0,
        noise,
        seed,
        dt: 0.02,
        t_max: 2.5 * delta + 10.0,
    }
}

fn run(c: &CreepFlowCurve) -> Analysis {
    analyze(&c.series().unwrap(), &DeltaOptions::with_beta(c.beta)).unwrap()
}

#[test]
fn two_lines_with_jump_ramp_and_noise_give_delta_within_2_percent() {
    let mut worst: f64 = 0.0;
    for (k, &delta) in [8.0, 25.0, 60.0].iter().enumerate() {
        for &ratio in &[5.0, 10.0, 30.0] {
            for &noise in &[0.0, 2e-4, 1e-3] {
                for &beta in &[0.5, 1.0, 2.0] {
                    for seed in 0..3u64 {
                        let c = curve(delta, ratio, noise, beta, seed + 10 * k as u64);
                        let a = run(&c);
                        assert_eq!(a.state, State::Flowing, "{c:?}: {:?}", a.reasons);
                        let d = a.delta.unwrap();
                        let err = (d - delta).abs() / delta;
                        worst = worst.max(err);
                        assert!(err < 0.02, "{c:?}: Delta {d} against {delta}");
                        assert_eq!(a.quality, Some(Quality::Good), "{c:?}: {:?}", a.reasons);
                        let (cl, fl) = (a.creep_line.unwrap(), a.flow_line.unwrap());
                        // The lines are the creep and flow asymptotes (the creep slope only
                        // where the creep phase after the ramp is long enough to pin it).
                        assert!(
                            (fl.slope - c.flow_rate).abs() < 0.02 * c.flow_rate,
                            "{fl:?}"
                        );
                        if delta >= 25.0 {
                            let e = (cl.slope - c.creep_rate).abs() / c.creep_rate;
                            assert!(e < 0.15, "{c:?}: {cl:?}");
                        }
                        assert!(cl.t_end < fl.t_start);
                        assert!(a.total_rms.unwrap() < noise + 2e-3);
                    }
                }
            }
        }
    }
    eprintln!("worst relative Delta error over the grid: {worst:.2e}");
}

#[test]
fn smooth_knee_delta_is_the_asymptotes_intersection_within_2_percent() {
    // A rounded transition of width 5 % of Delta: the breakpoint lies inside the knee, the two
    // fitted lines approach the asymptotes, which meet at the true Delta.
    for &delta in &[10.0, 30.0] {
        for &ratio in &[5.0, 20.0] {
            for seed in 0..3 {
                let c = CreepFlowCurve {
                    knee: 0.05 * delta,
                    ..curve(delta, ratio, 3e-4, 1.0, seed)
                };
                let a = run(&c);
                assert_eq!(a.state, State::Flowing);
                let d = a.delta.unwrap();
                assert!((d - delta).abs() < 0.02 * delta, "{c:?}: Delta {d}");
            }
        }
    }
}

#[test]
fn delta_is_invariant_under_strain_scale_and_offset() {
    let c = curve(25.0, 10.0, 5e-4, 1.0, 3);
    let s = c.series().unwrap();
    let a = analyze(&s, &DeltaOptions::default()).unwrap();
    let g2: Vec<f64> = s.gamma.iter().map(|g| 3.0 * g + 0.1).collect();
    let s2 = Series::from_columns("scaled", s.t.clone(), g2).unwrap();
    let b = analyze(&s2, &DeltaOptions::default()).unwrap();
    assert_eq!(a.state, b.state);
    let (da, db) = (a.delta.unwrap(), b.delta.unwrap());
    assert!((da - db).abs() < 1e-9 * da, "{da} against {db}");
    assert_eq!(
        a.creep_line.unwrap().points,
        b.creep_line.unwrap().points,
        "same breakpoint"
    );
}

#[test]
fn saturating_curve_is_arrested() {
    for &(g, tc) in &[(0.3, 10.0), (0.05, 5.0), (0.6, 25.0)] {
        for &noise in &[0.0, 1e-4, 1e-3] {
            for seed in 0..3 {
                let c = SaturatingCurve {
                    beta: 1.0,
                    elastic_jump: 0.02,
                    creep_strain: g,
                    creep_time: tc,
                    noise,
                    seed,
                    dt: 0.02,
                    t_max: 150.0,
                };
                let a = analyze(&c.series().unwrap(), &DeltaOptions::default()).unwrap();
                assert_eq!(a.state, State::Arrested, "{c:?}: {:?}", a.reasons);
                assert_eq!(a.delta, None);
                assert!(a.creep_line.is_none() && a.flow_line.is_none());
                assert!((a.final_strain - (0.02 + g)).abs() < 0.01);
                assert!(!a.reasons.is_empty());
            }
        }
    }
}

#[test]
fn decelerating_run_that_is_not_static_yet_is_arrested() {
    // Still creeping (late rate ~ 0.2 x early) when the run ends, strain far below 100 %.
    let c = SaturatingCurve {
        beta: 1.0,
        elastic_jump: 0.02,
        creep_strain: 0.3,
        creep_time: 40.0,
        noise: 2e-4,
        seed: 1,
        dt: 0.02,
        t_max: 60.0,
    };
    let a = analyze(&c.series().unwrap(), &DeltaOptions::default()).unwrap();
    assert_eq!(a.state, State::Arrested, "{:?}", a.reasons);
    assert!(a.reasons[0].contains("decreases"), "{:?}", a.reasons);
}

#[test]
fn straight_flowing_line_is_no_creep() {
    for &rate in &[0.01, 0.05] {
        for &noise in &[0.0, 1e-4, 1e-3] {
            for &beta in &[0.5, 1.0, 2.0] {
                for seed in 0..3 {
                    let c = CreepFlowCurve {
                        flow_rate: rate,
                        creep_rate: rate,
                        t_max: 200.0,
                        ..curve(25.0, 1.0, noise, beta, seed)
                    };
                    let a = run(&c);
                    assert_eq!(a.state, State::NoCreep, "{c:?}: {:?}", a.reasons);
                    assert_eq!(a.delta, None);
                    assert!(a.creep_line.is_none());
                    let l = a.flow_line.unwrap();
                    assert!((l.slope - rate).abs() < 0.02 * rate, "{l:?}");
                }
            }
        }
    }
}

#[test]
fn weak_acceleration_is_flowing_but_flagged_poor() {
    // Slopes differ by 2: above the no-creep factor 1.5, below the good factor 3.
    let c = curve(25.0, 2.0, 2e-4, 1.0, 5);
    let a = run(&c);
    assert_eq!(a.state, State::Flowing);
    assert_eq!(a.quality, Some(Quality::Poor));
    assert!(
        a.reasons.iter().any(|r| r.contains("factor")),
        "{:?}",
        a.reasons
    );
    assert!((a.delta.unwrap() - 25.0).abs() < 0.05 * 25.0);
}

#[test]
fn max_strain_ends_the_window_before_the_first_row_past_it() {
    // Straight creep and flow lines: the cut changes the window, not Delta.
    let c = curve(25.0, 10.0, 2e-4, 1.0, 3);
    let s = c.series().unwrap();
    let whole = run(&c);
    for cap in [0.3, 0.6] {
        let o = DeltaOptions {
            max_strain: Some(cap),
            ..DeltaOptions::with_beta(c.beta)
        };
        let a = analyze(&s, &o).unwrap();
        let last = s.t.iter().position(|&t| t == a.window.t_end).unwrap();
        assert!(s.gamma[last] <= cap && s.gamma[last + 1] > cap, "cap {cap}");
        assert!(s.gamma[..=last].iter().all(|&g| g <= cap));
        assert!(a.window.rows < whole.window.rows);
        assert_eq!(a.window.rows_total, s.len());
        assert_eq!(a.state, State::Flowing, "{:?}", a.reasons);
        let d = a.delta.unwrap();
        assert!((d - 25.0).abs() < 0.02 * 25.0, "cap {cap}: Delta {d}");
    }
    // A cap above the whole run's strain is the whole run.
    let o = DeltaOptions {
        max_strain: Some(10.0),
        ..DeltaOptions::with_beta(c.beta)
    };
    assert_eq!(analyze(&s, &o).unwrap().delta, whole.delta);
}

#[test]
fn accelerating_flow_gives_a_delta_that_grows_with_the_fitted_strain() {
    // Creep at 2e-3 / t_St to t = 20, then a flow whose rate keeps growing (0.01 + 4e-4 (t - 20)):
    // the soft knee of the N = 1000 runs. The longer the flow line, the steeper it is and the
    // later it meets the creep line; cutting at a strain makes Delta a property of that strain.
    let t: Vec<f64> = (0..=4000).map(|i| i as f64 * 0.02).collect();
    let gamma: Vec<f64> = t
        .iter()
        .map(|&t| {
            let x = (t - 20.0).max(0.0);
            0.02 + 2e-3 * t + 8e-3 * x + 2e-4 * x * x
        })
        .collect();
    let s = Series::from_columns("accelerating", t, gamma).unwrap();
    let delta = |cap: Option<f64>| {
        let o = DeltaOptions {
            max_strain: cap,
            ..DeltaOptions::default()
        };
        let a = analyze(&s, &o).unwrap();
        assert_eq!(a.state, State::Flowing, "{cap:?}: {:?}", a.reasons);
        a.delta.unwrap()
    };
    let (d_half, d_one, d_all) = (delta(Some(0.5)), delta(Some(1.0)), delta(None));
    assert!(d_half < d_one && d_one < d_all, "{d_half} {d_one} {d_all}");
    assert!(
        d_half > 20.0,
        "the intersection lies after the true onset: {d_half}"
    );
}

#[test]
fn transition_before_the_skipped_ramp_end_is_not_a_delta() {
    // Delta = 2 < t_skip = 3: what is left after the ramp is one straight line.
    let c = CreepFlowCurve {
        t_max: 100.0,
        ..curve(2.0, 10.0, 2e-4, 1.0, 2)
    };
    let a = run(&c);
    assert_eq!(a.state, State::NoCreep, "{:?}", a.reasons);
}

#[test]
fn three_rows_and_header_only_are_too_short_not_a_panic() {
    let s = Series::from_columns("three", vec![0.0, 1.0, 2.0], vec![0.0, 0.1, 0.3]).unwrap();
    let e = analyze(&s, &DeltaOptions::with_beta(0.1)).unwrap_err();
    assert!(
        matches!(
            e,
            AnalysisError::TooShort {
                rows: 3,
                usable: 2,
                needed: 20,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("too short"));
    let empty = Series::from_columns("empty", vec![], vec![]).unwrap();
    assert!(matches!(
        analyze(&empty, &DeltaOptions::default()),
        Err(AnalysisError::TooShort { rows: 0, .. })
    ));
    // A long series that ends before the ramp is over is too short as well.
    let t: Vec<f64> = (0..500).map(|i| i as f64 * 0.005).collect();
    let g = t.clone();
    let s = Series::from_columns("ramp only", t, g).unwrap();
    assert!(matches!(
        analyze(&s, &DeltaOptions::default()),
        Err(AnalysisError::TooShort { usable: 0, .. })
    ));
}

#[test]
fn a_hand_built_bad_series_is_an_error_not_nan() {
    let mut s = curve(25.0, 10.0, 0.0, 1.0, 0).series().unwrap();
    s.gamma[500] = f64::NAN;
    let e = analyze(&s, &DeltaOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            AnalysisError::NonFinite {
                line: 502,
                column: 2,
                ..
            }
        ),
        "{e:?}"
    );
    let mut s = curve(25.0, 10.0, 0.0, 1.0, 0).series().unwrap();
    s.t.pop();
    assert!(matches!(
        analyze(&s, &DeltaOptions::default()),
        Err(AnalysisError::LengthMismatch { .. })
    ));
}

#[test]
fn bad_options_are_errors() {
    let s = curve(25.0, 10.0, 0.0, 1.0, 0).series().unwrap();
    for (o, name) in [
        (DeltaOptions::with_beta(0.0), "beta"),
        (DeltaOptions::with_beta(f64::NAN), "beta"),
        (
            DeltaOptions {
                min_points: 2,
                ..DeltaOptions::default()
            },
            "min_points",
        ),
        (
            DeltaOptions {
                rate_window: 0.9,
                ..DeltaOptions::default()
            },
            "rate_window",
        ),
        (
            DeltaOptions {
                max_strain: Some(0.0),
                ..DeltaOptions::default()
            },
            "max_strain",
        ),
        (
            DeltaOptions {
                max_strain: Some(f64::NAN),
                ..DeltaOptions::default()
            },
            "max_strain",
        ),
        (
            DeltaOptions {
                good_slope_ratio: 1.2,
                ..DeltaOptions::default()
            },
            "good_slope_ratio",
        ),
    ] {
        match analyze(&s, &o) {
            Err(AnalysisError::InvalidOption { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn analysis_json_has_the_schema_and_round_trips() {
    let flowing = run(&curve(25.0, 10.0, 2e-4, 1.0, 1));
    let text = flowing.to_json();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["state"], "flowing");
    assert!(v["delta"].as_f64().unwrap() > 0.0);
    for key in ["slope", "intercept", "t_start", "t_end", "points", "rms"] {
        assert!(v["creep_line"][key].is_number(), "{key}");
        assert!(v["flow_line"][key].is_number(), "{key}");
    }
    assert_eq!(v["quality"], "good");
    assert_eq!(v["version"], softdyn_analysis::ANALYSIS_SCHEMA_VERSION);
    assert_eq!(Analysis::from_json("x", &text).unwrap(), flowing);

    let straight = CreepFlowCurve {
        creep_rate: 0.02,
        flow_rate: 0.02,
        ..curve(25.0, 1.0, 1e-4, 1.0, 1)
    };
    let v: serde_json::Value = serde_json::from_str(&run(&straight).to_json()).unwrap();
    assert_eq!(v["state"], "no-creep");
    assert!(v["delta"].is_null() && v["creep_line"].is_null());

    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("analysis-json");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("analysis.json");
    flowing.write_json(&p).unwrap();
    assert_eq!(Analysis::read_json(&p).unwrap(), flowing);
    assert!(matches!(
        Analysis::from_json("bad.json", "{\"state\": 3}"),
        Err(AnalysisError::Json { line: 1, .. })
    ));
}

#[test]
fn same_input_same_bits() {
    let c = curve(25.0, 10.0, 5e-4, 1.0, 9);
    let a = run(&c);
    let b = run(&c);
    assert_eq!(a.delta.unwrap().to_bits(), b.delta.unwrap().to_bits());
    assert_eq!(a.to_json(), b.to_json());
}

#[test]
fn csv_file_round_trip_gives_the_same_bits_as_memory() {
    let s = curve(25.0, 10.0, 5e-4, 1.0, 11).series().unwrap();
    let mut text = String::from("t,gamma,height\n");
    for (t, g) in s.t.iter().zip(&s.gamma) {
        text.push_str(&format!("{t},{g},10\n"));
    }
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("delta-csv");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("series.csv");
    std::fs::write(&p, text).unwrap();
    let back = Series::from_path(&p).unwrap();
    assert_eq!(back.t, s.t);
    assert_eq!(back.gamma, s.gamma);
    let (a, b) = (
        analyze(&s, &DeltaOptions::default()).unwrap(),
        analyze(&back, &DeltaOptions::default()).unwrap(),
    );
    assert_eq!(a.delta.unwrap().to_bits(), b.delta.unwrap().to_bits());
}
