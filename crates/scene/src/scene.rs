//! The scene: every parameter of a simulation, with the paper's Table II as defaults.
//!
//! Units are those of MODEL.md: lengths in the (number-mean) particle diameter `d = 1`, stresses
//! in the confining stress `P = 1`, times in the Stokes time `t_St = 3 pi eta / P = 1`.

use serde::{Deserialize, Serialize};

use crate::error::ValidationError;
use crate::preset::{ContactScheme, FAITHFUL, ParticleScheme, Preset};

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
    /// `[protocol]`: the creep test (step of shear stress at constant normal stress).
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

/// `[material]`: the reduced material parameters of the paper's Table II.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// Reduced confining stress `kappa = P / E` (so `E = 1 / kappa`); paper: `1e-3`.
    pub kappa: f64,
    /// Steric length `h0 / d`: the gap at which the steric repulsion equals `F_conf = P d_ij^2`,
    /// `F_dir = F_conf (h / h0)^(-alpha)`; paper: `8e-4 .. 1e-1`, default `2e-3` (Figs. 2b, 3).
    pub h0: f64,
    /// Exponent `alpha` of the steric repulsion `(h / h0)^(-alpha)`; paper: `8`.
    pub alpha: f64,
    /// Inertial time over Stokes time, `t_i / t_St`; the mass of a particle of diameter `d` is
    /// `m = (t_i / t_St)^2` in reduced units; paper: `0.1`. `0` (massless particles: bubbles,
    /// droplets, the paper's Table I) needs `numerics.particle_scheme = "overdamped"`, which
    /// needs it.
    pub ti: f64,
    /// Distribution of the particle diameters (the paper does not state its own).
    pub size_distribution: SizeDistribution,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            kappa: 1e-3,
            h0: 2e-3,
            alpha: 8.0,
            ti: 0.1,
            size_distribution: SizeDistribution::default(),
        }
    }
}

impl Material {
    /// Maxwell time `t_M = eta / E = kappa / (3 pi)` in units of `t_St` (with `eta = 1/(3 pi)`,
    /// `E = 1/kappa`): the shortest time scale, which sets the time step.
    pub fn t_m(&self) -> f64 {
        self.kappa / (3.0 * std::f64::consts::PI)
    }
}

/// Distribution of particle diameters, table `[material.size_distribution]`, tagged by `kind`.
///
/// The unit of length `d = 1` is the number-mean diameter in every variant, so `h0`, the
/// cut-off and the box are measured in it whatever the spread.
///
/// The paper does not say which sizes it used. The default is [`SizeDistribution::Uniform`] with
/// `half_width = 0.2`: diameters uniform in `[0.8, 1.2]`, a polydispersity (standard deviation
/// over mean) of `0.2 / sqrt(3) = 11.5 %`. Monodisperse spheres crystallise readily in 3D when
/// compressed slowly or sheared; a spread above ~8-10 % suppresses it (Pusey's terminal
/// polydispersity for hard-sphere crystals is ~12 %), and a single peak keeps every pair's
/// harmonic-mean diameter `d_ij` within `[0.8, 1.2]`, close to the paper's `d`, so that `h0` and
/// the cut-off keep their meaning for every pair. The classic alternative, a 50:50 bidisperse
/// mixture of size ratio 1.4, is available as [`SizeDistribution::Bidisperse`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum SizeDistribution {
    /// All diameters equal to `d = 1`. Beware: a monodisperse 3D packing crystallises (ordered
    /// layers slide past each other under shear); use it for tests and two-body checks only.
    Monodisperse,
    /// Diameters uniform in `[1 - half_width, 1 + half_width]`; polydispersity
    /// `half_width / sqrt(3)`. Default `half_width = 0.2` (11.5 %).
    Uniform {
        /// Half width `w` of the diameter interval, in `d`; `0 <= w <= 0.5`.
        #[serde(default = "default_half_width")]
        half_width: f64,
    },
    /// Two sizes `d_s` and `d_l = ratio d_s` with number fraction `small_fraction` of small ones,
    /// scaled so that the number-mean diameter is 1: `d_s = 1 / (f + (1 - f) ratio)`.
    Bidisperse {
        /// Size ratio `d_l / d_s`, `1 <= ratio <= 3`; default 1.4.
        #[serde(default = "default_ratio")]
        ratio: f64,
        /// Number fraction `f` of small particles, `0 <= f <= 1`; default 0.5.
        #[serde(default = "default_small_fraction")]
        small_fraction: f64,
    },
}

