//! The scene: every parameter of a simulation, with the paper's Table II as defaults.
//!
//! Units are those of `docs/model.md`: lengths in the (number-mean) particle diameter `d = 1`,
//! stresses in the confining stress `P = 1`, times in the Stokes time `t_St = 3 pi eta / P = 1`.
//!
//! One file per table of the scene file (`material`, `modes`, `system`, `numerics`, `protocol`,
//! `prepare`); the checks of a scene, its remarks and the estimate of its cell each have their
//! own module. Reading a scene from TOML is `crate::load`.

use serde::{Deserialize, Serialize};

use crate::preset::Preset;

mod cell;
mod material;
mod modes;
mod numerics;
mod prepare;
mod protocol;
mod system;
mod text;
mod validate;
mod warnings;

pub use material::{Material, SizeDistribution};
pub use modes::Modes;
pub use numerics::{ADAPTIVE_DT_MAX_OVER_TM, ADAPTIVE_DT_MIN_FRACTION, Numerics};
pub use prepare::Prepare;
pub use protocol::{Protocol, ProtocolKind};
pub use system::System;
pub(crate) use text::num;

/// Version of the scene format this build reads and writes (the top-level key `version`).
pub const SCENE_FORMAT_VERSION: u32 = 1;

/// Packing fraction a prepared packing typically reaches (measured at N = 1000: 0.49 at
/// `h0 = 0.1 d`, 0.65 at `2e-3 d`): the estimate of the compressed cell's shape,
/// [`Scene::prepare_warnings`].
pub const TYPICAL_PACKING_FRACTION: f64 = 0.6;

/// Upper bound of the packing fraction a prepared packing reaches (random close packing of the
/// polydisperse spheres is ~0.64-0.65): the cell compressed to it is the smallest `prepare` can
/// end with, and [`Scene::check_preparable`] refuses a scene whose such cell could not hold
/// twice the interaction range.
pub const MAX_PACKING_FRACTION: f64 = 0.66;

/// Largest ratio between two sides of the expected compressed cell that
/// [`Scene::prepare_warnings`] accepts without a remark.
pub const MAX_CELL_ELONGATION: f64 = 1.25;

/// Largest `numerics.dt_over_tm` accepted for the overdamped particle scheme with the explicit
/// contact update (the paper's `dt = t_M / 5` is well inside it; the implicit update has no
/// such bound).
pub const OVERDAMPED_EXPLICIT_MAX_DT_OVER_TM: f64 = 1.0;

/// A complete simulation scene: material, modes, system size, numerics and protocols.
///
/// Every key has a default ([`Default`]) equal to the paper's Table II (and its Fig. 2b/3 value
/// `h0 = 2e-3 d`); [`default_scene_toml`](crate::default_scene_toml) is the same scene as a
/// commented TOML file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scene {
    /// Scene format version; must be [`SCENE_FORMAT_VERSION`].
    pub version: u32,
    /// `[material]`: particle and liquid properties.
    pub material: Material,
    /// `[modes]`: which contact modes are modelled.
    pub modes: Modes,
    /// `[system]`: size, seed and initial configuration.
    pub system: System,
    /// `[numerics]`: schemes, time step, cut-off, Verlet skin, preset.
    pub numerics: Numerics,
    /// `[protocol]`: the experiment of a shear run (the creep test by default).
    pub protocol: Protocol,
    /// `[prepare]`: when the compressed packing counts as static.
    pub prepare: Prepare,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            version: SCENE_FORMAT_VERSION,
            material: Material::default(),
            modes: Modes::default(),
            system: System::default(),
            numerics: Numerics::default(),
            protocol: Protocol::default(),
            prepare: Prepare::default(),
        }
    }
}

/// The knobs of [`Scene::demo`], in one place to tune.
mod demo {
    /// Number of particles: enough for a few layers in every direction.
    pub const N: usize = 150;
    /// Steric length: large, so the creep phase lasts a few `t_St` only (Delta ~ 3 t_sep,
    /// `t_sep = ln(h_sep / h0) / 2` in the Poiseuille regime).
    pub const H0: f64 = 5e-2;
    /// Shear stress over `P`.
    pub const TAU: f64 = 0.5;
    /// Longest run, in `t_St`.
    pub const T_MAX: f64 = 40.0;
    /// Stop once the material has clearly flowed.
    pub const STOP_STRAIN: f64 = 2.0;
    /// Coarser series than the default: 50 rows per `t_St`, plenty for the two-line fit.
    pub const SAMPLE_EVERY: f64 = 0.02;
    /// Checkpoint every 2 t_St (a few seconds of wall time), so a killed demo can resume.
    pub const CHECKPOINT_EVERY: f64 = 2.0;
}

impl Scene {
    /// The small embedded scene of `softdyn run`: `N = 150`, `h0 = 5e-2 d`, `tau = 0.5 P`, the
    /// `fast` numerics preset; the default elsewhere (paper values, and the default loose box
    /// `[1, 2, 1]`, which compresses to a near cube). Meant to go from nothing to a Delta in
    /// seconds on 2 cores (4-7 s warm); its numbers are the constants of the private `demo`
    /// module of this file.
    pub fn demo() -> Scene {
        let mut s = Scene::default();
        s.system.n = demo::N;
        s.material.h0 = demo::H0;
        s.protocol.tau = demo::TAU;
        s.protocol.t_max = demo::T_MAX;
        s.protocol.stop_strain = demo::STOP_STRAIN;
        s.protocol.sample_every = demo::SAMPLE_EVERY;
        s.protocol.checkpoint_every = demo::CHECKPOINT_EVERY;
        s.numerics.set_preset(Preset::Fast);
        s
    }

    /// Time step `dt = dt_over_tm * t_M` in `t_St` (`t_M = kappa / (3 pi)`).
    pub fn dt(&self) -> f64 {
        self.numerics.dt_over_tm * self.material.t_m()
    }

    /// Largest centre distance at which a pair is kept in the Verlet list:
    /// `d_max + cutoff + skin` (a pair interacts while `r - (R_i + R_j) < cutoff`).
    pub fn interaction_range(&self) -> f64 {
        self.material.size_distribution.max_diameter() + self.numerics.cutoff + self.numerics.skin
    }
}
