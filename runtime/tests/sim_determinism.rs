//! Determinism and layouts: the same seed gives the same world, byte for byte, after a busy
//! scripted run; layouts respect their rules.

mod sim_support;

use mindart_lang::ir::Value;
use mindart_runtime::port::RobotPort;
use mindart_runtime::sim::{Layout, Scenario, World};
use sim_support::*;

/// A crude forager driven from each robot's own random stream: wander, grab what is in the
/// jaws, drop it after a while, localize now and then.
fn busy_run(seed: u64, layout: Layout) -> (String, Vec<(f64, f64, f64)>, Vec<String>) {
    let b = binding();
    let s = Scenario::default_scenario();
    let mut w = World::new(&s, 4, layout, seed);
    let mut events = Vec::new();
    for tick in 0..3000u32 {
        let now = tick * 100;
        for r in 0..w.robots() {
            let mut p = w.port(&b, r, now);
            if tick % 20 == 0 {
                let l = p.random_unit() * 2.0 - 1.0;
                let rr = p.random_unit() * 2.0 - 1.0;
                p.command(
                    DRIVE,
                    &[Value::Num(0.6 + 0.4 * l), Value::Num(0.6 + 0.4 * rr)],
                );
            }
            if p.read_sensor(BUMP_FRONT).as_bool() {
                p.command(DRIVE, &[Value::Num(-0.5), Value::Num(-0.8)]);
            }
            if p.read_sensor(IN_GRIPPER).as_bool() {
                p.command(GRIPPER, &[Value::Bool(true)]);
            }
            if tick % 97 == 0 {
                p.command(GRIPPER, &[Value::Bool(false)]);
            }
            if tick % 50 == 0 {
                p.op_start(LOCALIZE, &[], now, 0);
                p.op_poll(LOCALIZE, now);
            }
        }
        w.step(now, 100);
        events.extend(w.drain_events().iter().map(|e| format!("{e:?}")));
    }
    let poses = (0..w.robots()).map(|r| w.robot_pose(r)).collect();
    (format!("{:?}", w.metrics()), poses, events)
}

/// Pins D-sim-20.
#[test]
fn same_seed_same_world() {
    for layout in [Layout::Uniform, Layout::Clumped] {
        let a = busy_run(42, layout);
        let b = busy_run(42, layout);
        assert_eq!(a.0, b.0);
        // Bit-identical poses.
        let bits = |v: &[(f64, f64, f64)]| {
            v.iter()
                .map(|p| (p.0.to_bits(), p.1.to_bits(), p.2.to_bits()))
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&a.1), bits(&b.1));
        assert_eq!(a.2, b.2);
        assert!(!a.2.is_empty(), "the run did something");
    }
}

/// Pins D-sim-20.
#[test]
fn different_seeds_differ() {
    let s = Scenario::default_scenario();
    let a = World::new(&s, 1, Layout::Uniform, 1).targets();
    let b = World::new(&s, 1, Layout::Uniform, 2).targets();
    assert_ne!(a, b);
}

#[test]
fn uniform_layout_keeps_clear_of_walls_home_and_obstacles() {
    let s = Scenario::default_scenario();
    for seed in 0..20 {
        let w = World::new(&s, 1, Layout::Uniform, seed);
        let t = w.targets();
        assert_eq!(t.len(), 9);
        for (p, returned) in &t {
            assert!(!returned);
            assert!(
                p.0 >= 0.5 && p.0 <= 7.5 && p.1 >= -3.5 && p.1 <= 3.5,
                "{p:?}"
            );
            let dh = ((p.0 - 1.5).powi(2) + p.1.powi(2)).sqrt();
            assert!(dh >= 2.0, "{p:?} too close to home");
            for o in &s.arena.obstacles {
                let q = (p.0.clamp(o.min.0, o.max.0), p.1.clamp(o.min.1, o.max.1));
                assert!(((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt() >= 0.5);
            }
        }
        for i in 0..t.len() {
            for j in i + 1..t.len() {
                let d = ((t[i].0 .0 - t[j].0 .0).powi(2) + (t[i].0 .1 - t[j].0 .1).powi(2)).sqrt();
                assert!(d >= 0.3);
            }
        }
    }
}

#[test]
fn clumped_layout_is_one_cache() {
    let s = Scenario::default_scenario();
    for seed in 0..20 {
        let w = World::new(&s, 1, Layout::Clumped, seed);
        let t = w.targets();
        for (a, _) in &t {
            for (b, _) in &t {
                let d = ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
                assert!(d <= 2.0 * s.targets.cache_radius + 1e-9);
            }
        }
    }
}

#[test]
fn robots_start_in_a_compact_group_at_home() {
    let s = Scenario::default_scenario();
    let w = World::new(&s, 4, Layout::Uniform, 3);
    for r in 0..4 {
        let (x, y, th) = w.robot_pose(r);
        assert!(((x - 1.5).powi(2) + y.powi(2)).sqrt() < 0.6, "{x} {y}");
        assert_eq!(th, 0.0);
    }
}

/// Pins D-sim-21.
#[test]
fn scattered_starts_do_not_overlap_in_a_scaled_arena() {
    let mut s = Scenario::default_scenario().scaled_for(2000, 4);
    assert!(s.set("robots.start", "scattered").is_ok());
    assert!(
        (s.arena.width - 8.0 * (500.0f64).sqrt()).abs() < 1e-9,
        "scaling survives set"
    );
    let w = World::new(&s, 2000, Layout::Uniform, 3);
    let b = s.arena.bounds();
    let poses: Vec<_> = (0..w.robots()).map(|r| w.robot_pose(r)).collect();
    for p in &poses {
        assert!(b.contains((p.0, p.1)));
    }
    // Spot-check pairs through a sort on x (no all-pairs loop needed).
    let mut xs: Vec<_> = poses.iter().map(|p| (p.0, p.1)).collect();
    xs.sort_by(|a, b| a.0.total_cmp(&b.0));
    for i in 0..xs.len() {
        for j in i + 1..xs.len() {
            if xs[j].0 - xs[i].0 > 0.3 {
                break;
            }
            let d = ((xs[i].0 - xs[j].0).powi(2) + (xs[i].1 - xs[j].1).powi(2)).sqrt();
            assert!(d >= 0.3, "{:?} {:?}", xs[i], xs[j]);
        }
    }
}

#[test]
fn svg_is_written_atomically() {
    let s = Scenario::default_scenario();
    let mut w = World::new(&s, 2, Layout::Clumped, 3);
    let b = binding();
    w.port(&b, 0, 0)
        .command(DRIVE, &[Value::Num(0.5), Value::Num(0.7)]);
    for t in 0..100 {
        w.step(t * 100, 100);
    }
    let dir = std::env::temp_dir().join(format!("mindart-sim-svg-{}", std::process::id()));
    assert!(std::fs::create_dir_all(&dir).is_ok());
    let path = dir.join("run.svg");
    let paths = w.paths().to_vec();
    assert!(paths[0].len() > 10, "the driving robot's path is recorded");
    assert!(mindart_runtime::sim::write_svg(&w, &paths, &path).is_ok());
    let text = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        text.starts_with("<svg") && text.contains("polyline"),
        "{}",
        &text[..text.len().min(200)]
    );
    let leftovers = std::fs::read_dir(&dir).map(|d| d.count()).unwrap_or(0);
    assert_eq!(leftovers, 1, "no temporary file left behind");
    let _ = std::fs::remove_dir_all(&dir);
}
