//! State files: the packing written by `softdyn prepare`, the checkpoints and the final state of
//! `softdyn shear`. One JSON format for all three, so that any of them can be sheared again.
//!
//! The JSON is written by serde_json with `float_roundtrip`, so every f64 reads back bit for bit
//! (`-0.0`, subnormals and `1e-300` included); the writer refuses non-finite numbers (JSON has
//! none: serde_json would write `null`). Files are replaced atomically ([`write_atomic_with`]).

use std::collections::HashSet;
use std::io::Write;
use std::path::Path;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::atomic::write_atomic_with;
use crate::error::{StateError, ValidationError};
use crate::scene::{Modes, Numerics, Prepare, Protocol, Scene, System, num};

/// Value of the `format` field of every state file.
pub const STATE_FORMAT: &str = "softdyn-state";

/// Version of the state-file layout this build writes and reads (`format_version`).
pub const STATE_FORMAT_VERSION: u32 = 1;

/// The softdyn version recorded in the files written by this build.
pub const SOFTDYN_VERSION: &str = env!("CARGO_PKG_VERSION");

/// What a state file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StateKind {
    /// A static packing from `softdyn prepare`.
    Packing,
    /// A checkpoint of a running shear, for `softdyn shear --resume`.
    Checkpoint,
    /// The state at the end of a shear run.
    Final,
}

/// A complete simulation state, as stored in a state file.
///
/// Positions are stored wrapped into the primary cell, `0 <= x <= lx`, `0 <= y <= height`,
/// `0 <= z <= lz` (both ends allowed: wrapping can round onto the upper face). Reduced units of
/// MODEL.md throughout. No wall-clock time or host name is stored, so a deterministic run writes
/// identical bytes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Snapshot {
    /// Always [`STATE_FORMAT`] (`"softdyn-state"`).
    pub format: String,
    /// Always [`STATE_FORMAT_VERSION`] when written by this build.
    pub format_version: u32,
    /// softdyn version that wrote the file ([`SOFTDYN_VERSION`]).
    pub softdyn_version: String,
    /// Packing, checkpoint or final state.
    pub kind: StateKind,
    /// The full scene the state was produced with (overrides applied).
    pub scene: Scene,
    /// Seed of the random initial configuration of this state's history.
    pub seed: u64,
    /// Simulated time, in `t_St` (0 at the start of the current run).
    pub time: f64,
    /// Number of time steps taken to reach `time`.
    pub step: u64,
    /// The Lees-Edwards cell and its controller state.
    pub cell: CellRecord,
    /// The particles, `scene.system.n` of them.
    pub particles: Vec<ParticleRecord>,
    /// The pairs within the cut-off, with their contact states.
    pub pairs: Vec<PairRecord>,
    /// Where a shear run stands, for resuming; `None` for packings and final states.
    pub progress: Option<ProgressRecord>,
}

/// The Lees-Edwards periodic cell `lx x height x lz` (MODEL.md, "The cell").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellRecord {
    /// Length along the flow direction x, in `d` (fixed).
    pub lx: f64,
    /// Length along the vorticity direction z, in `d` (fixed).
    pub lz: f64,
    /// Height `H` along the gradient direction y, in `d`.
    pub height: f64,
    /// Lees-Edwards offset `s` of the image one cell above, in `d` (`ds/dt = gamma_dot H`).
    pub offset: f64,
    /// Nominal shear strain `gamma` since the start of the run.
    pub strain: f64,
    /// Shear rate `gamma_dot`, in `1/t_St`.
    pub gamma_dot: f64,
    /// Rate of the height `dH/dt`, in `d/t_St`.
    pub height_rate: f64,
    /// Free controller state of the integrator's cell (e.g. predictor-corrector derivatives of
    /// `H` and `gamma`); its meaning belongs to the integrator.
    pub extra: Vec<f64>,
}

/// One particle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleRecord {
    /// Centre `X`, in `d`, inside the primary cell.
    pub position: [f64; 3],
    /// Velocity `V`, in `d/t_St`.
    pub velocity: [f64; 3],
    /// Angular velocity `Omega`, in `1/t_St` (zero when `modes.rotation` is off).
    pub spin: [f64; 3],
    /// Radius `R`, in `d`.
    pub radius: f64,
    /// Higher time derivatives carried by the Gear predictor-corrector (layout defined by the
    /// integrator); empty for Verlet.
    pub higher_derivatives: Vec<[f64; 3]>,
}