fn default_half_width() -> f64 {
    0.2
}
fn default_ratio() -> f64 {
    1.4
}
fn default_small_fraction() -> f64 {
    0.5
}

impl Default for SizeDistribution {
    fn default() -> Self {
        SizeDistribution::Uniform {
            half_width: default_half_width(),
        }
    }
}

impl SizeDistribution {
    /// The diameter at cumulative number fraction `u` in `[0, 1]` (the inverse distribution
    /// function): uniform `1 + w (2u - 1)`; bidisperse `d_s` for `u < f`, else `d_l`.
    /// `u` outside `[0, 1]` is clamped.
    pub fn quantile(&self, u: f64) -> f64 {
        let u = if u.is_nan() { 0.5 } else { u.clamp(0.0, 1.0) };
        match *self {
            SizeDistribution::Monodisperse => 1.0,
            SizeDistribution::Uniform { half_width } => 1.0 + half_width * (2.0 * u - 1.0),
            SizeDistribution::Bidisperse {
                ratio,
                small_fraction,
            } => {
                let (ds, dl) = bidisperse_sizes(ratio, small_fraction);
                if u < small_fraction { ds } else { dl }
            }
        }
    }

    /// `n` diameters drawn deterministically at the mid-quantiles `quantile((k + 1/2) / n)`,
    /// `k = 0..n`, in increasing order: the sampled distribution is as close to the target as `n`
    /// allows (exact mean 1 for uniform and monodisperse). Positions are random, so the order
    /// carries no information; shuffle with your own generator if you need to.
    pub fn diameters(&self, n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| self.quantile((k as f64 + 0.5) / n as f64))
            .collect()
    }

    /// Smallest diameter the distribution produces.
    pub fn min_diameter(&self) -> f64 {
        self.quantile(0.0)
    }

    /// Largest diameter the distribution produces.
    pub fn max_diameter(&self) -> f64 {
        self.quantile(1.0)
    }

    /// Polydispersity: standard deviation of the diameter over its mean (= 1):
    /// uniform `w / sqrt(3)`; bidisperse `sqrt(f d_s^2 + (1 - f) d_l^2 - 1)`; monodisperse 0.
    pub fn polydispersity(&self) -> f64 {
        match *self {
            SizeDistribution::Monodisperse => 0.0,
            SizeDistribution::Uniform { half_width } => half_width / 3f64.sqrt(),
            SizeDistribution::Bidisperse {
                ratio,
                small_fraction: f,
            } => {
                let (ds, dl) = bidisperse_sizes(ratio, f);
                (f * ds * ds + (1.0 - f) * dl * dl - 1.0).max(0.0).sqrt()
            }
        }
    }

    /// The scene-file name of the variant (`monodisperse`, `uniform`, `bidisperse`).
    pub fn kind(&self) -> &'static str {
        match self {
            SizeDistribution::Monodisperse => "monodisperse",
            SizeDistribution::Uniform { .. } => "uniform",
            SizeDistribution::Bidisperse { .. } => "bidisperse",
        }
    }
}

/// `(d_s, d_l)` of a bidisperse mixture with number-mean diameter 1:
/// `d_s = 1 / (f + (1 - f) ratio)`, `d_l = ratio d_s`.
fn bidisperse_sizes(ratio: f64, f: f64) -> (f64, f64) {
    let ds = 1.0 / (f + (1.0 - f) * ratio);
    (ds, ratio * ds)
}

/// `[modes]`: which relative motions of a pair are modelled (MODEL.md, "Modes"). The normal
/// mode (squeeze flow, steric repulsion, normal deflection) is always on.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Modes {
    /// Tangential deflection and Couette sliding friction (tangential part of `delta`).
    pub sliding: bool,
    /// Particle spins, and the relative rotation `theta` of each pair with its torques.
    pub rotation: bool,
}

impl Default for Modes {
    fn default() -> Self {
        Modes {
            sliding: true,
            rotation: true,
        }
    }
}

/// `[system]`: how many particles, the random seed and the loose starting configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct System {
    /// Number of particles `N`; paper: 1000.
    pub n: usize,
    /// Seed of the random initial configuration (`0 ..= 2^63 - 1`, TOML integers are signed).
    pub seed: u64,
    /// Packing fraction of the random loose start, before compression by `P`; default 0.3.
    pub initial_packing_fraction: f64,
    /// Shape of the loose initial box, `Lx : H : Lz` (flow : gradient : vorticity). Only the
    /// ratios count; the size follows from `n` and the packing fraction. `prepare` compresses
    /// `H` only, by `phi0 / phi` (`phi` ~0.49 at `h0 = 0.1` to ~0.65 at `h0 <= 2e-3` at the
    /// end), so the default `[1, 2, 1]` with `phi0 = 0.3` ends as a near cube (`H / Lx`
    /// ~0.92-1.22); a loose cube would end as a slab about half as thick as wide.
    pub aspect: [f64; 3],
}

