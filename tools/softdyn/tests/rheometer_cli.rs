//! The rheometer protocols through the `softdyn` binary: an imposed shear rate (at constant
//! normal stress and at constant volume), a stress ramp and a strain-controlled oscillation on
//! the tiny shared packing; what each imposes is held in its series, each resumes to the same
//! bytes, `analyze` gives each its reading, and bad protocol input is refused before any work.

mod common;

use common::{
    fails, fails_with, ok_stdout, packing, read_json, series_columns, steps_to, time_step, workdir,
};
use std::path::Path;

/// The `fast` numerics, short runs with a row every 0.01 t_St and a checkpoint every 0.5.
const RUN: [&str; 6] = [
    "--preset",
    "fast",
    "--sample-every",
    "0.01",
    "--checkpoint-every",
    "0.5",
];

fn shear(dir: &Path, out: &str, protocol: &[&str]) -> String {
    let (_, packing, _) = packing();
    let packing = packing.to_str().expect("utf-8 path");
    let mut args = vec!["shear", "--packing", packing];
    args.extend(RUN);
    args.extend(protocol);
    if !protocol.contains(&"--t-max") {
        args.extend(["--t-max", "3"]);
    }
    args.extend(["--out", out]);
    ok_stdout(dir, &args)
}

fn col(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let k = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[k]).collect()
}

/// A run killed between checkpoints and resumed writes the same series.csv and final.json as
/// the uninterrupted run.
fn assert_resumes_to_the_same_bytes(dir: &Path, name: &str, protocol: &[&str]) {
    let whole = format!("{name}-whole/");
    let once = format!("{name}-once/");
    shear(dir, &whole, protocol);
    let (_, packing, _) = packing();
    let dt = time_step(packing);
    let mut killed: Vec<&str> = protocol.to_vec();
    let steps = steps_to(1.2, dt);
    killed.extend(["--max-steps", &steps]);
    let text = shear(dir, &once, &killed);
    assert!(text.contains("stopped: step-limit"), "{text}");
    ok_stdout(dir, &["shear", "--resume", &once]);
    for file in ["series.csv", "final.json"] {
        let a = std::fs::read(dir.join(&whole).join(file)).expect("whole");
        let b = std::fs::read(dir.join(&once).join(file)).expect("resumed");
        assert!(a == b, "{name}: {file} of the resumed run differs");
    }
}

/// An imposed rate is held: every row's gamma_dot is the rate, gamma = rate t, the series has
/// mu, phi, n1 and n2, `p_yy` stays near P = 1 (the servo), and the run resumes to the same
/// bytes; `analyze` writes the steady state's keys.
#[test]
fn an_imposed_rate_is_held_resumes_bit_for_bit_and_gives_a_steady_state() {
    let dir = workdir("rate");
    let rate = 0.4;
    shear(
        &dir,
        "rate/",
        &["--shear-rate", "0.4", "--stop-strain", "5"],
    );
    let (header, rows) = series_columns(&dir.join("rate/series.csv"));
    for name in ["mu", "phi", "n1", "n2", "p_yy", "coordination"] {
        assert!(header.iter().any(|h| h == name), "{name} in {header:?}");
    }
    assert!(!header.iter().any(|h| h == "tau_applied"), "{header:?}");
    let (t, gamma, gamma_dot) = (
        col(&header, &rows, "t"),
        col(&header, &rows, "gamma"),
        col(&header, &rows, "gamma_dot"),
    );
    for k in 0..t.len() {
        assert_eq!(gamma_dot[k], rate, "row {k}");
        assert!(
            (gamma[k] - rate * t[k]).abs() < 1e-9,
            "row {k}: {} vs {}",
            gamma[k],
            rate * t[k]
        );
    }
    let p_yy = col(&header, &rows, "p_yy");
    let late = &p_yy[p_yy.len() / 2..];
    let mean = late.iter().sum::<f64>() / late.len() as f64;
    assert!((mean - 1.0).abs() < 0.1, "p_yy {mean}");
    let run = read_json(&dir.join("rate/run.json"));
    assert_eq!(run["protocol"]["kind"], "rate");
    assert_eq!(run["protocol"]["shear_rate"], rate);
    let text = ok_stdout(&dir, &["analyze", "rate/", "--transient-strain", "0.2"]);
    assert!(text.contains("steady shear: J ="), "{text}");
    let a = read_json(&dir.join("rate/analysis.json"));
    for key in [
        "viscous_number",
        "mu",
        "mu_err",
        "phi",
        "phi_err",
        "n1",
        "n2",
        "coordination",
    ] {
        assert!(a["steady"][key].is_number(), "steady.{key}: {a}");
    }
    let j = a["steady"]["viscous_number"].as_f64().unwrap();
    assert!(
        (j * 3.0 * std::f64::consts::PI / rate - 1.0).abs() < 0.1,
        "J {j}"
    );
    assert_resumes_to_the_same_bytes(&dir, "rate-resume", &["--shear-rate", "0.4"]);
}

