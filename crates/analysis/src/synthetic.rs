//! Synthetic strain histories with known answers, for tests, benchmarks and demonstrations.
//!
//! [`CreepFlowCurve`]: an elastic jump that follows the ramp, a creep line, a flow line meeting it
//! at a known Delta (sharply or through a smooth knee), plus Gaussian noise.
//! [`SaturatingCurve`]: an elastic jump and a creep that saturates (an arrested run).
//! The noise is a fixed SplitMix64 stream turned Gaussian by Box-Muller: same seed, same bits.

use crate::error::AnalysisError;
use crate::series::Series;

/// SplitMix64 pseudo-random stream with Box-Muller Gaussian samples (deterministic).
#[derive(Debug, Clone)]
pub struct GaussianNoise {
    state: u64,
    spare: Option<f64>,
}

impl GaussianNoise {
    /// A stream seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        GaussianNoise {
            state: seed ^ 0x853c_49e6_748f_ea9b,
            spare: None,
        }
    }

    /// Next uniform sample in (0, 1) (53 random bits, never 0).
    pub fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Next standard normal sample: `sqrt(-2 ln u1) (cos, sin)(2 pi u2)`.
    pub fn normal(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let a = std::f64::consts::TAU * u2;
        self.spare = Some(r * a.sin());
        r * a.cos()
    }
}

/// Softplus `w ln(1 + exp(x / w))`, evaluated without overflow; `max(x, 0)` for `w = 0`.
fn ramp(x: f64, w: f64) -> f64 {
    if w <= 0.0 {
        return x.max(0.0);
    }
    let y = x / w;
    w * (y.max(0.0) + (-y.abs()).exp().ln_1p())
}

/// A creep-then-flow strain history with a known Delta (t in t_St):
/// `gamma(t) = J (1 - e^{-t/beta}) + s_c (t - beta (1 - e^{-t/beta})) + (s_f - s_c) R(t - Delta)`
/// plus noise, with `R` the ramp `max(x, 0)` (or its smooth version of width `knee`). The creep
/// term is driven by `tau(t) / tau_f`; after the ramp the two asymptotes
/// `J - s_c beta + s_c t` and `J - s_c beta + s_c t + (s_f - s_c)(t - Delta)` meet exactly at
/// `t = Delta`. With `creep_rate = flow_rate` it is a straight flowing line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CreepFlowCurve {
    /// Ramp time of the stress, t_St.
    pub beta: f64,
    /// Elastic strain J reached at the end of the ramp.
    pub elastic_jump: f64,
    /// Creep rate s_c, 1/t_St.
    pub creep_rate: f64,
    /// Flow rate s_f, 1/t_St.
    pub flow_rate: f64,
    /// The true creep time Delta, t_St.
    pub delta: f64,
    /// Width of the smooth knee, t_St (0: a sharp corner).
    pub knee: f64,
    /// Standard deviation of the added Gaussian noise (strain).
    pub noise: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// Sampling interval, t_St.
    pub dt: f64,
    /// Last sample time, t_St.
    pub t_max: f64,
}

impl CreepFlowCurve {
    /// The noise-free strain at time `t` (formula in the type's documentation).
    pub fn gamma_exact(&self, t: f64) -> f64 {
        let e = (-t / self.beta).exp();
        self.elastic_jump * (1.0 - e)
            + self.creep_rate * (t - self.beta * (1.0 - e))
            + (self.flow_rate - self.creep_rate) * ramp(t - self.delta, self.knee)
    }

    /// Samples at `t = 0, dt, 2 dt, .. <= t_max` with noise, as a [`Series`] (checked by
    /// [`Series::from_columns`], so non-finite parameters give an error, not NaN rows).
    pub fn series(&self) -> Result<Series, AnalysisError> {
        sample(self.dt, self.t_max, self.noise, self.seed, |t| {
            self.gamma_exact(t)
        })
    }
}

/// An arrested strain history: `gamma(t) = J (1 - e^{-t/beta}) + G (1 - e^{-t/T})` plus noise:
/// the creep saturates at the strain `J + G` with time constant `T` (t in t_St).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SaturatingCurve {
    /// Ramp time of the stress, t_St.
    pub beta: f64,
    /// Elastic strain J.
    pub elastic_jump: f64,
    /// Creep strain G reached at long times.
    pub creep_strain: f64,
    /// Creep time constant T, t_St.
    pub creep_time: f64,
    /// Standard deviation of the added Gaussian noise (strain).
    pub noise: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// Sampling interval, t_St.
    pub dt: f64,
    /// Last sample time, t_St.
    pub t_max: f64,
}

impl SaturatingCurve {
    /// The noise-free strain at time `t`.
    pub fn gamma_exact(&self, t: f64) -> f64 {
        self.elastic_jump * (1.0 - (-t / self.beta).exp())
            + self.creep_strain * (1.0 - (-t / self.creep_time).exp())
    }

    /// Samples at `t = 0, dt, 2 dt, .. <= t_max` with noise, as a [`Series`] (checked by
    /// [`Series::from_columns`], so non-finite parameters give an error, not NaN rows).
    pub fn series(&self) -> Result<Series, AnalysisError> {
        sample(self.dt, self.t_max, self.noise, self.seed, |t| {
            self.gamma_exact(t)
        })
    }
}

fn sample(
    dt: f64,
    t_max: f64,
    noise: f64,
    seed: u64,
    f: impl Fn(f64) -> f64,
) -> Result<Series, AnalysisError> {
    let n = if dt > 0.0 && t_max >= 0.0 && (t_max / dt) < 1e9 {
        (t_max / dt).floor() as usize + 1
    } else {
        0
    };
    let mut rng = GaussianNoise::new(seed);
    let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
    let gamma: Vec<f64> = t.iter().map(|&x| f(x) + noise * rng.normal()).collect();
    Series::from_columns(&format!("synthetic(seed {seed})"), t, gamma)
}