impl Default for System {
    fn default() -> Self {
        System {
            n: 1000,
            seed: 1,
            initial_packing_fraction: 0.3,
            aspect: [1.0, 2.0, 1.0],
        }
    }
}

/// `[numerics]`: integration schemes, time step, cut-off, neighbour-list skin.
///
/// `preset` names a set of the four numerical choices (schemes, `dt_over_tm`, `skin`; see
/// [`crate::preset`]). In a scene file, a key the preset controls may be left out (the preset
/// gives it) or repeated with the preset's value; any other value is an error unless
/// `preset = "custom"`. Command-line overrides of those keys switch the preset to `custom`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Numerics {
    /// Preset the numerics follow; default `faithful` (the paper's).
    pub preset: Preset,
    /// Particle integration scheme; paper: predictor-corrector (`gear`).
    pub particle_scheme: ParticleScheme,
    /// Contact-state update; paper: `explicit` Euler.
    pub contact_scheme: ContactScheme,
    /// Time step over the Maxwell time, `dt = dt_over_tm * t_M`, `t_M = kappa / (3 pi)`;
    /// paper: `0.2` (`dt = t_M / 5`).
    pub dt_over_tm: f64,
    /// Interaction cut-off on the surface separation, `r - (R_i + R_j) < cutoff` (absolute
    /// length, in `d`), for entering and leaving; paper: `0.25`.
    pub cutoff: f64,
    /// Verlet-list skin (length, in `d`): pairs within `cutoff + skin` are listed, the list is
    /// rebuilt before any particle moves by `skin / 2`. Changes the cost only.
    pub skin: f64,
}

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            preset: Preset::Faithful,
            particle_scheme: FAITHFUL.particle_scheme,
            contact_scheme: FAITHFUL.contact_scheme,
            dt_over_tm: FAITHFUL.dt_over_tm,
            cutoff: 0.25,
            skin: FAITHFUL.skin,
        }
    }
}

impl Numerics {
    /// Set the preset and the four values it prescribes (`custom` only changes the name).
    pub fn set_preset(&mut self, preset: Preset) {
        self.preset = preset;
        if let Some(p) = preset.values() {
            self.particle_scheme = p.particle_scheme;
            self.contact_scheme = p.contact_scheme;
            self.dt_over_tm = p.dt_over_tm;
            self.skin = p.skin;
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
        out
    }
}

/// `[protocol]`: the creep test of the paper's Sec. IV, and when a run stops.
///
/// Applied shear stress `tau(t) = tau_f (1 - exp(-t / (beta t_St)))` at constant normal stress
/// `P`, with `tau_f = tau P`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Protocol {
    /// Final shear stress over normal stress, `tau_f / P`; paper: `0.05 .. 1`, default 0.5.
    pub tau: f64,
    /// Rise time of the shear stress in `t_St`, the `beta` of `tau(t)`; paper: 1 (also 0.5, 2).
    pub beta: f64,
    /// Longest simulated time of a shear run, in `t_St`; default 200.
    pub t_max: f64,
    /// Interval between rows of `series.csv`, in `t_St` (row k at `t = k sample_every`);
    /// default 0.01.
    pub sample_every: f64,
    /// The run stops once the shear strain `gamma` reaches this value; default 3 (300 %).
    pub stop_strain: f64,
    /// Arrest threshold on the strain rate, in `1/t_St`: the run stops as arrested when, after
    /// the ramp (`t > 5 beta`), the mean rate over the last `arrest_window`,
    /// `(gamma(t) - gamma(t - arrest_window)) / arrest_window`, is below it. 0 disables
    /// detection. Default `1e-5`, well below the slowest creep rates of the paper's Fig. 2.
    pub arrest_rate: f64,
    /// Length of the arrest-detection window, in `t_St`; default 20.
    pub arrest_window: f64,
    /// Interval between checkpoints of a shear run, in simulated time `t_St` (simulated, not
    /// wall, time so that checkpoints and resumed runs are deterministic); default 10.
    pub checkpoint_every: f64,
}

impl Default for Protocol {
    fn default() -> Self {
        Protocol {
            tau: 0.5,
            beta: 1.0,
            t_max: 200.0,
            sample_every: 0.01,
            stop_strain: 3.0,
            arrest_rate: 1e-5,
            arrest_window: 20.0,
            checkpoint_every: 10.0,
        }
    }
}

