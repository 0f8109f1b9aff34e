//! The half-opening times of the pairs load-bearing at t = 0 (`softdyn_analysis::opening`):
//! read from the separation columns of a series, with their ratios to Delta and t_sep.

use softdyn_analysis::synthetic::CreepFlowCurve;
use softdyn_analysis::{Analysis, DeltaOptions, Series, State, analyze, t_sep_eq5};

fn curve() -> CreepFlowCurve {
    CreepFlowCurve {
        beta: 1.0,
        elastic_jump: 0.01,
        creep_rate: 2e-3,
        flow_rate: 4e-2,
        delta: 25.0,
        knee: 0.0,
        noise: 0.0,
        seed: 1,
        dt: 0.05,
        t_max: 80.0,
    }
}

/// The curve's series as CSV text with three opening columns that rise linearly and reach 1/2
/// at t = 10, 30 and never.
fn csv_with_openings() -> String {
    let s = curve().series().unwrap();
    let mut text = String::from("t,gamma,open_2h0,open_10h0,open_cutoff,gap_median\n");
    for (t, g) in s.t.iter().zip(&s.gamma) {
        let (a, b) = ((t / 20.0).min(1.0), (t / 60.0).min(1.0));
        text.push_str(&format!("{t},{g},{a},{b},{},1.2\n", 0.4 * b));
    }
    text
}

#[test]
fn half_opening_times_and_their_ratios() {
    let s = Series::from_bytes("openings.csv", csv_with_openings().as_bytes()).unwrap();
    assert!(s.open_2h0.is_some() && s.gap_median.is_some() && s.bearing_fraction.is_none());
    let mut a = analyze(&s, &DeltaOptions::with_beta(1.0)).unwrap();
    assert_eq!(a.state, State::Flowing);
    let delta = a.delta.unwrap();
    let t2 = a.t_open_half_2h0.expect("reaches 1/2 at t = 10");
    assert!((t2 - 10.0).abs() < 1e-9, "{t2}");
    let t10 = a.t_open_half_10h0.expect("reaches 1/2 at t = 30");
    assert!((t10 - 30.0).abs() < 1e-9, "{t10}");
    assert_eq!(a.t_open_half_cutoff, None, "0.4 at most");
    let o = &a.pair_openings;
    assert_eq!(o.len(), 3);
    assert!((o[0].over_delta.unwrap() - 10.0 / delta).abs() < 1e-9);
    // The strain at t = 10 on the curve itself.
    let k = s.t.iter().position(|&t| t >= 10.0).unwrap();
    assert!((o[0].gamma.unwrap() - s.gamma[k]).abs() < 1e-3 * s.gamma[k].abs().max(1e-3));
    assert!(
        o.iter().all(|x| x.over_t_sep.is_none()),
        "no t_sep given yet"
    );
    let t_sep = t_sep_eq5(2e-3, 1e-3, 1.0).unwrap();
    a.set_t_sep(t_sep, 1.0);
    assert!((a.pair_openings[1].over_t_sep.unwrap() - 30.0 / t_sep).abs() < 1e-9);
    assert_eq!(a.pair_openings[2].over_t_sep, None);
    // analysis.json keeps them, and the three keys are there as numbers or null.
    let json: serde_json::Value = serde_json::from_str(&a.to_json()).unwrap();
    assert_eq!(json["t_open_half_cutoff"], serde_json::Value::Null);
    assert!(json["t_open_half_2h0"].is_number());
    assert_eq!(Analysis::from_json("a.json", &a.to_json()).unwrap(), a);
}

#[test]
fn a_series_without_the_columns_still_analyses_and_an_old_analysis_still_reads() {
    let s = curve().series().unwrap();
    let a = analyze(&s, &DeltaOptions::with_beta(1.0)).unwrap();
    assert!(a.pair_openings.is_empty());
    assert_eq!(
        (a.t_open_half_2h0, a.t_open_half_10h0, a.t_open_half_cutoff),
        (None, None, None)
    );
    // An analysis.json written before these keys existed.
    let mut json: serde_json::Value = serde_json::from_str(&a.to_json()).unwrap();
    let obj = json.as_object_mut().unwrap();
    for key in [
        "t_open_half_2h0",
        "t_open_half_10h0",
        "t_open_half_cutoff",
        "pair_openings",
        "t_sep",
        "h_sep",
    ] {
        obj.remove(key);
    }
    let old = Analysis::from_json("old.json", &json.to_string()).unwrap();
    assert_eq!(old, a);
}

#[test]
fn a_non_finite_opening_fraction_is_refused_with_its_column() {
    let text = csv_with_openings().replacen(",1.2\n", ",NaN\n", 3);
    let e = Series::from_bytes("bad.csv", text.as_bytes()).unwrap_err();
    assert!(e.to_string().contains("gap_median"), "{e}");
}