/// One pair within the cut-off and its contact state (MODEL.md, "Pair geometry and state").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairRecord {
    /// Index of the first particle, `i < j`.
    pub i: usize,
    /// Index of the second particle.
    pub j: usize,
    /// Gap `h` between the surfaces, in `d`: the pair's normal state variable (the normal
    /// deflection follows, `delta_n = |branch| - (R_i + R_j) - gap`, positive in tension).
    pub gap: f64,
    /// Tangential elastic deflection `delta_t` (normal to `branch`), in `d`; zero with sliding
    /// off.
    pub delta_t: [f64; 3],
    /// Elastic relative rotation `theta` of the surfaces, in radians.
    pub theta: [f64; 3],
    /// Branch vector `l = X_j - X_i` (Lees-Edwards minimum image) at the pair's last update, in
    /// `d`: it fixes the pair's image and the orientation its state was carried with.
    pub branch: [f64; 3],
    /// Gap rate `dh/dt` of the pair's last implicit update, in `d / t_St`: the start of the
    /// next update's Newton solve (`h_prev + dt gap_rate`), so that a resumed run repeats the
    /// uninterrupted one to the bit. Optional: absent (written only when nonzero) means 0, a
    /// solve from `h_prev`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub gap_rate: f64,
}

/// Whether a stored number is exactly zero (not written: the default).
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// Where a shear run stands, so that `softdyn shear --resume` continues it exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProgressRecord {
    /// Simulated time of the next row of `series.csv`, in `t_St`.
    pub next_sample_time: f64,
    /// Rows of `series.csv` written so far (header excluded).
    pub rows_written: u64,
    /// Length of `series.csv` in bytes at the checkpoint: resume cuts the file back to it.
    pub series_bytes: u64,
    /// Simulated time of the next checkpoint, in `t_St`.
    pub next_checkpoint_time: f64,
    /// Free state of the run driver (e.g. the arrest detector's window of strains).
    pub extra: Vec<f64>,
    /// The pairs load-bearing when the shear run started (the set `S0`), each with the largest
    /// gap it has reached since (`softdyn_experiment::separation`); absent in checkpoints of
    /// runs written before this record existed, which then resume without it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracked_pairs: Option<Vec<TrackedPairRecord>>,
}

/// One pair of the set `S0` of a shear run and the largest gap it has reached since `t = 0`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackedPairRecord {
    /// Index of the first particle, `i < j`.
    pub i: usize,
    /// Index of the second particle.
    pub j: usize,
    /// Largest gap reached since `t = 0`, in `d`: the pair's `h` while it is within the
    /// cut-off, the surface distance `|l| - (R_i + R_j)` of the centres once it has left it.
    pub max_gap: f64,
}

impl Snapshot {
    /// An empty state of `kind` for `scene`: header filled, `seed = scene.system.seed`, time and
    /// step zero, no particles, no pairs, no progress; the caller fills the rest.
    pub fn new(kind: StateKind, scene: Scene, cell: CellRecord) -> Snapshot {
        Snapshot {
            format: STATE_FORMAT.to_string(),
            format_version: STATE_FORMAT_VERSION,
            softdyn_version: SOFTDYN_VERSION.to_string(),
            kind,
            seed: scene.system.seed,
            scene,
            time: 0.0,
            step: 0,
            cell,
            particles: Vec::new(),
            pairs: Vec::new(),
            progress: None,
        }
    }