/// At constant volume the height does not move and the normal stress is measured.
#[test]
fn at_constant_volume_the_height_is_held() {
    let dir = workdir("rate-volume");
    shear(
        &dir,
        "v/",
        &["--shear-rate", "0.4", "--constant-volume", "--t-max", "1"],
    );
    let (header, rows) = series_columns(&dir.join("v/series.csv"));
    let h = col(&header, &rows, "height");
    assert!(h.iter().all(|x| *x == h[0]), "height moved: {:?}", &h[..5]);
    let run = read_json(&dir.join("v/run.json"));
    assert_eq!(run["protocol"]["constant_volume"], true);
}

/// The oscillation's strain follows gamma0 sin(omega t) to second order in omega dt, the
/// series carries it as gamma_applied, the run resumes to the same bytes, and `analyze`
/// writes the moduli.
#[test]
fn an_oscillation_follows_its_strain_resumes_and_gives_moduli() {
    let dir = workdir("oscillatory");
    let (g0, omega) = (0.02, 6.0);
    let protocol = ["--amplitude", "0.02", "--omega", "6"];
    shear(&dir, "osc/", &protocol);
    let (header, rows) = series_columns(&dir.join("osc/series.csv"));
    let (t, gamma, applied) = (
        col(&header, &rows, "t"),
        col(&header, &rows, "gamma"),
        col(&header, &rows, "gamma_applied"),
    );
    for k in 0..t.len() {
        let want = g0 * (omega * t[k]).sin();
        assert!((applied[k] - want).abs() < 1e-12, "row {k}");
        assert!(
            (gamma[k] - want).abs() < 1e-3 * g0,
            "row {k}: gamma {} against {want}",
            gamma[k]
        );
    }
    let text = ok_stdout(&dir, &["analyze", "osc/"]);
    assert!(text.contains("G' ="), "{text}");
    let a = read_json(&dir.join("osc/analysis.json"));
    for key in ["g_storage", "g_loss", "phase", "third_harmonic"] {
        assert!(a["oscillatory"][key].is_number(), "oscillatory.{key}: {a}");
    }
    assert_resumes_to_the_same_bytes(&dir, "osc-resume", &protocol);
}

/// The stress ramp's applied stress follows the logarithmic ramp up and down, the run ends at
/// twice the ramp time, resumes to the same bytes, and `analyze` writes its flow curve.
#[test]
fn a_stress_ramp_follows_its_law_ends_with_it_and_gives_a_flow_curve() {
    let dir = workdir("ramp");
    let protocol = [
        "--tau-min",
        "0.05",
        "--tau-max",
        "0.8",
        "--ramp-time",
        "1.5",
    ];
    shear(&dir, "ramp/", &protocol);
    let (header, rows) = series_columns(&dir.join("ramp/series.csv"));
    let (t, tau) = (col(&header, &rows, "t"), col(&header, &rows, "tau_applied"));
    for k in 0..t.len() {
        let s = (t[k] / 1.5).clamp(0.0, 2.0);
        let up = if s <= 1.0 { s } else { 2.0 - s };
        let want = 0.05 * (0.8f64 / 0.05).powf(up);
        assert!((tau[k] - want).abs() < 1e-12 * want.max(1.0), "row {k}");
    }
    let end = *t.last().unwrap();
    assert!((2.9..3.1).contains(&end), "ended at {end}");
    let run = read_json(&dir.join("ramp/run.json"));
    assert_eq!(run["protocol"]["kind"], "stress-ramp");
    ok_stdout(&dir, &["analyze", "ramp/"]);
    let a = read_json(&dir.join("ramp/analysis.json"));
    assert!(
        a["flow_curve"]["up"]
            .as_array()
            .is_some_and(|v| !v.is_empty()),
        "{a}"
    );
    assert_resumes_to_the_same_bytes(&dir, "ramp-resume", &protocol);
}

