//! The checks of a state's content ([`Snapshot::validate`]): header, scene, finite numbers,
//! particles inside the cell, well-formed pairs.

use std::collections::HashSet;

use super::{STATE_FORMAT, STATE_FORMAT_VERSION, Snapshot};
use crate::error::ValidationError;
use crate::scene::num;
// Named in the doc comments only.
#[cfg(doc)]
use crate::scene::Scene;

impl Snapshot {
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
        if let Some(m) = &self.multistep {
            if !(m.dt.is_finite() && m.dt > 0.0) {
                return Err(ValidationError::new(
                    "multistep.dt",
                    format!("must be finite and positive, got {}", num(m.dt)),
                ));
            }
            if m.secant.len() != self.particles.len() {
                return Err(ValidationError::new(
                    "multistep.secant",
                    format!(
                        "holds {} rates for {} particles",
                        m.secant.len(),
                        self.particles.len()
                    ),
                ));
            }
            for (k, s) in m.secant.iter().enumerate() {
                finite3(&format!("multistep.secant[{k}]"), *s)?;
            }
            for (k, &v) in m.cell_secant.iter().enumerate() {
                finite(&format!("multistep.cell_secant[{k}]"), v)?;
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
            if let Some(s) = p.gap_secant {
                finite(&at("gap_secant"), s)?;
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