    /// Read a state file, refusing a truncated file, a wrong `format` or `format_version`, a
    /// malformed field (a string or `null` where a number belongs) and invalid content (see
    /// [`Snapshot::validate`]); errors name the file and the field, particle or pair.
    pub fn read(path: impl AsRef<Path>) -> Result<Snapshot, StateError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| StateError::Io {
            file: file.clone(),
            message: format!("cannot read state file: {e}"),
        })?;
        Snapshot::from_json_slice(&file, &bytes)
    }

    /// Parse and validate state-file bytes; `file` names them in errors.
    pub fn from_json_slice(file: &str, bytes: &[u8]) -> Result<Snapshot, StateError> {
        let snap = match serde_json::from_slice::<Snapshot>(bytes) {
            Ok(s) => s,
            Err(e) => return Err(diagnose(file, bytes, &e)),
        };
        if snap.format != STATE_FORMAT {
            return Err(StateError::Format {
                file: file.to_string(),
                found: format!("{:?}", snap.format),
            });
        }
        if snap.format_version != STATE_FORMAT_VERSION {
            return Err(StateError::Version {
                file: file.to_string(),
                found: u64::from(snap.format_version),
                supported: STATE_FORMAT_VERSION,
            });
        }
        snap.validate().map_err(|v| StateError::Invalid {
            file: file.to_string(),
            field: v.key,
            reason: v.reason,
        })?;
        Ok(snap)
    }

    /// The state as JSON bytes (one line and a newline), after [`Snapshot::validate`].
    pub fn to_json_vec(&self) -> Result<Vec<u8>, ValidationError> {
        self.validate()?;
        let mut v = Vec::new();
        self.write_json(&mut v).map_err(|e| {
            ValidationError::new("(state)", format!("cannot be written as JSON: {e}"))
        })?;
        Ok(v)
    }

    /// Validate, then replace `path` atomically with the JSON state (temporary file in the same
    /// directory, fsync, rename). A state that fails [`Snapshot::validate`] is not written.
    pub fn write_atomic(&self, path: impl AsRef<Path>) -> Result<(), StateError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        self.validate().map_err(|v| StateError::Invalid {
            file: file.clone(),
            field: v.key,
            reason: v.reason,
        })?;
        write_atomic_with(path, |w| self.write_json(w)).map_err(|e| StateError::Io {
            file,
            message: e.to_string(),
        })
    }

    /// The JSON layout: one line per top-level field, per scene table, per cell field, per
    /// particle and per pair (so a line number points at a record), then a newline.
    fn write_json<W: Write>(&self, w: &mut W) -> std::io::Result<()> {
        let mut ser = serde_json::Serializer::with_formatter(&mut *w, LineFormatter::default());
        self.serialize(&mut ser).map_err(std::io::Error::other)?;
        w.write_all(b"\n")
    }

    /// Checks of the content: the header, the scene ([`Scene::validate`]), finite numbers
    /// everywhere, `scene.system.n` particles with positive radii within the scene's size
    /// distribution and positions inside the cell, Gear derivatives of one length for all
    /// particles (none for Verlet), pairs with `i < j < n`, no duplicate, a nonzero branch.
    pub fn validate(&self) -> Result<(), ValidationError> {
        if self.format != STATE_FORMAT {
            return Err(ValidationError::new(
                "format",
                format!("must be {STATE_FORMAT:?}, got {:?}", self.format),
            ));
        }
        if self.format_version != STATE_FORMAT_VERSION {
            return Err(ValidationError::new(
                "format_version",
                format!(
                    "must be {STATE_FORMAT_VERSION}, got {}",
                    self.format_version
                ),
            ));
        }
        self.scene
            .validate()
            .map_err(|v| ValidationError::new(format!("scene.{}", v.key), v.reason))?;
        finite("time", self.time)?;
        if self.time < 0.0 {
            return Err(ValidationError::new(
                "time",
                format!("must not be negative, got {}", num(self.time)),
            ));
        }
        let c = &self.cell;
        for (name, v) in [("lx", c.lx), ("lz", c.lz), ("height", c.height)] {
            let key = format!("cell.{name}");
            finite(&key, v)?;
            if v <= 0.0 {
                return Err(ValidationError::new(
                    key,
                    format!("must be positive, got {}", num(v)),
                ));
            }
        }
        for (name, v) in [
            ("offset", c.offset),
            ("strain", c.strain),
            ("gamma_dot", c.gamma_dot),
            ("height_rate", c.height_rate),
        ] {
            finite(&format!("cell.{name}"), v)?;
        }
        for (k, &v) in c.extra.iter().enumerate() {
            finite(&format!("cell.extra[{k}]"), v)?;
        }
        self.validate_particles()?;
        self.validate_pairs()?;
        if let Some(p) = &self.progress {
            finite("progress.next_sample_time", p.next_sample_time)?;
            finite("progress.next_checkpoint_time", p.next_checkpoint_time)?;
            for (k, &v) in p.extra.iter().enumerate() {
                finite(&format!("progress.extra[{k}]"), v)?;
            }
            let n = self.particles.len();
            for (k, t) in p.tracked_pairs.iter().flatten().enumerate() {
                finite(&format!("progress.tracked_pairs[{k}].max_gap"), t.max_gap)?;
                if !(t.i < t.j && t.j < n) {
                    return Err(ValidationError::new(
                        format!("progress.tracked_pairs[{k}]"),
                        format!("is the pair ({}, {}): needs i < j < N = {n}", t.i, t.j),
                    ));
                }
            }
        }
        Ok(())
    }

    fn validate_particles(&self) -> Result<(), ValidationError> {
        let n = self.scene.system.n;
        if self.particles.len() != n {
            return Err(ValidationError::new(
                "particles",
                format!(
                    "holds {} particles but scene.system.n = {n}",
                    self.particles.len()
                ),
            ));
        }
        let dist = &self.scene.material.size_distribution;
        // Radii within the scene's distribution, with room for the round-off of d/2.
        let (rmin, rmax) = (
            0.5 * dist.min_diameter() * (1.0 - 1e-12),
            0.5 * dist.max_diameter() * (1.0 + 1e-12),
        );
        let box_ = [self.cell.lx, self.cell.height, self.cell.lz];
        let derivs = self
            .particles
            .first()
            .map_or(0, |p| p.higher_derivatives.len());
        for (k, p) in self.particles.iter().enumerate() {
            let at = |field: &str| format!("particles[{k}].{field}");
            finite3(&at("position"), p.position)?;
            finite3(&at("velocity"), p.velocity)?;
            finite3(&at("spin"), p.spin)?;
            finite(&at("radius"), p.radius)?;
            if p.radius <= 0.0 {
                return Err(ValidationError::new(
                    at("radius"),
                    format!("must be positive, got {}", num(p.radius)),
                ));
            }
            if p.radius < rmin || p.radius > rmax {
                return Err(ValidationError::new(
                    at("radius"),
                    format!(
                        "= {} is outside the scene's size distribution ({}: radii {} .. {})",
                        num(p.radius),
                        dist.kind(),
                        num(0.5 * dist.min_diameter()),
                        num(0.5 * dist.max_diameter())
                    ),
                ));
            }
            for a in 0..3 {
                let x = p.position[a];
                if !(0.0..=box_[a]).contains(&x) {
                    return Err(ValidationError::new(
                        at("position"),
                        format!(
                            "= [{}, {}, {}] is outside the cell [0, {}] x [0, {}] x [0, {}] \
                             (lx x height x lz)",
                            num(p.position[0]),
                            num(p.position[1]),
                            num(p.position[2]),
                            num(box_[0]),
                            num(box_[1]),
                            num(box_[2])
                        ),
                    ));
                }
            }
            if p.higher_derivatives.len() != derivs {
                return Err(ValidationError::new(
                    at("higher_derivatives"),
                    format!(
                        "holds {} vectors but particles[0] holds {derivs}: all particles carry \
                         the same Gear state",
                        p.higher_derivatives.len()
                    ),
                ));
            }
            for (q, &v) in p.higher_derivatives.iter().enumerate() {
                finite3(&format!("particles[{k}].higher_derivatives[{q}]"), v)?;
            }
        }
        Ok(())
    }

    fn validate_pairs(&self) -> Result<(), ValidationError> {
        let n = self.particles.len();
        let mut seen = HashSet::with_capacity(self.pairs.len());
        for (k, p) in self.pairs.iter().enumerate() {
            let at = |field: &str| format!("pairs[{k}].{field}");
            if p.i >= n || p.j >= n {
                return Err(ValidationError::new(
                    format!("pairs[{k}]"),
                    format!(
                        "= ({}, {}) refers to a particle that does not exist (there are {n})",
                        p.i, p.j
                    ),
                ));
            }
            if p.i >= p.j {
                return Err(ValidationError::new(
                    format!("pairs[{k}]"),
                    format!("= ({}, {}) must have i < j", p.i, p.j),
                ));
            }
            if !seen.insert((p.i, p.j)) {
                return Err(ValidationError::new(
                    format!("pairs[{k}]"),
                    format!("= ({}, {}) appears twice", p.i, p.j),
                ));
            }
            if !(p.gap.is_finite() && p.gap > 0.0) {
                return Err(ValidationError::new(
                    at("gap"),
                    format!("must be finite and positive, got {}", num(p.gap)),
                ));
            }
            if !p.gap_rate.is_finite() {
                return Err(ValidationError::new(
                    at("gap_rate"),
                    format!("must be finite, got {}", num(p.gap_rate)),
                ));
            }
            finite3(&at("delta_t"), p.delta_t)?;
            finite3(&at("theta"), p.theta)?;
            finite3(&at("branch"), p.branch)?;
            if p.branch.iter().all(|&x| x == 0.0) {
                return Err(ValidationError::new(
                    at("branch"),
                    "must not be zero (the pair's orientation n = l / |l| is undefined)",
                ));
            }
        }
        Ok(())
    }
}

