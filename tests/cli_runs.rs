//! `mindartc run` and `experiment` as a researcher uses them on their own program: inputs
//! honored by precedence (TEAM-0), a closed stdout, the trace and the summaries. Every test
//! runs from a temporary directory outside the repository.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn mindartc_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mindartc"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap_or_else(|e| panic!("cannot run mindartc: {e}"))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap_or_else(|e| panic!("tempdir: {e}"))
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap_or_else(|e| panic!("write {}: {e}", p.display()));
    p
}

fn patrol() -> String {
    repo("examples/patrol.mbl").display().to_string()
}

/// `run --json` of the patrol program for 5 s with `extra` arguments: (robots, layout).
fn team_of(dir: &Path, extra: &[&str]) -> (u64, String) {
    let p = patrol();
    let mut args = vec!["run", p.as_str(), "--until", "5s", "--json"];
    args.extend_from_slice(extra);
    let o = mindartc_in(dir, &args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("not JSON: {e}: {}", String::from_utf8_lossy(&o.stdout)));
    (
        v["robots"].as_u64().unwrap_or(0),
        v["layout"].as_str().unwrap_or("").to_string(),
    )
}

const THREE_CLUMPED: &str = "[robots]\ncount = 3\n[targets]\nlayout = \"clumped\"\n";

#[test]
fn team0_embedded_default_is_one_robot_uniform() {
    let d = tmp();
    assert_eq!(team_of(d.path(), &[]), (1, "uniform".into()));
}

#[test]
fn team0_scenario_file_wins_over_the_default() {
    let d = tmp();
    write(d.path(), "s.toml", THREE_CLUMPED);
    assert_eq!(
        team_of(d.path(), &["--scenario", "s.toml"]),
        (3, "clumped".into())
    );
}

#[test]
fn team0_set_wins_over_the_file_with_keys_and_aliases() {
    let d = tmp();
    write(d.path(), "s.toml", THREE_CLUMPED);
    assert_eq!(
        team_of(
            d.path(),
            &[
                "--scenario",
                "s.toml",
                "--set",
                "robots.count=4",
                "--set",
                "targets.layout=uniform"
            ]
        ),
        (4, "uniform".into())
    );
    assert_eq!(
        team_of(
            d.path(),
            &[
                "--scenario",
                "s.toml",
                "--set",
                "robots=5",
                "--set",
                "layout=uniform"
            ]
        ),
        (5, "uniform".into())
    );
    // Without a file, the aliases set the default scenario's keys.
    assert_eq!(
        team_of(d.path(), &["--set", "robots=2", "--set", "layout=clumped"]),
        (2, "clumped".into())
    );
}

#[test]
fn team0_explicit_flags_win_over_set_and_file() {
    let d = tmp();
    write(d.path(), "s.toml", THREE_CLUMPED);
    assert_eq!(
        team_of(
            d.path(),
            &[
                "--scenario",
                "s.toml",
                "--set",
                "robots=4",
                "--robots",
                "2",
                "--layout",
                "uniform"
            ]
        ),
        (2, "uniform".into())
    );
    // Only the flag that was passed overrides: the layout stays the file's.
    assert_eq!(
        team_of(d.path(), &["--scenario", "s.toml", "--robots", "2"]),
        (2, "clumped".into())
    );
}

#[test]
fn team0_a_bad_alias_value_is_a_located_scenario_error() {
    let d = tmp();
    let p = patrol();
    let o = mindartc_in(d.path(), &["run", &p, "--set", "layout=spiral"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("--set") && e.contains("layout"), "{e}");
    assert!(!e.contains("E0601"), "an alias is not a program param: {e}");
}

/// Run with stdout and stderr closed before the first write: the exit status.
fn closed_pipe_status(dir: &Path, args: &[&str]) -> Option<i32> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mindartc"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{e}"));
    drop(child.stdout.take());
    drop(child.stderr.take());
    child.wait().unwrap_or_else(|e| panic!("{e}")).code()
}

#[test]
fn cli1_closed_stdout_ends_every_command_quietly_with_success() {
    let d = tmp();
    let p = patrol();
    let forager = repo("examples/forager.mbl").display().to_string();
    write(
        d.path(),
        "plan.toml",
        "robots = [1]\nlayouts = [\"uniform\"]\nlocalization = [\"none\"]\nruns = 1\ncap_s = 5.0\n",
    );
    let runs: [&[&str]; 8] = [
        &["run", &p, "--until", "5s", "--json"],
        &["run", &p, "--until", "5s"],
        &["check", &p, "--report"],
        &["graph", &p],
        &["explain", "E0301"],
        &[
            "experiment",
            "plan.toml",
            "--program",
            &forager,
            "--quiet",
            "--out",
            "o1",
        ],
        &["merge", "o1", "--out", "o2", "--force"],
        &["--help"],
    ];
    for args in runs {
        // 101 would be a panic, a signal no code at all.
        assert_eq!(closed_pipe_status(d.path(), args), Some(0), "{args:?}");
    }
}

