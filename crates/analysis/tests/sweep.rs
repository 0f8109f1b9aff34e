//! Sweep rows, sweep.csv, the fit Delta = b t_sep and grouping by h0.

use softdyn_analysis::synthetic::GaussianNoise;
use softdyn_analysis::{
    AnalysisError, Quality, RunParams, State, SweepRow, delta_over_t_sep, fit_b, group_by,
    group_by_h0, read_sweep_csv, t_sep_eq5, write_sweep_csv,
};
use std::path::PathBuf;

fn params(h0: f64, tau: f64, seed: u64) -> RunParams {
    RunParams {
        h0,
        kappa: 1e-3,
        tau,
        beta: 1.0,
        seed,
    }
}

/// A stand-in separation time for the tests (any positive decreasing function of h0 will do;
/// the real one is the caller's Eq. (5)).
fn t_sep(h0: f64) -> f64 {
    0.5 * (1.0 / h0).ln() + 0.25 * (1e-4 / (h0 * h0) - 1.0).max(0.0)
}

const H0: [f64; 8] = [8e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 1e-1];

/// Flowing rows with Delta = b t_sep exp(sigma z), z standard normal, `seeds` per h0.
fn rows(b: f64, sigma: f64, seeds: u64) -> Vec<SweepRow> {
    let mut rng = GaussianNoise::new(42);
    let mut out = Vec::new();
    for &h0 in &H0 {
        for s in 0..seeds {
            let ts = t_sep(h0);
            let d = b * ts * (sigma * rng.normal()).exp();
            let name = format!("h0-{h0:e}_s{s}");
            out.push(
                SweepRow::new(
                    &name,
                    params(h0, 0.5, s),
                    State::Flowing,
                    Some(d),
                    Some(Quality::Good),
                    ts,
                )
                .unwrap(),
            );
        }
    }
    out
}

#[test]
fn exact_rows_give_b_exactly() {
    let r = rows(2.7, 0.0, 3);
    let f = fit_b(&r).unwrap();
    assert!((f.b - 2.7).abs() < 1e-12, "{f:?}");
    assert!(f.ln_b_se.unwrap() < 1e-12);
    assert_eq!((f.runs, f.excluded, f.poor), (24, 0, 0));
    assert!((f.ratio_min - 2.7).abs() < 1e-12 && (f.ratio_max - 2.7).abs() < 1e-12);
}

#[test]
fn noisy_rows_give_b_within_its_standard_error() {
    // ln(Delta / t_sep) ~ N(ln 3, 0.2^2): the estimate is within a few standard errors, and the
    // standard error is close to 0.2 / sqrt(n).
    let sigma = 0.2;
    let r = rows(3.0, sigma, 10);
    let f = fit_b(&r).unwrap();
    let n = f.runs as f64;
    let se = f.ln_b_se.unwrap();
    assert!(
        (se - sigma / n.sqrt()).abs() < 0.3 * sigma / n.sqrt(),
        "{f:?}"
    );
    assert!((f.ln_b - 3.0f64.ln()).abs() < 4.0 * se, "{f:?}");
    assert!((f.ln_ratio_sd.unwrap() - sigma).abs() < 0.3 * sigma);
    let (lo, hi) = f.b_interval.unwrap();
    assert!(lo < f.b && f.b < hi);
    assert!((f.b_se.unwrap() - f.b * se).abs() < 1e-12);
}

#[test]
fn only_flowing_runs_enter_the_fit() {
    let mut r = rows(3.0, 0.0, 2);
    for s in 0..3 {
        r.push(SweepRow::new("a", params(2e-3, 0.1, s), State::Arrested, None, None, 9.0).unwrap());
        r.push(SweepRow::new("n", params(1e-1, 0.5, s), State::NoCreep, None, None, 1.2).unwrap());
    }
    let f = fit_b(&r).unwrap();
    assert!((f.b - 3.0).abs() < 1e-12);
    assert_eq!((f.runs, f.excluded), (16, 6));
    let only_arrested: Vec<SweepRow> = r[16..].to_vec();
    assert_eq!(
        fit_b(&only_arrested).unwrap_err(),
        AnalysisError::NoFlowingRuns { rows: 6 }
    );
    let one = fit_b(&r[..1]).unwrap();
    assert_eq!(one.runs, 1);
    assert!(one.ln_b_se.is_none() && one.b_interval.is_none());
}

#[test]
fn rows_are_validated() {
    let p = params(2e-3, 0.5, 0);
    let bad = |state, delta, ts| SweepRow::new("r", p, state, delta, None, ts).unwrap_err();
    assert!(
        matches!(bad(State::Flowing, None, 8.0), AnalysisError::InvalidRow { field, .. } if field == "delta")
    );
    assert!(matches!(
        bad(State::Flowing, Some(-1.0), 8.0),
        AnalysisError::InvalidRow { .. }
    ));
    assert!(matches!(
        bad(State::Arrested, Some(3.0), 8.0),
        AnalysisError::InvalidRow { .. }
    ));
    assert!(
        matches!(bad(State::Flowing, Some(3.0), 0.0), AnalysisError::InvalidRow { field, .. } if field == "t_sep_eq5")
    );
    let e = SweepRow::new(
        "r",
        RunParams { h0: -1.0, ..p },
        State::NoCreep,
        None,
        None,
        1.0,
    )
    .unwrap_err();
    assert!(e.to_string().contains("h0"));
    assert_eq!(delta_over_t_sep(Some(6.0), 2.0), Some(3.0));
    assert_eq!(delta_over_t_sep(None, 2.0), None);
    assert_eq!(delta_over_t_sep(Some(6.0), 0.0), None);
    let r = SweepRow::new("r", p, State::Flowing, Some(6.0), Some(Quality::Poor), 2.0).unwrap();
    assert_eq!(r.ratio, Some(3.0));
}

