//! `softdyn tile` through the binary: a 2 x 2 x 2 replica of a sheared state (all modes, a
//! Lees-Edwards offset, nonzero tangential and rotational deflections) shears exactly like the
//! original, and bad input is refused.

mod common;

use common::{fails, ok_stdout, packing, read_json, series_columns};
use std::path::Path;

/// The replica is the same material state: sheared at the same constant-volume rate, its
/// stresses, strain and packing fraction follow the original's row for row (to the rounding
/// of a force sum taken in another order), its extensive columns (pairs, energies) are 8 times
/// the original's; `--copies 1` is the state without the integrator's history, which is what
/// the original is compared as.
#[test]
fn a_replica_shears_like_its_original() {
    let dir = common::workdir("tile");
    let (_, small, _) = packing();
    let small = small.to_str().unwrap();
    let fast = ["--preset", "fast", "--sample-every", "0.01"];
    let mut args = vec![
        "shear",
        "--packing",
        small,
        "--tau",
        "0.5",
        "--t-max",
        "1",
        "--out",
        "sheared",
    ];
    args.extend(fast);
    ok_stdout(&dir, &args);
    let sheared = read_json(&dir.join("sheared/final.json"));
    assert!(sheared["cell"]["offset"].as_f64().unwrap() != 0.0);
    let deflected = sheared["pairs"].as_array().unwrap().iter().any(|p| {
        p["theta"][0].as_f64().unwrap() != 0.0 && p["delta_t"][0].as_f64().unwrap() != 0.0
    });
    assert!(
        deflected,
        "the sheared state has tangential and rotational deflections"
    );
    for (k, out) in [("1", "one.json"), ("2", "eight.json")] {
        let report = ok_stdout(
            &dir,
            &[
                "tile",
                "--packing",
                "sheared/final.json",
                "--copies",
                k,
                "--out",
                out,
            ],
        );
        assert!(report.contains("packing fraction"), "{report}");
    }
    let eight = read_json(&dir.join("eight.json"));
    let n = sheared["particles"].as_array().unwrap().len();
    assert_eq!(eight["particles"].as_array().unwrap().len(), 8 * n);
    assert_eq!(
        eight["scene"]["system"]["n"].as_u64().unwrap() as usize,
        8 * n
    );
    for (packing, out) in [("one.json", "one"), ("eight.json", "eight")] {
        let mut args = vec![
            "shear",
            "--packing",
            packing,
            "--shear-rate",
            "0.5",
            "--constant-volume",
            "--t-max",
            "0.3",
            "--out",
            out,
        ];
        args.extend(fast);
        ok_stdout(&dir, &args);
    }
    let (header, one) = series_columns(&dir.join("one/series.csv"));
    let (header8, eight) = series_columns(&dir.join("eight/series.csv"));
    assert_eq!(header, header8);
    assert_eq!(one.len(), eight.len());
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (a, b) in one.iter().zip(&eight) {
        for name in ["t", "gamma", "gamma_dot", "height"] {
            let k = col(name);
            let scale = if name == "height" { 2.0 } else { 1.0 };
            assert!(
                (b[k] - scale * a[k]).abs() <= 1e-12 * a[k].abs().max(1.0),
                "{name}: {a:?} {b:?}"
            );
        }
        for name in ["sigma_xy", "p_yy", "p_xx", "p_zz"] {
            let k = col(name);
            assert!(
                (a[k] - b[k]).abs() < 1e-9,
                "{name} at t = {}: {} and {}",
                a[0],
                a[k],
                b[k]
            );
        }
        for name in ["pairs", "kinetic_energy", "stored_energy"] {
            let k = col(name);
            assert!(
                (b[k] - 8.0 * a[k]).abs() <= 1e-8 * a[k].abs().max(1e-12),
                "{name}: {} {}",
                a[k],
                b[k]
            );
        }
    }
}

/// Bad copies, a checkpoint, and an existing --out without --force are refused, naming why.
#[test]
fn bad_tile_input_is_refused() {
    let dir = common::workdir("tile-bad");
    let (_, small, _) = packing();
    let small = small.to_str().unwrap();
    let e = fails(
        &dir,
        &[
            "tile",
            "--packing",
            small,
            "--copies",
            "0",
            "--out",
            "x.json",
        ],
    );
    assert!(e.contains("--copies must be between 1 and 64"), "{e}");
    std::fs::write(dir.join("taken.json"), "{}").unwrap();
    let e = fails(
        &dir,
        &[
            "tile",
            "--packing",
            small,
            "--copies",
            "2",
            "--out",
            "taken.json",
        ],
    );
    assert!(e.contains("--force"), "{e}");
    let mut snap = read_json(Path::new(small));
    snap["kind"] = "checkpoint".into();
    std::fs::write(dir.join("checkpoint.json"), snap.to_string()).unwrap();
    let e = fails(
        &dir,
        &[
            "tile",
            "--packing",
            "checkpoint.json",
            "--copies",
            "2",
            "--out",
            "y.json",
        ],
    );
    assert!(e.contains("checkpoint belongs to its run"), "{e}");
    assert!(!dir.join("x.json").exists() && !dir.join("y.json").exists());
}
