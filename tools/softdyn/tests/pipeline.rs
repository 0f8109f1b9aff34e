//! The pipeline through the `softdyn` binary, each step a separate process: `scene`, `prepare`,
//! `shear` (with kill and resume), `analyze` (one run, a series, a sweep) and `run`; and the
//! errors of bad inputs (a clear `error: ...` line, a non-zero exit status, no panic).
//!
//! The tiny scene is the demo scene (`softdyn scene --demo`, box twice as high as wide so the
//! compressed box stays thicker than two interaction ranges) with `--n 80 --h0 0.1`: large
//! steric gaps relax fast. One packing is prepared once and shared by the tests of this file.

mod common;

use common::{
    SHORT_RUN, bin, fails, ok_stdout, packing, read_json, series_columns, softdyn, steps_to,
    time_step, workdir,
};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The value after `label` in `text`, up to the next white space, as a number.
fn number_after(text: &str, label: &str) -> f64 {
    let at = text
        .find(label)
        .unwrap_or_else(|| panic!("`{label}` not in:\n{text}"));
    let rest = text[at + label.len()..].trim_start();
    let word: String = rest
        .chars()
        .take_while(|c| !c.is_whitespace() && *c != ',' && *c != ')')
        .collect();
    word.parse()
        .unwrap_or_else(|_| panic!("`{word}` after `{label}` is not a number"))
}

#[test]
fn prepare_writes_a_packing_file_and_a_summary() {
    let (_, packing, summary) = packing();
    for key in [
        "N = 80",
        "packing fraction",
        "coordination Z",
        "mean gap / h0",
        "residual stress",
        "simulated time",
        "wall time",
    ] {
        assert!(summary.contains(key), "`{key}` missing in:\n{summary}");
    }
    let residual = number_after(summary, "(p_yy - P)/P =");
    assert!(residual.abs() < 1e-2, "residual stress {residual}");
    let phi = number_after(summary, "packing fraction");
    assert!(phi > 0.3 && phi < 0.74, "packing fraction {phi}");
    let p = read_json(packing);
    assert_eq!(p["format"], "softdyn-state");
    assert_eq!(p["kind"], "packing");
    assert_eq!(p["scene"]["system"]["n"], 80);
    assert_eq!(p["scene"]["material"]["h0"], 0.1);
    assert_eq!(p["scene"]["numerics"]["preset"], "fast");
    assert_eq!(p["time"], 0.0);
    assert_eq!(p["particles"].as_array().map(Vec::len), Some(80));
    assert!(p["pairs"].as_array().is_some_and(|a| !a.is_empty()));
}