const LOCALIZER: &str = "import \"mindart\"\n\nprogram Loc on MinDART {\n    var fix: option<pose> = none\n    var n: int = 0\n\n    initial state Scan {\n        behavior Look priority 1 always {\n            fix = localize()\n            n = n + 1\n            drive(0.5, 0.5) for 1s\n        }\n    }\n}\n";

fn jsonl(path: &Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{e}"));
    text.lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON: {l}: {e}")))
        .collect()
}

fn events<'a>(recs: &'a [serde_json::Value], name: &str) -> Vec<&'a serde_json::Value> {
    recs.iter().filter(|r| r["event"] == name).collect()
}

#[test]
fn team5a_trace_has_a_versioned_header_that_names_every_index() {
    let d = tmp();
    write(d.path(), "loc.mbl", LOCALIZER);
    write(
        d.path(),
        "s.toml",
        "[robots]\ncount = 2\n[faults]\ndeaths = [ { robot = 1, at = \"3s\" } ]\n",
    );
    let o = mindartc_in(
        d.path(),
        &[
            "run",
            "loc.mbl",
            "--scenario",
            "s.toml",
            "--until",
            "20s",
            "--trace",
            "t.jsonl",
            "--trace-every",
            "5",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let path = d.path().join("t.jsonl");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(&path).map(|m| m.permissions().mode() & 0o777);
        assert_eq!(mode.ok(), Some(0o644));
    }
    let recs = jsonl(&path);
    let h = &recs[0];
    assert_eq!(h["record"], "header");
    assert_eq!(h["format"], "mindartc-trace");
    assert_eq!(h["version"], 1);
    assert_eq!(h["program"]["name"], "Loc");
    assert_eq!(h["program"]["path"], "loc.mbl");
    assert!(h["program"]["hash"]
        .as_str()
        .is_some_and(|s| s.starts_with("fnv1a64:")));
    assert_eq!(h["scenario"]["path"], "s.toml");
    assert_eq!(h["robots"], 2);
    assert_eq!(h["trace_every"], 5);
    assert_eq!(h["states"], serde_json::json!(["Scan"]));
    assert_eq!(h["behaviors"], serde_json::json!([["Look"]]));
    assert_eq!(h["vars"], serde_json::json!(["fix", "n"]));
    for table in ["sensors", "actuators", "ops", "devices"] {
        assert!(
            h[table].as_array().is_some_and(|a| !a.is_empty()),
            "{table}"
        );
    }
    // Every op index an event carries names an op of the header.
    let ops = h["ops"].as_array().cloned().unwrap_or_default();
    for e in events(&recs, "OpStart") {
        let i = e["op"].as_u64().unwrap_or(u64::MAX) as usize;
        assert!(i < ops.len(), "{e}");
    }
    // Poses at ticks 0, 5, 10, ...: 200 ticks of 100 ms.
    let poses = events(&recs, "Poses");
    assert_eq!(poses.len(), 40);
    assert_eq!(poses[1]["t_ms"], 500);
    assert_eq!(poses[0]["poses"].as_array().map(Vec::len), Some(2));
    assert_eq!(events(&recs, "TargetAppear").len(), 9);
    let deaths = events(&recs, "Death");
    assert_eq!(deaths.len(), 1);
    assert_eq!(
        (deaths[0]["robot"].clone(), deaths[0]["t_ms"].clone()),
        (1.into(), 3000.into())
    );
    // The dead robot's program stops: no event of robot 1 after its death.
    assert!(!recs
        .iter()
        .any(|r| r["robot"] == 1 && r["t_ms"].as_u64().is_some_and(|t| t > 3000)));
    let loc = events(&recs, "Localized");
    assert!(!loc.is_empty());
    for l in loc {
        assert_eq!(l["truth"].as_array().map(Vec::len), Some(3), "{l}");
        if l["ok"] == true {
            assert_eq!(l["estimate"].as_array().map(Vec::len), Some(3), "{l}");
        }
    }
}

#[test]
fn team5a_dropouts_are_fault_events() {
    let d = tmp();
    write(d.path(), "loc.mbl", LOCALIZER);
    write(d.path(), "s.toml", "[faults]\nsensor_dropout = 0.5\n");
    let o = mindartc_in(
        d.path(),
        &[
            "run",
            "loc.mbl",
            "--scenario",
            "s.toml",
            "--until",
            "30s",
            "--trace",
            "t.jsonl",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let recs = jsonl(&d.path().join("t.jsonl"));
    let drops = events(&recs, "Dropout");
    assert!(!drops.is_empty());
    // `what` names a sensor or an op of the header.
    let h = &recs[0];
    let named = |e: &&serde_json::Value| {
        ["sensors", "ops"]
            .iter()
            .any(|t| h[*t].as_array().is_some_and(|a| a.contains(&e["what"])))
    };
    assert!(drops.iter().all(named), "{drops:?}");
    // Each lost localization is a failed one.
    let lost = drops.iter().filter(|e| e["what"] == "localize").count();
    let failed = events(&recs, "Localized")
        .iter()
        .filter(|l| l["ok"] == false && l["estimate"].is_null())
        .count();
    assert!(lost > 0 && failed >= lost);
}

fn run_json(dir: &Path, args: &[&str]) -> serde_json::Value {
    let o = mindartc_in(dir, args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("not JSON: {e}"))
}

#[test]
fn team8_summary_of_a_patrol_robot_has_states_behaviors_and_vars() {
    let d = tmp();
    let p = patrol();
    let o = mindartc_in(d.path(), &["run", &p, "--until", "60s", "--robots", "2"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    for want in [
        "Patrol on MinDART",
        "time per state",
        "Rest",
        "Leg",
        "robot 1:",
        "legs=",
    ] {
        assert!(text.contains(want), "{want}: {text}");
    }
    // Not a forager: no target lines.
    assert!(
        !text.contains("returned") && !text.contains("Table 1"),
        "{text}"
    );
    let v = run_json(
        d.path(),
        &["run", &p, "--until", "60s", "--robots", "2", "--json"],
    );
    assert_eq!(v["program"], "Patrol");
    assert_eq!(v["forager"], false);
    let states = v["states"].as_array().cloned().unwrap_or_default();
    assert_eq!(states.len(), 2);
    // Every tick of every robot is spent in some state.
    let total: f64 = states.iter().filter_map(|s| s["total_s"].as_f64()).sum();
    assert!((total - 120.0).abs() < 1e-6, "{total}");
    let legs = v["vars"]
        .as_array()
        .and_then(|vs| vs.iter().find(|x| x["var"] == "legs").cloned())
        .unwrap_or_default();
    assert!(
        legs["numeric"]["mean"].as_f64().is_some_and(|m| m > 0.0),
        "{legs}"
    );
    let robots = v["per_robot"].as_array().cloned().unwrap_or_default();
    assert_eq!(robots.len(), 2);
    // `legs` (var 0) counts the finished runs of `Leg` (behavior 1): its starts, or one fewer.
    for r in &robots {
        let starts_leg = r["starts"][1].as_u64().unwrap_or(0);
        let legs = r["vars"][0].as_u64().unwrap_or(u64::MAX);
        assert!(legs <= starts_leg && starts_leg <= legs + 1, "{r}");
    }
    let leg_row = v["blocking"]
        .as_array()
        .and_then(|b| b.iter().find(|x| x["behavior"] == "Leg").cloned())
        .unwrap_or_default();
    assert_eq!(leg_row["starts_per_robot"]["n"], 2);
}

#[test]
fn team8_a_big_team_is_summarized_not_listed() {
    let d = tmp();
    let p = patrol();
    let o = mindartc_in(d.path(), &["run", &p, "--until", "10s", "--robots", "100"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(!text.contains("robot 99:"), "{text}");
    assert!(
        text.contains("p90") && text.contains("final vars"),
        "{text}"
    );
    assert!(text.lines().count() < 30, "{text}");
    assert!(text.lines().all(|l| l.len() < 200), "{text}");
    let v = run_json(
        d.path(),
        &["run", &p, "--until", "10s", "--robots", "100", "--json"],
    );
    assert_eq!(v["per_robot"].as_array().map(Vec::len), Some(100));
    assert_eq!(v["distance"]["n"], 100);
}

#[test]
fn team8_the_forager_still_reports_its_targets() {
    let d = tmp();
    let f = repo("examples/forager.mbl").display().to_string();
    let o = mindartc_in(d.path(), &["run", &f, "--until", "30s"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        text.contains("last target home (Table 1)") && text.contains("returned 0/9"),
        "{text}"
    );
}

#[test]
fn team6_a_scenario_without_targets_runs_to_the_cap() {
    // "Every target home" is vacuous with no targets: a patrol with `targets.count = 0` must
    // run to `--until`, not end at 0 s.
    let d = tmp();
    let p = patrol();
    let v = run_json(
        d.path(),
        &[
            "run",
            &p,
            "--until",
            "30s",
            "--set",
            "targets.count=0",
            "--json",
        ],
    );
    let states = v["states"].as_array().cloned().unwrap_or_default();
    let total: f64 = states.iter().filter_map(|s| s["total_s"].as_f64()).sum();
    assert!((total - 30.0).abs() < 1e-6, "ran {total} s of 30: {v}");
}
