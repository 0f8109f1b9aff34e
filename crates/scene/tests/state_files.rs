//! State files: exact f64 round trip, atomic writes, and refusal of truncated, foreign, malformed
//! and invalid files with errors naming the file and the field, particle or pair.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};
use softdyn_scene::{
    CellRecord, MultistepRecord, PairRecord, ParticleRecord, ParticleScheme, Preset,
    ProgressRecord, Scene, Snapshot, StateError, StateKind, StepControlRecord, TrackedPairRecord,
    write_atomic_bytes,
};

/// splitmix64: a tiny deterministic generator for test data.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Any finite f64: random bit patterns, with the special values mixed in.
    fn any_finite(&mut self) -> f64 {
        const SPECIAL: [f64; 10] = [
            -0.0,
            0.0,
            1e-300,
            -1e-300,
            5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            2.225_073_858_507_201e-308, // largest subnormal
            0.1,
        ];
        let r = self.next();
        if r.is_multiple_of(4) {
            return SPECIAL[(r >> 8) as usize % SPECIAL.len()];
        }
        loop {
            let bits = self.next();
            // One in four draws a subnormal (exponent bits zero).
            let bits = if r % 4 == 1 {
                bits & 0x800F_FFFF_FFFF_FFFF
            } else {
                bits
            };
            let x = f64::from_bits(bits);
            if x.is_finite() {
                return x;
            }
        }
    }
    fn vec3(&mut self) -> [f64; 3] {
        [self.any_finite(), self.any_finite(), self.any_finite()]
    }
}

fn small_scene() -> Scene {
    let mut s = Scene::default();
    s.system.n = 60;
    s.material.h0 = 0.1 + 0.2 - 0.29; // not a short decimal
    s.validate().unwrap();
    s
}

/// A valid snapshot whose free numbers are random bit patterns.
fn random_snapshot(seed: u64) -> Snapshot {
    let mut rng = Rng(seed);
    let scene = small_scene();
    let [lx, h, lz] = scene.initial_box();
    let cell = CellRecord {
        lx,
        lz,
        height: h * (0.5 + 0.25 * rng.unit()),
        offset: rng.any_finite(),
        strain: rng.any_finite(),
        gamma_dot: rng.any_finite(),
        height_rate: rng.any_finite(),
        extra: (0..5).map(|_| rng.any_finite()).collect(),
    };
    let mut s = Snapshot::new(StateKind::Checkpoint, scene, cell);
    s.time = rng.unit() * 100.0;
    s.step = rng.next();
    s.seed = rng.next();
    let n = s.scene.system.n;
    let dist = s.scene.material.size_distribution.clone();
    for _ in 0..n {
        let box_ = [s.cell.lx, s.cell.height, s.cell.lz];
        s.particles.push(ParticleRecord {
            position: [
                rng.unit() * box_[0],
                rng.unit() * box_[1],
                rng.unit() * box_[2],
            ],
            velocity: rng.vec3(),
            spin: rng.vec3(),
            radius: 0.5 * dist.quantile(rng.unit()),
            higher_derivatives: (0..4).map(|_| rng.vec3()).collect(),
        });
    }
    for i in 0..n {
        for j in (i + 1..n).step_by(7) {
            let mut branch = rng.vec3();
            if branch.iter().all(|&x| x == 0.0) {
                branch[0] = 1.0;
            }
            s.pairs.push(PairRecord {
                i,
                j,
                gap: rng.vec3()[0].abs() + 1e-300,
                delta_t: rng.vec3(),
                theta: rng.vec3(),
                branch,
                gap_rate: if j % 2 == 0 { rng.vec3()[1] } else { 0.0 },
                gap_secant: (j % 3 == 0).then(|| rng.vec3()[2]),
            });
        }
    }
    s.progress = Some(ProgressRecord {
        next_sample_time: rng.any_finite(),
        rows_written: rng.next(),
        series_bytes: rng.next(),
        next_checkpoint_time: rng.any_finite(),
        extra: (0..3).map(|_| rng.any_finite()).collect(),
        tracked_pairs: Some(
            (0..4)
                .map(|k| TrackedPairRecord {
                    i: k,
                    j: k + 1 + (rng.next() % 5) as usize,
                    max_gap: rng.any_finite(),
                })
                .collect(),
        ),
        step_control: Some(StepControlRecord {
            dt: rng.any_finite(),
            last_dt: rng.any_finite(),
            last_error: rng.any_finite(),
            accepted: rng.next(),
            rejected: rng.next(),
            failed: rng.next(),
        }),
    });
    s.multistep = Some(MultistepRecord {
        dt: rng.vec3()[0].abs() + 1e-300,
        secant: (0..n).map(|_| rng.vec3()).collect(),
        cell_secant: [rng.vec3()[0], rng.vec3()[1]],
    });
    s.validate().unwrap();
    s
}