#[test]
fn pipeline_prepare_shear_analyze_as_separate_processes() {
    let (_, packing, summary) = packing();
    let dir = workdir("pipeline");
    let packing = packing.to_str().expect("utf-8 path");
    let mut args = vec!["shear", "--packing", packing, "--tau", "0.5"];
    args.extend(SHORT_RUN);
    args.extend(["--vtk-every", "0.5", "--out", "run/"]);
    let report = ok_stdout(&dir, &args);
    assert!(report.contains("stopped: time-limit"), "{report}");
    let run = dir.join("run");
    let dt = time_step(Path::new(packing));

    // series.csv: the columns below, a row every 0.01 t_St from 0 to 1.5, tau(t) of the ramp.
    let (header, rows) = series_columns(&run.join("series.csv"));
    for col in [
        "t",
        "gamma",
        "gamma_dot",
        "height",
        "tau_applied",
        "sigma_xy",
        "p_yy",
        "pairs",
        "kinetic_energy",
    ] {
        assert!(header.iter().any(|h| h == col), "column {col} missing");
    }
    let col = |name: &str| header.iter().position(|h| h == name).expect("column");
    let (it, ig, itau, ip) = (col("t"), col("gamma"), col("tau_applied"), col("p_yy"));
    assert_eq!(rows.len(), 151, "rows at t = 0, 0.01, ..., 1.5");
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), header.len());
        let t = r[it];
        // Row k is written at the first step at or after k * 0.01.
        let late = t - k as f64 * 0.01;
        assert!((-1e-12..dt + 1e-12).contains(&late), "row {k} at t = {t}");
        let tau = 0.5 * (1.0 - (-t / 0.2).exp());
        assert!((r[itau] - tau).abs() < 1e-12, "tau_applied at t = {t}");
    }
    assert!(
        rows.windows(2).all(|w| w[1][ig] >= w[0][ig] - 1e-3),
        "gamma grows under a positive shear stress"
    );
    assert!(rows.last().is_some_and(|r| r[ig] > 0.0));
    // The cell holds the normal stress at P = 1 after the ramp (t > 5 beta = 1).
    let late: Vec<f64> = rows.iter().filter(|r| r[it] > 1.0).map(|r| r[ip]).collect();
    let p_mean = late.iter().sum::<f64>() / late.len() as f64;
    assert!((p_mean - 1.0).abs() < 0.1, "mean p_yy {p_mean}");

    // The separation columns of the pairs load-bearing at t = 0: fractions in
    // [0, 1], the three open_* non-decreasing from 0, a higher threshold never holding the
    // larger fraction (h0 = 0.1: 2 h0 = 0.2 < cut-off 0.25 < 10 h0 = 1), S0 all bearing at
    // t = 0, and a positive median gap.
    let (o2, o10, oc) = (col("open_2h0"), col("open_10h0"), col("open_cutoff"));
    for name in ["bearing_fraction", "tension_fraction", "hertz_fraction"] {
        let c = col(name);
        assert!(rows.iter().all(|r| (0.0..=1.0).contains(&r[c])), "{name}");
    }
    assert_eq!(rows[0][col("bearing_fraction")], 1.0);
    assert_eq!((rows[0][o2], rows[0][o10], rows[0][oc]), (0.0, 0.0, 0.0));
    for c in [o2, o10, oc] {
        assert!(rows.iter().all(|r| (0.0..=1.0).contains(&r[c])));
        assert!(
            rows.windows(2).all(|w| w[1][c] >= w[0][c]),
            "non-decreasing"
        );
    }
    assert!(rows.iter().all(|r| r[o2] >= r[oc] && r[oc] >= r[o10]));
    assert!(rows.iter().all(|r| r[col("gap_median")] > 0.0));
    assert!(
        rows.last().is_some_and(|r| r[o2] > 0.0),
        "some pairs opened"
    );
    let z0 = rows[0][col("coordination")];
    let summary_z = number_after(summary, "coordination Z");
    assert!(
        (z0 - summary_z).abs() < 5e-4,
        "Z(0) {z0} vs the packing's {summary_z}"
    );

    // run.json and final.json.
    let record = read_json(&run.join("run.json"));
    for key in [
        "softdyn_version",
        "scene",
        "protocol",
        "packing",
        "stop_reason",
        "time",
        "strain",
        "steps",
        "wall_seconds",
        "rows",
    ] {
        assert!(record.get(key).is_some(), "run.json lacks {key}");
    }
    assert_eq!(record["stop_reason"], "time-limit");
    assert_eq!(record["protocol"]["tau"], 0.5);
    assert_eq!(record["protocol"]["beta"], 0.2);
    assert_eq!(record["protocol"]["vtk_every"], 0.5);
    assert_eq!(record["rows"], 151);
    assert_eq!(record["scene"]["material"]["h0"], 0.1);
    let fin = read_json(&run.join("final.json"));
    assert_eq!(fin["kind"], "final");
    assert_eq!(fin["particles"].as_array().map(Vec::len), Some(80));
    assert_eq!(fin["step"], record["steps"]);
    let vtk: Vec<PathBuf> = std::fs::read_dir(run.join("vtk"))
        .expect("vtk folder")
        .map(|e| e.expect("entry").path())
        .collect();
    assert!(
        vtk.len() >= 4,
        "{} vtk snapshots for t = 0 .. 2 every 0.5",
        vtk.len()
    );
    let first = std::fs::read(run.join("vtk/state_000000.vtu")).expect("vtu file");
    let first = String::from_utf8_lossy(&first);
    for key in [
        "type=\"UnstructuredGrid\"",
        "NumberOfPoints=\"80\"",
        "Name=\"radius\"",
        "Name=\"velocity\"",
        "Name=\"spin\"",
        "Name=\"force\"",
        "<AppendedData encoding=\"raw\">",
    ] {
        assert!(first.contains(key), "vtu lacks {key}");
    }
    assert!(run.join("vtk/particles.pvd").is_file() && run.join("vtk/cell.pvd").is_file());

    // analyze RUN_DIR --plot.
    let text = ok_stdout(&dir, &["analyze", "run/", "--plot"]);
    assert!(text.contains("state "), "{text}");
    let a = read_json(&run.join("analysis.json"));
    for key in [
        "state",
        "delta",
        "creep_line",
        "flow_line",
        "quality",
        "window",
        "reasons",
        "t_open_half_2h0",
        "t_open_half_10h0",
        "t_open_half_cutoff",
    ] {
        assert!(a.get(key).is_some(), "analysis.json lacks {key}");
    }
    for key in ["t_open_half_2h0", "t_open_half_10h0", "t_open_half_cutoff"] {
        assert!(a[key].is_number() || a[key].is_null(), "{key}: {}", a[key]);
    }
    // The default h_sep of Eq. (5) is d, and t_sep is recorded with it.
    assert_eq!(a["h_sep"], 1.0);
    let t_sep_default = a["t_sep"].as_f64().expect("t_sep");
    assert!(
        (t_sep_default - 0.5 * 10f64.ln()).abs() < 1e-12,
        "{t_sep_default}"
    );
    let state = a["state"].as_str().expect("a state");
    assert!(
        ["flowing", "arrested", "no-creep"].contains(&state),
        "{state}"
    );
    assert_eq!(a["delta"].is_number(), state == "flowing");
    assert_eq!(a["options"]["beta"], 0.2, "beta comes from run.json");
    let png = std::fs::read(run.join("gamma.png")).expect("gamma.png");
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "gamma.png is a PNG");

    // analyze --series gives the same answer for the same beta.
    ok_stdout(
        &dir,
        &[
            "analyze",
            "--series",
            "run/series.csv",
            "--beta",
            "0.2",
            "--out",
            "series-analysis.json",
        ],
    );
    let b = read_json(&dir.join("series-analysis.json"));
    assert_eq!(a["state"], b["state"]);
    assert_eq!(a["delta"], b["delta"]);
    assert_eq!(a["single_line"], b["single_line"]);

    // The final state has the packing's format: it can be sheared again.
    ok_stdout(
        &dir,
        &[
            "shear",
            "--packing",
            "run/final.json",
            "--t-max",
            "0.1",
            "--out",
            "again/",
        ],
    );
    assert!(dir.join("again/final.json").is_file());

    // A sweep of one analysable run (the 0.1 t_St one is too short and is skipped).
    let text = ok_stdout(
        &dir,
        &[
            "analyze", "--sweep", "run/", "again/", "--out", "sweep", "--plot",
        ],
    );
    assert!(text.contains("1 run folder(s) skipped"), "{text}");
    let csv = std::fs::read_to_string(dir.join("sweep/sweep.csv")).expect("sweep.csv");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "run,h0,kappa,tau,beta,seed,state,delta,t_sep_eq5,ratio,quality,final_strain,\
             t_open_half_2h0,t_open_half_10h0,t_open_half_cutoff,t_rise_half,t_rise_90,\
             dilation,gamma_dilation_90"
        )
    );
    let row: Vec<&str> = lines.next().expect("one row").split(',').collect();
    assert_eq!(
        &row[..7],
        &["run", "0.1", "0.001", "0.5", "0.2", "1", state]
    );
    // Eq. (5), Poiseuille branch (h0 = 0.1 > kappa^(2/3) = 0.01), h_sep = d by default:
    // t_sep = ln(1/0.1)/2.
    let t_sep: f64 = row[8].parse().expect("t_sep");
    assert!((t_sep - 0.5 * 10f64.ln()).abs() < 1e-12, "t_sep {t_sep}");
    // --h-sep still works.
    ok_stdout(
        &dir,
        &[
            "analyze", "--sweep", "run/", "--out", "sweep02", "--h-sep", "0.2",
        ],
    );
    let csv02 = std::fs::read_to_string(dir.join("sweep02/sweep.csv")).expect("sweep.csv");
    let row02: Vec<&str> = csv02.lines().nth(1).expect("one row").split(',').collect();
    let t_sep02: f64 = row02[8].parse().expect("t_sep");
    assert!((t_sep02 - 0.5 * 2f64.ln()).abs() < 1e-12, "t_sep {t_sep02}");
    assert!(lines.next().is_none());
    assert!(dir.join("sweep/gamma_overlay.png").is_file());

    // --skip-ramp: the fit window starts at SKIP_RAMP * beta, and a sweep redoes a stored
    // analysis that was made with another value (and keeps one made with the same).
    ok_stdout(&dir, &["analyze", "--sweep", "run/", "--skip-ramp", "1"]);
    let c = read_json(&run.join("analysis.json"));
    assert_eq!(c["options"]["skip_ramp"], 1.0);
    let t_skip = c["window"]["t_skip"].as_f64().expect("t_skip");
    assert!((t_skip - 0.2).abs() < 1e-12, "t_skip {t_skip} = 1 beta");
    let stamp = std::fs::metadata(run.join("analysis.json"))
        .and_then(|m| m.modified())
        .expect("mtime");
    ok_stdout(&dir, &["analyze", "--sweep", "run/", "--skip-ramp", "1"]);
    let again = std::fs::metadata(run.join("analysis.json"))
        .and_then(|m| m.modified())
        .expect("mtime");
    assert_eq!(stamp, again, "an analysis with the same options is reused");
    ok_stdout(&dir, &["analyze", "run/"]);
    let d = read_json(&run.join("analysis.json"));
    assert_eq!(d["options"]["skip_ramp"], 3.0, "the default is 3 beta");
    assert_eq!(d["delta"], a["delta"]);
    let err = fails(&dir, &["analyze", "run/", "--skip-ramp", "-1"]);
    assert!(err.contains("skip_ramp"), "{err}");
}

