//! Helpers shared by the CLI integration tests: the binary under test, a fresh folder per test,
//! runs that must succeed or fail cleanly, JSON files, and the tiny shared packing.
//!
//! `SOFTDYN_BIN=path` runs the tests against another build of the binary (for instance an
//! older one, to see which of them it fails).

// Every test file compiles this module into its own binary and uses only some of the helpers.
#![allow(dead_code)]

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// Shear flags of the short runs: the ramp over beta = 0.2 t_St, 1.5 t_St in all (a few hundred
/// steps with the `fast` preset), a row every 0.01 t_St, a checkpoint every 0.5 t_St.
pub const SHORT_RUN: [&str; 8] = [
    "--beta",
    "0.2",
    "--t-max",
    "1.5",
    "--sample-every",
    "0.01",
    "--checkpoint-every",
    "0.5",
];

/// The binary under test: `SOFTDYN_BIN` when set, else the one cargo built for these tests.
pub fn bin() -> PathBuf {
    std::env::var_os("SOFTDYN_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_softdyn")))
}

/// A fresh, empty folder for one test, under a folder of the test file's own
/// (`softdyn-cli-pipeline/` for `pipeline.rs`, `softdyn-cli-cell-shape/` for
/// `cell_shape_cli.rs`), so that files may use the same test names.
pub fn workdir(name: &str) -> PathBuf {
    let file = env!("CARGO_CRATE_NAME")
        .trim_end_matches("_cli")
        .replace('_', "-");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("softdyn-cli-{file}"))
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the test folder");
    dir
}

/// Runs `softdyn ARGS` in `dir`.
pub fn softdyn(dir: &Path, args: &[&str]) -> Output {
    Command::new(bin())
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run the softdyn binary")
}

/// Runs `softdyn ARGS` in the test's own working folder with `RUST_BACKTRACE=1`, so that a
/// panic would print a backtrace (which [`assert_clean_failure`] refuses).
pub fn softdyn_with_backtrace(args: &[&str]) -> Output {
    Command::new(bin())
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the softdyn binary runs")
}

/// Bytes of a stdout or stderr that must be UTF-8, as a string.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).unwrap()
}

/// Stdout and stderr of a successful run (the test fails with both otherwise).
pub fn ok(dir: &Path, args: &[&str]) -> (String, String) {
    let out = softdyn(dir, args);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "softdyn {args:?} failed ({})\nstdout:\n{stdout}\nstderr:\n{stderr}",
        out.status
    );
    (stdout, stderr)
}

/// Stdout of a successful run (the test fails with stdout and stderr otherwise).
pub fn ok_stdout(dir: &Path, args: &[&str]) -> String {
    ok(dir, args).0
}

