//! Command-line flags shared by the pipeline subcommands: the scene file and the overrides of
//! its keys, in three groups (physics and system, numerics, protocol) so that each subcommand
//! offers only the ones that make sense for it.

use crate::output::BoxError;
use clap::ValueEnum;
use softdyn_scene::{ContactScheme, Overrides, ParticleScheme, Preset, ProtocolKind, Scene};
use std::path::PathBuf;

/// The scene file (`--scene`); without it the subcommand's built-in scene is used.
#[derive(Debug, Clone, clap::Args)]
pub struct SceneFile {
    /// Scene file (TOML; `softdyn scene --default` prints a complete commented one). Keys left
    /// out take the paper's Table II values, and the numerics the `fast` preset.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
}

impl SceneFile {
    /// The scene of `--scene`, or `fallback()` without it.
    pub fn load(&self, fallback: fn() -> Scene) -> Result<Scene, BoxError> {
        match &self.scene {
            Some(path) => Ok(Scene::from_toml_file(path)?),
            None => Ok(fallback()),
        }
    }
}

/// Overrides of the material and system keys (they change the packing itself).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct PhysicsFlags {
    /// Number of particles N (`system.n`).
    #[arg(long)]
    pub n: Option<usize>,
    /// Seed of the random loose configuration (`system.seed`, 0 ..= 2^63 - 1).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Shape Lx:H:Lz of the loose box that prepare compresses along y only (`system.aspect`,
    /// three positive ratios, e.g. 1,2,1, the default, which ends as a near cube).
    #[arg(long, value_name = "LX,H,LZ", value_parser = parse_aspect, allow_hyphen_values = true)]
    pub aspect: Option<Aspect>,
    /// Steric length h0 in units of d (`material.h0`; the paper: 8e-4 .. 1e-1).
    #[arg(long, value_name = "D", allow_hyphen_values = true)]
    pub h0: Option<f64>,
    /// Reduced stress kappa = P/E (`material.kappa`; the paper: 1e-3).
    #[arg(long, allow_hyphen_values = true)]
    pub kappa: Option<f64>,
    /// Steric exponent alpha (`material.alpha`; the paper: 8).
    #[arg(long, allow_hyphen_values = true)]
    pub alpha: Option<f64>,
    /// Inertial time t_i/t_St (`material.ti`, mass m = ti^2; the paper: 0.1).
    #[arg(long, value_name = "T_ST", allow_hyphen_values = true)]
    pub ti: Option<f64>,
    /// Model the tangential (sliding) mode: true or false (`modes.sliding`).
    #[arg(long, value_name = "BOOL")]
    pub sliding: Option<bool>,
    /// Model particle spins and pair rotations: true or false (`modes.rotation`).
    #[arg(long, value_name = "BOOL")]
    pub rotation: Option<bool>,
    /// Interaction cut-off on the surface separation, in d (`numerics.cutoff`; the paper: 0.25).
    #[arg(long, value_name = "D", allow_hyphen_values = true)]
    pub cutoff: Option<f64>,
}

impl PhysicsFlags {
    fn set(&self, o: &mut Overrides) {
        o.n = self.n;
        o.seed = self.seed;
        o.aspect = self.aspect.map(|a| a.0);
        o.h0 = self.h0;
        o.kappa = self.kappa;
        o.alpha = self.alpha;
        o.ti = self.ti;
        o.sliding = self.sliding;
        o.rotation = self.rotation;
        o.cutoff = self.cutoff;
    }
}

/// The value of `--aspect`: three positive finite ratios `Lx : H : Lz`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aspect(pub [f64; 3]);

/// Parses `LX,H,LZ` (three positive finite numbers separated by commas, spaces allowed).
fn parse_aspect(text: &str) -> Result<Aspect, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three ratios LX,H,LZ separated by commas (e.g. 1,2,1), got {} value{}",
            parts.len(),
            if parts.len() == 1 { "" } else { "s" }
        ));
    }
    let mut a = [0.0; 3];
    for (slot, (part, name)) in a.iter_mut().zip(parts.iter().zip(["LX", "H", "LZ"])) {
        let v: f64 = part
            .parse()
            .map_err(|_| format!("{name} = '{part}' is not a number (expected e.g. 1,2,1)"))?;
        if !v.is_finite() || v <= 0.0 {
            return Err(format!(
                "{name} = {part} must be a positive finite number (a ratio of box sides)"
            ));
        }
        *slot = v;
    }
    Ok(Aspect(a))
}