/// Writes a fake run folder: a synthetic creep-then-flow series with the creep time `delta`
/// (ramp time `scene.protocol.beta`) and a run.json whose scene has steric length `h0`.
fn synthetic_run(dir: &Path, scene: &softdyn_scene::Scene, h0: f64, delta: f64, seed: u64) {
    use softdyn_analysis::synthetic::CreepFlowCurve;
    use softdyn_experiment::shear::{RunRecord, ShearProtocol, StopReason};
    std::fs::create_dir_all(dir).expect("run folder");
    let curve = CreepFlowCurve {
        beta: scene.protocol.beta,
        elastic_jump: 0.01,
        creep_rate: 2e-3,
        flow_rate: 4e-2,
        delta,
        knee: 0.0,
        noise: 1e-4,
        seed,
        dt: 0.02,
        // Long enough for the flow to pass 100 % strain (the rate-rise reading needs it).
        t_max: (3.0 * delta).max(delta + 30.0),
    };
    let series = curve.series().expect("synthetic series");
    let mut csv = String::from("t,gamma\n");
    for (t, g) in series.t.iter().zip(&series.gamma) {
        csv.push_str(&format!("{t},{g}\n"));
    }
    std::fs::write(dir.join("series.csv"), csv).expect("series.csv");
    let mut scene = scene.clone();
    scene.material.h0 = h0;
    scene.system.seed = seed;
    let record = RunRecord {
        softdyn_version: "test".to_owned(),
        protocol: ShearProtocol::from_scene(&scene),
        scene,
        packing: "synthetic".to_owned(),
        stop_reason: Some(StopReason::TimeLimit),
        time: 3.0 * delta,
        strain: 1.0,
        steps: 1,
        wall_seconds: 0.0,
        rows: series.len() as u64,
        failure: None,
        balance: None,
        inertial_transient: None,
        packing_sha256: None,
        packing_bytes: None,
        step_control: None,
    };
    let json = serde_json::to_string_pretty(&record).expect("run.json");
    std::fs::write(dir.join("run.json"), json).expect("run.json");
}

