//! Issue 18: hostile scenarios are refused with a located error before anything is allocated
//! (docs/spec.md, D-sim "Limits"), never accepted silently, never a panic or a 226 GB
//! allocation. Each case is the fuzz campaign's minimized reproducer.

use mindart_runtime::sim::Scenario;

fn err(text: &str) -> String {
    match Scenario::from_toml_str("s.toml", text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn d_sim_limits_refuse_huge_and_non_physical_figures() {
    insta::assert_snapshot!([
        err("[arena]\nwidth = \"1e100m\"\n"),
        err("[arena]\nheight = \"99999999999999999999m\"\n"),
        err("[robots]\nradius = \"100m\"\n"),
        err("[robots]\nspeed = \"1e300m/s\"\n"),
        err("[camera]\nfov = \"720deg\"\n"),
        err("[ir]\nside_min = \"160deg\"\nside_max = \"150deg\"\n"),
        err("[targets]\ncount = 50\nseparation = \"5m\"\n"),
        err("[arena]\norigin = [\"0m\", \"-4m\", \"7m\"]\n"),
    ]
    .join("\n"));
}

#[test]
fn d_sim_obstacles_are_positive_and_leave_home_free() {
    insta::assert_snapshot!([
        err("[arena]\nobstacles = [ { center = [\"5m\", \"2m\"], size = [\"-1m\", \"0.4m\"] } ]\n"),
        err("[arena]\nobstacles = [ { center = [\"4m\", \"0m\"], size = [\"100m\", \"100m\"] } ]\n"),
        err("[arena]\nobstacles = [ { center = [\"1.5m\", \"0m\"], size = [\"0.4m\", \"0.4m\"] } ]\n"),
        err("[arena]\nobstacles = [\n  { center = [\"5m\", \"2m\"], size = [\"1m\", \"1m\"] },\n  { center = [\"5m\", \"-2m\"] },\n]\n"),
    ]
    .join("\n"));
}

#[test]
fn d_sim_faults_are_located_and_within_the_run() {
    insta::assert_snapshot!([
        err("[faults]\ndeaths = [ { robot = 0, at = \"-10s\" } ]\n"),
        err("[faults]\ndeaths = [ { robot = 0 } ]\n"),
        err("[faults]\noccluders = [ { center = [\"1m\", \"0m\"], radius = \"-0.3m\" } ]\n"),
        err("[faults]\noccluders = [ { center = [\"1m\", \"0m\"], radius = \"0.3m\", from = \"9s\", until = \"2s\" } ]\n"),
    ]
    .join("\n"));
    let s = Scenario::from_toml_str(
        "s.toml",
        "[faults]\ndeaths = [ { robot = 99, at = \"5s\" } ]\n",
    )
    .expect("a death is checked against the team when it runs");
    let e = s.check_team(1).map(|_| ()).map_err(|e| e.to_string());
    assert_eq!(
        e,
        Err("error: s.toml:2:22: faults.deaths[0].robot: robot 99 dies, but the team has 1 robot (0 to 0) (help: a death names a robot of the team by index)".to_string())
    );
    assert!(s.check_team(100).is_ok());
    assert!(s.check_team(0).is_err());
    assert!(s.check_team(1_000_001).is_err());
}

#[test]
fn d_sim_moved_arena_is_blamed_not_the_landmarks() {
    let e = err("[arena]\norigin = [\"100m\", \"100m\"]\n");
    assert!(e.contains("arena.origin"), "{e}");
    assert!(e.contains("s.toml:2:1"), "{e}");
}

/// `--set` gives one value: no tables, no extra lines that smuggle in other keys.
#[test]
fn d_sim_set_cannot_inject_tables() {
    let mut s = Scenario::default_scenario();
    let before = s.clone();
    let e1 = s.set("arena.width", "{ a = 1 }").map_err(|e| e.to_string());
    let e2 = s
        .set("robots.count", "1\n[arena]\nwidth = \"1e9m\"")
        .map_err(|e| e.to_string());
    assert_eq!(s, before);
    insta::assert_snapshot!(format!("{e1:?}\n{e2:?}"));
    assert!(s.set("arena.obstacles", "[]").is_ok());
}

/// EXP-6: shards of two different splits (1/2 and 1/3) are named, not "job 0 appears in two
/// parts".
#[test]
fn exp6_merge_names_shards_of_different_splits() {
    use mindart_runtime::experiment::{merge, Plan, Results, Shard};
    let plan = Plan::paper();
    let part = |k, n| Results {
        plan: plan.clone(),
        shard: Shard::new(k, n).ok(),
        runs: Vec::new(),
    };
    let e = merge(&[part(1, 2), part(1, 3)])
        .map(|_| ())
        .map_err(|e| e.to_string());
    assert_eq!(
        e,
        Err("part 2 is shard 1/3 but part 1 is shard 1/2: the shards of one merge split the plan the same way (K/2 for every part)".to_string())
    );
}