impl Protocol {
    /// Applied shear stress over `P` at time `t` (in `t_St`):
    /// `tau(t) = tau_f (1 - exp(-t / beta))`, zero for `t <= 0`.
    pub fn tau_at(&self, t: f64) -> f64 {
        if t <= 0.0 {
            0.0
        } else {
            -self.tau * (-t / self.beta).exp_m1()
        }
    }
}

/// `[prepare]`: the thresholds below which a packing compressed by `P` counts as static. All
/// three must hold at once.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Prepare {
    /// Mean kinetic energy per particle, `(1/N) sum_i (m_i |v'_i|^2 + J_i |Omega_i|^2) / 2`, in
    /// `P d^3`; default `1e-8` (an rms velocity ~`1.4e-3 d / t_St` at `m = 0.01`, a tenth of the
    /// slowest creep rates of interest: a dense soft packing keeps ageing slowly below that).
    pub max_kinetic_energy: f64,
    /// Relative rate of the cell height, `|dH/dt| / H`, in `1/t_St`; default `1e-4`.
    pub max_height_rate: f64,
    /// Relative normal-stress error `|p_yy - P| / P` with `p_yy = -sigma_yy`; default `1e-2`.
    pub max_stress_error: f64,
    /// Give up (with an error) if the packing is not static after this simulated time, in
    /// `t_St`; default 2000.
    pub max_time: f64,
}

