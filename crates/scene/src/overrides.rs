//! Command-line overrides of scene keys (`--n`, `--aspect`, `--h0`, `--kappa`, `--seed`,
//! `--dt-over-tm`, ...).

use crate::error::SceneError;
use crate::preset::{ContactScheme, ParticleScheme, Preset};
use crate::scene::{ProtocolKind, Scene};

/// Values given on the command line that replace the scene's; `None` keeps the scene's value.
///
/// [`Overrides::apply`] sets `preset` first (with the four values it prescribes), then every other
/// key. Setting `particle_scheme`, `contact_scheme`, `dt_over_tm` or `skin` to a value other than
/// the preset's switches `numerics.preset` to `custom`, so the run is never labelled with a
/// preset it does not follow. The result is validated again.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// `--n`: `system.n`.
    pub n: Option<usize>,
    /// `--seed`: `system.seed`.
    pub seed: Option<u64>,
    /// `--aspect`: `system.aspect`, the loose box's shape `Lx : H : Lz`.
    pub aspect: Option<[f64; 3]>,
    /// `--h0`: `material.h0`.
    pub h0: Option<f64>,
    /// `--kappa`: `material.kappa`.
    pub kappa: Option<f64>,
    /// `--alpha`: `material.alpha`.
    pub alpha: Option<f64>,
    /// `--ti`: `material.ti`.
    pub ti: Option<f64>,
    /// `--sliding`: `modes.sliding`.
    pub sliding: Option<bool>,
    /// `--rotation`: `modes.rotation`.
    pub rotation: Option<bool>,
    /// `--preset`: `numerics.preset` (applied before the other numerics keys).
    pub preset: Option<Preset>,
    /// `--particle-scheme`: `numerics.particle_scheme`.
    pub particle_scheme: Option<ParticleScheme>,
    /// `--contact-scheme`: `numerics.contact_scheme`.
    pub contact_scheme: Option<ContactScheme>,
    /// `--dt-over-tm`: `numerics.dt_over_tm`.
    pub dt_over_tm: Option<f64>,
    /// `--cutoff`: `numerics.cutoff`.
    pub cutoff: Option<f64>,
    /// `--skin`: `numerics.skin`.
    pub skin: Option<f64>,
    /// `--tolerance`: `numerics.tolerance` (the adaptive step).
    pub tolerance: Option<f64>,
    /// `--dt-max-over-tm`: `numerics.dt_max_over_tm`.
    pub dt_max_over_tm: Option<f64>,
    /// `--order`: `numerics.order`.
    pub order: Option<u32>,
    /// `--tau`: `protocol.tau`.
    pub tau: Option<f64>,
    /// `--beta`: `protocol.beta`.
    pub beta: Option<f64>,
    /// `--t-max`: `protocol.t_max`.
    pub t_max: Option<f64>,
    /// `--sample-every`: `protocol.sample_every`.
    pub sample_every: Option<f64>,
    /// `--stop-strain`: `protocol.stop_strain`.
    pub stop_strain: Option<f64>,
    /// `--checkpoint-every`: `protocol.checkpoint_every`.
    pub checkpoint_every: Option<f64>,
    /// `--protocol`: `protocol.kind` (when not given, a key of one kind alone implies it:
    /// `--shear-rate` the rate protocol, `--tau-min`/`--tau-max`/`--ramp-time` the stress ramp,
    /// `--amplitude`/`--omega` the oscillation).
    pub kind: Option<ProtocolKind>,
    /// `--shear-rate`: `protocol.shear_rate`.
    pub shear_rate: Option<f64>,
    /// `--constant-volume`: `protocol.constant_volume`.
    pub constant_volume: Option<bool>,
    /// `--tau-min`: `protocol.tau_min`.
    pub tau_min: Option<f64>,
    /// `--tau-max`: `protocol.tau_max`.
    pub tau_max: Option<f64>,
    /// `--ramp-time`: `protocol.ramp_time`.
    pub ramp_time: Option<f64>,
    /// `--amplitude`: `protocol.amplitude`.
    pub amplitude: Option<f64>,
    /// `--omega`: `protocol.omega`.
    pub omega: Option<f64>,
}