#[test]
fn sweep_fits_b_of_runs_with_known_creep_times() {
    let dir = workdir("sweep");
    let mut scene = softdyn_scene::Scene::default();
    // A short ramp, so that even the shortest creep phase (h0 = 5e-2) lies after it.
    scene.protocol.beta = 0.2;
    let kappa = scene.material.kappa;
    // Creep times b t_sep(h0) with b = 3 on both sides of the Hertz crossover h0 = 1e-2.
    let b_true = 3.0;
    let mut args = vec!["analyze".to_owned(), "--sweep".to_owned()];
    for (k, h0) in [2e-3, 5e-3, 2e-2, 5e-2].into_iter().enumerate() {
        let t_sep =
            softdyn_analysis::t_sep_eq5(h0, kappa, softdyn_analysis::DEFAULT_H_SEP).expect("t_sep");
        let name = format!("runs/h0-{h0}");
        synthetic_run(&dir.join(&name), &scene, h0, b_true * t_sep, k as u64 + 1);
        args.push(name);
    }
    args.extend(["--out", "out", "--plot"].map(str::to_owned));
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let text = ok_stdout(&dir, &argv);
    let b = number_after(&text, "b =");
    assert!((b - b_true).abs() < 0.02 * b_true, "b = {b}:\n{text}");
    assert!(text.contains("n = 4 flowing runs"), "{text}");
    // The rate-rise reading: a sharp knee at Delta is where the smoothed rate completes half of
    // its rise, so b comes out the same; --reading needs --sweep.
    let mut rise: Vec<&str> = argv
        .iter()
        .map(|a| if *a == "out" { "out-rise" } else { a })
        .collect();
    rise.extend(["--reading", "rise-half"]);
    let rise_text = ok_stdout(&dir, &rise);
    assert!(rise_text.contains("reading: t_rise_half"), "{rise_text}");
    let b_rise = number_after(&rise_text, "b =");
    assert!(
        (b_rise - b_true).abs() < 0.03 * b_true,
        "b = {b_rise}:\n{rise_text}"
    );
    let out = softdyn(&dir, &["analyze", "runs/h0-0.002", "--reading", "rise-90"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "a usage error: {err}");
    assert!(err.contains("--sweep"), "{err}");
    let rows = softdyn_analysis::read_sweep_csv(&dir.join("out/sweep.csv")).expect("sweep.csv");
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let ratio = r.ratio.expect("a flowing run has Delta/t_sep");
        assert!((ratio - b_true).abs() < 0.02 * b_true, "{}: {ratio}", r.run);
    }
    // Each run got its analysis.json on the way.
    assert!(dir.join("runs/h0-0.002/analysis.json").is_file());
    for png in ["out/delta_vs_h0.png", "out/gamma_overlay.png"] {
        let bytes = std::fs::read(dir.join(png)).expect(png);
        assert!(bytes.starts_with(b"\x89PNG"), "{png}");
    }

    // The light results (run.json and analysis.json, no series.csv) give the same rows and
    // delta_vs_h0.png; a folder with only run.json is skipped with a warning.
    let mut args = vec!["analyze".to_owned(), "--sweep".to_owned()];
    for h0 in [2e-3, 5e-3, 2e-2, 5e-2] {
        let (from, to) = (dir.join(format!("runs/h0-{h0}")), format!("light/h0-{h0}"));
        std::fs::create_dir_all(dir.join(&to)).expect("light folder");
        for f in ["run.json", "analysis.json"] {
            std::fs::copy(from.join(f), dir.join(&to).join(f)).expect(f);
        }
        args.push(to);
    }
    std::fs::create_dir_all(dir.join("light/bare")).expect("bare folder");
    std::fs::copy(
        dir.join("runs/h0-0.002/run.json"),
        dir.join("light/bare/run.json"),
    )
    .expect("run.json");
    args.push("light/bare".to_owned());
    args.extend(["--out", "light-out", "--plot"].map(str::to_owned));
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = softdyn(&dir, &argv);
    let text = String::from_utf8_lossy(&out.stdout);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{text}\n{err}");
    assert!(text.contains("1 run folder(s) skipped"), "{text}");
    assert!(err.contains("skipping light/bare"), "{err}");
    assert!(!dir.join("light/h0-0.002/series.csv").exists());
    let light =
        softdyn_analysis::read_sweep_csv(&dir.join("light-out/sweep.csv")).expect("sweep.csv");
    assert_eq!(light.len(), rows.len());
    for (l, r) in light.iter().zip(&rows) {
        assert_eq!(l.run, r.run.replacen("runs/", "light/", 1));
        let mut l = l.clone();
        l.run.clone_from(&r.run);
        assert_eq!(&l, r);
    }
    let bytes = std::fs::read(dir.join("light-out/delta_vs_h0.png")).expect("delta_vs_h0.png");
    assert!(bytes.starts_with(b"\x89PNG"));
    assert!(!dir.join("light-out/gamma_overlay.png").exists());
    assert!(text.contains("gamma_overlay.png not drawn"), "{text}");

    // --max-strain: the sweep redoes every analysis with the fit cut at that strain; with
    // straight creep and flow lines, b is unchanged. Light results cannot be redone: a warning.
    let mut args = vec!["analyze", "--sweep"];
    let names: Vec<String> = [2e-3, 5e-3, 2e-2, 5e-2]
        .iter()
        .map(|h0| format!("runs/h0-{h0}"))
        .collect();
    args.extend(names.iter().map(String::as_str));
    args.extend(["--max-strain", "0.15", "--out", "cut"]);
    let text = ok_stdout(&dir, &args);
    let b = number_after(&text, "b =");
    assert!((b - b_true).abs() < 0.02 * b_true, "b = {b}:\n{text}");
    for name in &names {
        let a = read_json(&dir.join(name).join("analysis.json"));
        assert_eq!(a["options"]["max_strain"], 0.15, "{name}");
        let series = softdyn_analysis::Series::from_path(&dir.join(name).join("series.csv"))
            .expect("series");
        let t_end = a["window"]["t_end"].as_f64().expect("t_end");
        let last = series
            .t
            .iter()
            .position(|&t| t == t_end)
            .expect("t_end row");
        assert!(
            series.gamma[last] <= 0.15 && series.gamma[last + 1] > 0.15,
            "{name}"
        );
    }
    let out = softdyn(
        &dir,
        &[
            "analyze",
            "--sweep",
            "light/h0-0.002",
            "--max-strain",
            "0.15",
        ],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("made with other options"), "{err}");
    let err = fails(&dir, &["analyze", "runs/h0-0.002", "--max-strain", "-1"]);
    assert!(err.contains("max_strain"), "{err}");

    // Seeds: one run per h0 gives no per-h0 table; two seeds at h0 = 2e-3 give their mean and
    // sample standard deviation (Delta = 3 t_sep and 4 t_sep: mean 3.5 t_sep, sd t_sep / sqrt 2).
    assert!(!text.contains("per h0"), "{text}");
    let t_sep =
        softdyn_analysis::t_sep_eq5(2e-3, kappa, softdyn_analysis::DEFAULT_H_SEP).expect("t_sep");
    synthetic_run(&dir.join("runs/h0-0.002-b"), &scene, 2e-3, 4.0 * t_sep, 7);
    let text = ok_stdout(
        &dir,
        &[
            "analyze",
            "--sweep",
            "runs/h0-0.002",
            "runs/h0-0.002-b",
            "--out",
            "seeds",
        ],
    );
    let table = text.split("per h0").nth(1).expect("a per-h0 table");
    assert!(table.contains("2 / 2"), "{text}");
    let mean = number_after(table, "2 / 2");
    assert!(
        (mean - 3.5 * t_sep).abs() < 0.05 * t_sep,
        "mean {mean}:\n{text}"
    );
    let row = table.split("2 / 2").nth(1).expect("the h0 = 2e-3 row");
    let sd = number_after(row, "±");
    let sd_true = t_sep / 2f64.sqrt();
    assert!((sd - sd_true).abs() < 0.1 * sd_true, "sd {sd}:\n{text}");
}

/// Asserts that a resumed run wrote the same bytes as the uninterrupted one: series.csv and
/// final.json.
fn assert_same_run(a: &Path, b: &Path) {
    let (sa, sb) = (
        std::fs::read(a.join("series.csv")).expect("series"),
        std::fs::read(b.join("series.csv")).expect("series"),
    );
    assert!(
        sa == sb,
        "{}/series.csv and {}/series.csv differ",
        a.display(),
        b.display()
    );
    let (fa, fb) = (
        std::fs::read(a.join("final.json")).expect("final"),
        std::fs::read(b.join("final.json")).expect("final"),
    );
    assert!(
        fa == fb,
        "{}/final.json and {}/final.json differ",
        a.display(),
        b.display()
    );
}

/// The `scaled` scheme's kick inertia is part of the checkpoint: a run interrupted between
/// checkpoints and resumed equals the uninterrupted one byte for byte (the kick masses are
/// computed from the last update's pair responses, which an evaluation at the saved state
/// reproduces only to round-off).
#[test]
fn a_scaled_run_resumes_to_the_same_bytes() {
    let (_, packing, _) = packing();
    let dir = workdir("resume-scaled");
    let packing = packing.to_str().expect("utf-8 path");
    let numerics = [
        "--preset",
        "custom",
        "--particle-scheme",
        "scaled",
        "--contact-scheme",
        "implicit",
        "--dt-over-tm",
        "20",
    ];
    let shear = |out: &str, extra: &[&str]| {
        let mut args = vec!["shear", "--packing", packing, "--tau", "0.5"];
        args.extend(SHORT_RUN);
        args.extend(numerics);
        args.extend(["--out", out]);
        args.extend(extra);
        ok_stdout(&dir, &args)
    };
    shear("whole/", &[]);
    // dt = 20 t_M, t_M = kappa t_St / (3 pi).
    let kappa = read_json(Path::new(packing))["scene"]["material"]["kappa"]
        .as_f64()
        .expect("kappa");
    let dt = 20.0 * kappa / (3.0 * std::f64::consts::PI);
    let text = shear("once/", &["--max-steps", &steps_to(0.74, dt)]);
    assert!(text.contains("stopped: step-limit"), "{text}");
    let cp = read_json(&dir.join("once/checkpoint.json"));
    assert_eq!(
        cp["particles"][0]["higher_derivatives"]
            .as_array()
            .map(|h| h.len()),
        Some(7),
        "the checkpoint carries the kick inertia"
    );
    ok_stdout(&dir, &["shear", "--resume", "once/"]);
    assert_same_run(&dir.join("whole"), &dir.join("once"));
}