/// A JSON formatter that breaks lines inside the two outermost levels of containers only:
/// every top-level field, scene table, cell field, particle and pair on its own line, each
/// record compact. Numbers are written as serde_json writes them (shortest round-trip form).
#[derive(Default)]
struct LineFormatter {
    /// For each open container: whether it has had an element yet.
    open: Vec<bool>,
}

/// Containers nested this deep or less get one line per element.
const BREAK_DEPTH: usize = 2;

impl LineFormatter {
    fn newline<W: ?Sized + Write>(&self, w: &mut W, depth: usize) -> std::io::Result<()> {
        w.write_all(b"\n")?;
        for _ in 0..depth {
            w.write_all(b" ")?;
        }
        Ok(())
    }
    fn begin<W: ?Sized + Write>(&mut self, w: &mut W, c: &[u8]) -> std::io::Result<()> {
        self.open.push(false);
        w.write_all(c)
    }
    fn end<W: ?Sized + Write>(&mut self, w: &mut W, c: &[u8]) -> std::io::Result<()> {
        let depth = self.open.len();
        let had = self.open.pop().unwrap_or(false);
        if had && depth <= BREAK_DEPTH {
            self.newline(w, depth - 1)?;
        }
        w.write_all(c)
    }
    fn element<W: ?Sized + Write>(&mut self, w: &mut W, first: bool) -> std::io::Result<()> {
        if !first {
            w.write_all(b",")?;
        }
        let depth = self.open.len();
        if let Some(had) = self.open.last_mut() {
            *had = true;
        }
        if depth <= BREAK_DEPTH {
            self.newline(w, depth)?;
        }
        Ok(())
    }
}

