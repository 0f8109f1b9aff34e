//! The semantic checks of a scene ([`Scene::validate`]): each key, then the keys against each
//! other.

use super::ProtocolKind;
use super::text::{approx, aspect_text, num};
use super::{OVERDAMPED_EXPLICIT_MAX_DT_OVER_TM, SCENE_FORMAT_VERSION, Scene, SizeDistribution};
use crate::error::ValidationError;
use crate::preset::{ContactScheme, ParticleScheme};

/// The fewest time steps per cycle of an oscillation (`omega dt <= 2 pi / 100`).
pub const MIN_STEPS_PER_CYCLE: f64 = 100.0;
/// The fewest rows of the series per cycle of an oscillation.
pub const MIN_ROWS_PER_CYCLE: f64 = 50.0;

impl Scene {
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
        self.validate_step_control()?;
        self.validate_order()
    }

    /// `numerics.order`: 1 or 2; the second needs overdamped particles, the implicit contact
    /// update and the normal mode alone.
    fn validate_order(&self) -> Result<(), ValidationError> {
        let n = &self.numerics;
        match n.order {
            None | Some(1) => Ok(()),
            Some(2) => {
                let why = if n.particle_scheme != ParticleScheme::Overdamped {
                    format!(
                        "needs numerics.particle_scheme = \"overdamped\" (massless particles, \
                         material.ti = 0: --ti 0 --preset adaptive), got \"{}\"",
                        n.particle_scheme.name()
                    )
                } else if n.contact_scheme != ContactScheme::Implicit {
                    "needs numerics.contact_scheme = \"implicit\"".to_string()
                } else if self.modes.sliding || self.modes.rotation {
                    "models the normal mode alone (modes.sliding = false, modes.rotation = \
                     false: --sliding false --rotation false); the tangential deflections' \
                     relaxation is first order in the step"
                        .to_string()
                } else {
                    return Ok(());
                };
                Err(ValidationError::new(
                    "numerics.order",
                    format!("= 2 (the second-order massless step) {why}"),
                ))
            }
            Some(k) => Err(ValidationError::new(
                "numerics.order",
                format!("must be 1 (backward Euler) or 2 (BDF2), got {k}"),
            )),
        }
    }

    /// The adaptive step's keys: a positive tolerance, overdamped particles, a largest step not
    /// below the first, no oscillation (whose drive is set per step from the step's size).
    fn validate_step_control(&self) -> Result<(), ValidationError> {
        let n = &self.numerics;
        let Some(tol) = n.tolerance else {
            if n.dt_max_over_tm.is_some() {
                return Err(ValidationError::new(
                    "numerics.dt_max_over_tm",
                    "bounds the adaptive step and needs numerics.tolerance (--tolerance, or \
                     --preset adaptive); remove it for a fixed step"
                        .to_string(),
                ));
            }
            return Ok(());
        };
        interval(
            "numerics.tolerance",
            tol,
            Open(0.0),
            Closed(0.1),
            "largest local error of an adaptive step, of a displacement in d and of the strain",
        )?;
        if let Some(max) = n.dt_max_over_tm {
            positive("numerics.dt_max_over_tm", max)?;
            if max < n.dt_over_tm {
                return Err(ValidationError::new(
                    "numerics.dt_max_over_tm",
                    format!(
                        "= {} is below the first step numerics.dt_over_tm = {}: the largest \
                         adaptive step must be at least the first",
                        num(max),
                        num(n.dt_over_tm)
                    ),
                ));
            }
        }
        if n.particle_scheme != ParticleScheme::Overdamped {
            return Err(ValidationError::new(
                "numerics.tolerance",
                format!(
                    "sets an adaptive step, which needs numerics.particle_scheme = \
                     \"overdamped\" (massless particles, material.ti = 0: --ti 0 --preset \
                     adaptive), got \"{}\": an explicit scheme's step is bound by the stiffest \
                     mode, not by the error",
                    n.particle_scheme.name()
                ),
            ));
        }
        if self.protocol.kind == crate::scene::ProtocolKind::Oscillatory {
            return Err(ValidationError::new(
                "numerics.tolerance",
                "sets an adaptive step, which the oscillatory protocol does not support (its \
                 strain rate is set per step from a fixed step): remove it (a fixed step, \
                 --preset overdamped)"
                    .to_string(),
            ));
        }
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
        if let Some(key) = p.foreign_keys().first() {
            let owner = ProtocolKind::owner_of(key).map_or("another", ProtocolKind::name);
            return Err(ValidationError::new(
                format!("protocol.{key}"),
                format!(
                    "belongs to the {owner} protocol, but protocol.kind = \"{}\" (whose own keys \
                     are {}): remove it, or set protocol.kind = \"{owner}\"",
                    p.kind,
                    p.kind.own_keys().join(", ")
                ),
            ));
        }
        let required = |key: &str, v: Option<f64>| {
            v.ok_or_else(|| {
                ValidationError::new(
                    format!("protocol.{key}"),
                    format!("is required by protocol.kind = \"{}\"", p.kind),
                )
            })
        };
        match p.kind {
            ProtocolKind::Creep => {}
            ProtocolKind::Rate => {
                positive("protocol.shear_rate", required("shear_rate", p.shear_rate)?)?;
            }
            ProtocolKind::StressRamp => {
                let lo = required("tau_min", p.tau_min)?;
                let hi = required("tau_max", p.tau_max)?;
                let ramp = required("ramp_time", p.ramp_time)?;
                positive("protocol.tau_min", lo)?;
                positive("protocol.tau_max", hi)?;
                positive("protocol.ramp_time", ramp)?;
                if hi <= lo {
                    return Err(ValidationError::new(
                        "protocol.tau_max",
                        format!(
                            "must exceed protocol.tau_min = {}, got {}",
                            num(lo),
                            num(hi)
                        ),
                    ));
                }
                if p.t_max < 2.0 * ramp {
                    return Err(ValidationError::new(
                        "protocol.t_max",
                        format!(
                            "must be at least 2 protocol.ramp_time = {} (the ramp up and down), \
                             got {}",
                            num(2.0 * ramp),
                            num(p.t_max)
                        ),
                    ));
                }
            }
            ProtocolKind::Oscillatory => {
                positive("protocol.amplitude", required("amplitude", p.amplitude)?)?;
                positive("protocol.omega", required("omega", p.omega)?)?;
            }
        }
        Ok(())
    }

    /// An oscillation the run can resolve: at least [`MIN_STEPS_PER_CYCLE`] time steps and
    /// [`MIN_ROWS_PER_CYCLE`] rows of the series per cycle `2 pi / omega` (the refusal names
    /// the largest `omega` and `sample_every` that would do).
    fn validate_oscillation(&self) -> Result<(), ValidationError> {
        let p = &self.protocol;
        let (ProtocolKind::Oscillatory, Some(omega)) = (p.kind, p.omega) else {
            return Ok(());
        };
        let period = 2.0 * std::f64::consts::PI / omega;
        let dt = self.dt();
        if period < MIN_STEPS_PER_CYCLE * dt {
            return Err(ValidationError::new(
                "protocol.omega",
                format!(
                    "= {} cannot be resolved by the time step dt = {} t_St ({MIN_STEPS_PER_CYCLE} \
                     steps a cycle are needed): the largest omega it resolves is {} / t_St \
                     (or choose a smaller numerics.dt_over_tm)",
                    num(omega),
                    num(dt),
                    num(2.0 * std::f64::consts::PI / (MIN_STEPS_PER_CYCLE * dt))
                ),
            ));
        }
        if period < MIN_ROWS_PER_CYCLE * p.sample_every {
            return Err(ValidationError::new(
                "protocol.sample_every",
                format!(
                    "= {} gives fewer than {MIN_ROWS_PER_CYCLE} rows a cycle of omega = {}: \
                     use protocol.sample_every <= {}",
                    num(p.sample_every),
                    num(omega),
                    num(period / MIN_ROWS_PER_CYCLE)
                ),
            ));
        }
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

    /// The keys against each other, in this order: `h0` below the cut-off, the particle
    /// scheme against the mass, the step against the inertia, the sampling within the run,
    /// the initial box against the interaction range.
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
        self.validate_particle_scheme()?;
        self.validate_inertial_step()?;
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
        self.validate_oscillation()?;
        self.validate_initial_box()
    }

    /// The particle scheme against the mass (`overdamped` exactly when `ti = 0`), and, for
    /// massless particles, the step against the explicit gap update.
    fn validate_particle_scheme(&self) -> Result<(), ValidationError> {
        let (m, n) = (&self.material, &self.numerics);
        let overdamped = n.particle_scheme == ParticleScheme::Overdamped;
        if overdamped && m.ti != 0.0 {
            return Err(ValidationError::new(
                "numerics.particle_scheme",
                format!(
                    "= \"overdamped\" models massless particles and needs material.ti = 0, got \
                     material.ti = {}: set material.ti = 0 (--ti 0 when preparing, --massless \
                     when shearing a packing), or choose an inertial particle scheme (gear, \
                     verlet, scaled; the presets faithful, fast)",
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
        Ok(())
    }

    /// The step of an inertial scheme against the inertia: `dt <= t_i / 10`.
    fn validate_inertial_step(&self) -> Result<(), ValidationError> {
        let (m, n) = (&self.material, &self.numerics);
        let overdamped = n.particle_scheme == ParticleScheme::Overdamped;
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
        Ok(())
    }

    /// The smallest side of the initial box above twice the interaction range.
    fn validate_initial_box(&self) -> Result<(), ValidationError> {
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