/// Scene key path and command-line option of every override field.
const OPTIONS: [(&str, &str); 32] = [
    ("system.n", "--n"),
    ("system.seed", "--seed"),
    ("system.aspect", "--aspect"),
    ("material.h0", "--h0"),
    ("material.kappa", "--kappa"),
    ("material.alpha", "--alpha"),
    ("material.ti", "--ti"),
    ("modes.sliding", "--sliding"),
    ("modes.rotation", "--rotation"),
    ("numerics.preset", "--preset"),
    ("numerics.particle_scheme", "--particle-scheme"),
    ("numerics.contact_scheme", "--contact-scheme"),
    ("numerics.dt_over_tm", "--dt-over-tm"),
    ("numerics.cutoff", "--cutoff"),
    ("numerics.skin", "--skin"),
    ("numerics.tolerance", "--tolerance"),
    ("numerics.dt_max_over_tm", "--dt-max-over-tm"),
    ("numerics.order", "--order"),
    ("protocol.tau", "--tau"),
    ("protocol.beta", "--beta"),
    ("protocol.t_max", "--t-max"),
    ("protocol.sample_every", "--sample-every"),
    ("protocol.stop_strain", "--stop-strain"),
    ("protocol.checkpoint_every", "--checkpoint-every"),
    ("protocol.kind", "--protocol"),
    ("protocol.shear_rate", "--shear-rate"),
    ("protocol.constant_volume", "--constant-volume"),
    ("protocol.tau_min", "--tau-min"),
    ("protocol.tau_max", "--tau-max"),
    ("protocol.ramp_time", "--ramp-time"),
    ("protocol.amplitude", "--amplitude"),
    ("protocol.omega", "--omega"),
];

impl Overrides {
    /// True when no override is set.
    pub fn is_empty(&self) -> bool {
        self.set_keys().is_empty()
    }

    /// Scene key paths of the overrides that are set, in the order of [`Overrides`]' fields.
    pub fn set_keys(&self) -> Vec<&'static str> {
        let set = [
            self.n.is_some(),
            self.seed.is_some(),
            self.aspect.is_some(),
            self.h0.is_some(),
            self.kappa.is_some(),
            self.alpha.is_some(),
            self.ti.is_some(),
            self.sliding.is_some(),
            self.rotation.is_some(),
            self.preset.is_some(),
            self.particle_scheme.is_some(),
            self.contact_scheme.is_some(),
            self.dt_over_tm.is_some(),
            self.cutoff.is_some(),
            self.skin.is_some(),
            self.tolerance.is_some(),
            self.dt_max_over_tm.is_some(),
            self.order.is_some(),
            self.tau.is_some(),
            self.beta.is_some(),
            self.t_max.is_some(),
            self.sample_every.is_some(),
            self.stop_strain.is_some(),
            self.checkpoint_every.is_some(),
            self.kind.is_some(),
            self.shear_rate.is_some(),
            self.constant_volume.is_some(),
            self.tau_min.is_some(),
            self.tau_max.is_some(),
            self.ramp_time.is_some(),
            self.amplitude.is_some(),
            self.omega.is_some(),
        ];
        OPTIONS
            .iter()
            .zip(set)
            .filter(|(_, s)| *s)
            .map(|((k, _), _)| *k)
            .collect()
    }

    /// The command-line option that sets scene key `key` (`"material.h0"` -> `"--h0"`).
    pub fn option_for(key: &str) -> Option<&'static str> {
        OPTIONS.iter().find(|(k, _)| *k == key).map(|(_, o)| *o)
    }

    /// A copy of `scene` with the overrides applied, validated again. An error caused by an
    /// override names its option (`command-line option --h0: material.h0 must be positive, ...`);
    /// one that the overrides merely revealed says so.
    pub fn apply(&self, scene: &Scene) -> Result<Scene, SceneError> {
        let mut s = scene.clone();
        if let Some(p) = self.preset {
            s.numerics.set_preset(p);
        }
        set(&mut s.system.n, self.n);
        set(&mut s.system.seed, self.seed);
        set(&mut s.system.aspect, self.aspect);
        set(&mut s.material.h0, self.h0);
        set(&mut s.material.kappa, self.kappa);
        set(&mut s.material.alpha, self.alpha);
        set(&mut s.material.ti, self.ti);
        set(&mut s.modes.sliding, self.sliding);
        set(&mut s.modes.rotation, self.rotation);
        set(&mut s.numerics.particle_scheme, self.particle_scheme);
        set(&mut s.numerics.contact_scheme, self.contact_scheme);
        set(&mut s.numerics.dt_over_tm, self.dt_over_tm);
        set(&mut s.numerics.cutoff, self.cutoff);
        set(&mut s.numerics.skin, self.skin);
        if self.tolerance.is_some() {
            s.numerics.tolerance = self.tolerance;
        }
        if self.dt_max_over_tm.is_some() {
            s.numerics.dt_max_over_tm = self.dt_max_over_tm;
        }
        if self.order.is_some() {
            s.numerics.order = self.order;
        }
        set(&mut s.protocol.tau, self.tau);
        set(&mut s.protocol.beta, self.beta);
        set(&mut s.protocol.t_max, self.t_max);
        set(&mut s.protocol.sample_every, self.sample_every);
        set(&mut s.protocol.stop_strain, self.stop_strain);
        set(&mut s.protocol.checkpoint_every, self.checkpoint_every);
        self.apply_protocol(&mut s)?;
        if !s.numerics.preset_mismatches().is_empty() {
            s.numerics.preset = Preset::Custom;
        }
        s.validate().map_err(|v| {
            let set = self.set_keys();
            let file = if set.contains(&v.key.as_str()) {
                format!(
                    "command-line option {}",
                    Overrides::option_for(&v.key).unwrap_or("?")
                )
            } else {
                format!("scene with command-line overrides ({})", options_list(&set))
            };
            SceneError::Invalid {
                file,
                position: None,
                key: v.key,
                reason: v.reason,
            }
        })?;
        Ok(s)
    }
}

