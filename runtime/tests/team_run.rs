//! Team runs (docs/spec.md, TEAM-1..TEAM-8): the order of a tick across robots, world
//! events in the trace, the stop rule, determinism, the report, and the forager as the
//! paper's replication needs it.

use mindart_lang::ir::Module;
use mindart_lang::pipeline::{compile_path, compile_str};
use mindart_runtime::sim::scenario::Death;
use mindart_runtime::sim::{Layout, Scenario};
use mindart_runtime::team::{run_team, TeamConfig};
use mindart_runtime::trace::{Event, NoTrace, VecTrace};
use std::path::PathBuf;

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel)
}

fn forager(overrides: &[&str]) -> Module {
    let sets: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let c = compile_path(&repo("examples/forager.mbl"), &sets).expect("forager readable");
    assert!(!c.has_errors(), "forager must check clean");
    c.module.expect("forager lowers")
}

fn cfg(robots: usize, layout: Layout, seed: u64, until_ms: u32) -> TeamConfig {
    TeamConfig {
        robots,
        layout,
        seed,
        until_ms,
        dt_ms: Some(100),
        record_paths: false,
    }
}

/// TEAM-7: the same seed gives the same trace, byte for byte; another seed another one.
#[test]
fn team7_same_seed_same_trace_byte_for_byte() {
    let m = forager(&[]);
    let sc = Scenario::default_scenario();
    let run = |seed| {
        let mut tr = VecTrace::new(0);
        let r = run_team(&m, &sc, &cfg(2, Layout::Clumped, seed, 120_000), &mut tr)
            .expect("forager binds");
        (tr.to_jsonl(), r.report)
    };
    let (a, ra) = run(7);
    let (b, rb) = run(7);
    assert!(!a.is_empty());
    assert_eq!(a, b);
    assert_eq!(ra, rb);
    let (c, _) = run(8);
    assert_ne!(a, c);
}

/// TEAM-2, TEAM-5: every robot's program events carry its id; world events (grab, drop,
/// returned, localized) join the trace stamped with the robot they happened to, in time order.
#[test]
fn team2_team5_trace_interleaves_robots_and_world_events() {
    let m = forager(&[]);
    let sc = Scenario::default_scenario();
    let mut tr = VecTrace::new(0);
    let r = run_team(&m, &sc, &cfg(2, Layout::Uniform, 3, 600_000), &mut tr).expect("binds");
    let robots: std::collections::BTreeSet<u32> = tr.events.iter().map(|e| e.robot).collect();
    assert_eq!(robots.into_iter().collect::<Vec<_>>(), vec![0, 1]);
    assert!(tr.events.windows(2).all(|w| w[0].t_ms <= w[1].t_ms));
    let grabs: Vec<_> = tr
        .events
        .iter()
        .filter(|e| matches!(e.event, Event::Grab { .. }))
        .collect();
    let returned = tr
        .events
        .iter()
        .filter(|e| matches!(e.event, Event::Returned { .. }))
        .count();
    assert_eq!(grabs.len() as u32, r.report.grabs);
    // Collisions are recorded for the lower-indexed robot of the pair.
    let collisions: Vec<_> = tr
        .events
        .iter()
        .filter_map(|e| match e.event {
            Event::Collision { with } => Some((e.robot as usize, with)),
            _ => None,
        })
        .collect();
    assert_eq!(collisions.len() as u32, r.report.collisions);
    assert!(collisions.iter().all(|&(a, b)| a < b));
    assert_eq!(returned, r.report.returned);
    assert!(r.report.returned > 0, "ten minutes bring something home");
    // A grab is preceded, for the same robot, by the GrabTarget state being entered.
    for g in grabs {
        assert!(tr.events.iter().any(|e| e.robot == g.robot
            && e.t_ms <= g.t_ms
            && e.event == Event::StateChange { from: 0, to: 1 }));
    }
}

/// TEAM-6: the run stops at the cap, after exactly cap / dt ticks.
#[test]
fn team6_stops_at_the_cap() {
    let m = forager(&[]);
    let sc = Scenario::default_scenario();
    let r = run_team(&m, &sc, &cfg(1, Layout::Uniform, 1, 10_000), &mut NoTrace).expect("binds");
    assert_eq!(r.report.ticks, 100);
    assert_eq!(r.report.robot_ticks, 100);
    assert!((r.report.sim_time_s - 10.0).abs() < 1e-9);
    assert!(!r.report.all_returned);
    assert_eq!(r.report.last_return_s, None);
}

