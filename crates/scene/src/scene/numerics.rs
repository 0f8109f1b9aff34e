//! `[numerics]`: schemes, time step, cut-off, Verlet skin and the preset they follow.

use serde::{Deserialize, Serialize};

use crate::preset::{ContactScheme, FAST, ParticleScheme, Preset};

/// `[numerics]`: integration schemes, time step, cut-off, neighbour-list skin.
///
/// `preset` names a set of the numerical choices (schemes, `dt_over_tm`, `skin`, `tolerance`; see
/// [`crate::preset`]). In a scene file, a key the preset controls may be left out (the preset
/// gives it) or repeated with the preset's value; any other value is an error unless
/// `preset = "custom"`. Command-line overrides of those keys switch the preset to `custom`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Numerics {
    /// Preset the numerics follow; default `fast` (the paper's Delta to 0.22 % for about 1/100
    /// of the CPU, `docs/accuracy.md`; `faithful` is the paper's own numerics).
    pub preset: Preset,
    /// Particle integration scheme; default the `fast` preset's (`scaled`); paper:
    /// predictor-corrector (`gear`).
    pub particle_scheme: ParticleScheme,
    /// Contact-state update; default the `fast` preset's (`implicit`); paper: `explicit` Euler.
    pub contact_scheme: ContactScheme,
    /// Time step over the Maxwell time, `dt = dt_over_tm * t_M`, `t_M = kappa / (3 pi)`;
    /// default the `fast` preset's (`40`); paper: `0.2` (`dt = t_M / 5`).
    pub dt_over_tm: f64,
    /// Interaction cut-off on the surface separation, `r - (R_i + R_j) < cutoff` (absolute
    /// length, in `d`), for entering and leaving; paper: `0.25`.
    pub cutoff: f64,
    /// Verlet-list skin (length, in `d`): pairs within `cutoff + skin` are listed, the list is
    /// rebuilt before any particle moves by `skin / 2`. Changes the cost only.
    pub skin: f64,
    /// The adaptive step's tolerance: the largest local error of a step, of a particle's
    /// displacement (units of `d`) and of the cell's strain (`docs/model.md`, "The adaptive
    /// step"); absent (the default): a fixed step `dt_over_tm`. With it, `dt_over_tm` is the
    /// first step and a hundredth of it the smallest. Overdamped particles only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// The adaptive step's largest step over the Maxwell time; default
    /// [`ADAPTIVE_DT_MAX_OVER_TM`] (a step of about a `t_St`). Only with `tolerance`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dt_max_over_tm: Option<f64>,
    /// Order of the massless (overdamped) step in time: `1`, backward Euler (the default,
    /// absent), or `2`, the two-step backward differentiation formula with a variable step
    /// (`docs/model.md`, "The second-order massless step"; the normal mode alone).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub order: Option<u32>,
}

/// The largest adaptive step over the Maxwell time when `numerics.dt_max_over_tm` is not given:
/// `1e4 t_M`, about `1.1 t_St` at `kappa = 1e-3`.
pub const ADAPTIVE_DT_MAX_OVER_TM: f64 = 1e4;

/// The smallest adaptive step relative to the first (`numerics.dt_over_tm`).
pub const ADAPTIVE_DT_MIN_FRACTION: f64 = 1e-2;

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            preset: Preset::Fast,
            particle_scheme: FAST.particle_scheme,
            contact_scheme: FAST.contact_scheme,
            dt_over_tm: FAST.dt_over_tm,
            cutoff: 0.25,
            skin: FAST.skin,
            tolerance: FAST.tolerance,
            dt_max_over_tm: None,
            order: None,
        }
    }
}

impl Numerics {
    /// The adaptive step's bounds `(dt_min, dt_max)` over the Maxwell time, when `tolerance`
    /// is set: a hundredth of the first step, and `dt_max_over_tm` (default
    /// [`ADAPTIVE_DT_MAX_OVER_TM`], never below the first step).
    pub fn adaptive_bounds_over_tm(&self) -> Option<(f64, f64)> {
        self.tolerance.map(|_| {
            let max = self.dt_max_over_tm.unwrap_or(ADAPTIVE_DT_MAX_OVER_TM);
            (
                self.dt_over_tm * ADAPTIVE_DT_MIN_FRACTION,
                max.max(self.dt_over_tm),
            )
        })
    }

    /// Set the preset and the four values it prescribes (`custom` only changes the name).
    pub fn set_preset(&mut self, preset: Preset) {
        self.preset = preset;
        if let Some(p) = preset.values() {
            self.particle_scheme = p.particle_scheme;
            self.contact_scheme = p.contact_scheme;
            self.dt_over_tm = p.dt_over_tm;
            self.skin = p.skin;
            self.tolerance = p.tolerance;
        }
    }

    /// Keys (below `numerics.`) whose values differ from what `preset` prescribes; empty for
    /// `custom` or a consistent scene.
    pub fn preset_mismatches(&self) -> Vec<&'static str> {
        let Some(p) = self.preset.values() else {
            return Vec::new();
        };
        let mut out = Vec::new();
        if self.particle_scheme != p.particle_scheme {
            out.push("particle_scheme");
        }
        if self.contact_scheme != p.contact_scheme {
            out.push("contact_scheme");
        }
        if self.dt_over_tm.to_bits() != p.dt_over_tm.to_bits() {
            out.push("dt_over_tm");
        }
        if self.skin.to_bits() != p.skin.to_bits() {
            out.push("skin");
        }
        if self.tolerance.map(f64::to_bits) != p.tolerance.map(f64::to_bits) {
            out.push("tolerance");
        }
        out
    }
}
