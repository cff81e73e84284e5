//! The geometry of each sensor, actuator and op of a simulated robot: IR sectors and range,
//! bumpers, gripper capture and drops at home, beacon range, camera field of view, occlusion,
//! oblique view and minimum distance, turret and turn ops, faults.

mod sim_support;

use mindart_lang::ir::Value;
use mindart_runtime::port::RobotPort;
use mindart_runtime::sim::{Layout, Scenario, World, WorldEvent};
use sim_support::*;
use std::f64::consts::{FRAC_PI_2, PI};

fn cmd(w: &mut World, robot: usize, actuator: usize, args: &[Value]) {
    let b = binding();
    w.port(&b, robot, 0).command(actuator, args);
}

fn steps(w: &mut World, from: u32, n: u32) -> u32 {
    let mut t = from;
    for _ in 0..n {
        w.step(t, 100);
        t += 100;
    }
    t
}

/// Pins D-sim-9.
#[test]
fn ir_sectors_and_range() {
    let b = binding();
    let mut w = bare_world(1, 1);
    w.place_robot(0, 4.0, 0.0, 0.0);
    // 0.65 m beyond the front edge, dead ahead: front only.
    w.place_target(0, 4.0 + 0.15 + 0.65, 0.0);
    assert!(read(&mut w, &b, 0, IR_FRONT));
    assert!(!read(&mut w, &b, 0, IR_LEFT) && !read(&mut w, &b, 0, IR_RIGHT));
    // Beyond the 0.7 m range: nothing.
    w.place_target(0, 4.0 + 0.15 + 0.75, 0.0);
    assert!(!read(&mut w, &b, 0, IR_FRONT));
    // 8 deg left is still front (the default ±12 deg); 40 deg left is the left sector.
    let at = |deg: f64| {
        (
            4.0 + 0.6 * deg.to_radians().cos(),
            0.6 * deg.to_radians().sin(),
        )
    };
    let (x, y) = at(8.0);
    w.place_target(0, x, y);
    assert!(read(&mut w, &b, 0, IR_FRONT) && !read(&mut w, &b, 0, IR_LEFT));
    let (x, y) = at(40.0);
    w.place_target(0, x, y);
    assert!(!read(&mut w, &b, 0, IR_FRONT) && read(&mut w, &b, 0, IR_LEFT));
    let (x, y) = at(-90.0);
    w.place_target(0, x, y);
    assert!(read(&mut w, &b, 0, IR_RIGHT) && !read(&mut w, &b, 0, IR_LEFT));
    // Behind (outside every sector).
    let (x, y) = at(175.0);
    w.place_target(0, x, y);
    assert!(
        !read(&mut w, &b, 0, IR_FRONT)
            && !read(&mut w, &b, 0, IR_LEFT)
            && !read(&mut w, &b, 0, IR_RIGHT)
    );
}

/// Pins D-sim-4, D-sim-5.
#[test]
fn driving_into_a_wall_stops_and_presses_the_front_bumper() {
    let b = binding();
    let mut w = bare_world(1, 0);
    w.place_robot(0, 7.5, 0.0, 0.0);
    cmd(&mut w, 0, DRIVE, &[Value::Num(1.0), Value::Num(1.0)]);
    steps(&mut w, 0, 30);
    let (x, _, _) = w.robot_pose(0);
    assert!(
        (x - (8.0 - 0.15)).abs() < 0.01,
        "stopped at the wall, x = {x}"
    );
    assert!(read(&mut w, &b, 0, BUMP_FRONT));
    assert!(!read(&mut w, &b, 0, BUMP_REAR));
    assert_eq!(w.metrics().wall_contacts, 1, "one contact episode");
    // Backing away releases the bumper.
    cmd(&mut w, 0, DRIVE, &[Value::Num(-1.0), Value::Num(-1.0)]);
    steps(&mut w, 3000, 5);
    assert!(!read(&mut w, &b, 0, BUMP_FRONT) && !read(&mut w, &b, 0, BUMP_REAR));
}