/// Every f64 of a snapshot, as bits, in a fixed order.
fn all_bits(s: &Snapshot) -> Vec<u64> {
    let mut v = vec![s.time.to_bits()];
    let c = &s.cell;
    v.extend(
        [
            c.lx,
            c.lz,
            c.height,
            c.offset,
            c.strain,
            c.gamma_dot,
            c.height_rate,
        ]
        .iter()
        .map(|x| x.to_bits()),
    );
    v.extend(c.extra.iter().map(|x| x.to_bits()));
    for p in &s.particles {
        for a in [p.position, p.velocity, p.spin]
            .iter()
            .chain(p.higher_derivatives.iter())
        {
            v.extend(a.iter().map(|x| x.to_bits()));
        }
        v.push(p.radius.to_bits());
    }
    for p in &s.pairs {
        v.push(p.gap.to_bits());
        for a in [p.delta_t, p.theta, p.branch] {
            v.extend(a.iter().map(|x| x.to_bits()));
        }
    }
    if let Some(p) = &s.progress {
        v.push(p.next_sample_time.to_bits());
        v.push(p.next_checkpoint_time.to_bits());
        v.extend(p.extra.iter().map(|x| x.to_bits()));
        v.extend(
            p.tracked_pairs
                .iter()
                .flatten()
                .map(|t| t.max_gap.to_bits()),
        );
    }
    v.push(s.scene.material.h0.to_bits());
    v
}