/// Overrides of the numerics (they change the cost and the accuracy, not the physics).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct NumericsFlags {
    /// Numerics preset: fast (the default of a scene that names none), faithful (the paper's:
    /// the same Delta for about 100x the CPU), overdamped (needs --ti 0), or custom
    /// (`numerics.preset`), adaptive (massless particles with the step set by an error
    /// estimate; needs --ti 0); applied before the other numerics flags.
    #[arg(long, value_enum)]
    pub preset: Option<PresetArg>,
    /// Particle scheme: gear (the paper's), verlet, scaled, or overdamped (massless particles,
    /// needs --ti 0) (`numerics.particle_scheme`).
    #[arg(long, value_enum)]
    pub particle_scheme: Option<ParticleSchemeArg>,
    /// Contact-state update: explicit (the paper's) or implicit (`numerics.contact_scheme`).
    #[arg(long, value_enum)]
    pub contact_scheme: Option<ContactSchemeArg>,
    /// Time step over the Maxwell time t_M = kappa/(3 pi) (`numerics.dt_over_tm`; the paper: 0.2).
    #[arg(long, value_name = "T_M", allow_hyphen_values = true)]
    pub dt_over_tm: Option<f64>,
    /// Verlet-list skin, in d (`numerics.skin`; cost only).
    #[arg(long, value_name = "D", allow_hyphen_values = true)]
    pub skin: Option<f64>,
    /// The adaptive step's tolerance: the largest local error of a step, of a particle's
    /// displacement in d and of the strain (`numerics.tolerance`; overdamped particles only).
    #[arg(long, value_name = "TOL", allow_hyphen_values = true)]
    pub tolerance: Option<f64>,
    /// The adaptive step's largest step over the Maxwell time (`numerics.dt_max_over_tm`;
    /// default 1e4).
    #[arg(long, value_name = "T_M", allow_hyphen_values = true)]
    pub dt_max_over_tm: Option<f64>,
    /// Order of the massless (overdamped) step: 1, backward Euler (the default), or 2, BDF2
    /// (`numerics.order`; the normal mode alone).
    #[arg(long, value_name = "1|2")]
    pub order: Option<u32>,
}

impl NumericsFlags {
    fn set(&self, o: &mut Overrides) {
        o.preset = self.preset.map(Into::into);
        o.particle_scheme = self.particle_scheme.map(Into::into);
        o.contact_scheme = self.contact_scheme.map(Into::into);
        o.dt_over_tm = self.dt_over_tm;
        o.skin = self.skin;
        o.tolerance = self.tolerance;
        o.dt_max_over_tm = self.dt_max_over_tm;
        o.order = self.order;
    }
}