impl Default for Prepare {
    fn default() -> Self {
        Prepare {
            max_kinetic_energy: 1e-8,
            max_height_rate: 1e-4,
            max_stress_error: 1e-2,
            max_time: 2000.0,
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
    /// about a minute on 2 cores; its numbers are the constants of the private `demo` module of
    /// this file.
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

    /// Initial box `[Lx, H, Lz]` (in `d`) holding the `n` diameters of
    /// [`SizeDistribution::diameters`] at the initial packing fraction `phi0`, with the shape of
    /// `system.aspect`: `Lx H Lz = sum_i (pi/6) d_i^3 / phi0`.
    pub fn initial_box(&self) -> [f64; 3] {
        let n = self.system.n;
        let dist = &self.material.size_distribution;
        let volume: f64 = (0..n)
            .map(|k| {
                let d = dist.quantile((k as f64 + 0.5) / n as f64);
                std::f64::consts::PI / 6.0 * d * d * d
            })
            .sum();
        let total = volume / self.system.initial_packing_fraction;
        let [ax, ay, az] = self.system.aspect;
        let s = (total / (ax * ay * az)).cbrt();
        [ax * s, ay * s, az * s]
    }

    /// The cell `[Lx, H, Lz]` (in `d`) that `prepare` makes of [`Scene::initial_box`] if the
    /// packing ends at `packing_fraction`: only `H` moves, to `H phi0 / packing_fraction`.
    pub fn compressed_box(&self, packing_fraction: f64) -> [f64; 3] {
        let [lx, h, lz] = self.initial_box();
        [
            lx,
            h * self.system.initial_packing_fraction / packing_fraction,
            lz,
        ]
    }

    /// The `system.aspect` whose loose box compresses to a cube at
    /// [`TYPICAL_PACKING_FRACTION`]: `[1, phi_typical / phi0, 1]` (`[1, 2, 1]` at `phi0 = 0.3`).
    pub fn cubic_aspect(&self) -> [f64; 3] {
        [
            1.0,
            TYPICAL_PACKING_FRACTION / self.system.initial_packing_fraction,
            1.0,
        ]
    }

    /// True when the cell compressed to [`MAX_PACKING_FRACTION`] (the smallest `prepare` can
    /// end with) has every side above twice the interaction range.
    fn compressed_cell_fits(&self) -> bool {
        let side = self
            .compressed_box(MAX_PACKING_FRACTION)
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        side > 2.0 * self.interaction_range()
    }

    /// The smallest `system.n` (at most 10^7) that [`Scene::check_preparable`] accepts with
    /// every other key of this scene (aspect, `phi0`, size distribution, cut-off, skin), or
    /// `None` if none does. The volume of the `n` mid-quantile diameters grows with `n`, so the
    /// sides do too: an exponential search from the scene's own `n`, then a bisection.
    pub fn smallest_preparable_n(&self) -> Option<usize> {
        const MAX_N: usize = 10_000_000;
        let mut s = self.clone();
        let mut fits = |n: usize| {
            s.system.n = n;
            s.compressed_cell_fits()
        };
        let mut hi = self.system.n.clamp(2, MAX_N);
        // Invariant: fits(hi) (once found) and not fits(lo); n = 1 is never a packing.
        let mut lo = 1;
        if fits(hi) {
            while hi > 2 {
                let mid = (hi / 2).max(2);
                if fits(mid) {
                    hi = mid;
                } else {
                    lo = mid;
                    break;
                }
            }
        } else {
            loop {
                if hi == MAX_N {
                    return None;
                }
                lo = hi;
                hi = (hi * 2).min(MAX_N);
                if fits(hi) {
                    break;
                }
            }
        }
        // Now fits(hi) and not fits(lo), lo < hi.
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if fits(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Some(hi)
    }

    /// The check `prepare` makes before any simulation: the cell compressed to
    /// [`MAX_PACKING_FRACTION`] (only `H` moves) must keep every side above twice the
    /// interaction range, or the compression would fail on the way. The error names
    /// `system.n` and `system.aspect`, the estimated cell, the required length and the smallest
    /// `n` that fits ([`Scene::smallest_preparable_n`]). Not part of [`Scene::validate`]: an
    /// existing packing or checkpoint is judged by its own cell, not by this estimate.
    pub fn check_preparable(&self) -> Result<(), ValidationError> {
        if self.compressed_cell_fits() {
            return Ok(());
        }
        let [lx, h, lz] = self.compressed_box(MAX_PACKING_FRACTION);
        Err(ValidationError::new(
            "system.n",
            format!(
                "= {} is too small for this scene's cell: prepare compresses the loose box \
                 (system.aspect = {}, initial packing fraction {}) along y only, to about \
                 {} x {} x {} d at packing fraction {MAX_PACKING_FRACTION} (the densest it \
                 reaches), and every side of the cell must exceed twice the interaction range, \
                 2 (d_max + cutoff + skin) = {} d; {}",
                self.system.n,
                aspect_text(self.system.aspect),
                num(self.system.initial_packing_fraction),
                approx(lx),
                approx(h),
                approx(lz),
                approx(2.0 * self.interaction_range()),
                self.smallest_n_hint()
            ),
        ))
    }

    /// "the smallest N that fits ... is K: raise system.n ...", for the box-size errors.
    fn smallest_n_hint(&self) -> String {
        match self.smallest_preparable_n() {
            Some(k) => format!(
                "the smallest N that fits with this aspect and size distribution is {k}: \
                 raise system.n to at least {k}, or change system.aspect"
            ),
            None => "no N up to 10000000 fits: change system.aspect".to_string(),
        }
    }

    /// Semantic checks of every key and of the keys against each other; the first problem found
    /// is returned. Called by the loaders and after overrides.
    pub fn validate(&self) -> Result<(), ValidationError> {
        if self.version != SCENE_FORMAT_VERSION {
            return Err(ValidationError::new(
                "version",
                format!(
                    "must be {SCENE_FORMAT_VERSION} (the scene format this softdyn reads), got {}",
                    self.version
                ),
            ));
        }
        self.validate_material()?;
        self.validate_system()?;
        self.validate_numerics()?;
        self.validate_protocol()?;
        self.validate_prepare()?;
        self.validate_cross()
    }

    fn validate_material(&self) -> Result<(), ValidationError> {
        let m = &self.material;
        interval(
            "material.kappa",
            m.kappa,
            Open(0.0),
            Closed(0.1),
            "kappa = P/E: the model assumes small elastic deformations; paper: 1e-3",
        )?;
        positive("material.h0", m.h0)?;
        interval(
            "material.alpha",
            m.alpha,
            Open(1.0),
            Closed(100.0),
            "the steric energy F_conf h0/(alpha-1) (h/h0)^(1-alpha) needs alpha > 1; paper: 8",
        )?;
        interval(
            "material.ti",
            m.ti,
            Closed(0.0),
            Closed(1.0),
            "the model needs t_i <= t_St, viscous dynamics (0: massless particles); paper: 0.1",
        )?;
        match m.size_distribution {
            SizeDistribution::Monodisperse => {}
            SizeDistribution::Uniform { half_width } => interval(
                "material.size_distribution.half_width",
                half_width,
                Closed(0.0),
                Closed(0.5),
                "diameters 1 +- half_width must stay positive and within a factor 3",
            )?,
            SizeDistribution::Bidisperse {
                ratio,
                small_fraction,
            } => {
                interval(
                    "material.size_distribution.ratio",
                    ratio,
                    Closed(1.0),
                    Closed(3.0),
                    "d_large / d_small; beyond 3 small particles rattle through the large ones' cages",
                )?;
                interval(
                    "material.size_distribution.small_fraction",
                    small_fraction,
                    Closed(0.0),
                    Closed(1.0),
                    "a number fraction",
                )?;
            }
        }
        Ok(())
    }

    fn validate_system(&self) -> Result<(), ValidationError> {
        let s = &self.system;
        if !(2..=10_000_000).contains(&s.n) {
            return Err(ValidationError::new(
                "system.n",
                format!(
                    "must be in 2 ..= 10000000 (number of particles), got {}",
                    s.n
                ),
            ));
        }
        if s.seed > i64::MAX as u64 {
            return Err(ValidationError::new(
                "system.seed",
                format!(
                    "must be at most 2^63 - 1 = {} (TOML integers are signed 64-bit), got {}",
                    i64::MAX,
                    s.seed
                ),
            ));
        }
        interval(
            "system.initial_packing_fraction",
            s.initial_packing_fraction,
            Open(0.0),
            Closed(0.5),
            "the start is a loose random configuration, well below random close packing ~0.64",
        )?;
        for a in s.aspect {
            finite("system.aspect", a)?;
            if a <= 0.0 {
                return Err(ValidationError::new(
                    "system.aspect",
                    format!(
                        "must hold three positive ratios Lx : H : Lz, got {:?}",
                        s.aspect
                    ),
                ));
            }
        }
        let (lo, hi) = s
            .aspect
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), &a| {
                (lo.min(a), hi.max(a))
            });
        if hi / lo > 20.0 {
            return Err(ValidationError::new(
                "system.aspect",
                format!(
                    "must not be more elongated than 20 : 1 (a slab that thin has no bulk), got {:?}",
                    s.aspect
                ),
            ));
        }
        Ok(())
    }

    fn validate_numerics(&self) -> Result<(), ValidationError> {
        let n = &self.numerics;
        positive("numerics.dt_over_tm", n.dt_over_tm)?;
        interval(
            "numerics.cutoff",
            n.cutoff,
            Open(0.0),
            Closed(1.0),
            "surface-to-surface cut-off in d (no long-range hydrodynamics); paper: 0.25",
        )?;
        interval(
            "numerics.skin",
            n.skin,
            Open(0.0),
            Closed(1.0),
            "Verlet-list skin in d",
        )?;
        Ok(())
    }

    fn validate_protocol(&self) -> Result<(), ValidationError> {
        let p = &self.protocol;
        non_negative("protocol.tau", p.tau)?;
        positive("protocol.beta", p.beta)?;
        positive("protocol.t_max", p.t_max)?;
        positive("protocol.sample_every", p.sample_every)?;
        positive("protocol.stop_strain", p.stop_strain)?;
        non_negative("protocol.arrest_rate", p.arrest_rate)?;
        positive("protocol.arrest_window", p.arrest_window)?;
        positive("protocol.checkpoint_every", p.checkpoint_every)?;
        Ok(())
    }

    fn validate_prepare(&self) -> Result<(), ValidationError> {
        let p = &self.prepare;
        positive("prepare.max_kinetic_energy", p.max_kinetic_energy)?;
        positive("prepare.max_height_rate", p.max_height_rate)?;
        interval(
            "prepare.max_stress_error",
            p.max_stress_error,
            Open(0.0),
            Open(1.0),
            "a relative error |p_yy - P| / P",
        )?;
        positive("prepare.max_time", p.max_time)?;
        Ok(())
    }

    fn validate_cross(&self) -> Result<(), ValidationError> {
        let (m, n, p) = (&self.material, &self.numerics, &self.protocol);
        if m.h0 >= n.cutoff {
            return Err(ValidationError::new(
                "material.h0",
                format!(
                    "must be smaller than numerics.cutoff = {} (a pair entering the cut-off would \
                     start with a steric force above F_conf), got {}",
                    num(n.cutoff),
                    num(m.h0)
                ),
            ));
        }
        let overdamped = n.particle_scheme == ParticleScheme::Overdamped;
        if overdamped && m.ti != 0.0 {
            return Err(ValidationError::new(
                "numerics.particle_scheme",
                format!(
                    "= \"overdamped\" models massless particles and needs material.ti = 0, got \
                     material.ti = {}: set material.ti = 0 (--ti 0), or choose an inertial \
                     particle scheme (gear, verlet, scaled; the presets faithful, fast)",
                    num(m.ti)
                ),
            ));
        }
        if !overdamped && m.ti == 0.0 {
            return Err(ValidationError::new(
                "material.ti",
                format!(
                    "= 0 (massless particles) needs numerics.particle_scheme = \"overdamped\" \
                     (--particle-scheme overdamped, or --preset overdamped), got \"{}\": the \
                     inertial schemes divide by the mass",
                    n.particle_scheme.name()
                ),
            ));
        }
        // Massless particles have no inertial limit; what bounds their step is the explicit
        // gap update (N = 200 at 100 t_M: a gap overshot zero within six steps).
        if overdamped
            && n.contact_scheme == ContactScheme::Explicit
            && n.dt_over_tm > OVERDAMPED_EXPLICIT_MAX_DT_OVER_TM
        {
            return Err(ValidationError::new(
                "numerics.contact_scheme",
                format!(
                    "= \"explicit\" with numerics.particle_scheme = \"overdamped\" is stable up \
                     to numerics.dt_over_tm = {} only, got {}: set numerics.contact_scheme = \
                     \"implicit\" (--contact-scheme implicit, or --preset overdamped), the point \
                     of massless particles being the large step",
                    num(OVERDAMPED_EXPLICIT_MAX_DT_OVER_TM),
                    num(n.dt_over_tm)
                ),
            ));
        }
        let dt = self.dt();
        if !overdamped && dt > 0.1 * m.ti {
            // The largest step that resolves the inertia, in t_M (t_M = dt / dt_over_tm), and
            // the lightest particles that the scene's own step resolves.
            let exact = 0.1 * m.ti * n.dt_over_tm / dt;
            // Rounded down: to an integer, or below 1 to two significant digits.
            let largest = if exact >= 1.0 {
                exact.floor()
            } else {
                let scale = 10f64.powi(1 - exact.log10().floor() as i32);
                (exact * scale).floor() / scale
            };
            return Err(ValidationError::new(
                "numerics.dt_over_tm",
                format!(
                    "is too large: dt = dt_over_tm * t_M = {} t_St must be at most t_i / 10 = {} \
                     to resolve the particles' inertia, got dt_over_tm = {}: step at most \
                     dt_over_tm = {} (--preset custom --particle-scheme {} --contact-scheme {} \
                     --dt-over-tm {}), or raise material.ti to at least {} (--ti); massless \
                     particles: --ti 0 --preset overdamped",
                    approx(dt),
                    approx(0.1 * m.ti),
                    num(n.dt_over_tm),
                    num(largest),
                    n.particle_scheme.name(),
                    n.contact_scheme.name(),
                    num(largest),
                    approx(10.0 * dt)
                ),
            ));
        }
        if p.sample_every > p.t_max {
            return Err(ValidationError::new(
                "protocol.sample_every",
                format!(
                    "must not exceed protocol.t_max = {}, got {}",
                    num(p.t_max),
                    num(p.sample_every)
                ),
            ));
        }
        let sides = self.initial_box();
        let side = sides.iter().copied().fold(f64::INFINITY, f64::min);
        let range = self.interaction_range();
        if side <= 2.0 * range {
            return Err(ValidationError::new(
                "system.n",
                format!(
                    "= {} is too small for a periodic box: the initial box is {} x {} x {} d \
                     (system.aspect = {}) and its smallest side must exceed twice the \
                     interaction range, 2 (d_max + cutoff + skin) = {} d; {}",
                    self.system.n,
                    approx(sides[0]),
                    approx(sides[1]),
                    approx(sides[2]),
                    aspect_text(self.system.aspect),
                    approx(2.0 * range),
                    self.smallest_n_hint()
                ),
            ));
        }
        Ok(())
    }

    /// Non-fatal remarks on a valid scene (one line each): choices outside the paper's range or
    /// validated numerics, a monodisperse packing, a `preset` that does not match the numerics,
    /// an arrest window that cannot fit. Meant to be printed by the command line whenever the
    /// scene is used; the remarks on the loose box, which only matter before a packing exists,
    /// are [`Scene::prepare_warnings`].
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        let (m, n, p) = (&self.material, &self.numerics, &self.protocol);
        if matches!(m.size_distribution, SizeDistribution::Monodisperse) {
            w.push(
                "material.size_distribution is monodisperse: a 3D monodisperse packing \
                 crystallises; prefer the default uniform distribution"
                    .to_string(),
            );
        }
        if !(8e-4..=1e-1).contains(&m.h0) {
            w.push(format!(
                "material.h0 = {} is outside the paper's range 8e-4 .. 1e-1",
                num(m.h0)
            ));
        }
        if p.tau > 0.0 && !(0.05..=1.0).contains(&p.tau) {
            w.push(format!(
                "protocol.tau = {} is outside the paper's range 0.05 .. 1",
                num(p.tau)
            ));
        }
        if n.contact_scheme == ContactScheme::Explicit && n.dt_over_tm > FAITHFUL.dt_over_tm {
            w.push(format!(
                "numerics.dt_over_tm = {} with the explicit contact scheme: the paper found \
                 dt = t_M / 5 short enough; larger steps may fail (gap <= 0)",
                num(n.dt_over_tm)
            ));
        }
        for key in n.preset_mismatches() {
            w.push(format!(
                "numerics.{key} differs from preset \"{}\": the run is labelled with a preset it \
                 does not follow (set numerics.preset = \"custom\")",
                n.preset.name()
            ));
        }
        if p.arrest_rate > 0.0 && p.arrest_window + 5.0 * p.beta > p.t_max {
            w.push(format!(
                "protocol.arrest_window = {} (after the ramp 5 beta) does not fit in \
                 protocol.t_max = {}: arrest will never be detected",
                num(p.arrest_window),
                num(p.t_max)
            ));
        }
        if p.sample_every < self.dt() {
            w.push(format!(
                "protocol.sample_every = {} is below the time step {}: one row per step",
                num(p.sample_every),
                approx(self.dt())
            ));
        }
        w
    }

