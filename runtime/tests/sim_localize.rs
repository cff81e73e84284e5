//! The `localize` op end to end: exact without noise, the paper's ~25 cm / 5 deg with the
//! default bearing noise (measured here), and the frame transform when the landmarks are not
//! at the world origin.

mod sim_support;

use mindart_lang::ir::Value;
use mindart_runtime::sim::geometry::wrap;
use mindart_runtime::sim::{Layout, Scenario, World};
use rand::{Rng, SeedableRng};
use sim_support::*;

/// Random poses from which the three landmarks resolve (in range, not oblique).
fn visible_poses(w: &World, n: usize, seed: u64) -> Vec<(f64, f64, f64)> {
    let sc = w.scenario();
    let b = sc.arena.bounds();
    let lm = w.landmark_positions();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    while out.len() < n {
        let x = rng.random_range(b.min.0 + 0.2..b.max.0 - 0.2);
        let y = rng.random_range(b.min.1 + 0.2..b.max.1 - 0.2);
        let th = rng.random_range(-3.1..3.1);
        let ok = lm.iter().all(|l| {
            let d = ((x - l.0).powi(2) + (y - l.1).powi(2)).sqrt();
            let ray = (y - l.1).atan2(x - l.0);
            d > sc.camera.min_view_distance + 0.01
                && d < sc.camera.max_view_distance
                && wrap(ray - sc.landmarks.facing).abs() < sc.camera.max_oblique - 0.01
        });
        if ok {
            out.push((x, y, th));
        }
    }
    out
}

fn errors(w: &mut World, poses: &[(f64, f64, f64)]) -> (Vec<f64>, Vec<f64>, usize) {
    let b = binding();
    let (mut pos, mut head, mut none) = (Vec::new(), Vec::new(), 0);
    for &(x, y, th) in poses {
        w.place_robot(0, x, y, th);
        match run_op(w, &b, 0, LOCALIZE, &[], 0, 0).0 {
            Value::Pose(ex, ey, et) => {
                pos.push(((ex as f64 - x).powi(2) + (ey as f64 - y).powi(2)).sqrt());
                head.push(wrap(et as f64 - th).abs());
            }
            _ => none += 1,
        }
    }
    (pos, head, none)
}

/// Pins D-sim-15.
#[test]
fn localize_without_noise_is_exact() {
    let mut w = bare_world(1, 0);
    let poses = visible_poses(&w, 300, 3);
    let (pos, head, none) = errors(&mut w, &poses);
    assert_eq!(none, 0);
    // f32 results: about 1e-6 relative.
    assert!(
        pos.iter().all(|&e| e < 1e-4),
        "{:?}",
        pos.iter().cloned().fold(0.0, f64::max)
    );
    assert!(head.iter().all(|&e| e < 1e-5));
}

/// The default bearing sigma (0.25 deg) gives the paper's "within 25 cm and 5 degrees": the
/// mean position error over the lab arena lands near 25 cm, the mean heading error near 2 deg.
/// Pins D-sim-13, D-sim-15.
#[test]
fn default_noise_gives_about_25cm_and_5deg() {
    let mut s = Scenario::default_scenario();
    assert!(s.set("arena.obstacles", "[]").is_ok() && s.set("targets.count", "0").is_ok());
    let mut w = World::new(&s, 1, Layout::Uniform, 11);
    let poses = visible_poses(&w, 2000, 5);
    let (pos, head, none) = errors(&mut w, &poses);
    assert!(none < 20, "{none} failures");
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let mut sorted = pos.clone();
    sorted.sort_by(f64::total_cmp);
    let (mp, med, mh) = (
        mean(&pos),
        sorted[sorted.len() / 2],
        mean(&head).to_degrees(),
    );
    assert!((0.15..0.40).contains(&mp), "mean position error {mp}");
    assert!((0.08..0.25).contains(&med), "median position error {med}");
    assert!((1.0..5.0).contains(&mh), "mean heading error {mh} deg");
}

/// Landmarks on the north wall facing south, landmark 2 at (4, 4): the op still returns the
/// world-frame pose.
/// Pins D-sim-1, D-sim-15.
#[test]
fn localize_returns_world_frame_poses_for_any_landmark_placement() {
    let mut s = bare_scenario(0);
    let r = s.set_all(&[
        ("arena.origin", "[\"0m\", \"0m\"]"),
        ("landmarks.position", "[\"4m\", \"8m\"]"),
        ("landmarks.facing", "-90deg"),
        ("home.position", "[\"4m\", \"6.5m\"]"),
        ("robots.start_position", "[\"4m\", \"6.5m\"]"),
    ]);
    if let Err(e) = r {
        panic!("{e}");
    }
    let mut w = World::new(&s, 1, Layout::Uniform, 1);
    let lm = w.landmark_positions();
    // Landmark 1 is at the localization frame's -y: seen from the arena (looking north), on
    // the robot's left, to the west.
    assert!(
        (lm[0].0 - 2.0).abs() < 1e-12 && (lm[0].1 - 8.0).abs() < 1e-12,
        "{lm:?}"
    );
    let poses = visible_poses(&w, 200, 9);
    let (pos, head, none) = errors(&mut w, &poses);
    assert_eq!(none, 0);
    assert!(pos.iter().all(|&e| e < 1e-4) && head.iter().all(|&e| e < 1e-5));
}

/// Pins D-sim-15.
#[test]
fn localize_counts_attempts_and_successes() {
    let b = binding();
    let mut w = bare_world(1, 0);
    w.place_robot(0, 4.0, 0.0, 0.0);
    run_op(&mut w, &b, 0, LOCALIZE, &[], 0, 5000);
    // Too oblique for landmark 1 at (0, -2): standing on the landmark line's extension.
    w.place_robot(0, 0.3, 3.5, 0.0);
    let (v, _) = run_op(&mut w, &b, 0, LOCALIZE, &[], 6000, 5000);
    assert_eq!(v, Value::None);
    let m = w.metrics();
    assert_eq!(
        (m.localizations_attempted, m.localizations_succeeded),
        (2, 1)
    );
}