/// Overrides of the creep protocol `tau(t) = tau_f (1 - exp(-t/(beta t_St)))` at constant P.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ProtocolFlags {
    /// Final shear stress over the normal stress, tau_f/P (`protocol.tau`; the paper: 0.05 .. 1).
    #[arg(long, value_name = "P", allow_hyphen_values = true)]
    pub tau: Option<f64>,
    /// Rise time of the shear stress, in t_St (`protocol.beta`; the paper: 1).
    #[arg(long, value_name = "T_ST", allow_hyphen_values = true)]
    pub beta: Option<f64>,
    /// Longest simulated time, in t_St (`protocol.t_max`).
    #[arg(long, value_name = "T_ST", allow_hyphen_values = true)]
    pub t_max: Option<f64>,
    /// Interval between rows of series.csv, in t_St (`protocol.sample_every`).
    #[arg(long, value_name = "T_ST", allow_hyphen_values = true)]
    pub sample_every: Option<f64>,
    /// Stop once the shear strain gamma reaches this (`protocol.stop_strain`; 3 = 300 %).
    #[arg(long, value_name = "STRAIN", allow_hyphen_values = true)]
    pub stop_strain: Option<f64>,
    /// Interval between checkpoints, in simulated t_St (`protocol.checkpoint_every`).
    #[arg(long, value_name = "T_ST", allow_hyphen_values = true)]
    pub checkpoint_every: Option<f64>,
    /// The experiment (`protocol.kind`): creep (the default), rate, stress-ramp or oscillatory;
    /// implied by the options of one kind (--shear-rate: rate, --tau-min/--tau-max/--ramp-time:
    /// stress-ramp, --amplitude/--omega: oscillatory).
    #[arg(long, value_name = "KIND", value_parser = parse_protocol_kind)]
    pub protocol: Option<ProtocolKind>,
    /// Rate protocol: the imposed shear rate gamma_dot, in 1/t_St (`protocol.shear_rate`; the
    /// viscous number J = eta gamma_dot / P = gamma_dot / (3 pi)).
    #[arg(long, value_name = "PER_T_ST", allow_hyphen_values = true)]
    pub shear_rate: Option<f64>,
    /// Rate protocol: hold the cell's height (constant volume) instead of the normal stress P,
    /// which is then measured (`protocol.constant_volume`).
    #[arg(long)]
    pub constant_volume: bool,
    /// Stress ramp: the lowest shear stress over P (`protocol.tau_min`).
    #[arg(long, value_name = "P", allow_hyphen_values = true)]
    pub tau_min: Option<f64>,
    /// Stress ramp: the highest shear stress over P (`protocol.tau_max`).
    #[arg(long, value_name = "P", allow_hyphen_values = true)]
    pub tau_max: Option<f64>,
    /// Stress ramp: the duration of the logarithmic ramp up (and of the ramp down), in t_St
    /// (`protocol.ramp_time`).
    #[arg(long, value_name = "T_ST", allow_hyphen_values = true)]
    pub ramp_time: Option<f64>,
    /// Oscillatory: the strain amplitude gamma0 of gamma(t) = gamma0 sin(omega t)
    /// (`protocol.amplitude`).
    #[arg(long, value_name = "STRAIN", allow_hyphen_values = true)]
    pub amplitude: Option<f64>,
    /// Oscillatory: the angular frequency omega, in 1/t_St (`protocol.omega`).
    #[arg(long, value_name = "PER_T_ST", allow_hyphen_values = true)]
    pub omega: Option<f64>,
}

/// Parses `--protocol`, naming the kinds.
fn parse_protocol_kind(s: &str) -> Result<ProtocolKind, String> {
    ProtocolKind::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = ProtocolKind::ALL.iter().map(|k| k.name()).collect();
        format!(
            "unknown protocol `{s}`: expected one of {}",
            names.join(", ")
        )
    })
}

impl ProtocolFlags {
    fn set(&self, o: &mut Overrides) {
        o.tau = self.tau;
        o.beta = self.beta;
        o.t_max = self.t_max;
        o.sample_every = self.sample_every;
        o.stop_strain = self.stop_strain;
        o.checkpoint_every = self.checkpoint_every;
        o.kind = self.protocol;
        o.shear_rate = self.shear_rate;
        o.constant_volume = self.constant_volume.then_some(true);
        o.tau_min = self.tau_min;
        o.tau_max = self.tau_max;
        o.ramp_time = self.ramp_time;
        o.amplitude = self.amplitude;
        o.omega = self.omega;
    }
}

/// The [`Overrides`] of the flag groups a subcommand has.
pub fn overrides(
    physics: Option<&PhysicsFlags>,
    numerics: Option<&NumericsFlags>,
    protocol: Option<&ProtocolFlags>,
) -> Overrides {
    let mut o = Overrides::default();
    if let Some(p) = physics {
        p.set(&mut o);
    }
    if let Some(n) = numerics {
        n.set(&mut o);
    }
    if let Some(p) = protocol {
        p.set(&mut o);
    }
    o
}

/// Prints the scene's non-fatal remarks on stderr as `warning: ...` lines.
pub fn print_warnings(scene: &Scene) {
    for w in scene.warnings() {
        crate::output::warn(&w);
    }
}

/// Before a preparation, before any work: refuses a scene whose compressed cell cannot hold
/// twice the interaction range ([`Scene::check_preparable`], with the smallest N that fits),
/// and one whose particles are too light for the compaction stage ([`check_compaction_ti`]).
pub fn refuse_unpreparable(scene: &Scene) -> Result<(), BoxError> {
    scene
        .check_preparable()
        .map_err(|e| format!("cannot prepare this scene: {e}"))?;
    check_compaction_ti(scene).map_err(|e| format!("cannot prepare this scene: {e}").into())
}