/// Pins D-sim-5.
#[test]
fn reversing_into_a_wall_presses_the_rear_bumper() {
    let b = binding();
    let mut w = bare_world(1, 0);
    w.place_robot(0, 7.5, 0.0, PI);
    cmd(&mut w, 0, DRIVE, &[Value::Num(-1.0), Value::Num(-1.0)]);
    steps(&mut w, 0, 30);
    assert!(read(&mut w, &b, 0, BUMP_REAR) && !read(&mut w, &b, 0, BUMP_FRONT));
}

/// Pins D-sim-5.
#[test]
fn obstacles_stop_robots_too() {
    let b = binding();
    let mut s = Scenario::default_scenario();
    assert!(s.set("targets.count", "0").is_ok());
    let mut w = World::new(&s, 1, Layout::Uniform, 1);
    // The default obstacle centered at (5, 2.5), 0.4 m square.
    w.place_robot(0, 4.0, 2.5, 0.0);
    cmd(&mut w, 0, DRIVE, &[Value::Num(1.0), Value::Num(1.0)]);
    steps(&mut w, 0, 40);
    let (x, _, _) = w.robot_pose(0);
    assert!((x - (4.8 - 0.15)).abs() < 0.01, "x = {x}");
    assert!(read(&mut w, &b, 0, BUMP_FRONT));
}

/// Pins D-sim-6.
#[test]
fn robot_contacts_push_apart_and_count_once_per_episode() {
    let b = binding();
    let mut w = bare_world(2, 0);
    w.place_robot(0, 3.0, 0.0, 0.0);
    w.place_robot(1, 4.0, 0.0, PI);
    cmd(&mut w, 0, DRIVE, &[Value::Num(1.0), Value::Num(1.0)]);
    cmd(&mut w, 1, DRIVE, &[Value::Num(1.0), Value::Num(1.0)]);
    let t = steps(&mut w, 0, 40);
    let (x0, _, _) = w.robot_pose(0);
    let (x1, _, _) = w.robot_pose(1);
    assert!(x1 - x0 >= 0.3 - 1e-6, "discs do not overlap: {x0} {x1}");
    assert!(read(&mut w, &b, 0, BUMP_FRONT) && read(&mut w, &b, 1, BUMP_FRONT));
    assert_eq!(w.metrics().collisions, 1);
    let ev = w.drain_events();
    assert_eq!(
        ev.iter()
            .filter(|e| matches!(e, WorldEvent::Collision { a: 0, b: 1, .. }))
            .count(),
        1
    );
    // Part, then meet again: a second episode.
    cmd(&mut w, 0, DRIVE, &[Value::Num(-1.0), Value::Num(-1.0)]);
    cmd(&mut w, 1, DRIVE, &[Value::Num(-1.0), Value::Num(-1.0)]);
    let t = steps(&mut w, t, 5);
    cmd(&mut w, 0, DRIVE, &[Value::Num(1.0), Value::Num(1.0)]);
    cmd(&mut w, 1, DRIVE, &[Value::Num(1.0), Value::Num(1.0)]);
    steps(&mut w, t, 10);
    assert_eq!(w.metrics().collisions, 2);
}

/// Pins D-sim-7, D-sim-10.
#[test]
fn gripper_captures_a_target_in_the_jaws_and_carries_it() {
    let b = binding();
    let mut w = bare_world(1, 1);
    w.place_robot(0, 4.0, 0.0, 0.0);
    w.place_target(0, 4.0 + 0.15 + 0.1, 0.05);
    assert!(read(&mut w, &b, 0, IN_GRIPPER));
    assert!(!read(&mut w, &b, 0, HOLDING));
    cmd(&mut w, 0, GRIPPER, &[Value::Bool(true)]);
    let t = steps(&mut w, 0, 1);
    assert!(read(&mut w, &b, 0, HOLDING));
    assert_eq!(w.metrics().grabs, 1);
    // The held target is no longer free: not in the jaws, not seen by IR.
    assert!(!read(&mut w, &b, 0, IN_GRIPPER) && !read(&mut w, &b, 0, IR_FRONT));
    cmd(&mut w, 0, DRIVE, &[Value::Num(1.0), Value::Num(1.0)]);
    steps(&mut w, t, 10);
    let (x, _, _) = w.robot_pose(0);
    let (tp, returned) = w.targets()[0];
    assert!(!returned);
    assert!(
        (tp.0 - (x + 0.15)).abs() < 1e-9,
        "the target moves with the robot"
    );
}