impl Overrides {
    /// The protocol kind the overrides ask for: `--protocol`, else the kind whose own keys are
    /// given (`None`: the scene's stays).
    fn protocol_kind(&self) -> Option<ProtocolKind> {
        self.kind.or_else(|| {
            let given = |keys: &[Option<f64>]| keys.iter().any(Option::is_some);
            if given(&[self.shear_rate]) || self.constant_volume.is_some() {
                Some(ProtocolKind::Rate)
            } else if given(&[self.tau_min, self.tau_max, self.ramp_time]) {
                Some(ProtocolKind::StressRamp)
            } else if given(&[self.amplitude, self.omega]) {
                Some(ProtocolKind::Oscillatory)
            } else {
                None
            }
        })
    }

    /// Sets the protocol's kind and its keys. A change of kind clears the optional keys of
    /// the scene's former kind that the command line does not set; a creep key given with
    /// another kind (`--tau` with `--shear-rate`) is refused, naming both options.
    fn apply_protocol(&self, s: &mut Scene) -> Result<(), SceneError> {
        let p = &mut s.protocol;
        if let Some(kind) = self.protocol_kind()
            && kind != p.kind
        {
            p.kind = kind;
            p.shear_rate = None;
            p.constant_volume = false;
            p.tau_min = None;
            p.tau_max = None;
            p.ramp_time = None;
            p.amplitude = None;
            p.omega = None;
        }
        if !p.kind.is_creep() {
            let creep = [
                ("protocol.tau", self.tau.is_some()),
                ("protocol.beta", self.beta.is_some()),
            ];
            if let Some((key, _)) = creep.iter().find(|(_, set)| *set) {
                let option = Overrides::option_for(key).unwrap_or("?");
                return Err(SceneError::Invalid {
                    file: format!("command-line option {option}"),
                    position: None,
                    key: key.to_string(),
                    reason: format!(
                        "belongs to the creep protocol, but the run's protocol is \"{}\" (its \
                         options: {}): leave {option} out",
                        p.kind,
                        p.kind
                            .own_keys()
                            .iter()
                            .filter_map(|k| Overrides::option_for(&format!("protocol.{k}")))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                });
            }
        }
        for (slot, value) in [
            (&mut p.shear_rate, self.shear_rate),
            (&mut p.tau_min, self.tau_min),
            (&mut p.tau_max, self.tau_max),
            (&mut p.ramp_time, self.ramp_time),
            (&mut p.amplitude, self.amplitude),
            (&mut p.omega, self.omega),
        ] {
            if value.is_some() {
                *slot = value;
            }
        }
        set(&mut p.constant_volume, self.constant_volume);
        Ok(())
    }
}

fn set<T>(slot: &mut T, value: Option<T>) {
    if let Some(v) = value {
        *slot = v;
    }
}

fn options_list(keys: &[&str]) -> String {
    keys.iter()
        .filter_map(|k| Overrides::option_for(k))
        .collect::<Vec<_>>()
        .join(" ")
}
