//! The rheometer protocols through the `softdyn` binary: an imposed shear rate (at constant
//! normal stress and at constant volume), a stress ramp and a strain-controlled oscillation on
//! the tiny shared packing; what each imposes is held in its series, each resumes to the same
//! bytes, `analyze` gives each its reading, and bad protocol input is refused before any work.

mod common;

use common::{fails, fails_with, ok_stdout, packing, read_json, steps_to, time_step, workdir};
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

/// The columns of a series by name.
fn columns(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("series");
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
        .collect();
    (header, rows)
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
    let (header, rows) = columns(&dir.join("rate/series.csv"));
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
    let (header, rows) = columns(&dir.join("v/series.csv"));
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
    let (header, rows) = columns(&dir.join("osc/series.csv"));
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
    let (header, rows) = columns(&dir.join("ramp/series.csv"));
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