/// TEAM-6 and the replication's bar: one robot brings all nine targets home in a simulated
/// time of the paper's order (hundreds to ~2000 s), and the run stops at the tick boundary
/// right after the last return.
#[test]
fn team6_one_robot_returns_nine_targets_in_the_papers_order() {
    let m = forager(&[]);
    let sc = Scenario::default_scenario();
    let r = run_team(
        &m,
        &sc,
        &cfg(1, Layout::Uniform, 2, 3_600_000),
        &mut NoTrace,
    )
    .expect("binds");
    let rep = &r.report;
    assert!(rep.all_returned, "{}", rep.render_text());
    assert_eq!(rep.returned, 9);
    let last = rep.last_return_s.expect("all home");
    assert!((200.0..2500.0).contains(&last), "last return {last}");
    assert!(rep.sim_time_s >= last && rep.sim_time_s - last <= 0.1 + 1e-9);
    assert_eq!(
        rep.drop_to_grab_s.len(),
        8,
        "one interval between each pair of returns"
    );
    assert!(rep.mean_drop_to_grab_s.is_some_and(|s| s > 0.0));
    assert!(rep.distance_m[0] > 10.0);
}

/// TEAM-3: a robot that dies stops ticking; the run goes on without a crash.
#[test]
fn team3_dead_robots_are_skipped() {
    let m = forager(&[]);
    let mut sc = Scenario::default_scenario();
    sc.faults.deaths.push(Death {
        robot: 1,
        at_ms: 5_000,
    });
    let r = run_team(&m, &sc, &cfg(2, Layout::Uniform, 4, 20_000), &mut NoTrace).expect("binds");
    // Robot 0: 200 ticks; robot 1: the 50 ticks before 5 s.
    assert_eq!(r.report.robot_ticks, 250);
}

/// TEAM-4: a platform the simulator cannot run is refused before the run, naming what is
/// missing.
#[test]
fn team4_unbindable_platform_is_an_error() {
    let src = r#"
platform Odd {
    sensor sonar: bool
    actuator drive(left: real, right: real)
}
program P on Odd {
    initial state S {
        behavior Go priority 1 when sonar {
            drive(0, 0)
        }
    }
}
"#;
    let c = compile_str("odd.mbl", src, &[]);
    let m = c.module.expect("lowers");
    let err = run_team(
        &m,
        &Scenario::default_scenario(),
        &TeamConfig::default(),
        &mut NoTrace,
    )
    .err()
    .expect("refused");
    assert!(err.problems.iter().any(|p| p.contains("sonar")), "{err}");
}

/// TEAM-8: the report carries every behavior's blocking, and the analysis' bound beside it;
/// the observed longest episode never exceeds the bound (exactly: B(H) is counted in whole
/// ticks, rule H-time, as D-20 measures) on a real team run.
#[test]
fn team8_report_blocking_within_the_analysis_bound() {
    let c = compile_path(&repo("examples/forager.mbl"), &[]).expect("readable");
    let (m, a) = c.clean().expect("clean");
    let sc = Scenario::default_scenario();
    let mut r =
        run_team(m, &sc, &cfg(4, Layout::Clumped, 5, 900_000), &mut NoTrace).expect("binds");
    r.report.attach_bounds(a);
    let n: usize = m.states.iter().map(|s| s.behaviors.len()).sum();
    assert_eq!(r.report.blocking.len(), n);
    let mut saw_blocking = false;
    for row in &r.report.blocking {
        assert!(
            row.bound_ms.is_some() || row.bound_unbounded,
            "{row:?} has a bound"
        );
        if let Some(b) = row.bound_ms {
            assert!(row.longest_episode_ms <= b, "{row:?}");
        }
        saw_blocking |= row.longest_episode_ms > 0;
    }
    assert!(
        saw_blocking,
        "the 5 s atomic scan blocks someone in 15 minutes"
    );
    let text = r.report.render_text();
    assert!(text.contains("DetectTarget") && text.contains("last target home"));
    let json = r.report.to_json();
    assert_eq!(json["robots"], 4);
    assert!(json["blocking"].as_array().is_some_and(|b| b.len() == n));
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(12))]

    /// TEAM-1, TEAM-6, TEAM-7, TEAM-8 over random seeds, team sizes, layouts and caps: the run
    /// never panics, ends at the cap or at the last return, counts its ticks exactly, never
    /// returns more targets than there are, and repeats itself exactly.
    #[test]
    fn team_report_invariants(seed in 0u64..10_000, robots in 1usize..5, clumped: bool, cap_s in 1u32..90) {
        let m = forager(&[]);
        let sc = Scenario::default_scenario();
        let layout = if clumped { Layout::Clumped } else { Layout::Uniform };
        let c = cfg(robots, layout, seed, cap_s * 1000);
        let a = run_team(&m, &sc, &c, &mut NoTrace).expect("binds").report;
        proptest::prop_assert_eq!(a.ticks, u64::from(cap_s) * 10);
        proptest::prop_assert_eq!(a.robot_ticks, a.ticks * robots as u64);
        proptest::prop_assert!((a.sim_time_s - f64::from(cap_s)).abs() < 1e-9 || a.all_returned);
        proptest::prop_assert!(a.returned <= a.targets && a.targets == 9);
        proptest::prop_assert_eq!(a.returned, a.return_times_s.iter().flatten().count());
        proptest::prop_assert!(a.drops <= a.grabs);
        proptest::prop_assert_eq!(a.distance_m.len(), robots);
        let b = run_team(&m, &sc, &c, &mut NoTrace).expect("binds").report;
        proptest::prop_assert_eq!(a, b);
    }
}
