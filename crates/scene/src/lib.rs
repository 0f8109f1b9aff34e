//! softdyn-scene: the scene files (TOML) and the state files (JSON) of softdyn.
//!
//! Plain serde data types and their validation, nothing else: the integrator and the packing
//! crates convert them to their own types.
//!
//! - [`Scene`]: every parameter of a run (`[material]`, `[modes]`, `[system]`, `[numerics]`,
//!   `[protocol]`, `[prepare]`), each with the paper's Table II as default. Read with
//!   [`Scene::from_toml_file`]; errors name the file, line, column, key path and reason.
//!   [`default_scene_toml`] is the same defaults as a commented file (`softdyn scene --default`).
//! - [`Overrides`]: command-line values applied on top of a scene, validated again.
//! - [`Preset`]: named numerics (`faithful` = the paper's, `fast`, `custom`); their values live
//!   in [`FAITHFUL`] and [`FAST`] only.
//! - [`Snapshot`]: packing, checkpoint and final state, exact f64 round trip, atomic writes
//!   ([`write_atomic_bytes`], [`write_atomic_with`] for any other file).
//!
//! Units: the reduced units of `docs/model.md`, `d = 1` (number-mean diameter), `P = 1`,
//! `t_St = 3 pi eta / P = 1`.
//!
//! ```
//! use softdyn_scene::{Overrides, Scene};
//! let scene = Scene::from_toml_str("s.toml", "[material]\nh0 = 1e-2\n").unwrap();
//! assert_eq!(scene.material.kappa, 1e-3); // Table II default
//! let o = Overrides { n: Some(500), ..Overrides::default() };
//! let scene = o.apply(&scene).unwrap();
//! assert_eq!((scene.system.n, scene.material.h0), (500, 1e-2));
//! let err = Scene::from_toml_str("s.toml", "[material]\nh0 = -1\n").unwrap_err();
//! assert_eq!(err.to_string(), "s.toml:2:6: material.h0 must be positive, got -1");
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod atomic;
mod error;
mod load;
mod overrides;
pub mod preset;
pub mod run_folder;
mod scene;
mod snapshot;

pub use atomic::{commit_temp, temp_path_beside, write_atomic_bytes, write_atomic_with};
pub use error::{Position, SceneError, StateError, ValidationError};
pub use load::PRESET_KEYS;
pub use overrides::Overrides;
pub use preset::{
    ADAPTIVE, ContactScheme, FAITHFUL, FAST, NumericsPreset, OVERDAMPED, ParticleScheme, Preset,
};
pub use scene::{
    ADAPTIVE_DT_MAX_OVER_TM, ADAPTIVE_DT_MIN_FRACTION, MAX_CELL_ELONGATION, MAX_PACKING_FRACTION,
    Material, Modes, Numerics, OVERDAMPED_EXPLICIT_MAX_DT_OVER_TM, Prepare, Protocol, ProtocolKind,
    SCENE_FORMAT_VERSION, Scene, SizeDistribution, System, TYPICAL_PACKING_FRACTION,
};
pub use snapshot::{
    CellRecord, MultistepRecord, PairRecord, ParticleRecord, ProgressRecord, SOFTDYN_VERSION,
    STATE_FORMAT, STATE_FORMAT_VERSION, Snapshot, StateKind, StepControlRecord, TrackedPairRecord,
};

/// The complete commented default scene (`softdyn scene --default`): every key with its
/// meaning, units and default. It parses to exactly [`Scene::default()`] (a test guards this).
pub fn default_scene_toml() -> &'static str {
    include_str!("default_scene.toml")
}