/// The compaction stage of `prepare` steps at `dt = COMPACTION_DT_OVER_TM t_M` whatever the
/// scene's own time step (`softdyn_packing`, docs/model.md), and particles are resolved only
/// when `dt <= t_i / 10` (the rule the scene applies to its own `dt`). Lighter particles are
/// thrown through each other in the first steps, or survive only by halving the step many
/// times (`docs/model.md`, "Preparation"), so a scene with `t_i < 10 dt` (about 1e-2 t_St at
/// kappa = 1e-3) is refused before any work, with the reason.
pub fn check_compaction_ti(scene: &Scene) -> Result<(), String> {
    let m = &scene.material;
    if scene.numerics.particle_scheme == ParticleScheme::Overdamped {
        // Massless particles: no inertia to resolve (the scene refuses ti > 0 with it).
        return Ok(());
    }
    let dt = softdyn_packing::COMPACTION_DT_OVER_TM * m.t_m();
    let ti_min = 10.0 * dt;
    if m.ti < ti_min {
        return Err(format!(
            "material.ti = {} is too small: prepare compacts the loose box with a time step of \
             {} t_M = {} t_St (whatever numerics.dt_over_tm), and the particles' inertia needs a \
             time step of at most t_i / 10 = {} t_St: particles this light are thrown through \
             each other in the first steps (the compaction fails, or crawls at a step many times \
             smaller); raise material.ti (--ti) to at least {} (the paper: 0.1)",
            crate::output::short(m.ti),
            softdyn_packing::COMPACTION_DT_OVER_TM,
            crate::output::num(dt),
            crate::output::num(m.ti / 10.0),
            crate::output::num(ti_min)
        ));
    }
    Ok(())
}

/// Prints the scene's remarks and those on its loose box ([`Scene::prepare_warnings`]), for the
/// subcommands that prepare a packing.
pub fn print_prepare_warnings(scene: &Scene) {
    print_warnings(scene);
    for w in scene.prepare_warnings() {
        crate::output::warn(&w);
    }
}

/// CLI spelling of [`Preset`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PresetArg {
    /// The paper's numerics: Gear, explicit contacts, dt = t_M / 5.
    Faithful,
    /// Cheaper numerics whose Delta stays within 2 % of faithful (softdyn_scene::FAST).
    Fast,
    /// Massless particles (needs --ti 0): overdamped scheme, implicit contacts, dt = 100 t_M.
    Overdamped,
    /// Massless particles (needs --ti 0) with the adaptive step: overdamped scheme, implicit
    /// contacts, the step set by a local error estimate (softdyn_scene::ADAPTIVE).
    Adaptive,
    /// The scene's own particle_scheme, contact_scheme, dt_over_tm, skin and tolerance.
    Custom,
}

impl From<PresetArg> for Preset {
    fn from(p: PresetArg) -> Preset {
        match p {
            PresetArg::Faithful => Preset::Faithful,
            PresetArg::Fast => Preset::Fast,
            PresetArg::Overdamped => Preset::Overdamped,
            PresetArg::Adaptive => Preset::Adaptive,
            PresetArg::Custom => Preset::Custom,
        }
    }
}

/// CLI spelling of [`ParticleScheme`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ParticleSchemeArg {
    /// The paper's predictor-corrector.
    Gear,
    /// Velocity Verlet.
    Verlet,
    /// Velocity Verlet with stiffness-scaled inertia (lifts the spins' limit on dt).
    Scaled,
    /// Massless particles (needs --ti 0): force balance at every step, no inertial limit on dt.
    Overdamped,
}

impl From<ParticleSchemeArg> for ParticleScheme {
    fn from(p: ParticleSchemeArg) -> ParticleScheme {
        match p {
            ParticleSchemeArg::Gear => ParticleScheme::Gear,
            ParticleSchemeArg::Verlet => ParticleScheme::Verlet,
            ParticleSchemeArg::Scaled => ParticleScheme::Scaled,
            ParticleSchemeArg::Overdamped => ParticleScheme::Overdamped,
        }
    }
}

/// CLI spelling of [`ContactScheme`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ContactSchemeArg {
    /// The paper's explicit Euler update (dt <~ t_M).
    Explicit,
    /// Implicit update of the spring-gap element (dt >> t_M).
    Implicit,
}

impl From<ContactSchemeArg> for ContactScheme {
    fn from(c: ContactSchemeArg) -> ContactScheme {
        match c {
            ContactSchemeArg::Explicit => ContactScheme::Explicit,
            ContactSchemeArg::Implicit => ContactScheme::Implicit,
        }
    }
}
