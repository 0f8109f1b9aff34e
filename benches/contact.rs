//! Criterion benchmarks of the pair law (softdyn-contact): one pair evaluation, and one state
//! update per scheme, for the normal-only model and the full model with all modes.
//!
//! Each iteration processes a batch of `PAIRS` different pairs (varied gaps, deflections,
//! orientations, velocities) so that the figure is a realistic per-pair cost; divide the
//! reported time by `PAIRS` (criterion also prints the throughput in pairs per second).
//! Results: docs/parts/performance-contact.md.

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;
use softdyn::contact::{
    ContactModel, FullModel, FullState, Kinematics, Material, Modes, NormalModel, NormalState,
    Scheme, TwoBodyConfig, run_two_body,
};
use std::hint::black_box;
use std::time::Duration;

const PAIRS: usize = 1024;

/// Deterministic pseudo-random numbers in [0, 1) (64-bit LCG).
struct Lcg(u64);
impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn vector(&mut self, scale: f64) -> Vector3<f64> {
        Vector3::new(
            scale * (2.0 * self.unit() - 1.0),
            scale * (2.0 * self.unit() - 1.0),
            scale * (2.0 * self.unit() - 1.0),
        )
    }
}

/// Pairs of the paper's material (kappa = 1e-3, h0 = 2e-3, alpha = 8) with gaps from h0/2 to
/// 0.1 d, small compressive or tensile deflections, random orientations and motions.
fn pairs(material: &Material) -> (Vec<Kinematics>, Vec<FullState>) {
    let mut rng = Lcg(42);
    let mut kins = Vec::with_capacity(PAIRS);
    let mut states = Vec::with_capacity(PAIRS);
    for _ in 0..PAIRS {
        let n = loop {
            let v = rng.vector(1.0);
            if v.norm() > 0.2 && v.norm() < 1.0 {
                break v.normalize();
            }
        };
        let h = material.h0 * 0.5 * (200.0f64).powf(rng.unit());
        let delta_n = 0.01 * (2.0 * rng.unit() - 1.5);
        let branch = n * (1.0 + h + delta_n);
        let dt = rng.vector(1e-3);
        kins.push(Kinematics {
            branch,
            radius_i: 0.5,
            radius_j: 0.5,
            velocity_i: rng.vector(1e-3),
            velocity_j: rng.vector(1e-3),
            spin_i: rng.vector(1e-3),
            spin_j: rng.vector(1e-3),
        });
        // The stored branch is that of the previous step: slightly off, so that the objective
        // carry (rotation from the old normal to the new) is exercised as in a simulation.
        let old_branch = branch + rng.vector(1e-6);
        let m = old_branch.normalize();
        states.push(FullState {
            gap: h,
            delta_t: dt - m * dt.dot(&m),
            theta: rng.vector(1e-3),
            branch: old_branch,
            gap_rate: 0.0,
        });
    }
    (kins, states)
}

fn bench_model<M: ContactModel>(
    c: &mut Criterion,
    name: &str,
    model: M,
    kins: &[Kinematics],
    states: Vec<M::State>,
    dt: f64,
) {
    let mut group = c.benchmark_group(format!("contact/{name}"));
    group.throughput(Throughput::Elements(PAIRS as u64));
    group.bench_function("evaluate", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for (s, k) in states.iter().zip(kins) {
                let r = model.evaluate(black_box(s), black_box(k)).unwrap();
                sum += r.force_i.x + r.torque_i.y;
            }
            black_box(sum)
        })
    });
    for scheme in [Scheme::Explicit, Scheme::Implicit] {
        group.bench_function(format!("advance_{scheme}"), |b| {
            b.iter_batched_ref(
                || states.clone(),
                |st| {
                    let mut sum = 0.0;
                    for (s, k) in st.iter_mut().zip(kins) {
                        let r = model.advance(s, black_box(k), dt, scheme).unwrap();
                        sum += r.force_i.x + r.torque_i.y;
                    }
                    black_box(sum)
                },
                BatchSize::SmallInput,
            )
        });
    }
    group.finish();
}

fn contact(c: &mut Criterion) {
    let material = Material::reduced(1e-3, 2e-3, 8.0).unwrap();
    let dt = 0.2 * material.maxwell_time();
    let (kins, full_states) = pairs(&material);
    let normal_states: Vec<NormalState> = full_states
        .iter()
        .map(|s| NormalState {
            gap: s.gap,
            branch: s.branch,
            gap_rate: 0.0,
        })
        .collect();
    bench_model(
        c,
        "normal",
        NormalModel::new(material).unwrap(),
        &kins,
        normal_states,
        dt,
    );
    bench_model(
        c,
        "full_all_modes",
        FullModel::new(material, Modes::ALL).unwrap(),
        &kins,
        full_states.clone(),
        dt,
    );
    bench_model(
        c,
        "full_sliding_only",
        FullModel::new(
            material,
            Modes {
                sliding: true,
                rotation: false,
            },
        )
        .unwrap(),
        &kins,
        full_states,
        dt,
    );
}

/// Whole two-body separation runs (h0 = 0.1, the paper's dt = t_M/5: 14 840 steps massless,
/// 66 491 inertial), for the per-step cost of `softdyn two-body`.
fn two_body(c: &mut Criterion) {
    let mut group = c.benchmark_group("contact/two_body_h0_0.1");
    group.sample_size(10);
    for (name, ti) in [("massless", 0.0), ("inertial", 0.1)] {
        for scheme in [Scheme::Explicit, Scheme::Implicit] {
            let cfg = TwoBodyConfig {
                h0: 0.1,
                ti,
                scheme,
                ..TwoBodyConfig::default()
            };
            let steps = run_two_body(&cfg).unwrap().steps;
            group.throughput(Throughput::Elements(steps));
            group.bench_function(format!("{name}_{scheme}"), |b| {
                b.iter(|| black_box(run_two_body(black_box(&cfg)).unwrap().t_sep))
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(40)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = contact, two_body
}
criterion_main!(benches);