    /// Non-fatal remarks on the loose box that `prepare` compresses (for `prepare` and `run`,
    /// not for a shear of an existing packing, whose cell is known): the expected compressed
    /// cell ([`Scene::compressed_box`] at [`TYPICAL_PACKING_FRACTION`]) far from a cube, its
    /// sides differing by more than [`MAX_CELL_ELONGATION`].
    pub fn prepare_warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        let sides = self.compressed_box(TYPICAL_PACKING_FRACTION);
        let lo = sides.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = sides.iter().copied().fold(0.0, f64::max);
        if hi > MAX_CELL_ELONGATION * lo {
            w.push(format!(
                "system.aspect = {}: prepare compresses the loose box along y only, so the cell \
                 will be about {} x {} x {} d (Lx x H x Lz at packing fraction ~{}), its sides \
                 differing by {}x, more than {}x; system.aspect = {} gives a near-cubic cell",
                aspect_text(self.system.aspect),
                approx(sides[0]),
                approx(sides[1]),
                approx(sides[2]),
                TYPICAL_PACKING_FRACTION,
                approx(hi / lo),
                MAX_CELL_ELONGATION,
                aspect_text(self.cubic_aspect())
            ));
        }
        w
    }
}

/// `[1, 2, 1]`: an aspect as written in a scene file, each ratio to 4 significant digits.
fn aspect_text(a: [f64; 3]) -> String {
    format!("[{}, {}, {}]", approx(a[0]), approx(a[1]), approx(a[2]))
}