/// Bad protocol input is refused before any work, naming the option or key and a remedy: a zero
/// or negative rate, a zero amplitude, an omega the step cannot resolve (with the largest it
/// can), a creep option in a rate run, a creep key in a rate scene file.
#[test]
fn bad_protocol_input_is_refused_before_any_work() {
    let dir = workdir("bad");
    let (scene, packing, _) = packing();
    let packing = packing.to_str().unwrap();
    let refused = |extra: &[&str], needles: &[&str]| {
        let mut args = vec!["shear", "--packing", packing, "--out", "never/"];
        args.extend(extra);
        let err = fails(&dir, &args);
        for n in needles {
            assert!(err.contains(n), "{extra:?}: {n} not in {err}");
        }
        assert!(!dir.join("never").exists(), "{extra:?} left a folder");
    };
    refused(&["--shear-rate", "0"], &["protocol.shear_rate", "positive"]);
    refused(&["--shear-rate", "-1"], &["protocol.shear_rate"]);
    refused(
        &["--amplitude", "0", "--omega", "1"],
        &["protocol.amplitude"],
    );
    refused(&["--amplitude", "0.01"], &["protocol.omega", "required"]);
    refused(
        &["--amplitude", "0.01", "--omega", "1e6"],
        &["protocol.omega", "the largest omega it resolves"],
    );
    refused(
        &["--shear-rate", "0.1", "--tau", "0.5"],
        &["--tau", "creep protocol", "--shear-rate"],
    );
    refused(
        &["--tau-min", "0.5", "--tau-max", "0.1", "--ramp-time", "1"],
        &["protocol.tau_max", "must exceed"],
    );
    let err = fails_with(
        &dir,
        &[
            "shear",
            "--packing",
            packing,
            "--protocol",
            "swirl",
            "--out",
            "never/",
        ],
        2,
    );
    assert!(
        err.contains("unknown protocol") && err.contains("oscillatory"),
        "{err}"
    );
    // A scene file: a creep key with protocol.kind = "rate".
    let text = std::fs::read_to_string(scene).unwrap().replacen(
        "[protocol]\n",
        "[protocol]\nkind = \"rate\"\nshear_rate = 0.1\n",
        1,
    );
    assert!(text.contains("tau ="), "the demo scene names protocol.tau");
    std::fs::write(dir.join("bad.toml"), text).unwrap();
    let err = fails(&dir, &["scene", "--check", "bad.toml"]);
    assert!(
        err.contains("protocol.tau") && err.contains("creep protocol") && err.contains("bad.toml"),
        "{err}"
    );
}

/// The steady state is the material's, not the packing's: two packings of the tiny scene
/// (seeds 1 and 2) sheared at the same rate reach the same `mu` and `phi` within three
/// combined standard errors, although their series differ.
#[test]
fn two_packings_reach_the_same_steady_state() {
    let dir = workdir("two-packings");
    let (scene, first, _) = packing();
    let second = dir.join("seed-2.json");
    ok_stdout(
        &dir,
        &[
            "prepare",
            "--scene",
            scene.to_str().unwrap(),
            "--n",
            "80",
            "--h0",
            "0.1",
            "--seed",
            "2",
            "--out",
            second.to_str().unwrap(),
        ],
    );
    let mut steady = Vec::new();
    for (name, packing) in [("one", first.clone()), ("two", second)] {
        let mut args = vec!["shear", "--packing", packing.to_str().unwrap()];
        args.extend(RUN);
        args.extend([
            "--shear-rate",
            "0.4",
            "--t-max",
            "16",
            "--stop-strain",
            "6",
            "--out",
            name,
        ]);
        ok_stdout(&dir, &args);
        ok_stdout(&dir, &["analyze", name, "--transient-strain", "2"]);
        steady.push(read_json(&dir.join(name).join("analysis.json"))["steady"].clone());
    }
    let (a, b) = (&steady[0], &steady[1]);
    let get = |s: &serde_json::Value, k: &str| s[k].as_f64().unwrap_or(f64::NAN);
    for (key, err) in [("mu", "mu_err"), ("phi", "phi_err")] {
        let (x, y) = (get(a, key), get(b, key));
        let e = get(a, err).hypot(get(b, err));
        assert!(
            e.is_finite() && e > 0.0 && e < 0.3 * x.abs(),
            "{key}: {a} {b}"
        );
        assert!(
            (x - y).abs() <= 3.0 * e,
            "{key}: {x} and {y}, combined error {e}"
        );
    }
    assert_ne!(get(a, "mu"), get(b, "mu"), "two packings, two series");
}

/// The repository's light results of a sweep (run.json and analysis.json of each run).
fn stored_runs(sweep: &str) -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/results")
        .join(sweep);
    let mut runs: Vec<String> = std::fs::read_dir(root.join("runs"))
        .expect("stored runs")
        .map(|e| e.expect("entry").path().display().to_string())
        .collect();
    runs.sort();
    runs
}