#[test]
fn interrupted_and_resumed_runs_equal_the_uninterrupted_run() {
    let (_, packing, _) = packing();
    let dir = workdir("resume");
    let packing = packing.to_str().expect("utf-8 path");
    let shear = |out: &str, extra: &[&str]| {
        let mut args = vec!["shear", "--packing", packing, "--tau", "0.5"];
        args.extend(SHORT_RUN);
        args.extend(["--out", out]);
        args.extend(extra);
        ok_stdout(&dir, &args)
    };
    shear("whole/", &[]);
    let dt = time_step(Path::new(packing));
    let (s074, s064, s095, s001) = (
        steps_to(0.74, dt),
        steps_to(0.64, dt),
        steps_to(0.95, dt),
        steps_to(0.01, dt),
    );
    // Interrupted once, between the first and second checkpoints (t ~ 0.74 t_St).
    let text = shear("once/", &["--max-steps", &s074]);
    assert!(text.contains("stopped: step-limit"), "{text}");
    assert!(!dir.join("once/final.json").exists());
    ok_stdout(&dir, &["shear", "--resume", "once/"]);
    // Interrupted twice: at ~0.64 t_St, then ~0.95 t_St after the checkpoint at 0.5 (so past
    // the one at 1.0), then finished.
    shear("twice/", &["--max-steps", &s064]);
    ok_stdout(&dir, &["shear", "--resume", "twice/", "--max-steps", &s095]);
    assert!(!dir.join("twice/final.json").exists());
    ok_stdout(&dir, &["shear", "--resume", "twice/"]);
    let whole = dir.join("whole");
    assert_same_run(&whole, &dir.join("once"));
    assert_same_run(&whole, &dir.join("twice"));
    let (a, b) = (
        read_json(&whole.join("run.json")),
        read_json(&dir.join("twice/run.json")),
    );
    for key in ["steps", "rows", "time", "strain", "stop_reason"] {
        assert_eq!(a[key], b[key], "run.json {key}");
    }
    // A finished run has nothing to resume; a run stopped before its first checkpoint neither.
    let err = fails(&dir, &["shear", "--resume", "whole/"]);
    assert!(err.contains("nothing to resume"), "{err}");
    shear("early/", &["--max-steps", &s001]);
    let err = fails(&dir, &["shear", "--resume", "early/"]);
    assert!(err.contains("before its first checkpoint"), "{err}");

    // A run started before the separation columns existed (its checkpoint has no
    // tracked_pairs, its series 13 columns) resumes without them, to the same 13 columns as
    // the whole run has; a series whose header does not match its checkpoint is refused, and
    // nothing is cut.
    shear("old/", &["--max-steps", &s074]);
    let cp = dir.join("old/checkpoint.json");
    let mut snap = read_json(&cp);
    snap["progress"]
        .as_object_mut()
        .expect("progress")
        .remove("tracked_pairs")
        .expect("a new checkpoint tracks S0");
    let series = dir.join("old/series.csv");
    let full = std::fs::read_to_string(&series).expect("series");
    let cut = |text: &str| -> String {
        text.lines()
            .map(|l| l.split(',').take(13).collect::<Vec<_>>().join(",") + "\n")
            .collect()
    };
    // The series as an old run would have written it, up to the checkpoint.
    let bytes_at_checkpoint = snap["progress"]["series_bytes"].as_u64().expect("bytes") as usize;
    let old_series = cut(&full[..bytes_at_checkpoint]);
    snap["progress"]["series_bytes"] = old_series.len().into();
    std::fs::write(&cp, serde_json::to_string(&snap).expect("json")).expect("write");
    std::fs::write(&series, full.clone()).expect("write");
    let err = fails(&dir, &["shear", "--resume", "old/"]);
    assert!(err.contains("does not match its checkpoint"), "{err}");
    assert_eq!(std::fs::read_to_string(&series).expect("series"), full);
    std::fs::write(&series, &old_series).expect("write");
    ok_stdout(&dir, &["shear", "--resume", "old/"]);
    let resumed = std::fs::read_to_string(&series).expect("series");
    let whole_series = std::fs::read_to_string(whole.join("series.csv")).expect("series");
    assert_eq!(
        resumed,
        cut(&whole_series),
        "the old run goes on with its 13 columns"
    );
}