impl serde_json::ser::Formatter for LineFormatter {
    fn begin_array<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.begin(w, b"[")
    }
    fn end_array<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.end(w, b"]")
    }
    fn begin_array_value<W: ?Sized + Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.element(w, first)
    }
    fn begin_object<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.begin(w, b"{")
    }
    fn end_object<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.end(w, b"}")
    }
    fn begin_object_key<W: ?Sized + Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.element(w, first)
    }
    fn begin_object_value<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        w.write_all(b":")
    }
}

fn finite(key: &str, v: f64) -> Result<(), ValidationError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ValidationError::new(
            key,
            format!("must be a finite number, got {v}"),
        ))
    }
}

fn finite3(key: &str, v: [f64; 3]) -> Result<(), ValidationError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ValidationError::new(
            key,
            format!("must hold finite numbers, got {v:?}"),
        ))
    }
}

/// Turn a serde_json failure into a precise error: truncation, syntax, header, or the path of
/// the malformed field (found by probing the parts of the document one by one).
fn diagnose(file: &str, bytes: &[u8], e: &serde_json::Error) -> StateError {
    use serde_json::error::Category;
    let file_s = file.to_string();
    let malformed = |field: String, message: String| StateError::Malformed {
        file: file_s.clone(),
        field,
        line: e.line(),
        column: e.column(),
        message,
    };
    match e.classify() {
        Category::Eof => StateError::Truncated {
            file: file_s.clone(),
            line: e.line(),
            column: e.column(),
        },
        Category::Io => StateError::Io {
            file: file_s.clone(),
            message: e.to_string(),
        },
        Category::Syntax => match non_finite_token(bytes, e.line(), e.column()) {
            // JSON has no NaN or infinity: name the value and, from a copy with `null` in its
            // place, the field.
            Some((token, patched)) => {
                let field = serde_json::from_slice::<Value>(&patched)
                    .ok()
                    .and_then(|v| locate(&v))
                    .map(|(f, _)| f)
                    .unwrap_or_default();
                malformed(
                    field,
                    format!(
                        "`{token}` is not a number a state file can hold (NaN or infinite): the \
                         state was written by a run that had blown up, or the file was edited; \
                         every value must be a finite number"
                    ),
                )
            }
            None => malformed(String::new(), strip_location(e)),
        },
        Category::Data => {
            let Ok(v) = serde_json::from_slice::<Value>(bytes) else {
                return malformed(String::new(), strip_location(e));
            };
            let Some(obj) = v.as_object() else {
                return malformed(String::new(), "the top level must be a JSON object".into());
            };
            match obj.get("format") {
                Some(Value::String(s)) if s == STATE_FORMAT => {}
                Some(other) => {
                    return StateError::Format {
                        file: file_s.clone(),
                        found: other.to_string(),
                    };
                }
                None => {
                    return StateError::Format {
                        file: file_s.clone(),
                        found: "missing".to_string(),
                    };
                }
            }
            match obj.get("format_version").and_then(Value::as_u64) {
                Some(ver) if ver == u64::from(STATE_FORMAT_VERSION) => {}
                Some(ver) => {
                    return StateError::Version {
                        file: file_s.clone(),
                        found: ver,
                        supported: STATE_FORMAT_VERSION,
                    };
                }
                None => {
                    return malformed(
                        "format_version".into(),
                        "must be a non-negative integer".into(),
                    );
                }
            }
            match locate(&v) {
                Some((field, message)) => malformed(field, message),
                None => malformed(String::new(), strip_location(e)),
            }
        }
    }
}