#[test]
fn sweep_csv_round_trips() {
    let mut r = rows(3.0, 0.3, 2);
    r.push(
        SweepRow::new(
            "arr",
            params(2e-3, 0.1, 0),
            State::Arrested,
            None,
            None,
            9.0,
        )
        .unwrap(),
    );
    r.push(SweepRow::new("nc", params(1e-1, 0.5, 0), State::NoCreep, None, None, 1.2).unwrap());
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sweep-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("sweep.csv");
    write_sweep_csv(&p, &r).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "run,h0,kappa,tau,beta,seed,state,delta,t_sep_eq5,ratio,quality,final_strain,\
         t_open_half_2h0,t_open_half_10h0,t_open_half_cutoff,t_rise_half,t_rise_90,\
         dilation,gamma_dilation_90"
    );
    assert!(text.contains(",arrested,,9.0,,"), "{text}");
    assert!(text.contains(",no-creep,,"));
    assert_eq!(read_sweep_csv(&p).unwrap(), r);
    // A sweep.csv written before the last eight columns existed still reads, without them.
    let old: String = text
        .lines()
        .map(|l| l.split(',').take(11).collect::<Vec<_>>().join(",") + "\n")
        .collect();
    let p_old = dir.join("sweep-old.csv");
    std::fs::write(&p_old, old).unwrap();
    assert_eq!(read_sweep_csv(&p_old).unwrap(), r);
    std::fs::remove_file(&p_old).unwrap();
    // No temporary file is left beside it.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec!["sweep.csv".to_string()]);
    // A hand-broken row is refused.
    std::fs::write(&p, text.replacen(",flowing,", ",sliding,", 1)).unwrap();
    assert!(matches!(read_sweep_csv(&p), Err(AnalysisError::Csv { .. })));
}

#[test]
fn groups_by_h0_match_direct_statistics() {
    let r = rows(3.0, 0.3, 4);
    let g = group_by_h0(&r);
    assert_eq!(g.len(), H0.len());
    for (gr, &h0) in g.iter().zip(H0.iter()) {
        assert_eq!(gr.key, h0);
        let d: Vec<f64> = r
            .iter()
            .filter(|x| x.h0 == h0)
            .filter_map(|x| x.delta)
            .collect();
        let m = d.iter().sum::<f64>() / 4.0;
        let sd = (d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 3.0).sqrt();
        assert_eq!((gr.runs, gr.flowing, gr.arrested), (4, 4, 0));
        assert!((gr.delta_mean.unwrap() - m).abs() < 1e-12 * m);
        assert!((gr.delta_std.unwrap() - sd).abs() < 1e-12 * m);
        assert!(gr.delta_min.unwrap() <= m && m <= gr.delta_max.unwrap());
        assert!((gr.t_sep_eq5 - t_sep(h0)).abs() < 1e-12);
    }
    // h0 values that differ only by rounding share a group; tau groups count arrested runs.
    let mut r2 = vec![
        SweepRow::new(
            "a",
            params(2e-3, 0.2, 0),
            State::Flowing,
            Some(10.0),
            None,
            8.0,
        )
        .unwrap(),
        SweepRow::new(
            "b",
            params(2e-3 * (1.0 + 1e-12), 0.2, 1),
            State::Flowing,
            Some(12.0),
            None,
            8.0,
        )
        .unwrap(),
    ];
    r2.push(SweepRow::new("c", params(2e-3, 0.1, 0), State::Arrested, None, None, 8.0).unwrap());
    let g = group_by_h0(&r2);
    assert_eq!(g.len(), 1);
    assert_eq!((g[0].runs, g[0].flowing, g[0].arrested), (3, 2, 1));
    assert_eq!(g[0].delta_mean, Some(11.0));
    let by_tau = group_by(&r2, |x| x.tau);
    assert_eq!(by_tau.len(), 2);
    assert_eq!(
        (by_tau[0].key, by_tau[0].arrested, by_tau[0].delta_mean),
        (0.1, 1, None)
    );
    assert_eq!(by_tau[1].delta_std, Some(2.0f64.sqrt()));
}

#[test]
fn t_sep_eq5_is_the_papers_two_branches() {
    // Poiseuille above h0 = kappa^(2/3) = 1e-2: 1/2 ln(h_sep / h0).
    let p = t_sep_eq5(5e-2, 1e-3, 1.0).unwrap();
    assert!((p - 0.5 * 20.0f64.ln()).abs() < 1e-12, "{p}");
    // Hertz below: 1/4 [kappa^(4/3) / h0^2 - 1] + 1/2 ln(h_sep / kappa^(2/3)).
    let h = t_sep_eq5(2e-3, 1e-3, 1.0).unwrap();
    assert!(
        (h - (0.25 * (25.0 - 1.0) + 0.5 * 100.0f64.ln())).abs() < 1e-9,
        "{h}"
    );
    let e = t_sep_eq5(2e-3, 1e-3, 1e-3).unwrap_err();
    assert!(matches!(e, AnalysisError::Separation { .. }));
    assert!(e.to_string().contains("h_sep"), "{e}");
}