#[test]
fn bad_inputs_give_clear_errors() {
    let (scene, packing, _) = packing();
    let dir = workdir("errors");
    let text = std::fs::read_to_string(packing).expect("packing");

    // A truncated packing, and one edited to hold a negative radius.
    std::fs::write(dir.join("cut.json"), &text[..text.len() / 2]).expect("write");
    let err = fails(&dir, &["shear", "--packing", "cut.json", "--out", "r/"]);
    assert!(
        err.contains("cut.json") && err.contains("truncated"),
        "{err}"
    );
    assert!(!dir.join("r").exists(), "no run folder for a bad packing");
    let at = text.find("\"radius\":").expect("a radius") + "\"radius\":".len();
    let edited = format!("{}-{}", &text[..at], &text[at..]);
    std::fs::write(dir.join("edited.json"), edited).expect("write");
    let err = fails(&dir, &["shear", "--packing", "edited.json", "--out", "r/"]);
    assert!(
        err.contains("edited.json") && err.contains("radius"),
        "{err}"
    );
    let err = fails(&dir, &["shear", "--packing", "missing.json", "--out", "r/"]);
    assert!(err.contains("missing.json"), "{err}");

    // NaN and out-of-range overrides name their option.
    let err = fails(&dir, &["prepare", "--h0", "nan", "--out", "p.json"]);
    assert!(err.contains("--h0") && err.contains("NaN"), "{err}");
    let err = fails(&dir, &["prepare", "--kappa", "-1", "--out", "p.json"]);
    assert!(err.contains("--kappa"), "{err}");
    let packing = packing.to_str().expect("utf-8 path");
    let err = fails(
        &dir,
        &["shear", "--packing", packing, "--tau", "NaN", "--out", "r/"],
    );
    assert!(err.contains("--tau"), "{err}");
    let err = fails(
        &dir,
        &[
            "shear",
            "--packing",
            packing,
            "--vtk-every",
            "0",
            "--out",
            "r/",
        ],
    );
    assert!(err.contains("--vtk-every"), "{err}");
    assert!(!dir.join("p.json").exists() && !dir.join("r").exists());

    // Bad scene files name file, line, column and key.
    std::fs::write(dir.join("bad.toml"), "[material]\nh0 = -1\n").expect("write");
    let err = fails(&dir, &["scene", "--check", "bad.toml"]);
    assert!(err.contains("bad.toml:2:6: material.h0"), "{err}");
    let err = fails(&dir, &["prepare", "--scene", "bad.toml", "--out", "p.json"]);
    assert!(err.contains("bad.toml:2:6"), "{err}");
    let check = ok_stdout(&dir, &["scene", "--check", scene.to_str().expect("utf-8")]);
    assert!(check.contains("valid scene"), "{check}");

    // Missing run folders and files.
    let err = fails(&dir, &["analyze", "no-such-run/"]);
    assert!(err.contains("no-such-run"), "{err}");
    let err = fails(&dir, &["shear", "--resume", "no-such-run/"]);
    assert!(err.contains("no-such-run"), "{err}");
    std::fs::create_dir_all(dir.join("empty")).expect("mkdir");
    let err = fails(&dir, &["shear", "--resume", "empty"]);
    assert!(err.contains("run.json"), "{err}");
    let err = fails(&dir, &["analyze", "--series", "none.csv"]);
    assert!(err.contains("none.csv"), "{err}");

    // Series with a NaN row, a cut last line, or too few rows.
    std::fs::write(dir.join("nan.csv"), "t,gamma\n0,0\n0.1,NaN\n0.2,0.1\n").expect("write");
    let err = fails(&dir, &["analyze", "--series", "nan.csv"]);
    assert!(err.contains("nan.csv:3"), "{err}");
    std::fs::write(dir.join("cut.csv"), "t,gamma\n0,0\n0.1").expect("write");
    let err = fails(&dir, &["analyze", "--series", "cut.csv"]);
    assert!(err.contains("truncated"), "{err}");
    std::fs::write(dir.join("short.csv"), "t,gamma\n0,0\n1,0.1\n2,0.2\n").expect("write");
    let err = fails(&dir, &["analyze", "--series", "short.csv"]);
    assert!(err.contains("too short"), "{err}");

    // `run` refuses an output folder that holds a run, before any work.
    std::fs::create_dir_all(dir.join("out/run")).expect("mkdir");
    std::fs::write(dir.join("out/run/series.csv"), "t,gamma\n").expect("write");
    let err = fails(&dir, &["run", "--out", "out"]);
    assert!(err.contains("--force"), "{err}");
    assert!(!dir.join("out/packing.json").exists());
}

#[test]
fn default_scene_is_printed_and_parses_to_the_paper_values() {
    let dir = workdir("scene");
    let text = ok_stdout(&dir, &["scene", "--default"]);
    std::fs::write(dir.join("default.toml"), &text).expect("write");
    let parsed = softdyn_scene::Scene::from_toml_file(dir.join("default.toml")).expect("it parses");
    assert_eq!(parsed, softdyn_scene::Scene::default());
    assert!(
        text.lines().filter(|l| l.starts_with('#')).count() > 20,
        "commented"
    );
    let demo = ok_stdout(&dir, &["scene", "--demo"]);
    let parsed = softdyn_scene::Scene::from_toml_str("demo", &demo).expect("demo parses");
    assert_eq!(parsed, softdyn_scene::Scene::demo());
}