/// Pins D-sim-7.
#[test]
fn gripper_misses_a_target_outside_the_jaws() {
    let b = binding();
    let mut w = bare_world(1, 1);
    w.place_robot(0, 4.0, 0.0, 0.0);
    // 30 deg off the axis (jaws are ±15 deg).
    let a: f64 = 30f64.to_radians();
    w.place_target(0, 4.0 + 0.25 * a.cos(), 0.25 * a.sin());
    assert!(!read(&mut w, &b, 0, IN_GRIPPER));
    // Too far ahead (0.3 m beyond the front edge, reach is 0.2 m).
    w.place_target(0, 4.0 + 0.45, 0.0);
    assert!(!read(&mut w, &b, 0, IN_GRIPPER));
    cmd(&mut w, 0, GRIPPER, &[Value::Bool(true)]);
    steps(&mut w, 0, 1);
    assert!(!read(&mut w, &b, 0, HOLDING));
}

/// Pins D-sim-7, D-sim-8.
#[test]
fn a_drop_within_the_home_radius_is_a_return() {
    let b = binding();
    let mut w = bare_world(1, 2);
    w.place_target(1, 6.0, 3.0);
    // Home is (1.5, 0) with radius 1 m.
    w.place_robot(0, 2.0, 0.0, PI);
    w.place_target(0, 2.0 - 0.15 - 0.05, 0.0);
    cmd(&mut w, 0, GRIPPER, &[Value::Bool(true)]);
    w.step(1000, 100);
    cmd(&mut w, 0, GRIPPER, &[Value::Bool(false)]);
    w.step(5000, 100);
    let m = w.metrics();
    assert_eq!(m.return_times_ms[0], Some(5000));
    assert_eq!(m.returned_by[0], Some(0));
    assert_eq!(m.drops, 1);
    assert!(w.targets()[0].1);
    assert!(!w.all_returned());
    let ev = w.drain_events();
    assert!(ev.contains(&WorldEvent::Returned {
        target: 0,
        robot: 0,
        t_ms: 5000
    }));
    // The next grab measures the time from that return (Table 2).
    w.place_robot(0, 5.5, 3.0, 0.0);
    w.place_target(1, 5.5 + 0.2, 3.0);
    cmd(&mut w, 0, GRIPPER, &[Value::Bool(false)]);
    w.step(6000, 100);
    cmd(&mut w, 0, GRIPPER, &[Value::Bool(true)]);
    w.step(9000, 100);
    assert!(read(&mut w, &b, 0, HOLDING));
    assert_eq!(w.metrics().drop_to_grab_ms, vec![4000]);
    assert_eq!(w.metrics().mean_drop_to_grab_s(), Some(4.0));
    // Drop the second one at home too: all returned, the last return is the run's time.
    w.place_robot(0, 1.5, 0.0, 0.0);
    cmd(&mut w, 0, GRIPPER, &[Value::Bool(false)]);
    w.step(12_000, 100);
    assert!(w.all_returned());
    assert_eq!(w.metrics().last_return_ms(), Some(12_000));
}

/// Pins D-sim-7.
#[test]
fn a_drop_away_from_home_leaves_a_free_target() {
    let b = binding();
    let mut w = bare_world(1, 1);
    w.place_robot(0, 5.0, 0.0, 0.0);
    w.place_target(0, 5.2, 0.0);
    cmd(&mut w, 0, GRIPPER, &[Value::Bool(true)]);
    w.step(0, 100);
    cmd(&mut w, 0, GRIPPER, &[Value::Bool(false)]);
    w.step(100, 100);
    assert_eq!(w.metrics().return_times_ms[0], None);
    assert!(!read(&mut w, &b, 0, HOLDING));
    assert!(
        read(&mut w, &b, 0, IR_FRONT),
        "the dropped target is free again"
    );
}