struct TempDir(PathBuf);
impl TempDir {
    fn new(name: &str) -> TempDir {
        let p =
            std::env::temp_dir().join(format!("softdyn-scene-test-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
    fn path(&self, f: &str) -> PathBuf {
        self.0.join(f)
    }
    fn entries(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}
impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn state_round_trips_every_f64_bit() {
    let dir = TempDir::new("roundtrip");
    for seed in 1..=5 {
        let s = random_snapshot(seed);
        let path = dir.path("state.json");
        s.write_atomic(&path).unwrap();
        let back = Snapshot::read(&path).unwrap();
        assert_eq!(all_bits(&back), all_bits(&s), "seed {seed}");
        assert_eq!(back.step, s.step);
        assert_eq!(back.seed, s.seed);
        assert_eq!(
            back.progress.as_ref().unwrap().rows_written,
            s.progress.as_ref().unwrap().rows_written
        );
        assert_eq!(back.scene, s.scene);
        // Written again: the same bytes (determinism of the writer).
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(back.to_json_vec().unwrap(), bytes);
        // No temporary file is left behind.
        assert_eq!(dir.entries(), vec!["state.json".to_string()]);
    }
    // The special values survive in place, sign of zero included.
    let mut s = random_snapshot(9);
    s.particles[0].velocity = [-0.0, 5e-324, 1e-300];
    s.pairs[0].delta_t = [f64::MAX, -f64::MIN_POSITIVE, -1e-300];
    let back = Snapshot::from_json_slice("mem", &s.to_json_vec().unwrap()).unwrap();
    assert!(back.particles[0].velocity[0].is_sign_negative());
    assert_eq!(back.particles[0].velocity[1].to_bits(), 1);
    assert_eq!(back.particles[0].velocity[2], 1e-300);
    assert_eq!(back.pairs[0].delta_t[0], f64::MAX);
    assert_eq!(all_bits(&back), all_bits(&s));
}

#[test]
fn a_verlet_packing_without_progress_round_trips() {
    let mut s = random_snapshot(3);
    s.kind = StateKind::Packing;
    s.scene.numerics.set_preset(Preset::Custom);
    s.scene.numerics.particle_scheme = ParticleScheme::Verlet;
    for p in &mut s.particles {
        p.higher_derivatives.clear();
    }
    s.progress = None;
    let back = Snapshot::from_json_slice("mem", &s.to_json_vec().unwrap()).unwrap();
    assert_eq!(back, s);
    assert_eq!(back.kind, StateKind::Packing);
}

fn read_err(dir: &TempDir, name: &str, bytes: &[u8]) -> (StateError, String) {
    let path = dir.path(name);
    std::fs::write(&path, bytes).unwrap();
    let e = Snapshot::read(&path).expect_err("a bad state file was accepted");
    let msg = e.to_string();
    assert!(
        msg.starts_with(&path.display().to_string()),
        "the error does not name the file: {msg}"
    );
    (e, msg)
}

#[test]
fn a_truncated_file_is_refused_at_every_cut() {
    let dir = TempDir::new("truncated");
    let bytes = random_snapshot(4).to_json_vec().unwrap();
    // Every cut that removes more than the final newline.
    let last = bytes.len() - 1;
    let cuts: Vec<usize> = (0..last).step_by(97).chain(last - 3..last).collect();
    for k in cuts {
        let (e, msg) = read_err(&dir, "cut.json", &bytes[..k]);
        assert!(
            matches!(e, StateError::Truncated { .. }),
            "cut at {k}/{}: {msg}",
            bytes.len()
        );
        assert!(msg.contains("truncated state file"), "{msg}");
    }
    // The final newline alone is not needed.
    let s = Snapshot::from_json_slice("mem", &bytes[..last]).unwrap();
    assert_eq!(s.to_json_vec().unwrap(), bytes);
}

/// A valid snapshot as a JSON value, to be edited into a bad one.
fn value() -> Value {
    serde_json::from_slice(&random_snapshot(5).to_json_vec().unwrap()).unwrap()
}

fn bytes(v: &Value) -> Vec<u8> {
    serde_json::to_vec(v).unwrap()
}

#[test]
fn a_foreign_or_future_file_is_refused_by_its_header() {
    let dir = TempDir::new("header");
    let mut v = value();
    v["format"] = json!("lammps-data");
    let (e, msg) = read_err(&dir, "f.json", &bytes(&v));
    assert!(matches!(e, StateError::Format { .. }), "{msg}");
    assert!(msg.contains("\"lammps-data\""), "{msg}");

    let mut v = value();
    v.as_object_mut().unwrap().remove("format");
    let (e, msg) = read_err(&dir, "f.json", &bytes(&v));
    assert!(matches!(e, StateError::Format { .. }), "{msg}");

    // A future version is named as such even if its layout changed too.
    let mut v = value();
    v["format_version"] = json!(2);
    v.as_object_mut().unwrap().remove("pairs");
    v["bonds"] = json!([]);
    let (e, msg) = read_err(&dir, "f.json", &bytes(&v));
    assert!(
        matches!(
            e,
            StateError::Version {
                found: 2,
                supported: 1,
                ..
            }
        ),
        "{msg}"
    );

    let (e, msg) = read_err(&dir, "f.json", b"[material]\nh0 = 1e-3\n");
    assert!(matches!(e, StateError::Malformed { .. }), "{msg}");
    let (e, msg) = read_err(&dir, "f.json", b"[1, 2, 3]");
    assert!(matches!(e, StateError::Malformed { .. }), "{msg}");
    assert!(msg.contains("top level must be a JSON object"), "{msg}");
}

/// Edit a valid state file, read it, and check the error names the expected field.
fn refuses(dir: &TempDir, edit: impl FnOnce(&mut Value), expected: &[&str]) -> StateError {
    let mut v = value();
    edit(&mut v);
    let (e, msg) = read_err(dir, "bad.json", &bytes(&v));
    for x in expected {
        assert!(msg.contains(x), "expected {x:?} in: {msg}");
    }
    e
}

/// An edit of a state file's JSON.
type Edit = Box<dyn FnOnce(&mut Value)>;

#[test]
fn non_finite_numbers_written_as_strings_or_nulls_are_refused_by_field() {
    let dir = TempDir::new("nonfinite");
    let cases: Vec<(Edit, &str)> = vec![
        (
            Box::new(|v| v["particles"][3]["radius"] = json!("NaN")),
            "particles[3].radius",
        ),
        (
            Box::new(|v| v["particles"][7]["velocity"][1] = json!("inf")),
            "particles[7].velocity",
        ),
        (
            Box::new(|v| v["pairs"][2]["delta_t"][0] = Value::Null),
            "pairs[2].delta_t",
        ),
        (
            Box::new(|v| v["pairs"][2]["gap_rate"] = json!("NaN")),
            "pairs[2].gap_rate",
        ),
        (
            Box::new(|v| v["cell"]["height"] = Value::Null),
            "cell.height",
        ),
        (Box::new(|v| v["time"] = json!("Infinity")), "time"),
        (
            Box::new(|v| v["scene"]["material"]["h0"] = Value::Null),
            "scene.material.h0",
        ),
        (
            Box::new(|v| v["progress"]["next_sample_time"] = json!("-inf")),
            "progress.next_sample_time",
        ),
        (
            Box::new(|v| v["particles"][0]["higher_derivatives"][2][1] = Value::Null),
            "particles[0].higher_derivatives",
        ),
    ];
    for (edit, field) in cases {
        let e = refuses(&dir, edit, &[field]);
        assert!(matches!(e, StateError::Malformed { .. }), "{e}");
    }
    // A number JSON cannot hold as f64.
    let text = String::from_utf8(bytes(&value())).unwrap();
    let text = text.replacen("\"time\":", "\"time\":1e999,\"x\":", 1);
    let (e, msg) = read_err(&dir, "big.json", text.as_bytes());
    assert!(matches!(e, StateError::Malformed { .. }), "{msg}");
}

#[test]
fn malformed_records_name_the_particle_or_pair() {
    let dir = TempDir::new("malformed");
    refuses(
        &dir,
        |v| {
            v["particles"][4].as_object_mut().unwrap().remove("radius");
        },
        &["particles[4]", "missing field `radius`"],
    );
    refuses(
        &dir,
        |v| v["pairs"][1]["weight"] = json!(1.0),
        &["pairs[1]", "unknown field `weight`"],
    );
    refuses(&dir, |v| v["pairs"][0]["i"] = json!(-1), &["pairs[0].i"]);
    refuses(
        &dir,
        |v| v["particles"][2]["position"] = json!([1.0, 2.0]),
        &["particles[2].position", "invalid length 2"],
    );
    refuses(
        &dir,
        |v| v["kind"] = json!("snapshot"),
        &["kind", "unknown variant"],
    );
    refuses(
        &dir,
        |v| v["scene"]["numerics"]["preset"] = json!("quick"),
        &["scene.numerics.preset", "unknown variant `quick`"],
    );
    refuses(
        &dir,
        |v| v["scene"]["material"]["colour"] = json!("red"),
        &["scene.material.colour", "unknown field `colour`"],
    );
}

#[test]
fn invalid_content_is_refused_by_field() {
    let dir = TempDir::new("invalid");
    let invalid = |e: StateError| assert!(matches!(e, StateError::Invalid { .. }), "{e}");
    invalid(refuses(
        &dir,
        |v| v["particles"][3]["radius"] = json!(-0.5),
        &["particles[3].radius must be positive, got -0.5"],
    ));
    invalid(refuses(
        &dir,
        |v| v["particles"][3]["radius"] = json!(0.9),
        &["particles[3].radius = 0.9 is outside the scene's size distribution"],
    ));
    invalid(refuses(
        &dir,
        |v| v["pairs"][2]["j"] = json!(600),
        &[
            "pairs[2] = (",
            "600) refers to a particle that does not exist (there are 60)",
        ],
    ));
    invalid(refuses(
        &dir,
        |v| {
            let (i, j) = (v["pairs"][1]["i"].clone(), v["pairs"][1]["j"].clone());
            v["pairs"][1]["i"] = j;
            v["pairs"][1]["j"] = i;
        },
        &["pairs[1] = (", "must have i < j"],
    ));
    invalid(refuses(
        &dir,
        |v| {
            let i = v["pairs"][1]["i"].clone();
            v["pairs"][1]["j"] = i;
        },
        &["must have i < j"],
    ));
    invalid(refuses(
        &dir,
        |v| {
            let first = v["pairs"][0].clone();
            v["pairs"].as_array_mut().unwrap().push(first);
        },
        &["appears twice"],
    ));
    invalid(refuses(
        &dir,
        |v| {
            let h = v["cell"]["height"].as_f64().unwrap();
            v["particles"][5]["position"][1] = json!(h * 1.01);
        },
        &["particles[5].position = [", "is outside the cell [0, "],
    ));
    invalid(refuses(
        &dir,
        |v| v["particles"][5]["position"][0] = json!(-1e-9),
        &["particles[5].position", "is outside the cell"],
    ));
    invalid(refuses(
        &dir,
        |v| {
            v["particles"].as_array_mut().unwrap().pop();
        },
        &["particles holds 59 particles but scene.system.n = 60"],
    ));
    invalid(refuses(
        &dir,
        |v| {
            v["particles"][9]["higher_derivatives"]
                .as_array_mut()
                .unwrap()
                .pop();
        },
        &["particles[9].higher_derivatives holds 3 vectors but particles[0] holds 4"],
    ));
    invalid(refuses(
        &dir,
        |v| v["pairs"][1]["gap"] = json!(-1e-3),
        &["pairs[1].gap must be finite and positive"],
    ));
    invalid(refuses(
        &dir,
        |v| v["pairs"][3]["branch"] = json!([0.0, -0.0, 0.0]),
        &["pairs[3].branch must not be zero"],
    ));
    invalid(refuses(
        &dir,
        |v| v["scene"]["material"]["h0"] = json!(-1e-3),
        &["scene.material.h0 must be positive"],
    ));
    invalid(refuses(
        &dir,
        |v| v["cell"]["lx"] = json!(0.0),
        &["cell.lx must be positive"],
    ));
    invalid(refuses(
        &dir,
        |v| v["time"] = json!(-1.0),
        &["time must not be negative"],
    ));
}

#[test]
fn the_writer_refuses_a_non_finite_state_and_keeps_the_old_file() {
    let dir = TempDir::new("writer");
    let path = dir.path("packing.json");
    let good = random_snapshot(6);
    good.write_atomic(&path).unwrap();
    let before = std::fs::read(&path).unwrap();

    let mut bad = good.clone();
    bad.particles[11].velocity[2] = f64::NAN;
    let e = bad.write_atomic(&path).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: particles[11].velocity must hold finite numbers, got [{:?}, {:?}, NaN]",
            path.display(),
            good.particles[11].velocity[0],
            good.particles[11].velocity[1]
        )
    );
    let mut bad = good.clone();
    bad.pairs[0].theta[0] = f64::INFINITY;
    assert!(bad.write_atomic(&path).is_err());
    assert!(bad.to_json_vec().is_err());
    // Untouched, and no temporary file left.
    assert_eq!(std::fs::read(&path).unwrap(), before);
    assert_eq!(dir.entries(), vec!["packing.json".to_string()]);
}

#[test]
fn atomic_bytes_replace_the_file_whole() {
    let dir = TempDir::new("atomic");
    let path = dir.path("series.csv");
    write_atomic_bytes(&path, b"t,gamma\n0,0\n").unwrap();
    write_atomic_bytes(&path, b"t,gamma\n").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"t,gamma\n");
    assert_eq!(dir.entries(), vec!["series.csv".to_string()]);
    // A write that fails midway leaves the old content and no temporary file.
    let r = softdyn_scene::write_atomic_with(&path, |w| {
        use std::io::Write;
        w.write_all(b"partial")?;
        Err(std::io::Error::other("disk full"))
    });
    let e = r.unwrap_err().to_string();
    assert!(e.contains("disk full") && e.contains("series.csv"), "{e}");
    assert_eq!(std::fs::read(&path).unwrap(), b"t,gamma\n");
    assert_eq!(dir.entries(), vec!["series.csv".to_string()]);
    // A directory that does not exist: an error naming the path.
    let missing = Path::new(&dir.0).join("no/such/dir/x.json");
    let e = write_atomic_bytes(&missing, b"{}").unwrap_err().to_string();
    assert!(e.contains("no/such/dir"), "{e}");
}

#[test]
fn missing_and_empty_files_are_clear_errors() {
    let dir = TempDir::new("missing");
    let e = Snapshot::read(dir.path("nope.json")).unwrap_err();
    assert!(matches!(e, StateError::Io { .. }), "{e}");
    assert!(e.to_string().contains("nope.json"));
    let (e, _) = read_err(&dir, "empty.json", b"");
    assert!(matches!(e, StateError::Truncated { .. }), "{e}");
}
