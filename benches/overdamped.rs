//! One step of the overdamped (massless) particle scheme beside the `fast` step it
//! replaces, on the jittered FCC packings of `benches/step.rs` (N = 1000 and 1e4, all modes,
//! the creep drive: `P = 1`, `tau` ramping to 0.5): the overdamped scheme at `dt = 100 t_M`
//! (`softdyn_scene::OVERDAMPED`), massless particles, the cell's drag time 1e-3 t_St; `fast`
//! at its preset step (`softdyn_scene::FAST`) with `t_i = 0.1`. The overdamped runs print, per
//! step, the Newton iterations, the conjugate-gradient iterations, the pair evaluations, the
//! share of the step's wall time spent in the conjugate gradients, and the residual reached.
//! `overdamped_step/adaptive` is one accepted step of the adaptive step (`softdyn_scene::ADAPTIVE`)
//! after the ramp, with the mean step it took, for the cost per simulated `t_St`.
//! Results: docs/parts/performance-integrator.md.

mod common;

use common::{CUTOFF, fcc};
use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use softdyn::cell::NeighbourParams;
use softdyn::contact::{FullModel, Material, Modes, Scheme};
use softdyn::experiment::particle_scheme;
use softdyn::integrator::{CellDrive, Numerics, ParticleScheme, ShearStress, StepControl, System};
use softdyn::scene::{ADAPTIVE, FAST, OVERDAMPED};

/// The creep system after `warm` steps with the given scheme, `dt / t_M`, `t_i` and cell time.
fn creep(
    material: Material,
    cells: [usize; 3],
    scheme: ParticleScheme,
    dt_over_tm: f64,
    ti: f64,
    t_cell: f64,
    warm: u64,
) -> System<FullModel> {
    let skin = FAST.skin;
    let (p, cell) = fcc(cells, 17, skin, ti);
    let numerics = Numerics {
        particle_scheme: scheme,
        contact_scheme: Scheme::Implicit,
        dt: dt_over_tm * material.maxwell_time(),
        neighbours: NeighbourParams::new(CUTOFF, skin).unwrap(),
        verify_list: false,
    };
    let drive = CellDrive {
        pressure: Some(1.0),
        shear: Some(ShearStress::Ramp {
            tau_f: 0.5,
            beta: 1.0,
        }),
        response_time: t_cell,
    };
    let model = FullModel::new(material, Modes::ALL).unwrap();
    let mut s = System::new(model, p, cell, drive, numerics).unwrap();
    s.run(warm).unwrap();
    s
}

fn bench(c: &mut Criterion) {
    let material = Material::reduced(1e-3, 2e-3, 8.0).unwrap();
    let mut group = c.benchmark_group("overdamped_step");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for (n, cells) in [(1000usize, [5, 5, 10]), (10000, [10, 10, 25])] {
        group.throughput(Throughput::Elements(n as u64));
        let mut od = pool.install(|| {
            creep(
                material,
                cells,
                ParticleScheme::Overdamped,
                OVERDAMPED.dt_over_tm,
                0.0,
                1e-3,
                10,
            )
        });
        let before = od.balance_stats();
        group.bench_with_input(BenchmarkId::new("overdamped_100tm", n), &n, |b, _| {
            pool.install(|| b.iter(|| black_box(&mut od).step().unwrap()))
        });
        let after = od.balance_stats();
        let steps = (after.steps - before.steps).max(1) as f64;
        eprintln!(
            "overdamped N = {n} ({} pairs): per step {:.2} Newton iterations, {:.1} CG iterations, \
             {:.2} pair evaluations; CG share of the step {:.1} %; last residual {:.2e} P d^2",
            od.observables().pairs,
            (after.total_newton - before.total_newton) as f64 / steps,
            (after.total_cg - before.total_cg) as f64 / steps,
            (after.total_evaluations - before.total_evaluations) as f64 / steps,
            100.0 * (after.cg_seconds - before.cg_seconds)
                / (after.step_seconds - before.step_seconds),
            after.residual
        );
        let mut fast = pool.install(|| {
            creep(
                material,
                cells,
                particle_scheme(FAST.particle_scheme),
                FAST.dt_over_tm,
                0.1,
                0.025,
                10,
            )
        });
        let t0 = fast.time();
        let mut fast_steps = 0u64;
        group.bench_with_input(BenchmarkId::new("fast", n), &n, |b, _| {
            pool.install(|| {
                b.iter(|| {
                    fast_steps += 1;
                    black_box(&mut fast).step().unwrap()
                })
            })
        });
        eprintln!(
            "fast N = {n}: {:.1} t_M a step",
            (fast.time() - t0) / fast_steps as f64 / material.maxwell_time()
        );
        // The adaptive step (the `adaptive` preset's tolerance, bounds 1-1e4 t_M) on the same
        // creep, after its ramp: one accepted step per iteration, its rejected attempts
        // included; with the mean step it took, the cost per simulated t_St against `fast`'s.
        let mut adaptive = pool.install(|| {
            let mut s = creep(
                material,
                cells,
                ParticleScheme::Overdamped,
                ADAPTIVE.dt_over_tm,
                0.0,
                1e-3,
                0,
            );
            let tm = material.maxwell_time();
            let control = StepControl {
                tolerance: ADAPTIVE.tolerance.unwrap(),
                dt_min: tm,
                dt_max: 1e4 * tm,
            };
            s.set_step_control(Some(control), None).unwrap();
            while s.time() < 3.0 {
                s.step().unwrap();
            }
            s
        });
        let (t0, (_, c0)) = (adaptive.time(), adaptive.step_control().unwrap());
        group.bench_with_input(BenchmarkId::new("adaptive", n), &n, |b, _| {
            pool.install(|| b.iter(|| black_box(&mut adaptive).step().unwrap()))
        });
        let (_, c1) = adaptive.step_control().unwrap();
        let accepted = (c1.accepted - c0.accepted).max(1) as f64;
        eprintln!(
            "adaptive N = {n}: mean step {:.0} t_M, {:.2} attempts an accepted step",
            (adaptive.time() - t0) / accepted / material.maxwell_time(),
            (c1.accepted + c1.rejected - c0.accepted - c0.rejected) as f64 / accepted
        );
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