/// Pins D-sim-17, D-sim-14.
#[test]
fn beacon_is_seen_within_range_and_field_of_view() {
    let b = binding();
    let mut w = bare_world(2, 0);
    w.place_robot(0, 2.0, 0.0, 0.0);
    w.place_robot(1, 6.0, 0.5, PI);
    let (none, _) = run_op(&mut w, &b, 0, FIND_BEACON, &[], 0, 400);
    assert_eq!(none, Value::None, "beacon off");
    cmd(&mut w, 1, BEACON, &[Value::Bool(true)]);
    let (v, t) = run_op(&mut w, &b, 0, FIND_BEACON, &[], 1000, 400);
    assert_eq!(t, 1400, "one frame: the op's bound");
    let expect = (0.5f64).atan2(4.0);
    assert!((v.as_f32() as f64 - expect).abs() < 1e-5, "{v:?}");
    // Beyond 4.5 m: unseen.
    w.place_robot(1, 6.8, 0.0, PI);
    let (v, _) = run_op(&mut w, &b, 0, FIND_BEACON, &[], 2000, 400);
    assert_eq!(v, Value::None);
    // Within range but 90 deg to the side: outside the 60 deg field of view...
    w.place_robot(1, 2.0, 3.0, 0.0);
    let (v, _) = run_op(&mut w, &b, 0, FIND_BEACON, &[], 3000, 400);
    assert_eq!(v, Value::None);
    // ... until the turret points there.
    let (_, t) = run_op(
        &mut w,
        &b,
        0,
        AIM_TURRET,
        &[Value::Num(FRAC_PI_2 as f32)],
        4000,
        300,
    );
    let (v, _) = run_op(&mut w, &b, 0, FIND_BEACON, &[], t, 400);
    assert!((v.as_f32() as f64 - FRAC_PI_2).abs() < 1e-5, "{v:?}");
}

/// Pins D-sim-12.
#[test]
fn camera_sees_a_landmark_only_inside_the_field_of_view() {
    let b = binding();
    let mut w = bare_world(1, 0);
    // Facing landmark 2 (green, at the origin) from 4 m.
    w.place_robot(0, 4.0, 0.0, PI);
    let (v, _) = run_op(
        &mut w,
        &b,
        0,
        SIGHT_LANDMARK,
        &[Value::Color(GREEN)],
        0,
        400,
    );
    assert!((v.as_f32()).abs() < 1e-6, "{v:?}");
    // Red at (0, -2) is 26.6 deg to the left: inside ±30 deg.
    let (v, _) = run_op(&mut w, &b, 0, SIGHT_LANDMARK, &[Value::Color(RED)], 0, 400);
    let expect = (-2.0f64).atan2(-4.0) - PI + 2.0 * PI;
    assert!(
        (v.as_f32() as f64 - expect).abs() < 1e-5,
        "{v:?} vs {expect}"
    );
    // Facing away: unseen; then the turret turned around sees it again.
    w.place_robot(0, 4.0, 0.0, 0.0);
    let (v, _) = run_op(
        &mut w,
        &b,
        0,
        SIGHT_LANDMARK,
        &[Value::Color(GREEN)],
        0,
        400,
    );
    assert_eq!(v, Value::None);
    run_op(&mut w, &b, 0, AIM_TURRET, &[Value::Num(PI as f32)], 0, 1000);
    let (v, _) = run_op(
        &mut w,
        &b,
        0,
        SIGHT_LANDMARK,
        &[Value::Color(GREEN)],
        0,
        400,
    );
    assert!(
        matches!(v, Value::Num(a) if (a.abs() as f64 - PI).abs() < 1e-5),
        "{v:?}"
    );
    // A color that is no landmark.
    let (v, _) = run_op(&mut w, &b, 0, SIGHT_LANDMARK, &[Value::Color(5)], 0, 400);
    assert_eq!(v, Value::None);
}