/// Stderr of a refused run: exit status `code`, stderr starting with `error: ` (no warning
/// before it), no panic, nothing on stdout.
pub fn fails_with(dir: &Path, args: &[&str], code: i32) -> String {
    let out = softdyn(dir, args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(
        out.status.code(),
        Some(code),
        "softdyn {args:?} should fail with status {code}\nstderr:\n{stderr}"
    );
    assert!(
        stderr.starts_with("error: "),
        "softdyn {args:?}: stderr should start with `error: `:\n{stderr}"
    );
    assert!(
        !stderr.contains("panicked"),
        "softdyn {args:?} panicked:\n{stderr}"
    );
    assert!(out.stdout.is_empty(), "softdyn {args:?} printed on stdout");
    stderr
}

/// Stderr of a failed run, which must be a clear error: [`fails_with`] status 1.
pub fn fails(dir: &Path, args: &[&str]) -> String {
    fails_with(dir, args, 1)
}

/// Stderr of a failed run, which must be a clear error: exit status 1, an `error: ` line
/// (after any warnings), no panic; stdout is not checked.
pub fn fails_after_warnings(dir: &Path, args: &[&str]) -> String {
    let out = softdyn(dir, args);
    checked_failure_after_warnings(args, &out)
}

/// [`fails_after_warnings`] for the output `out` of a run of `softdyn ARGS` made elsewhere.
pub fn checked_failure_after_warnings(args: &[&str], out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(
        out.status.code(),
        Some(1),
        "softdyn {args:?} should fail with status 1\nstdout:\n{}\nstderr:\n{stderr}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(
        stderr.lines().any(|l| l.starts_with("error: ")),
        "softdyn {args:?}: no `error: ` line:\n{stderr}"
    );
    assert!(
        !stderr.contains("panicked"),
        "softdyn {args:?} panicked:\n{stderr}"
    );
    stderr
}

/// The one JSON object a successful `softdyn ARGS` prints on stdout
/// ([`softdyn_with_backtrace`]).
pub fn json(args: &[&str]) -> Value {
    let out = softdyn_with_backtrace(args);
    assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
    serde_json::from_str(&text(&out.stdout)).expect("stdout is one JSON object")
}

/// A failure of `softdyn ARGS` ([`softdyn_with_backtrace`]): non-zero exit, stderr starting
/// with an `error:` line that names `needle`, no panic or backtrace; stdout is not checked.
pub fn assert_clean_failure(args: &[&str], needle: &str) {
    clean_failure(args, needle);
}

/// [`assert_clean_failure`], and nothing on stdout (no partial output on failure).
pub fn assert_clean_failure_no_stdout(args: &[&str], needle: &str) {
    let out = clean_failure(args, needle);
    assert!(text(&out.stdout).is_empty(), "no partial output on failure");
}

/// The checks of [`assert_clean_failure`]; returns the run's output.
fn clean_failure(args: &[&str], needle: &str) -> Output {
    let out = softdyn_with_backtrace(args);
    let err = text(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(err.starts_with("error:"), "{args:?}: stderr {err:?}");
    assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
    for bad in ["panicked", "backtrace", "RUST_BACKTRACE"] {
        assert!(!err.contains(bad), "{args:?}: {err:?}");
    }
    out
}

/// The JSON document in the file at `path`.
pub fn read_json(path: &Path) -> Value {
    let text =
        std::fs::read_to_string(path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("parse {}: {e}", path.display()))
}

/// Time step of a state file's scene, `dt = dt_over_tm kappa / (3 pi)`, in t_St.
pub fn time_step(state: &Path) -> f64 {
    let v = read_json(state);
    let dt_over_tm = v["scene"]["numerics"]["dt_over_tm"]
        .as_f64()
        .expect("dt_over_tm");
    let kappa = v["scene"]["material"]["kappa"].as_f64().expect("kappa");
    dt_over_tm * kappa / (3.0 * std::f64::consts::PI)
}

/// `--max-steps` value that stops a run of time step `dt` at about `t` t_St.
pub fn steps_to(t: f64, dt: f64) -> String {
    ((t / dt).round() as u64).to_string()
}

/// The tiny scene and its packing, made once per test file through `scene --demo` and
/// `prepare` in `workdir("shared")`: the demo scene (its loose box twice as high as wide, so
/// the compressed box stays thicker than two interaction ranges) as `tiny.toml`, prepared with
/// `--n 80 --h0 0.1` (large steric gaps relax fast). Returns the scene file, the packing file
/// and the summary `prepare` printed.
pub fn packing() -> &'static (PathBuf, PathBuf, String) {
    static PACKING: OnceLock<(PathBuf, PathBuf, String)> = OnceLock::new();
    PACKING.get_or_init(|| {
        let dir = workdir("shared");
        let scene = ok_stdout(&dir, &["scene", "--demo"]);
        std::fs::write(dir.join("tiny.toml"), scene).expect("write the scene");
        let summary = ok_stdout(
            &dir,
            &[
                "prepare",
                "--scene",
                "tiny.toml",
                "--n",
                "80",
                "--h0",
                "0.1",
                "--out",
                "packing.json",
            ],
        );
        (dir.join("tiny.toml"), dir.join("packing.json"), summary)
    })
}

/// The header and the rows of a series file (`series.csv`), every value parsed as a number.
pub fn series_columns(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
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