/// Format a number compactly: plain for `1e-4 <= |v| < 1e6` (and 0), scientific otherwise.
pub(crate) fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Format a derived (computed) number to 4 significant digits, for messages.
pub(crate) fn approx(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.3e}")
    }
}

/// A bound of an interval check.
#[derive(Clone, Copy)]
enum Bound {
    Open(f64),
    Closed(f64),
}
use Bound::{Closed, Open};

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

fn positive(key: &str, v: f64) -> Result<(), ValidationError> {
    finite(key, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(ValidationError::new(
            key,
            format!("must be positive, got {}", num(v)),
        ))
    }
}

fn non_negative(key: &str, v: f64) -> Result<(), ValidationError> {
    finite(key, v)?;
    // `-0.0 >= 0.0` holds; reject it too so that a sign cannot sneak in.
    if v >= 0.0 && v.is_sign_positive() {
        Ok(())
    } else {
        Err(ValidationError::new(
            key,
            format!("must not be negative, got {}", num(v)),
        ))
    }
}

fn interval(key: &str, v: f64, lo: Bound, hi: Bound, why: &str) -> Result<(), ValidationError> {
    finite(key, v)?;
    let ok_lo = match lo {
        Open(a) => v > a,
        Closed(a) => v >= a,
    };
    let ok_hi = match hi {
        Open(b) => v < b,
        Closed(b) => v <= b,
    };
    if ok_lo && ok_hi {
        return Ok(());
    }
    let l = match lo {
        Open(a) => format!("({}", num(a)),
        Closed(a) => format!("[{}", num(a)),
    };
    let h = match hi {
        Open(b) => format!("{})", num(b)),
        Closed(b) => format!("{}]", num(b)),
    };
    Err(ValidationError::new(
        key,
        format!("must be in {l}, {h} ({why}), got {}", num(v)),
    ))
}