/// Pins D-sim-12.
#[test]
fn another_robot_occludes_a_landmark() {
    let b = binding();
    let mut w = bare_world(2, 0);
    w.place_robot(0, 4.0, 0.0, PI);
    w.place_robot(1, 2.0, 0.05, 0.0);
    let (v, _) = run_op(
        &mut w,
        &b,
        0,
        SIGHT_LANDMARK,
        &[Value::Color(GREEN)],
        0,
        400,
    );
    assert_eq!(v, Value::None);
    let (v, _) = run_op(&mut w, &b, 0, SIGHT_LANDMARK, &[Value::Color(RED)], 0, 400);
    assert!(matches!(v, Value::Num(_)), "red is not behind the robot");
    let (v, _) = run_op(&mut w, &b, 0, LOCALIZE, &[], 0, 5000);
    assert_eq!(v, Value::None, "localization needs all three landmarks");
}

/// Pins D-sim-12.
#[test]
fn a_spectator_occludes_only_while_present() {
    let b = binding();
    let mut s = bare_scenario(0);
    assert!(s
        .set(
            "faults.occluders",
            "[{ center = [\"1m\", \"0m\"], radius = \"0.3m\", from = \"0s\", until = \"10s\" }]"
        )
        .is_ok());
    let mut w = World::new(&s, 1, Layout::Uniform, 1);
    w.place_robot(0, 4.0, 0.0, PI);
    let (v, _) = run_op(
        &mut w,
        &b,
        0,
        SIGHT_LANDMARK,
        &[Value::Color(GREEN)],
        0,
        400,
    );
    assert_eq!(v, Value::None);
    let (v, _) = run_op(
        &mut w,
        &b,
        0,
        SIGHT_LANDMARK,
        &[Value::Color(GREEN)],
        10_000,
        400,
    );
    assert!(matches!(v, Value::Num(_)));
}

/// Pins D-sim-12.
#[test]
fn oblique_views_and_close_views_do_not_resolve() {
    let b = binding();
    let mut w = bare_world(1, 0);
    // Landmark 2 seen at 70 deg from its normal (limit 60 deg).
    let a: f64 = 70f64.to_radians();
    let (x, y) = (3.0 * a.cos(), 3.0 * a.sin());
    w.place_robot(0, x, y, (-y).atan2(-x));
    let (v, _) = run_op(
        &mut w,
        &b,
        0,
        SIGHT_LANDMARK,
        &[Value::Color(GREEN)],
        0,
        400,
    );
    assert_eq!(v, Value::None);
    // 50 deg: fine.
    let a: f64 = 50f64.to_radians();
    let (x, y) = (3.0 * a.cos(), 3.0 * a.sin());
    w.place_robot(0, x, y, (-y).atan2(-x));
    let (v, _) = run_op(
        &mut w,
        &b,
        0,
        SIGHT_LANDMARK,
        &[Value::Color(GREEN)],
        0,
        400,
    );
    assert!(matches!(v, Value::Num(_)));
    // Closer than min_view_distance (0.5 m): not resolved for a bearing...
    w.place_robot(0, 0.4, 0.0, PI);
    let (v, _) = run_op(
        &mut w,
        &b,
        0,
        SIGHT_LANDMARK,
        &[Value::Color(GREEN)],
        0,
        400,
    );
    assert_eq!(v, Value::None);
    // ... but it fills the image: the lab's home test by landmark size.
    let (near, _) = run_op(&mut w, &b, 0, LANDMARK_SIZE, &[Value::Color(GREEN)], 0, 400);
    w.place_robot(0, 3.0, 0.0, PI);
    let (far, _) = run_op(&mut w, &b, 0, LANDMARK_SIZE, &[Value::Color(GREEN)], 0, 400);
    assert!(
        near.as_f32() > 0.9 && far.as_f32() > 0.0 && far.as_f32() < 0.2,
        "{near:?} {far:?}"
    );
    w.place_robot(0, 3.0, 0.0, 0.0);
    let (unseen, _) = run_op(&mut w, &b, 0, LANDMARK_SIZE, &[Value::Color(GREEN)], 0, 400);
    assert_eq!(unseen, Value::Num(0.0));
}