/// Kill a real `shear` process at a pseudo-random moment after its first checkpoint, resume it,
/// and compare with an uninterrupted run.
#[test]
#[ignore = "release-mode physics test: cargo test --release -- --ignored"]
fn killed_process_resumes_to_the_uninterrupted_run() {
    let (_, packing, _) = packing();
    let dir = workdir("kill");
    let packing = packing.to_str().expect("utf-8 path");
    // SHORT_RUN, 4 t_St long.
    let args = |out: &'static str| {
        let mut a = vec!["shear", "--packing", packing, "--tau", "0.6"];
        a.extend(SHORT_RUN);
        a[8] = "4";
        a.extend(["--out", out]);
        a
    };
    ok_stdout(&dir, &args("whole/"));
    // A delay of 0 to 0.5 s after the first checkpoint, varying from run to run.
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    let delay = std::time::Duration::from_millis(u64::from(nanos % 500));
    let mut child = Command::new(bin())
        .args(args("killed/"))
        .current_dir(&dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("spawn shear");
    let checkpoint = dir.join("killed/checkpoint.json");
    let waited = std::time::Instant::now();
    while !checkpoint.exists() {
        assert!(
            child.try_wait().expect("poll").is_none(),
            "the run ended before its first checkpoint"
        );
        assert!(
            waited.elapsed().as_secs() < 120,
            "no checkpoint after 120 s"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    std::thread::sleep(delay);
    child.kill().expect("kill");
    child.wait().expect("reap");
    // What decides is run.json: the kill can land after the last step, even after final.json
    // was written but before run.json took the stop reason (it is written last); a run without
    // a stop reason is resumed, which repeats the end to the same bytes.
    let record = read_json(&dir.join("killed/run.json"));
    if record["stop_reason"].is_null() {
        ok_stdout(&dir, &["shear", "--resume", "killed/"]);
    }
    assert_same_run(&dir.join("whole"), &dir.join("killed"));
}

/// `softdyn run` on the tiny scene: prepare, shear and analyze in one process.
#[test]
#[ignore = "release-mode physics test: cargo test --release -- --ignored"]
fn run_does_the_whole_experiment() {
    let (scene, _, _) = packing();
    let dir = workdir("run");
    let scene = scene.to_str().expect("utf-8 path");
    let args = [
        "run", "--scene", scene, "--n", "80", "--h0", "0.1", "--beta", "0.2", "--t-max", "3",
        "--out", "out",
    ];
    let text = ok_stdout(&dir, &args);
    for key in [
        "[1/3] prepare",
        "[2/3] shear",
        "[3/3] analyze",
        "result: ",
        "plot: ",
    ] {
        assert!(text.contains(key), "`{key}` missing in:\n{text}");
    }
    for f in [
        "out/packing.json",
        "out/run/series.csv",
        "out/run/final.json",
        "out/run/run.json",
        "out/run/analysis.json",
        "out/run/gamma.png",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    // The packing is the one `prepare` makes from the same scene and flags (the scene it
    // records differs in the protocol flags only).
    let (_, shared_packing, _) = packing();
    let (mut mine, mut shared) = (
        read_json(&dir.join("out/packing.json")),
        read_json(shared_packing),
    );
    assert_eq!(mine["scene"]["protocol"]["t_max"], 3.0);
    mine["scene"] = Value::Null;
    shared["scene"] = Value::Null;
    assert!(
        mine == shared,
        "softdyn run prepares the same packing as softdyn prepare"
    );
    let err = fails(&dir, &args);
    assert!(err.contains("--force"), "{err}");
    let mut forced = args.to_vec();
    forced.push("--force");
    ok_stdout(&dir, &forced);
    let a = read_json(&dir.join("out/run/analysis.json"));
    assert!(a["state"].is_string());
}

#[test]
fn shear_of_a_packing_says_nothing_about_a_hypothetical_compressed_box() {
    // The shared packing (N = 80, cell H ~4 d) with its scene's loose box
    // changed to a cube, whose compression to phi ~0.64 would be ~2.5 d high: the packing
    // exists, so a shear of it must not warn about a box it will never be compressed to.
    let (_, packing, _) = packing();
    let dir = workdir("no-box-warning");
    let mut v = read_json(packing);
    v["scene"]["system"]["aspect"] = serde_json::json!([1.0, 1.0, 1.0]);
    std::fs::write(dir.join("cube.json"), v.to_string()).expect("write the packing");
    let mut args = vec!["shear", "--packing", "cube.json", "--out", "r/"];
    args.extend(SHORT_RUN);
    args.extend(["--max-steps", "20"]);
    let out = softdyn(&dir, &args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "shear failed:\n{stderr}");
    for line in stderr.lines().filter(|l| l.starts_with("warning")) {
        for word in ["box", "compress", "height", "system.n", "system.aspect"] {
            assert!(!line.contains(word), "a remark on the loose box: {line}");
        }
    }
}

/// Massless particles through the whole pipeline: `prepare --ti 0
/// --particle-scheme overdamped --dt-over-tm 100` makes a packing (the scene's refusals of
/// the bad combinations come first, naming both keys) and a shear of it runs. With
/// `resume = true` (the release-mode test below) a shear interrupted and resumed also writes
/// the same bytes as the uninterrupted one (at 100 t_M the step exceeds `sample_every`, so the
/// resumed run must not write its resume state's row a second time: `ShearRun` remembers which
/// step's outputs were done).
fn massless_pipeline(resume: bool) {
    let dir = workdir(if resume {
        "massless-resume"
    } else {
        "massless"
    });
    fn prep<'a>(extra: &[&'a str]) -> Vec<&'a str> {
        let mut args = vec![
            "prepare", "--n", "80", "--h0", "0.1", "--preset", "fast", "--out", "od.json",
        ];
        args.extend(extra);
        args
    }
    // Refused before any simulation, naming the keys.
    let err = fails(&dir, &prep(&["--ti", "0"]));
    assert!(
        err.contains("material.ti") && err.contains("overdamped"),
        "{err}"
    );
    let err = fails(&dir, &prep(&["--particle-scheme", "overdamped"]));
    assert!(
        err.contains("numerics.particle_scheme") && err.contains("material.ti = 0"),
        "{err}"
    );
    assert!(!dir.join("od.json").exists());
    ok_stdout(
        &dir,
        &prep(&[
            "--ti",
            "0",
            "--particle-scheme",
            "overdamped",
            "--dt-over-tm",
            "100",
        ]),
    );
    let shear = |out: &str, extra: &[&str]| {
        let mut args = vec!["shear", "--packing", "od.json", "--tau", "0.5"];
        args.extend(SHORT_RUN);
        args.extend(["--out", out]);
        args.extend(extra);
        ok_stdout(&dir, &args)
    };
    shear("whole/", &[]);
    if resume {
        let dt = time_step(&dir.join("od.json"));
        let text = shear("once/", &["--max-steps", &steps_to(0.74, dt)]);
        assert!(text.contains("stopped: step-limit"), "{text}");
        ok_stdout(&dir, &["shear", "--resume", "once/"]);
        assert_same_run(&dir.join("whole"), &dir.join("once"));
        // The force-balance counts of the two sessions add up to the uninterrupted run's.
        assert_eq!(balance(&dir.join("once")), balance(&dir.join("whole")));
    }
    // run.json says what the balance took: one record per step taken, at least one Newton
    // iteration per step (the ramp changes the stress every step) and one more pair
    // evaluation than Newton iterations per step.
    let b = balance(&dir.join("whole"));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("whole/run.json")).unwrap())
            .unwrap();
    assert_eq!(b[0], record["steps"].as_u64().unwrap(), "{b:?}");
    assert!(b[1] >= b[0] && b[2] >= b[1] + b[0] && b[3] >= b[1], "{b:?}");
    // The massless packing sheared: the strain grew under the applied stress.
    let (_, rows) = series_columns(&dir.join("whole/series.csv"));
    let last = rows.last().expect("rows");
    assert!(last[1] > 1e-3, "gamma {}", last[1]);
}

/// `[steps, newton_iterations, pair_evaluations, cg_iterations]` of a run's `run.json`
/// `balance` record.
fn balance(run: &Path) -> [u64; 4] {
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    let b = &record["balance"];
    [
        "steps",
        "newton_iterations",
        "pair_evaluations",
        "cg_iterations",
    ]
    .map(|k| {
        b[k].as_u64()
            .unwrap_or_else(|| panic!("run.json balance.{k}: {b}"))
    })
}

#[test]
fn massless_particles_prepare_and_shear() {
    massless_pipeline(false);
}

#[test]
#[ignore = "release-mode physics test: cargo test --release -- --ignored"]
fn massless_particles_resume_byte_identical() {
    massless_pipeline(true);
}

