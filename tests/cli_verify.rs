//! The CLI contract of `mindartc verify` and `mindartc run --script` (Part 9 of
//! docs/spec.md): exit codes, JSON a script can parse, the human report by snapshot, and an
//! exported counterexample that `run --script` replays in the interpreter.

use std::process::{Command, Output};

fn mindartc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mindartc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap_or_else(|e| panic!("cannot run mindartc: {e}"))
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn v9_verify_reports_the_race_with_its_timeline() {
    let o = mindartc(&["verify", "examples/hazards/e0305_fail.mbl"]);
    assert_eq!(o.status.code(), Some(1));
    insta::assert_snapshot!("verify_e0305_fail", stdout(&o));
}

#[test]
fn v9_verify_json_and_exit_0_on_a_fixed_program() {
    let o = mindartc(&[
        "verify",
        "examples/hazards/e0305_fixed.mbl",
        "--format",
        "json",
    ]);
    assert_eq!(o.status.code(), Some(0));
    let v: serde_json::Value = match serde_json::from_str(&stdout(&o)) {
        Ok(v) => v,
        Err(e) => panic!("not JSON: {e}"),
    };
    assert_eq!(v["violations"].as_array().map(Vec::len), Some(0));
    assert_eq!(v["truncated"], false);
    let look = v["behaviors"]
        .as_array()
        .and_then(|b| b.iter().find(|x| x["behavior"] == "Look"));
    // Center's unlocked aim never blocks Look; Look's own section is not blocking.
    assert_eq!(look.map(|l| l["blocking_ms"].clone()), Some(300.into()));
}

#[test]
fn v10_run_script_replays_an_exported_counterexample() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let out = dir.path().to_string_lossy().into_owned();
    let o = mindartc(&[
        "verify",
        "examples/hazards/e0302_fail.mbl",
        "--horizon",
        "3s",
        "--out",
        &out,
    ]);
    assert_eq!(o.status.code(), Some(1));
    let script = dir.path().join("E0302-1.toml");
    let script = script.to_string_lossy().into_owned();
    let r = mindartc(&[
        "run",
        "examples/hazards/e0302_fail.mbl",
        "--script",
        &script,
        "--json",
    ]);
    assert_eq!(
        r.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let v: serde_json::Value = match serde_json::from_str(&stdout(&r)) {
        Ok(v) => v,
        Err(e) => panic!("not JSON: {e}"),
    };
    let detect = v["behaviors"]
        .as_array()
        .and_then(|b| b.iter().find(|x| x["behavior_name"] == "Detect"));
    assert_eq!(
        detect.map(|d| d["deadline_misses"].clone()),
        Some(1.into()),
        "{v}"
    );
}

#[test]
fn verify_rejects_an_unknown_behavior_and_a_bad_horizon() {
    let o = mindartc(&[
        "verify",
        "examples/hazards/e0305_fail.mbl",
        "--behavior",
        "Nobody",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = mindartc(&[
        "verify",
        "examples/hazards/e0305_fail.mbl",
        "--horizon",
        "x",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn run_script_points_at_a_bad_script_line() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let p = dir.path().join("bad.toml");
    if let Err(e) = std::fs::write(
        &p,
        "until = \"1s\"\n[[sensor]]\nname = \"nope\"\nat = 0\nvalue = true\n",
    ) {
        panic!("{e}");
    }
    let p = p.to_string_lossy().into_owned();
    let o = mindartc(&["run", "examples/hazards/e0305_fail.mbl", "--script", &p]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no sensor `nope`") && err.contains(":3"),
        "{err}"
    );
}

/// `check --explain-schedule` (V-10): each E0301..E0304 that check reports comes with the
/// shortest schedule of the same engine as `verify`; the JSON form says whether it was
/// confirmed and carries the replayable script.
#[test]
fn v10_check_explain_schedule_shows_the_shortest_schedule() {
    let o = mindartc(&[
        "check",
        "examples/hazards/e0301_fail.mbl",
        "--explain-schedule",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(
        err.contains("note[E0301]: a shortest schedule that realizes it, 3 ticks"),
        "{err}"
    );
    assert!(err.contains("<-- E0301"), "{err}");
    let o = mindartc(&[
        "check",
        "examples/hazards/e0304_fail.mbl",
        "--explain-schedule",
        "--format",
        "json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let out = stdout(&o);
    let line = out
        .lines()
        .find(|l| l.contains("\"schedule\""))
        .unwrap_or_else(|| panic!("no schedule line in {out}"));
    let v: serde_json::Value = match serde_json::from_str(line) {
        Ok(v) => v,
        Err(e) => panic!("not JSON: {e}: {line}"),
    };
    assert_eq!(v["schedule"]["code"], "E0304");
    assert_eq!(v["schedule"]["confirmed"], true);
    assert!(v["schedule"]["script"]
        .as_str()
        .is_some_and(|s| s.contains("[[sensor]]") || s.contains("tick")));
    // A clean program prints no schedule.
    let o = mindartc(&[
        "check",
        "examples/hazards/e0301_fixed.mbl",
        "--explain-schedule",
    ]);
    assert_eq!(o.status.code(), Some(0));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("note[E03"));
}