/// Pins D-sim-14.
#[test]
fn turn_rotates_exactly_at_the_turn_rate() {
    let b = binding();
    let mut w = bare_world(1, 0);
    w.place_robot(0, 4.0, 0.0, 0.0);
    cmd(&mut w, 0, DRIVE, &[Value::Num(1.0), Value::Num(1.0)]);
    let (v, t) = run_op(
        &mut w,
        &b,
        0,
        TURN,
        &[Value::Num(FRAC_PI_2 as f32)],
        0,
        3000,
    );
    assert_eq!(v, Value::Unit);
    assert_eq!(t, 1000, "90 deg at 90 deg/s");
    let (x, y, th) = w.robot_pose(0);
    assert!((th - FRAC_PI_2 as f32 as f64).abs() < 1e-9, "{th}");
    assert!((x - 4.0).abs() < 1e-12 && y.abs() < 1e-12, "turns in place");
    // The op leaves the tracks stopped.
    w.step(t, 100);
    assert!((w.robot_pose(0).0 - 4.0).abs() < 1e-12);
    // A turn larger than the bound allows is capped at rate x bound (270 deg in 3 s).
    let (_, t2) = run_op(
        &mut w,
        &b,
        0,
        TURN,
        &[Value::Num(-4.0 * PI as f32)],
        t,
        3000,
    );
    assert_eq!(t2 - t, 3000);
    let th2 = w.robot_pose(0).2;
    let expect = mindart_runtime::sim::geometry::wrap(FRAC_PI_2 as f32 as f64 - 1.5 * PI);
    assert!((th2 - expect).abs() < 1e-9, "{th2} vs {expect}");
}

/// Pins D-sim-14, D-sim-18.
#[test]
fn aim_turret_takes_delta_over_servo_rate_and_devices_save_and_restore() {
    let b = binding();
    let mut w = bare_world(1, 0);
    let (_, t) = run_op(
        &mut w,
        &b,
        0,
        AIM_TURRET,
        &[Value::Num(FRAC_PI_2 as f32)],
        0,
        300,
    );
    assert_eq!(t, 300, "90 deg at 300 deg/s");
    assert!((w.turret_angle(0) - FRAC_PI_2 as f32 as f64).abs() < 1e-9);
    let saved = w.port(&b, 0, t).save_device(TURRET);
    // A 180 deg move is capped at the 300 ms bound: the servo gets 90 deg of the way.
    let (_, t2) = run_op(
        &mut w,
        &b,
        0,
        AIM_TURRET,
        &[Value::Num(-FRAC_PI_2 as f32)],
        t,
        300,
    );
    assert_eq!(t2 - t, 300);
    assert!(w.turret_angle(0).abs() < 1e-6, "{}", w.turret_angle(0));
    w.port(&b, 0, t2).restore_device(TURRET, saved);
    assert!((w.turret_angle(0) - FRAC_PI_2 as f32 as f64).abs() < 1e-6);
    assert_eq!(w.port(&b, 0, t2).save_device(CAMERA).0, 0.0);
}

/// Pins D-sim-12, D-sim-14, D-sim-15.
#[test]
fn localize_moves_the_turret_and_ends_at_its_bound() {
    let b = binding();
    let mut w = bare_world(1, 0);
    w.place_robot(0, 4.0, 1.0, 2.5);
    let (v, t) = run_op(&mut w, &b, 0, LOCALIZE, &[], 200, 5000);
    assert_eq!(t, 5200);
    assert!(matches!(v, Value::Pose(..)));
    // The scan ends on landmark 3: the state a preempted turret user would lose.
    let l3 = (2.0f64 - 1.0).atan2(-4.0) - 2.5;
    assert!((w.turret_angle(0) - mindart_runtime::sim::geometry::wrap(l3)).abs() < 1e-9);
    assert_eq!(w.metrics().localizations_attempted, 1);
    assert_eq!(w.metrics().localizations_succeeded, 1);
    // Instant localization (bound 0) completes in the same tick.
    let (v, t) = run_op(&mut w, &b, 0, LOCALIZE, &[], 6000, 0);
    assert_eq!(t, 6000);
    assert!(matches!(v, Value::Pose(..)));
}