/// `analyze --sweep` of the stored low-J flow curve (15 imposed-rate runs, light results)
/// writes one row a run with the J of its imposed rate, fits each h0 to the numbers of an
/// independent implementation of the fit (the workflow's earlier Python script, over the five
/// points of each h0: mu_c = 0.1011 +- 0.0033, phi_c = 0.6601 +- 0.0016 at h0 = 2e-3), draws
/// the figure, fits only the J asked for with --fit-j-max; an oscillation among the rate runs
/// is skipped, naming its folder; the stored oscillations give the moduli table and figure.
#[test]
fn a_sweep_of_rate_runs_gives_the_flow_curve_its_fits_and_figures() {
    let dir = workdir("rheometer-sweep");
    let mut runs = stored_runs("flow-curve-low-J");
    assert_eq!(runs.len(), 15);
    let oscillations = stored_runs("oscillation-partial");
    runs.push(oscillations[0].clone());
    let mut args = vec![
        "analyze",
        "--sweep",
        "--out",
        "flow",
        "--plot",
        "--include-drifting",
    ];
    args.extend(runs.iter().map(String::as_str));
    let (stdout, stderr) = common::ok(&dir, &args);
    assert!(
        stderr.contains(&format!("skipping {}", oscillations[0])) && stderr.contains("oscillatory"),
        "{stderr}"
    );
    assert!(stdout.contains("1 run folder(s) skipped"), "{stdout}");
    let (header, rows) = {
        let text = std::fs::read_to_string(dir.join("flow/flow_curve.csv")).unwrap();
        let mut lines = text
            .lines()
            .map(str::to_owned)
            .collect::<Vec<_>>()
            .into_iter();
        let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        (header, lines.collect::<Vec<_>>())
    };
    assert_eq!(rows.len(), 15);
    let at = |row: &str, name: &str| -> String {
        let k = header.iter().position(|h| h == name).unwrap();
        row.split(',').nth(k).unwrap().to_owned()
    };
    for row in &rows {
        let (j, rate): (f64, f64) = (
            at(row, "J").parse().unwrap(),
            at(row, "shear_rate").parse().unwrap(),
        );
        let p: f64 = at(row, "p_yy").parse().unwrap();
        assert!(
            (j - rate / (3.0 * std::f64::consts::PI * p)).abs() < 1e-9 * j,
            "{row}"
        );
        assert_eq!(at(row, "modes"), "normal");
    }
    let fits = read_json(&dir.join("flow/fits.json"));
    let fits = fits["fits"].as_array().unwrap();
    assert_eq!(fits.len(), 3);
    let hertz = fits.iter().find(|f| f["h0"] == 0.002).unwrap();
    assert_eq!(hertz["runs"], 5);
    let (mu_c, err) = (
        hertz["mu"]["mu_c"].as_f64().unwrap(),
        hertz["mu"]["mu_c_err"].as_f64().unwrap(),
    );
    assert!(
        (mu_c - 0.1011).abs() < 1e-3 && (err - 0.0033).abs() < 2e-4,
        "{hertz}"
    );
    let phi_c = hertz["phi"]["phi_c"].as_f64().unwrap();
    assert!((phi_c - 0.6601).abs() < 1e-3, "{hertz}");
    let png = std::fs::read(dir.join("flow/mu_phi_vs_J.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    // Without --include-drifting only the steady windows are fitted.
    let mut args = vec!["analyze", "--sweep", "--out", "steady"];
    args.extend(runs[..15].iter().map(String::as_str));
    ok_stdout(&dir, &args);
    let steady = read_json(&dir.join("steady/fits.json"));
    let drifting = rows.iter().filter(|r| at(r, "steady") == "false").count();
    let fitted: u64 = steady["fits"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["runs"].as_u64().unwrap())
        .sum();
    assert!(
        drifting > 0 && fitted as usize == 15 - drifting,
        "{drifting} {fitted}"
    );

    // --fit-j-max keeps the runs up to that J (within the 1 % of a measured p_yy).
    let mut args = vec![
        "analyze",
        "--sweep",
        "--out",
        "low",
        "--include-drifting",
        "--fit-j-max",
        "3e-4",
    ];
    args.extend(runs[..15].iter().map(String::as_str));
    ok_stdout(&dir, &args);
    let low = read_json(&dir.join("low/fits.json"));
    for f in low["fits"].as_array().unwrap() {
        assert_eq!(
            (f["runs"].as_u64(), f["left_out"].as_u64()),
            (Some(4), Some(1)),
            "{f}"
        );
    }
    let e = fails(
        &dir,
        &[
            "analyze",
            "--sweep",
            "--out",
            "x",
            "--fit-j-max",
            "0",
            &runs[0],
        ],
    );
    assert!(e.contains("--fit-j-max must be a positive"), "{e}");

    let mut args = vec!["analyze", "--sweep", "--out", "moduli", "--plot"];
    args.extend(oscillations.iter().map(String::as_str));
    ok_stdout(&dir, &args);
    let table = std::fs::read_to_string(dir.join("moduli/moduli.csv")).unwrap();
    assert_eq!(table.lines().count(), 1 + oscillations.len());
    assert!(
        std::fs::read(dir.join("moduli/moduli_vs_omega.png"))
            .unwrap()
            .starts_with(b"\x89PNG")
    );
}