/// The adaptive step through the CLI (`--preset adaptive` on a massless packing): the series
/// carries the step taken (`dt`, growing past the first step once the ramp is over, within the
/// bounds), `run.json` the controller's counts (every step accepted once, every attempt a force
/// balance), no two rows fall in one interval of `sample_every`, and a run stopped and resumed writes the
/// same bytes as the uninterrupted one (the checkpoint holds the controller's state). The
/// adaptive step is refused with the inertial schemes and with the oscillation, naming the key.
#[test]
fn adaptive_step_records_its_steps_and_resumes_byte_identical() {
    let dir = workdir("adaptive");
    ok_stdout(
        &dir,
        &[
            "prepare",
            "--n",
            "80",
            "--h0",
            "0.1",
            "--ti",
            "0",
            "--preset",
            "overdamped",
            "--out",
            "od.json",
        ],
    );
    let shear = |out: &str, extra: &[&str]| {
        let mut args = vec![
            "shear",
            "--packing",
            "od.json",
            "--tau",
            "0.5",
            "--beta",
            "0.2",
            "--t-max",
            "3",
            "--preset",
            "adaptive",
            "--sample-every",
            "0.01",
            "--checkpoint-every",
            "0.5",
            "--out",
            out,
        ];
        args.extend(extra);
        ok_stdout(&dir, &args)
    };
    shear("whole/", &[]);
    let record = read_json(&dir.join("whole/run.json"));
    let control = &record["step_control"];
    let accepted = control["accepted"].as_u64().expect("accepted");
    let rejected = control["rejected"].as_u64().expect("rejected");
    assert_eq!(accepted, record["steps"].as_u64().unwrap(), "{control}");
    assert_eq!(
        accepted + rejected,
        balance(&dir.join("whole"))[0],
        "every attempt is one force balance: {control}"
    );
    let (header, rows) = series_columns(&dir.join("whole/series.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    let (t, dt) = (col("t"), col("dt"));
    let tm = 1e-3 / (3.0 * std::f64::consts::PI);
    let steps: Vec<f64> = rows[1..].iter().map(|r| r[dt]).collect();
    let largest = steps.iter().copied().fold(0.0, f64::max);
    assert!(largest > 150.0 * tm, "largest step {largest}");
    assert!(
        steps
            .iter()
            .all(|&s| s >= tm && s <= 1e4 * tm * (1.0 + 1e-12))
    );
    // One row at most per interval [k, k + 1) sample_every.
    for w in rows.windows(2) {
        let k = |r: &Vec<f64>| (r[t] / 0.01).floor();
        assert!(k(&w[1]) > k(&w[0]), "rows at {} and {}", w[0][t], w[1][t]);
    }
    // Stopped after a few steps (between checkpoints) and resumed: the same bytes.
    let text = shear("once/", &["--max-steps", &(accepted / 2).to_string()]);
    assert!(text.contains("stopped: step-limit"), "{text}");
    ok_stdout(&dir, &["shear", "--resume", "once/"]);
    assert_same_run(&dir.join("whole"), &dir.join("once"));
    assert_eq!(
        read_json(&dir.join("once/run.json"))["step_control"],
        *control
    );
    // What it cannot do, refused before any work.
    let err = fails(
        &dir,
        &[
            "shear",
            "--packing",
            "od.json",
            "--tau",
            "0.5",
            "--t-max",
            "1",
            "--preset",
            "fast",
            "--tolerance",
            "1e-4",
            "--out",
            "no/",
        ],
    );
    assert!(err.contains("numerics.tolerance"), "{err}");
    let err = fails(
        &dir,
        &[
            "shear",
            "--packing",
            "od.json",
            "--amplitude",
            "0.01",
            "--omega",
            "1",
            "--t-max",
            "1",
            "--preset",
            "adaptive",
            "--out",
            "no/",
        ],
    );
    assert!(
        err.contains("numerics.tolerance") && err.contains("oscillat"),
        "{err}"
    );
    assert!(!dir.join("no").exists());
    // An inertial packing: refused with the remedy, sheared massless with it.
    let (_, inertial, _) = packing();
    let inertial = inertial.to_str().unwrap();
    fn run<'a>(inertial: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
        let mut args = vec![
            "shear",
            "--packing",
            inertial,
            "--tau",
            "0.5",
            "--beta",
            "0.2",
            "--t-max",
            "0.5",
            "--preset",
            "adaptive",
        ];
        args.extend(extra);
        args
    }
    let err = fails(&dir, &run(inertial, &["--out", "no/"]));
    assert!(
        err.contains("material.ti") && err.contains("--massless"),
        "{err}"
    );
    ok_stdout(&dir, &run(inertial, &["--massless", "--out", "massless/"]));
    let record = read_json(&dir.join("massless/run.json"));
    assert_eq!(record["scene"]["material"]["ti"].as_f64(), Some(0.0));
    assert!(record["step_control"]["accepted"].as_u64().unwrap() > 0);
}

/// The second-order massless step (`--order 2`, the normal mode alone): its checkpoint carries
/// the secants (`multistep`, `pairs[k].gap_secant`), a run stopped halfway and resumed gives
/// the bytes of the uninterrupted one, it takes fewer steps than the first order at the same
/// tolerance; an order it does not have, or the tangential modes, are refused naming the key.
#[test]
fn second_order_step_resumes_byte_identical_and_refuses_what_it_cannot_do() {
    let dir = workdir("order2");
    ok_stdout(
        &dir,
        &[
            "prepare",
            "--n",
            "80",
            "--h0",
            "0.1",
            "--ti",
            "0",
            "--sliding",
            "false",
            "--rotation",
            "false",
            "--preset",
            "overdamped",
            "--out",
            "normal.json",
        ],
    );
    fn shear<'a>(packing: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
        let mut args = vec![
            "shear",
            "--packing",
            packing,
            "--tau",
            "0.5",
            "--beta",
            "0.2",
            "--t-max",
            "3",
            "--preset",
            "adaptive",
            "--sample-every",
            "0.01",
            "--checkpoint-every",
            "0.5",
            "--out",
            out,
        ];
        args.extend(extra);
        args
    }
    ok_stdout(&dir, &shear("normal.json", "first/", &[]));
    ok_stdout(&dir, &shear("normal.json", "whole/", &["--order", "2"]));
    let steps = |run: &str| read_json(&dir.join(run).join("run.json"))["steps"].as_u64();
    let (first, second) = (steps("first").unwrap(), steps("whole").unwrap());
    assert!(second < first, "{second} steps against {first}");
    let text = ok_stdout(
        &dir,
        &shear(
            "normal.json",
            "once/",
            &["--order", "2", "--max-steps", &(second / 2).to_string()],
        ),
    );
    assert!(text.contains("stopped: step-limit"), "{text}");
    let checkpoint = read_json(&dir.join("once/checkpoint.json"));
    assert_eq!(
        checkpoint["multistep"]["secant"].as_array().map(Vec::len),
        Some(80),
        "the checkpoint carries the secants"
    );
    assert!(
        checkpoint["pairs"]
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p["gap_secant"].is_f64())
    );
    ok_stdout(&dir, &["shear", "--resume", "once/"]);
    assert_same_run(&dir.join("whole"), &dir.join("once"));
    // What it cannot do, refused before any work.
    let err = fails(&dir, &shear("normal.json", "no/", &["--order", "3"]));
    assert!(
        err.contains("numerics.order") && err.contains("1 ("),
        "{err}"
    );
    ok_stdout(
        &dir,
        &[
            "prepare",
            "--n",
            "80",
            "--h0",
            "0.1",
            "--ti",
            "0",
            "--preset",
            "overdamped",
            "--out",
            "all.json",
        ],
    );
    let err = fails(&dir, &shear("all.json", "no/", &["--order", "2"]));
    assert!(
        err.contains("numerics.order") && err.contains("normal mode alone"),
        "{err}"
    );
    assert!(!dir.join("no").exists());
}