/// Pins D-sim-11.
#[test]
fn sensor_dropout_loses_reads_and_op_results() {
    let b = binding();
    let mut s = bare_scenario(1);
    assert!(s.set("faults.sensor_dropout", "1.0").is_ok());
    let mut w = World::new(&s, 1, Layout::Uniform, 1);
    w.place_robot(0, 4.0, 0.0, PI);
    w.place_target(0, 4.0 - 0.3, 0.0);
    assert!(!read(&mut w, &b, 0, IR_FRONT));
    assert!(!read(&mut w, &b, 0, IN_GRIPPER));
    let (v, _) = run_op(&mut w, &b, 0, LOCALIZE, &[], 0, 5000);
    assert_eq!(v, Value::None);
    // Half the reads with p = 0.5 (a seeded stream, so the count is exact for the seed).
    let mut s = bare_scenario(1);
    assert!(s.set("faults.sensor_dropout", "0.5").is_ok());
    let mut w = World::new(&s, 1, Layout::Uniform, 1);
    w.place_robot(0, 4.0, 0.0, PI);
    w.place_target(0, 4.0 - 0.3, 0.0);
    let seen = (0..1000).filter(|_| read(&mut w, &b, 0, IR_FRONT)).count();
    assert!((400..600).contains(&seen), "{seen}");
}

/// Pins D-sim-19.
#[test]
fn a_dead_robot_stops_and_ignores_commands() {
    let b = binding();
    let mut s = bare_scenario(0);
    assert!(s
        .set("faults.deaths", "[{ robot = 0, at = \"1s\" }]")
        .is_ok());
    let mut w = World::new(&s, 2, Layout::Uniform, 1);
    w.place_robot(0, 3.0, 0.0, 0.0);
    assert!(w.is_alive(0, 999) && !w.is_alive(0, 1000) && w.is_alive(1, 1_000_000));
    cmd(&mut w, 0, DRIVE, &[Value::Num(1.0), Value::Num(1.0)]);
    let t = steps(&mut w, 0, 20);
    let (x, _, _) = w.robot_pose(0);
    assert!(
        (x - 3.25).abs() < 1e-9,
        "moved for 1 s at 0.25 m/s, x = {x}"
    );
    w.port(&b, 0, t).command(BEACON, &[Value::Bool(true)]);
    assert!(!w.port(&b, 0, t).read_sensor(BUMP_FRONT).as_bool());
    w.place_robot(1, 5.0, 0.0, PI);
    let (v, _) = run_op(&mut w, &b, 1, FIND_BEACON, &[], t, 400);
    assert_eq!(v, Value::None, "a dead robot lights no beacon");
}

/// Pins D-sim-16.
#[test]
fn home_direction_leads_home() {
    let b = binding();
    let mut w = bare_world(1, 0);
    w.place_robot(0, 5.0, 2.0, 1.0);
    let mut t = 0;
    let home = (1.5, 0.0);
    let mut reached = false;
    for _ in 0..400 {
        let (x, y, th) = w.robot_pose(0);
        if ((x - home.0).powi(2) + (y - home.1).powi(2)).sqrt() < 0.5 {
            reached = true;
            break;
        }
        let (v, t2) = run_op(&mut w, &b, 0, HOME_DIRECTION, &[], t, 1200);
        t = t2;
        let Value::Num(rel) = v else {
            panic!("homing needs all three landmarks: {v:?}")
        };
        let d = th + rel as f64;
        w.place_robot(0, x + 0.1 * d.cos(), y + 0.1 * d.sin(), d);
    }
    assert!(reached, "ended at {:?}", w.robot_pose(0));
}

/// Pins D-sim-20.
#[test]
fn random_unit_is_in_range_and_per_robot() {
    let b = binding();
    let mut w = bare_world(2, 0);
    let a: Vec<f32> = (0..100).map(|_| w.port(&b, 0, 0).random_unit()).collect();
    let c: Vec<f32> = (0..100).map(|_| w.port(&b, 1, 0).random_unit()).collect();
    assert!(a.iter().all(|x| (0.0..1.0).contains(x)));
    assert_ne!(a, c, "each robot has its own stream");
}