/// The NaN or infinity (`NaN`, `-Infinity`, `inf`, ...) at or just before the 1-based `line` and
/// `column` of a syntax error, with a copy of `bytes` that has `null` in its place.
fn non_finite_token(bytes: &[u8], line: usize, column: usize) -> Option<(String, Vec<u8>)> {
    let start = bytes
        .split_inclusive(|&b| b == b'\n')
        .take(line.saturating_sub(1))
        .map(<[u8]>::len)
        .sum::<usize>();
    let line_end = bytes[start..]
        .iter()
        .position(|&b| b == b'\n')
        .map_or(bytes.len(), |p| start + p);
    let at = (start + column.saturating_sub(1)).min(line_end.saturating_sub(1));
    let word = |b: u8| b.is_ascii_alphanumeric() || b == b'-' || b == b'+' || b == b'.';
    if at < start || !word(*bytes.get(at)?) {
        return None;
    }
    let mut lo = at;
    while lo > start && word(bytes[lo - 1]) {
        lo -= 1;
    }
    let mut hi = at;
    while hi < line_end && word(bytes[hi]) {
        hi += 1;
    }
    let token = std::str::from_utf8(&bytes[lo..hi]).ok()?;
    let bare = token.trim_start_matches(['-', '+']).to_ascii_lowercase();
    if !matches!(bare.as_str(), "nan" | "inf" | "infinity") {
        return None;
    }
    let mut patched = bytes[..lo].to_vec();
    patched.extend_from_slice(b"null");
    patched.extend_from_slice(&bytes[hi..]);
    Some((token.to_owned(), patched))
}

