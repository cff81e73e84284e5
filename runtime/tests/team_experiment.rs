//! The experiment's real runner (docs/spec.md, TEAM-9..TEAM-11) and the programs of the
//! replication: a small plan through `SimRunner`, the forager checking clean, the faithful
//! paper forager rejected for the paper's priority inversion.

use mindart_lang::ir::Module;
use mindart_lang::pipeline::compile_path;
use mindart_runtime::experiment::runner::{SimRunner, SimRunnerError};
use mindart_runtime::experiment::{conditions, execute, Localization, Plan};
use mindart_runtime::sim::Scenario;
use std::path::PathBuf;

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel)
}

/// The forager lowered once per strategy, as `mindartc experiment` does.
fn modules() -> Vec<(Localization, Module)> {
    Localization::ALL
        .into_iter()
        .map(|l| {
            let sets: Vec<String> = l
                .param_overrides()
                .into_iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect();
            let c = compile_path(&repo("examples/forager.mbl"), &sets).expect("readable");
            assert!(!c.has_errors(), "forager with {sets:?} checks clean");
            (l, c.module.expect("lowers"))
        })
        .collect()
}

fn small_plan() -> Plan {
    let mut plan = Plan::embedded_default().expect("default plan parses");
    plan.robots = vec![1, 4];
    plan.runs = 2;
    plan.cap_s = 300.0;
    plan
}

/// TEAM-9, TEAM-10: every cell of a small plan is run (all 16 conditions, 2 runs each), the
/// same seed gives the same CSV, and the thread count changes nothing (4-robot runs included).
#[test]
fn team10_small_plan_every_cell_same_csv_whatever_the_threads() {
    let plan = small_plan();
    let runner = SimRunner::new(modules(), Scenario::default_scenario(), plan.cap_s, 9);
    runner
        .validate(&plan.localization)
        .expect("every strategy runs");
    let one = execute(&plan, &runner, None, 1, &|_, _| {});
    let two = execute(&plan, &runner, None, 2, &|_, _| {});
    assert_eq!(one.runs.len(), 16 * 2);
    for c in conditions(&plan) {
        assert_eq!(one.outcomes_of(&c).count(), 2, "{c}");
    }
    let csv = one.to_csv_string();
    assert_eq!(csv, two.to_csv_string());
    assert_eq!(
        csv,
        execute(&plan, &runner, None, 2, &|_, _| {}).to_csv_string()
    );
    // Five simulated minutes bring something home somewhere, and the cap is honoured.
    assert!(one.runs.iter().any(|r| r.outcome.returned > 0));
    assert!(one
        .runs
        .iter()
        .all(|r| r.outcome.sim_time_s <= 300.0 + 1e-9));
    // Runs differ by seed: not every outcome of a cell is the same.
    assert!(one
        .runs
        .windows(2)
        .any(|w| w[0].outcome.sim_time_s != w[1].outcome.sim_time_s
            || w[0].outcome.collisions != w[1].outcome.collisions
            || w[0].outcome.drop_to_grab_s != w[1].outcome.drop_to_grab_s));
}

/// TEAM-11: the strategy selects the program: "none" never localizes, "instant" does, and a
/// plan's target count overrides the scenario's.
#[test]
fn team11_strategies_select_their_module() {
    let ms = modules();
    let none = ms
        .iter()
        .find(|(l, _)| *l == Localization::None)
        .map(|(_, m)| m);
    let no_localize = none
        .and_then(|m| m.params.iter().find(|p| p.name == "no_localize"))
        .map(|p| p.value);
    assert_eq!(no_localize, Some(mindart_lang::ir::Value::Bool(true)));
    let runner = SimRunner::new(ms, Scenario::default_scenario(), 60.0, 3);
    assert_eq!(runner.scenario().targets.count, 3);
}

/// TEAM-9: a strategy with no module is caught before the sweep, and its runs are censored
/// at time 0 rather than panicking.
#[test]
fn team9_missing_module_is_reported() {
    let mut ms = modules();
    ms.retain(|(l, _)| *l != Localization::Secs18);
    let runner = SimRunner::new(ms, Scenario::default_scenario(), 60.0, 9);
    assert_eq!(
        runner.validate(&Localization::ALL),
        Err(SimRunnerError::MissingModule(Localization::Secs18))
    );
    let plan = Plan {
        localization: vec![Localization::Secs18],
        robots: vec![1],
        runs: 1,
        ..small_plan()
    };
    let res = execute(&plan, &runner, None, 1, &|_, _| {});
    assert_eq!(res.runs.len(), 2);
    assert!(res
        .runs
        .iter()
        .all(|r| r.outcome.censored() && r.outcome.sim_time_s == 0.0));
}

/// The forager checks clean: no error and no warning, under every strategy's overrides too.
#[test]
fn forager_checks_clean() {
    let c = compile_path(&repo("examples/forager.mbl"), &[]).expect("readable");
    let msgs: Vec<String> = c.diagnostics.iter().map(|d| d.code.to_string()).collect();
    assert!(msgs.is_empty(), "{msgs:?}");
    // Every behavior of Figures 3-6 at the paper's priorities.
    let m = c.module.expect("lowers");
    let got: Vec<(String, Vec<(String, u32)>)> = m
        .states
        .iter()
        .map(|s| {
            (
                s.name.clone(),
                s.behaviors
                    .iter()
                    .map(|b| (b.name.clone(), b.priority))
                    .collect(),
            )
        })
        .collect();
    let want = |s: &str, bs: &[(&str, u32)]| {
        (
            s.to_string(),
            bs.iter()
                .map(|(b, p)| (b.to_string(), *p))
                .collect::<Vec<_>>(),
        )
    };
    assert_eq!(
        got,
        vec![
            want(
                "FindTarget",
                &[
                    ("DetectTarget", 4),
                    ("AvoidObstacles", 3),
                    ("OrientToTarget", 2),
                    ("SearchForTargets", 1)
                ]
            ),
            want(
                "GrabTarget",
                &[
                    ("GrabTarget", 4),
                    ("RedoApproach", 3),
                    ("AvoidObstacles", 2),
                    ("ApproachTarget", 1)
                ]
            ),
            want(
                "ReturnTarget",
                &[
                    ("DropTarget", 4),
                    ("DetectTarget", 3),
                    ("AvoidObstacles", 2),
                    ("HeadHome", 1)
                ]
            ),
        ]
    );
    for sets in [
        vec!["home_by_position=true".to_string()],
        vec![
            "use_waypoints=true".to_string(),
            "localize_time=18s".to_string(),
        ],
        vec!["recruit=true".to_string(), "localize_time=0s".to_string()],
    ] {
        let c = compile_path(&repo("examples/forager.mbl"), &sets).expect("readable");
        assert!(!c.has_errors(), "{sets:?}");
    }
}

/// The faithful paper forager is rejected with E0302: the 5 s atomic landmark scan of a
/// lower-priority behavior blocks Detect Target past its 200 ms deadline.
#[test]
fn paper_forager_is_rejected_with_e0302() {
    let c = compile_path(&repo("examples/hazards/paper_forager.mbl"), &[]).expect("readable");
    let codes: Vec<&str> = c
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.code)
        .collect();
    assert!(codes.contains(&"E0302"), "{codes:?}");
    let e0302 = c
        .diagnostics
        .iter()
        .find(|d| d.code == "E0302")
        .expect("E0302");
    let text = mindart_lang::diag::render(e0302, &c.sources, false);
    assert!(text.contains("DetectTarget"), "{text}");
}
