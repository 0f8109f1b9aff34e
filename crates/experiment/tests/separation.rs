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
    two_pairs_and(&[])
}

/// [`two_pairs`] with free spheres (index 4, 5, ...) at `movers[k].0`, each pushed by the
/// constant force `movers[k].1`.
fn two_pairs_and(movers: &[(Vector3<f64>, Vector3<f64>)]) -> Simulation {
    let m = Material::reduced(KAPPA, H0, 8.0).unwrap();
    let sc = m.static_contact(1.0, 0.5, 0.5).unwrap();
    let cell = Cell::new(14.0, 6.0, 6.0, 1.0 + CUTOFF + 0.1).unwrap();
    let a0 = Vector3::new(6.0, 1.5, 3.0);
    let b0 = Vector3::new(6.0, 4.5, 3.0);
    let mut positions = vec![
        a0,
        a0 + Vector3::new(sc.r, 0.0, 0.0),
        b0,
        b0 + Vector3::new(sc.r, 0.0, 0.0),
    ];
    positions.extend(movers.iter().map(|m| m.0));
    let p = Particles::spheres(positions.clone(), vec![0.5; positions.len()], 0.1);
    let pair = |i: usize, j: usize| StoredPair {
        id: PairId::new(i, j),
        state: NormalState {
            gap: sc.h,
            branch: cell.min_image(&positions[i], &positions[j]).l,
            gap_rate: 0.0,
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
    let pushes: Vec<Vector3<f64>> = movers.iter().map(|m| m.1).collect();
    s.set_external_forces(Some(ExternalForces::new(move |_, i| {
        // Pair A: -x on 0, +x on 1 (pull); pair B: +x on 2, -x on 3 (the confining load).
        match i {
            0..4 => Vector3::new([-PULL, PULL, 1.0, -1.0][i], 0.0, 0.0),
            _ => pushes[i - 4],
        }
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
    // The tracker reads each pair by its slot in the neighbour list, refreshed when the list is
    // rebuilt (as A's particles move off): its largest gap for A is the running maximum of the
    // direct reading at every step, across the rebuilds, until A passes the cut-off (where the
    // tracker stops, every threshold passed).
    let mut running_max = gap_a(&sim);
    let (mut generation, mut rebuilds) = (sim.listed_pairs().1, 0);
    let max_gap_a = |t: &SeparationTracker| {
        t.max_gaps()
            .find(|(id, _)| *id == PairId::new(0, 1))
            .map(|(_, g)| g)
            .expect("A is in S0")
    };
    for step in 1..200_000u64 {
        sim.step().unwrap();
        tracker.update(&sim);
        let g = gap_a(&sim);
        if sim.listed_pairs().1 != generation {
            generation = sim.listed_pairs().1;
            rebuilds += 1;
        }
        if first[2].is_none() {
            running_max = running_max.max(g);
            assert_eq!(max_gap_a(&tracker), running_max, "step {step}");
        }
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
    assert!(rebuilds >= 2, "the list was rebuilt {rebuilds} times");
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

/// The largest gaps the way the tracker first computed them, for comparison: one merge of
/// `S0` with the interacting pairs at every step, the surface distance of the centres for the
/// pairs of `S0` not interacting (until a pair has passed `saturation`).
fn merged_max_gaps(sim: &Simulation, pairs: &[PairId], max: &mut [f64], saturation: f64) {
    let x = &sim.particles().position;
    let r = &sim.particles().radius;
    let mut seen = vec![false; pairs.len()];
    sim.for_each_pair_gap(|id, gap, _| {
        if let Ok(k) = pairs.binary_search(&id) {
            seen[k] = true;
            max[k] = max[k].max(gap);
        }
    });
    for (k, id) in pairs.iter().enumerate() {
        if !seen[k] && max[k] <= saturation {
            let (i, j) = id.indices();
            let s = sim.cell().min_image(&x[i], &x[j]).l.norm() - r[i] - r[j];
            max[k] = max[k].max(s);
        }
    }
}

/// A free sphere driven past pair A, within the cut-off of both its spheres, puts its pairs
/// (0, 4) and (1, 4) into the neighbour list ahead of pair B's (2, 3): B's slot moves at
/// rebuilds, and the tracker, which reads each pair by its slot, must follow. Its largest gaps
/// equal those of a merge of `S0` with the interacting pairs at every step.
#[test]
fn the_largest_gaps_follow_the_pairs_through_rebuilds_that_move_their_slots() {
    // 1.2 d above A's axis: a gap of 0.2 d to each of its spheres as it passes (cut-off 0.25).
    let mover = (Vector3::new(2.0, 2.7, 3.0), Vector3::new(0.5, 0.0, 0.0));
    let mut sim = two_pairs_and(&[mover]);
    let mut tracker = SeparationTracker::start(&sim);
    let pairs: Vec<PairId> = tracker.max_gaps().map(|(id, _)| id).collect();
    assert_eq!(
        pairs,
        [PairId::new(0, 1), PairId::new(2, 3)],
        "S0 = A and B"
    );
    let mut reference: Vec<f64> = tracker.max_gaps().map(|(_, g)| g).collect();
    let saturation = (10.0 * H0).max(CUTOFF);
    let slot_of_b = |sim: &Simulation| sim.listed_pairs().0.binary_search(&PairId::new(2, 3));
    let first_slot = slot_of_b(&sim).expect("B is listed");
    let (mut moved, mut mover_interacted) = (false, false);
    // Until A has passed the cut-off (step 21241 without the mover; its spheres then fly on
    // and come round the periodic box).
    for step in 1..20_000u64 {
        sim.step().unwrap();
        tracker.update(&sim);
        merged_max_gaps(&sim, &pairs, &mut reference, saturation);
        let got: Vec<f64> = tracker.max_gaps().map(|(_, g)| g).collect();
        assert_eq!(got, reference, "step {step}");
        moved |= slot_of_b(&sim).expect("B stays listed") != first_slot;
        sim.for_each_pair_gap(|id, _, _| mover_interacted |= id == PairId::new(0, 4));
    }
    assert!(
        mover_interacted,
        "the mover came within the cut-off of sphere 0"
    );
    assert!(moved, "B's slot moved with the mover's pairs");
}