/// serde_json's message without its " at line L column C" suffix (reported separately).
fn strip_location(e: &serde_json::Error) -> String {
    let s = e.to_string();
    match s.rfind(" at line ") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

type Probe = fn(&Value) -> Result<(), String>;

fn probe<T: DeserializeOwned>(v: &Value) -> Result<(), String> {
    T::deserialize(v).map(|_| ()).map_err(|e| e.to_string())
}

/// Probe the known fields of a record object first, then the whole record (which reports
/// missing and unknown fields). Returns the failing field's suffix (`.radius`, or empty) and
/// message.
fn locate_record(v: &Value, fields: &[(&str, Probe)], whole: Probe) -> Option<(String, String)> {
    if let Some(obj) = v.as_object() {
        for (name, p) in fields {
            if let Some(x) = obj.get(*name)
                && let Err(m) = p(x)
            {
                return Some((format!(".{name}"), m));
            }
        }
    }
    whole(v).err().map(|m| (String::new(), m))
}

/// Probe every element of an array of records; the first failure gives `NAME[k].field`.
fn locate_array(
    name: &str,
    v: &Value,
    fields: &[(&str, Probe)],
    whole: Probe,
) -> Option<(String, String)> {
    let Some(items) = v.as_array() else {
        return Some((name.to_string(), "must be an array".to_string()));
    };
    items.iter().enumerate().find_map(|(k, item)| {
        locate_record(item, fields, whole).map(|(f, m)| (format!("{name}[{k}]{f}"), m))
    })
}

/// The scene's tables have serde defaults for every key, so a table can be probed one key at a
/// time: `{key: value}` alone fails exactly when that key's value is malformed.
fn locate_scene(v: &Value) -> Option<(String, String)> {
    let tables: [(&str, Probe); 6] = [
        ("material", probe::<crate::scene::Material>),
        ("modes", probe::<Modes>),
        ("system", probe::<System>),
        ("numerics", probe::<Numerics>),
        ("protocol", probe::<Protocol>),
        ("prepare", probe::<Prepare>),
    ];
    if let Some(obj) = v.as_object() {
        for (name, p) in tables {
            let Some(t) = obj.get(name) else { continue };
            if p(t).is_ok() {
                continue;
            }
            if let Some(fields) = t.as_object() {
                for (key, x) in fields {
                    let single = Value::Object([(key.clone(), x.clone())].into_iter().collect());
                    if let Err(m) = p(&single) {
                        return Some((format!("scene.{name}.{key}"), m));
                    }
                }
            }
            return Some((format!("scene.{name}"), p(t).err().unwrap_or_default()));
        }
    }
    probe::<Scene>(v).err().map(|m| ("scene".to_string(), m))
}

/// The path and message of the first malformed part of a state document.
fn locate(v: &Value) -> Option<(String, String)> {
    let obj = v.as_object()?;
    let f3: Probe = probe::<[f64; 3]>;
    let particle_fields: [(&str, Probe); 5] = [
        ("position", f3),
        ("velocity", f3),
        ("spin", f3),
        ("radius", probe::<f64>),
        ("higher_derivatives", probe::<Vec<[f64; 3]>>),
    ];
    let pair_fields: [(&str, Probe); 7] = [
        ("i", probe::<usize>),
        ("j", probe::<usize>),
        ("gap", probe::<f64>),
        ("delta_t", f3),
        ("theta", f3),
        ("branch", f3),
        ("gap_rate", probe::<f64>),
    ];
    let cell_fields: [(&str, Probe); 8] = [
        ("lx", probe::<f64>),
        ("lz", probe::<f64>),
        ("height", probe::<f64>),
        ("offset", probe::<f64>),
        ("strain", probe::<f64>),
        ("gamma_dot", probe::<f64>),
        ("height_rate", probe::<f64>),
        ("extra", probe::<Vec<f64>>),
    ];
    let progress_fields: [(&str, Probe); 5] = [
        ("next_sample_time", probe::<f64>),
        ("rows_written", probe::<u64>),
        ("series_bytes", probe::<u64>),
        ("next_checkpoint_time", probe::<f64>),
        ("extra", probe::<Vec<f64>>),
    ];
    let scalars: [(&str, Probe); 6] = [
        ("softdyn_version", probe::<String>),
        ("kind", probe::<StateKind>),
        ("seed", probe::<u64>),
        ("time", probe::<f64>),
        ("step", probe::<u64>),
        ("format_version", probe::<u32>),
    ];
    for (name, p) in scalars {
        if let Some(x) = obj.get(name)
            && let Err(m) = p(x)
        {
            return Some((name.to_string(), m));
        }
    }
    if let Some(s) = obj.get("scene")
        && let Some(found) = locate_scene(s)
    {
        return Some(found);
    }
    if let Some(c) = obj.get("cell")
        && let Some((f, m)) = locate_record(c, &cell_fields, probe::<CellRecord>)
    {
        return Some((format!("cell{f}"), m));
    }
    if let Some(p) = obj.get("particles")
        && let Some(found) = locate_array("particles", p, &particle_fields, probe::<ParticleRecord>)
    {
        return Some(found);
    }
    if let Some(p) = obj.get("pairs")
        && let Some(found) = locate_array("pairs", p, &pair_fields, probe::<PairRecord>)
    {
        return Some(found);
    }
    if let Some(p) = obj.get("progress")
        && !p.is_null()
        && let Some((f, m)) = locate_record(p, &progress_fields, probe::<ProgressRecord>)
    {
        return Some((format!("progress{f}"), m));
    }
    None
}
