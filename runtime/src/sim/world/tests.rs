//! Sensing checked against a brute-force scan of every target, through grabs and drops.

use super::super::geometry::{dist, wrap};
use super::*;
use proptest::prelude::*;

/// The target sensors by scanning every target (no grid, no cache).
fn brute_sense(w: &World, i: usize) -> (bool, bool, bool, bool) {
    let r = &w.robots[i];
    let p = (r.pose.x, r.pose.y);
    let ir = &w.sc.ir;
    let ir_d = w.sc.robots.radius + ir.range;
    let jaw_d = w.sc.robots.radius + w.sc.gripper.reach;
    let mut s = (false, false, false, false);
    for tg in w.targets.iter().filter(|t| t.state == TargetState::Free) {
        let d = dist(p, tg.pos);
        let rel = wrap((tg.pos.1 - p.1).atan2(tg.pos.0 - p.0) - r.pose.theta);
        let inside = |lo: f64, hi: f64| d <= ir_d && rel >= lo && rel <= hi;
        s.0 |= inside(-ir.front_half_angle, ir.front_half_angle);
        s.1 |= inside(ir.side_min, ir.side_max);
        s.2 |= inside(-ir.side_max, -ir.side_min);
        s.3 |= d <= jaw_d && rel.abs() <= w.sc.gripper.half_angle;
    }
    s
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The cached one-query sensing reads what the four separate queries read and what a
    /// scan of every free target reads (grabs leave held targets listed in the grid), and
    /// a moved robot or target is seen afresh (the cache never outlives a change).
    #[test]
    fn target_sense_agrees_with_the_separate_queries(
        seed in 0u64..1_000,
        moves in proptest::collection::vec((0.0f64..8.0, 0.0f64..8.0, -3.2f64..3.2), 1..12),
    ) {
        let sc = Scenario::default_scenario();
        let mut w = World::new(&sc, 4, Layout::Clumped, seed);
        let ir = w.sc.ir.clone();
        let (f, lo, hi) = (ir.front_half_angle, ir.side_min, ir.side_max);
        for (k, &(x, y, th)) in moves.iter().enumerate() {
            let i = k % w.robots();
            let b = w.sc.arena.bounds();
            w.place_robot(i, b.min.0 + x, b.min.1 + y, th);
            if k % 3 == 0 {
                let t = k % w.targets.len().max(1);
                // Put a target just ahead, so the jaws and sectors see something.
                let p = w.front_point(i, 0.03 * (k % 4) as f64);
                w.place_target(t, p.0, p.1);
            }
            if k % 4 == 1 {
                w.robots[i].gripper_cmd = Some(k % 8 == 1);
            }
            for j in 0..w.robots() {
                let s = w.target_sense(j);
                prop_assert_eq!((s.ir_front, s.ir_left, s.ir_right, s.in_jaws), brute_sense(&w, j));
                prop_assert_eq!(s.ir_front, w.ir_sees(j, -f, f));
                prop_assert_eq!(s.ir_left, w.ir_sees(j, lo, hi));
                prop_assert_eq!(s.ir_right, w.ir_sees(j, -hi, -lo));
                prop_assert_eq!(s.in_jaws, w.target_in_jaws(j).is_some());
            }
            w.step(k as u32 * 100, 100);
        }
    }
}

/// A grab leaves the target grid as it was, yet the grabbed target is no longer sensed; a
/// drop away from home lists it again where it fell, and the sensors see it there.
#[test]
fn grab_and_drop_keep_the_sensors_exact() {
    let sc = Scenario::default_scenario();
    let mut w = World::new(&sc, 2, Layout::Uniform, 7);
    let b = w.sc.arena.bounds();
    let (cx, cy) = ((b.min.0 + b.max.0) / 2.0, (b.min.1 + b.max.1) / 2.0);
    // The arena's middle is away from home: the assertion on the dropped target's state
    // checks that the drop leaves it free rather than returned.
    w.place_robot(0, cx, cy, 0.0);
    w.place_robot(1, cx + 2.0, cy + 2.0, std::f64::consts::PI);
    let p = w.front_point(0, 0.02);
    w.place_target(0, p.0, p.1);
    assert!(w.target_sense(0).in_jaws);
    assert!(w.target_sense(0).ir_front);
    w.robots[0].gripper_cmd = Some(true);
    w.step(0, 100);
    assert_eq!(w.targets[0].state, TargetState::Held(0));
    assert!(!w.targets_dirty, "a grab must not force a rebuild");
    let s = w.target_sense(0);
    assert_eq!(
        (s.ir_front, s.ir_left, s.ir_right, s.in_jaws),
        brute_sense(&w, 0)
    );
    assert!(!s.in_jaws);
    w.place_robot(0, cx + 1.0, cy + 2.0, 0.0);
    w.robots[0].gripper_cmd = Some(false);
    w.step(100, 100);
    assert_eq!(w.targets[0].state, TargetState::Free);
    // The dropped target lies just ahead of robot 0, which must see it again.
    for i in 0..2 {
        let s = w.target_sense(i);
        assert_eq!(
            (s.ir_front, s.ir_left, s.ir_right, s.in_jaws),
            brute_sense(&w, i)
        );
    }
    assert!(w.target_sense(0).ir_front);
}
