//! The tracking of the pairs load-bearing at t = 0 (`softdyn_experiment::separation`) on a
//! few-pair scene where the crossing of every threshold can be read off directly.

use nalgebra::Vector3;
use softdyn_cell::{Cell, NeighbourParams, PairId};
use softdyn_contact::{Material, NormalModel, NormalState, Scheme};
use softdyn_experiment::Simulation;
use softdyn_experiment::separation::SeparationTracker;
use softdyn_integrator::{
    CellDrive, ExternalForces, Numerics, ParticleScheme, Particles, StoredPair, System,
};

const H0: f64 = 2e-3;
const KAPPA: f64 = 1e-3;
const CUTOFF: f64 = 0.25;
/// The pull on pair A, in `P d^2` (pair B keeps the confining load 1).
const PULL: f64 = 2.0;

/// Two separate pairs of unit spheres in a fixed box, both in the static compression under
/// `F_conf = 1`: pair A = (0, 1) along x is pulled apart by `PULL` from t = 0, pair B = (2, 3)
/// stays pressed by the load 1 (external forces on the centres).
fn two_pairs() -> Simulation {
    let m = Material::reduced(KAPPA, H0, 8.0).unwrap();
    let sc = m.static_contact(1.0, 0.5, 0.5).unwrap();
    let cell = Cell::new(14.0, 6.0, 6.0, 1.0 + CUTOFF + 0.1).unwrap();
    let a0 = Vector3::new(6.0, 1.5, 3.0);
    let b0 = Vector3::new(6.0, 4.5, 3.0);
    let positions = vec![
        a0,
        a0 + Vector3::new(sc.r, 0.0, 0.0),
        b0,
        b0 + Vector3::new(sc.r, 0.0, 0.0),
    ];
    let p = Particles::spheres(positions.clone(), vec![0.5; 4], 0.1);
    let pair = |i: usize, j: usize| StoredPair {
        id: PairId::new(i, j),
        state: NormalState {
            gap: sc.h,
            branch: cell.min_image(&positions[i], &positions[j]).l,
        },
    };
    let numerics = Numerics {
        particle_scheme: ParticleScheme::Verlet,
        contact_scheme: Scheme::Implicit,
        dt: 10.0 * m.maxwell_time(),
        neighbours: NeighbourParams::new(CUTOFF, 0.1).unwrap(),
        verify_list: false,
    };
    let pairs = vec![pair(0, 1), pair(2, 3)];
    let mut s = System::with_pairs(
        NormalModel::new(m).unwrap(),
        p,
        cell,
        CellDrive::fixed(),
        numerics,
        pairs,
        None,
    )
    .unwrap();
    s.set_external_forces(Some(ExternalForces::new(|_, i| {
        // Pair A: -x on 0, +x on 1 (pull); pair B: +x on 2, -x on 3 (the confining load).
        let f = [-PULL, PULL, 1.0, -1.0][i];
        Vector3::new(f, 0.0, 0.0)
    })))
    .unwrap();
    Simulation::Normal(s)
}

/// Pair A's gap measure now: its gap `h` within the cut-off, the surface distance of the centres
/// once it has left it.
fn gap_a(sim: &Simulation) -> f64 {
    match sim.pairs().iter().find(|p| p.id == PairId::new(0, 1)) {
        Some(p) => p.state.gap,
        None => {
            let x = &sim.particles().position;
            sim.cell().min_image(&x[0], &x[1]).l.norm() - 1.0
        }
    }
}

#[test]
fn a_pulled_pair_opens_past_each_threshold_at_the_step_its_gap_does() {
    let mut sim = two_pairs();
    let mut tracker = SeparationTracker::start(&sim);
    assert_eq!(tracker.len(), 2, "both pairs bear the load 1 > 0.1 F_conf");
    let row = tracker.row(&sim);
    assert_eq!(
        (row.open_2h0, row.open_10h0, row.open_cutoff),
        (0.0, 0.0, 0.0)
    );
    assert_eq!(
        (row.bearing_fraction, row.tension_fraction),
        (1.0, 0.0),
        "{row:?}"
    );
    assert_eq!(row.hertz_fraction, 1.0, "h0 = 2e-3 < kappa^(2/3): Hertz");
    assert!((row.gap_median - 1.0).abs() < 1e-9, "{row:?}");
    assert!((row.coordination - 2.0 * 2.0 / 4.0).abs() < 1e-12);

    // The step at which A's gap first exceeds each threshold, read off directly.
    let thresholds = [2.0 * H0, 10.0 * H0, CUTOFF];
    let mut first: [Option<u64>; 3] = [None; 3];
    let mut saw_tension = false;
    for step in 1..200_000u64 {
        sim.step().unwrap();
        tracker.update(&sim);
        let g = gap_a(&sim);
        for (k, &x) in thresholds.iter().enumerate() {
            if first[k].is_none() && g > x {
                first[k] = Some(step);
            }
        }
        let row = tracker.row(&sim);
        let open = [row.open_2h0, row.open_10h0, row.open_cutoff];
        for k in 0..3 {
            let expect = if first[k].is_some() { 0.5 } else { 0.0 };
            assert_eq!(open[k], expect, "step {step}, threshold {}", thresholds[k]);
        }
        // Pair B never opens and keeps bearing the load; A is pulled (tension) while within
        // the cut-off.
        assert!(row.bearing_fraction >= 0.5, "{row:?}");
        saw_tension |= row.tension_fraction == 0.5;
        if first[2].is_some_and(|s| step > s + 5) {
            assert_eq!(row.bearing_fraction, 0.5, "only B bears the load now");
            assert_eq!(row.tension_fraction, 0.0, "A has left: no force");
            assert_eq!(row.hertz_fraction, 0.5, "B stays on the Hertz side");
            assert!((row.gap_median - 1.0).abs() < 1e-6, "B's gap: {row:?}");
            break;
        }
    }
    assert!(saw_tension, "pair A was pulled");
    let [a, b, c] = first.map(|s| s.expect("pair A opened past every threshold"));
    eprintln!("pair A opened past 2 h0, 10 h0, the cut-off at steps {a}, {b}, {c}");
    assert!(a < b && b < c, "steps {a} < {b} < {c}");

    // The checkpoint form gives back the same tracker.
    let again = SeparationTracker::from_records(&sim, &tracker.to_records()).unwrap();
    assert_eq!(again, tracker);
    assert_eq!(again.row(&sim), tracker.row(&sim));
}

#[test]
fn a_checkpoint_record_out_of_order_or_past_n_is_refused() {
    let sim = two_pairs();
    let tracker = SeparationTracker::start(&sim);
    let mut records = tracker.to_records();
    records.reverse();
    let e = SeparationTracker::from_records(&sim, &records).unwrap_err();
    assert!(e.contains("out of order"), "{e}");
    let mut records = tracker.to_records();
    records[1].j = 9;
    let e = SeparationTracker::from_records(&sim, &records).unwrap_err();
    assert!(e.contains("tracked_pairs[1]") && e.contains("N = 4"), "{e}");
    let mut records = tracker.to_records();
    records[0].max_gap = f64::NAN;
    assert!(SeparationTracker::from_records(&sim, &records).is_err());
}
