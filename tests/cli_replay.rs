//! `mindartc replay` and `run --html` on a user's own program (the patrol, not the forager):
//! the trace additions a replay needs (TEAM-5b), the page (REPLAY-1, REPLAY-2), a scripted
//! run's trace, and located errors for bad traces. The page in a browser: `replay/test.sh`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(rel)
        .display()
        .to_string()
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

fn read(p: PathBuf) -> String {
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn jsonl(text: &str) -> Vec<serde_json::Value> {
    text.lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON: {l}: {e}")))
        .collect()
}

/// TEAM-5b: the header names priorities, deadlines, sensing ranges and each pc's source line;
/// Vars records carry every var at the start and then its changes; a Programs record follows
/// each pose record.
#[test]
fn team5b_a_trace_has_program_points_var_changes_and_source_lines() {
    let d = tmp();
    let patrol = repo("examples/patrol.mbl");
    let o = mindartc_in(
        d.path(),
        &[
            "run",
            &patrol,
            "--robots",
            "2",
            "--until",
            "30s",
            "--trace",
            "t.jsonl",
            "--trace-every",
            "10",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let recs = jsonl(&read(d.path().join("t.jsonl")));
    let h = &recs[0];
    assert_eq!(
        (h["version"].clone(), h["minor"].clone()),
        (1.into(), 2.into())
    );
    assert_eq!(h["priorities"], serde_json::json!([[3, 1], [1]]));
    assert_eq!(h["deadlines_ms"], serde_json::json!([[null, null], [null]]));
    assert!(h["scenario"]["ir_range"].as_f64().is_some_and(|r| r > 0.0));
    assert!(h["scenario"]["camera"]["fov"]
        .as_f64()
        .is_some_and(|r| r > 0.0));
    // Leg's first instruction is `drive(0.8, 0.8) for leg_time`, line 24 of the file.
    let src = &h["source"];
    let file = &src["files"][src["behaviors"][0][1]["file"].as_u64().unwrap_or(99) as usize];
    assert!(
        file["name"]
            .as_str()
            .is_some_and(|n| n.ends_with("patrol.mbl")),
        "{file}"
    );
    assert_eq!(src["behaviors"][0][1]["lines"][0], 24);
    let ev = |name: &'static str| recs.iter().filter(move |r| r["event"] == name);
    let vars: Vec<_> = ev("Vars").collect();
    assert_eq!(vars[0]["t_ms"], 0);
    assert_eq!(
        vars[0]["vars"],
        serde_json::json!([[0, {"Int": 0}], [1, {"Int": 0}], [2, {"Int": 0}]])
    );
    // `legs` (var 0) counts up by one per change, for each robot.
    let legs: Vec<i64> = vars
        .iter()
        .filter(|v| v["robot"] == 0)
        .flat_map(|v| v["vars"].as_array().cloned().unwrap_or_default())
        .filter(|p| p[0] == 0)
        .filter_map(|p| p[1]["Int"].as_i64())
        .collect();
    assert!(legs.len() >= 3, "{legs:?}");
    assert!(legs.windows(2).all(|w| w[1] == w[0] + 1), "{legs:?}");
    let poses: Vec<_> = ev("Poses").map(|r| r["t_ms"].clone()).collect();
    let programs: Vec<_> = ev("Programs").map(|r| r["t_ms"].clone()).collect();
    assert_eq!(poses, programs);
    let first = ev("Programs").next().cloned().unwrap_or_default();
    // Tick 0: both robots in Patrol (state 0) with Leg (1) at its first op, pc 0.
    assert_eq!(first["programs"], serde_json::json!([[0, 1, 0], [0, 1, 0]]));
}

/// REPLAY-1, REPLAY-2: `run --html` and `replay` of the same trace give the same page, which
/// names no network address and states its pose rate.
#[test]
fn replay1_run_html_equals_replay_of_the_trace() {
    let d = tmp();
    let patrol = repo("examples/patrol.mbl");
    let o = mindartc_in(
        d.path(),
        &[
            "run", &patrol, "--until", "20s", "--trace", "t.jsonl", "--html", "a.html",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = mindartc_in(d.path(), &["replay", "t.jsonl", "-o", "b.html"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let a = read(d.path().join("a.html"));
    assert_eq!(a, read(d.path().join("b.html")));
    assert!(!a.contains("http://") && !a.contains("https://"));
    assert!(a.contains("\"program\":\"Patrol\""));
    // A small budget decimates and the page says by how much.
    let o = mindartc_in(
        d.path(),
        &["replay", "t.jsonl", "-o", "c.html", "--max-poses", "20"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(read(d.path().join("c.html")).contains("\"decimation\":11"));
}

/// TEAM-5b, REPLAY-1: a `verify` counterexample replayed with `run --script` writes a trace
/// with a header (no scenario) and the page of it.
#[test]
fn replay1_a_scripted_counterexample_has_a_page() {
    let d = tmp();
    let prog = repo("examples/hazards/e0302_fail.mbl");
    let o = mindartc_in(
        d.path(),
        &["verify", &prog, "--horizon", "3s", "--out", "cex"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let o = mindartc_in(
        d.path(),
        &[
            "run",
            &prog,
            "--script",
            "cex/E0302-1.toml",
            "--trace",
            "s.jsonl",
            "--html",
            "s.html",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let recs = jsonl(&read(d.path().join("s.jsonl")));
    assert_eq!(recs[0]["record"], "header");
    assert!(recs[0]["scenario"].is_null());
    assert_eq!(recs[0]["script"]["path"], "cex/E0302-1.toml");
    // The miss verify found is in the trace, stamped when the late start happened.
    let miss: Vec<_> = recs
        .iter()
        .filter(|r| r["event"] == "DeadlineMiss")
        .collect();
    assert_eq!(miss.len(), 1, "{miss:?}");
    let start = recs
        .iter()
        .find(|r| r["event"] == "Start" && r["b"] == miss[0]["b"] && r["t_ms"] == miss[0]["t_ms"]);
    assert!(start.is_some(), "{miss:?}");
    assert!(read(d.path().join("s.html")).contains("\"scenario\":null"));
}

/// REPLAY-1: a bad trace is refused with its line and a hint, and no page is written.
#[test]
fn replay1_a_bad_trace_is_a_located_error() {
    let d = tmp();
    std::fs::write(
        d.path().join("bad.jsonl"),
        "{\"record\":\"header\",\"format\":\"mindartc-trace\",\"version\":1,\"robots\":1}\n{oops\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let o = mindartc_in(d.path(), &["replay", "bad.jsonl", "-o", "x.html"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("bad.jsonl: line 2: not JSON") && e.contains("help:"),
        "{e}"
    );
    assert!(!d.path().join("x.html").exists());
    let o = mindartc_in(d.path(), &["replay", "missing.jsonl", "-o", "x.html"]);
    assert_eq!(o.status.code(), Some(2));
}
