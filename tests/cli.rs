//! The CLI's contract: exit codes (0 clean, 1 errors, 2 usage/I-O), JSON diagnostics, explain
//! pages, `fmt --check`, `--deny warnings`, reports and graphs.

use std::path::{Path, PathBuf};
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

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn temp_file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap_or_else(|e| panic!("write {}: {e}", p.display()));
    p
}

#[test]
fn check_forager_is_clean_and_exits_0() {
    let o = mindartc(&["check", "examples/forager.mbl"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("ok"));
}

#[test]
fn check_paper_forager_exits_1_with_e0302() {
    let o = mindartc(&["check", "examples/hazards/paper_forager.mbl"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("E0302"), "{}", stderr(&o));
}

#[test]
fn check_json_prints_one_object_per_diagnostic() {
    let o = mindartc(&[
        "check",
        "--format",
        "json",
        "examples/hazards/paper_forager.mbl",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let lines: Vec<String> = stdout(&o).lines().map(str::to_owned).collect();
    assert!(!lines.is_empty());
    for l in &lines {
        let v: serde_json::Value =
            serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON: {l}: {e}"));
        for key in [
            "code", "severity", "message", "file", "line", "column", "start", "end", "labels",
            "help",
        ] {
            assert!(v.get(key).is_some(), "missing {key} in {l}");
        }
    }
    assert!(lines.iter().any(|l| l.contains("\"E0302\"")));
}

#[test]
fn missing_file_is_a_usage_error_exit_2() {
    let o = mindartc(&["check", "no/such/file.mbl"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot read"));
}

#[test]
fn bad_arguments_exit_2() {
    let o = mindartc(&["check"]);
    assert_eq!(o.status.code(), Some(2));
    let o = mindartc(&["frobnicate"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn deny_warnings_turns_a_warning_into_exit_1() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    // W0401: state Lost is unreachable.
    let p = temp_file(
        dir.path(),
        "w.mbl",
        "import \"mindart\"\n\nprogram P on MinDART {\n    initial state A {\n        behavior Go priority 1 always {\n            drive(0.5, 0.5) for 1s\n        }\n    }\n\n    state Lost {\n        behavior Stop priority 1 always {\n            drive(0, 0)\n        }\n    }\n}\n",
    );
    let path = p.to_string_lossy().into_owned();
    let o = mindartc(&["check", &path]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("W0401"), "{}", stderr(&o));
    let o = mindartc(&["check", "--deny", "warnings", &path]);
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn explain_prints_a_page_and_rejects_unknown_codes() {
    let o = mindartc(&["explain", "E0302"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("E0302"));
    assert!(stdout(&o).contains("```mbl"));
    let o = mindartc(&["explain", "e0301"]);
    assert_eq!(o.status.code(), Some(0));
    let o = mindartc(&["explain", "E9999"]);
    assert_eq!(o.status.code(), Some(2));
    let o = mindartc(&["explain", "--list"]);
    assert!(stdout(&o).lines().count() >= 20);
}

#[test]
fn fmt_check_reports_unformatted_files_without_touching_them() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let messy = "import \"mindart\"\nprogram P on MinDART {\ninitial state A {\nbehavior Go priority 1 always { drive(0.5,0.5) for 1s }\n}\n}\n";
    let p = temp_file(dir.path(), "m.mbl", messy);
    let path = p.to_string_lossy().into_owned();
    let o = mindartc(&["fmt", "--check", &path]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(std::fs::read_to_string(&p).unwrap_or_default(), messy);
    let o = mindartc(&["fmt", &path]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let formatted = std::fs::read_to_string(&p).unwrap_or_default();
    assert_ne!(formatted, messy);
    let o = mindartc(&["fmt", "--check", &path]);
    assert_eq!(o.status.code(), Some(0), "formatting is idempotent");
    let o = mindartc(&["check", &path]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn fmt_refuses_a_file_with_syntax_errors_and_keeps_it() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let broken = "program P on { }\n";
    let p = temp_file(dir.path(), "b.mbl", broken);
    let path = p.to_string_lossy().into_owned();
    let o = mindartc(&["fmt", &path]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("E01"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&p).unwrap_or_default(), broken);
}

#[test]
fn report_lists_every_behavior_of_the_forager() {
    let o = mindartc(&["check", "--report", "examples/forager.mbl"]);
    assert_eq!(o.status.code(), Some(0));
    let out = stdout(&o);
    for b in [
        "DetectTarget",
        "OrientToTarget",
        "SearchForTargets",
        "HeadHome",
        "DropTarget",
    ] {
        assert!(out.contains(b), "report misses {b}:\n{out}");
    }
    let o = mindartc(&[
        "check",
        "--report",
        "--format",
        "json",
        "examples/forager.mbl",
    ]);
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim())
        .unwrap_or_else(|e| panic!("report is not JSON: {e}"));
    assert!(v.is_object() || v.is_array());
}

#[test]
fn set_changes_the_analysis() {
    // With an 18 s scan the forager's deadline follows localize_time, so it still checks.
    let o = mindartc(&[
        "check",
        "--set",
        "localize_time=18s",
        "examples/forager.mbl",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = mindartc(&["check", "--set", "no_such_param=1", "examples/forager.mbl"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("E060"), "{}", stderr(&o));
}

#[test]
fn graph_prints_dot() {
    for what in ["fsm", "locks", "resources"] {
        let o = mindartc(&["graph", "examples/forager.mbl", "--what", what]);
        assert_eq!(o.status.code(), Some(0), "{what}: {}", stderr(&o));
        assert!(stdout(&o).contains("digraph"), "{what}");
    }
    let o = mindartc(&["graph", "examples/forager.mbl", "--what", "fsm"]);
    for s in ["FindTarget", "GrabTarget", "ReturnTarget"] {
        assert!(stdout(&o).contains(s));
    }
}

#[test]
fn run_forager_on_the_default_scenario_returns_targets() {
    let o = mindartc(&["run", "examples/forager.mbl", "--json", "--until", "600s"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim())
        .unwrap_or_else(|e| panic!("summary is not JSON: {e}"));
    assert!(v["returned"].as_u64().unwrap_or(0) >= 1, "{v}");
    assert!(v["sim_time_s"].as_f64().unwrap_or(f64::MAX) <= 600.0 + 0.1);
}

/// S-4 outside the source: `--until` takes `min` and `h` (and refuses a unit of another
/// dimension); the timers example's `every 0.25min` starts at 0, 15 s and 30 s.
#[test]
fn run_until_in_minutes_and_hours() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let trace = dir.path().join("t.jsonl");
    let o = mindartc(&[
        "run",
        "examples/timers.mbl",
        "--json",
        "--until",
        "0.01h",
        "--trace",
        &trace.to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim())
        .unwrap_or_else(|e| panic!("summary is not JSON: {e}"));
    assert!(
        v["sim_time_s"]
            .as_f64()
            .is_some_and(|t| (t - 36.0).abs() < 0.2),
        "{v}"
    );
    let text = std::fs::read_to_string(&trace).unwrap_or_default();
    let turns: Vec<u64> = text
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|e| e["event"] == "Start" && e["b"] == serde_json::json!([0, 1]))
        .filter_map(|e| e["t_ms"].as_u64())
        .collect();
    assert_eq!(turns, vec![0, 15_000, 30_000]);
    let o = mindartc(&["run", "examples/timers.mbl", "--until", "0.5min"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = mindartc(&["run", "examples/timers.mbl", "--until", "3m"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// Issue 12 item 6: a timer fires on time. `examples/alarm.mbl`'s `GoHome` (`after 0.2min`)
/// starts once per entry of `Search`, 12 s after it (0, 17.2 s), and `--until 0.5min` ends
/// the run in `Search` entered the second time.
#[test]
fn run_after_timer_fires_on_time() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let trace = dir.path().join("t.jsonl");
    let o = mindartc(&[
        "run",
        "examples/alarm.mbl",
        "--json",
        "--until",
        "0.5min",
        "--trace",
        &trace.to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&trace).unwrap_or_default();
    let starts = |b: serde_json::Value| -> Vec<u64> {
        text.lines()
            .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
            .filter(|e| e["event"] == "Start" && e["b"] == b)
            .filter_map(|e| e["t_ms"].as_u64())
            .collect()
    };
    assert_eq!(starts(serde_json::json!([0, 0])), vec![12_000, 29_200]);
    assert_eq!(starts(serde_json::json!([0, 1])), vec![3_000, 20_200]);
    assert_eq!(starts(serde_json::json!([1, 0])), vec![17_100]);
}

#[test]
fn run_is_deterministic_and_writes_trace_and_svg() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let t1 = dir.path().join("a.jsonl");
    let t2 = dir.path().join("b.jsonl");
    let svg = dir.path().join("run.svg");
    for t in [&t1, &t2] {
        let o = mindartc(&[
            "run",
            "examples/forager.mbl",
            "--robots",
            "2",
            "--seed",
            "7",
            "--until",
            "300s",
            "--trace",
            &t.to_string_lossy(),
            "--svg",
            &svg.to_string_lossy(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    let a = std::fs::read(&t1).unwrap_or_default();
    let b = std::fs::read(&t2).unwrap_or_default();
    assert!(!a.is_empty());
    assert_eq!(a, b, "same seed, same trace byte for byte");
    let svg_text = std::fs::read_to_string(&svg).unwrap_or_default();
    assert!(svg_text.contains("<svg"));
}

#[test]
fn run_refuses_a_program_that_fails_check() {
    let o = mindartc(&["run", "examples/hazards/paper_forager.mbl"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("E0302"));
}

#[test]
fn run_reports_a_bad_scenario_with_its_location() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let p = temp_file(dir.path(), "s.toml", "[robots]\nspeed = \"3kph\"\n");
    let o = mindartc(&[
        "run",
        "examples/forager.mbl",
        "--scenario",
        &p.to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("s.toml:2:"), "{err}");
    assert!(err.contains("robots.speed"), "{err}");
}

#[test]
fn build_writes_a_crate_and_protects_foreign_directories() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let out = dir.path().join("fw");
    let out_s = out.to_string_lossy().into_owned();
    let o = mindartc(&[
        "build",
        "examples/forager.mbl",
        "--emit",
        "rust",
        "-o",
        &out_s,
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("static RAM: "), "{}", stdout(&o));
    // F-3: without `--measure`, the flash is an estimate and says so.
    assert!(
        stdout(&o).contains("thumbv7em-none-eabihf: .text about ")
            && stdout(&o).contains("(estimated from its 154 instructions; not measured)"),
        "{}",
        stdout(&o)
    );
    let lib = std::fs::read_to_string(out.join("src/lib.rs")).unwrap_or_default();
    assert!(lib.contains("#![no_std]"));
    assert!(lib.contains("#![forbid(unsafe_code)]"));
    // Rebuilding over our own output is fine.
    let o = mindartc(&["build", "examples/forager.mbl", "-o", &out_s]);
    assert_eq!(o.status.code(), Some(0));
    // A directory we did not write is refused without --force, and left alone.
    let foreign = dir.path().join("mine");
    std::fs::create_dir_all(&foreign).unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(foreign.join("notes.txt"), "keep me").unwrap_or_else(|e| panic!("{e}"));
    let o = mindartc(&[
        "build",
        "examples/forager.mbl",
        "-o",
        &foreign.to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        std::fs::read_to_string(foreign.join("notes.txt")).unwrap_or_default(),
        "keep me"
    );
    // A program that fails check is not built.
    let o = mindartc(&["build", "examples/hazards/paper_forager.mbl", "-o", &out_s]);
    assert_eq!(o.status.code(), Some(1));
}

/// `static RAM: N bytes` of a build's output.
fn static_ram(out: &str) -> Option<u64> {
    out.lines()
        .find_map(|l| l.strip_prefix("static RAM: "))
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
}

/// A clean program that is not the forager: one behavior, one var.
const SMALL: &str = r#"import "mindart"
program Small on MinDART {
    var n: int = 0
    initial state S {
        behavior B priority 1 every 1s { n = n + 1 }
    }
}
"#;

/// F-3: `build` reports the static RAM of the program it builds (the crate's `STATE_BYTES`),
/// not the forager's, and no other program's figures.
#[test]
fn f3_build_reports_the_built_programs_static_ram() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let ram = |src: &str, out: &str| {
        let out = dir.path().join(out);
        let o = mindartc(&["build", src, "-o", &out.to_string_lossy()]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let text = stdout(&o);
        assert!(!text.contains("forager's"), "{text}");
        let lib = std::fs::read_to_string(out.join("src/program.rs")).unwrap_or_default();
        let n = static_ram(&text).unwrap_or_else(|| panic!("no static RAM line:\n{text}"));
        assert!(
            lib.contains(&format!("pub const STATE_BYTES: usize = {n};")),
            "{text}"
        );
        n
    };
    let small = temp_file(dir.path(), "small.mbl", SMALL);
    let forager = ram("examples/forager.mbl", "forager");
    let other = ram(&small.to_string_lossy(), "small");
    assert_ne!(forager, other);
    assert!(other < forager, "{other} >= {forager}");
}

/// `build --measure`: `.text` and the tick's stack of the program's own crate, linked for
/// thumbv7em-none-eabihf; a program that is not the forager gets its own figures.
#[test]
fn build_measure_reports_text_and_stack_of_the_built_program() {
    let target = "thumbv7em-none-eabihf";
    let installed = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map(|o| {
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .any(|l| l == target)
        })
        .unwrap_or(false);
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let small = temp_file(dir.path(), "small.mbl", SMALL);
    let out = dir.path().join("fw");
    let o = mindartc(&[
        "build",
        &small.to_string_lossy(),
        "-o",
        &out.to_string_lossy(),
        "--measure",
    ]);
    if !installed {
        eprintln!("\n*** build --measure test skipped: target not installed ({target}) ***\n");
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("rustup target add {target}")),
            "{}",
            stderr(&o)
        );
        return;
    }
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    let bytes = text
        .lines()
        .find_map(|l| l.strip_prefix(&format!("{target} (release, linked): .text ")))
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse::<u64>().ok())
        .unwrap_or_else(|| panic!("no .text line:\n{text}"));
    assert!(bytes > 500 && bytes < 64 * 1024, "{text}");
    assert!(text.contains(&format!("{target}: tick stack ")), "{text}");
}

#[test]
fn experiment_small_plan_and_shards_merge_to_the_same_tables() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let plan = temp_file(
        dir.path(),
        "plan.toml",
        "robots = [1, 2]\nlayouts = [\"uniform\"]\nlocalization = [\"none\", \"instant\"]\nruns = 2\ncap_s = 300\n",
    );
    let plan_s = plan.to_string_lossy().into_owned();
    let full = dir.path().join("full");
    let o = mindartc(&[
        "experiment",
        &plan_s,
        "--quiet",
        "--out",
        &full.to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("Table 1"), "{}", stdout(&o));
    let mut shard_dirs = Vec::new();
    for k in 1..=2 {
        let d = dir.path().join(format!("s{k}"));
        let o = mindartc(&[
            "experiment",
            &plan_s,
            "--quiet",
            "--shard",
            &format!("{k}/2"),
            "--jobs",
            "1",
            "--out",
            &d.to_string_lossy(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        shard_dirs.push(d.to_string_lossy().into_owned());
    }
    let merged = dir.path().join("merged");
    let mut args = vec!["merge".to_string()];
    args.extend(shard_dirs);
    args.push("--out".into());
    args.push(merged.to_string_lossy().into_owned());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = mindartc(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let a = std::fs::read(full.join("runs.csv")).unwrap_or_default();
    let b = std::fs::read(merged.join("runs.csv")).unwrap_or_default();
    assert!(!a.is_empty());
    assert_eq!(a, b, "merged shards equal the unsharded run");
}

/// EXP-15, EXP-16: `--synthesize` prints and writes the synthesized rows beside the
/// simulated ones with their difference, and every output has the contacts by place.
#[test]
fn exp15_experiment_synthesize_prints_and_writes_the_papers_rows() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let plan = temp_file(
        dir.path(),
        "plan.toml",
        "robots = [1]\nlayouts = [\"clumped\"]\nlocalization = [\"none\", \"18s\", \"instant\"]\nruns = 2\ncap_s = 400\n",
    );
    let out = dir.path().join("out");
    let o = mindartc(&[
        "experiment",
        &plan.to_string_lossy(),
        "--synthesize",
        "--quiet",
        "--out",
        &out.to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("synthesized from the 18s runs"), "{text}");
    assert!(text.contains("Synthesized minus simulated"), "{text}");
    assert!(text.contains("contacts per run, by place"), "{text}");
    for f in [
        "synthesized/table1.txt",
        "synthesized/table2.txt",
        "synthesis.csv",
        "collisions.txt",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let csv = std::fs::read_to_string(out.join("synthesis.csv")).unwrap_or_default();
    // Header, then one row per table for the one synthesized cell (instant, clumped, 1 robot).
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(std::fs::read_to_string(out.join("plan.toml"))
        .unwrap_or_default()
        .contains("synthesize = true"));
    // Without the 18 s row there is nothing to synthesize from: a usage error before any run.
    let bad = temp_file(
        dir.path(),
        "bad.toml",
        "localization = [\"none\", \"5s\"]\n",
    );
    let o = mindartc(&[
        "experiment",
        &bad.to_string_lossy(),
        "--synthesize",
        "--quiet",
        "--out",
        &dir.path().join("bad").to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("18s"), "{}", stderr(&o));
}

/// EXP-17: `--fit` on a tiny budget writes the report, its JSON and the fitted scenario, and
/// the same fit twice gives the same report (seeded, common random numbers); the named
/// `paper-fit` scenario runs and is recorded in the plan echo.
#[test]
fn exp17_fit_on_a_tiny_budget_is_deterministic() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let plan = temp_file(
        dir.path(),
        "plan.toml",
        "robots = [1]\nlayouts = [\"uniform\"]\ncap_s = 200\n",
    );
    let fit = temp_file(
        dir.path(),
        "fit.toml",
        "max_evals = 2\npredict_runs = 2\nreplicates = 1\nreplicate_runs = 2\n\
         [[param]]\nkey = \"ir.range\"\nmin = 0.5\nmax = 0.9\nunit = \"m\"\n",
    );
    let mut reports = Vec::new();
    for k in 0..2 {
        let out = dir.path().join(format!("fit{k}"));
        let o = mindartc(&[
            "experiment",
            &plan.to_string_lossy(),
            "--fit",
            &fit.to_string_lossy(),
            "--jobs",
            "2",
            "--quiet",
            "--out",
            &out.to_string_lossy(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        for f in ["fit.txt", "fit.json", "paper-fit.toml"] {
            assert!(out.join(f).exists(), "{f}");
        }
        let scenario = std::fs::read_to_string(out.join("paper-fit.toml")).unwrap_or_default();
        assert!(scenario.contains("[ir]"), "{scenario}");
        reports.push(std::fs::read_to_string(out.join("fit.txt")).unwrap_or_default());
    }
    assert!(reports[0].contains("F1"), "{}", reports[0]);
    assert_eq!(reports[0], reports[1]);
    let bad = temp_file(
        dir.path(),
        "bad.toml",
        "runs = 3\n[[param]]\nkey = \"ir.range\"\nmin = 0.5\nmax = 0.9\n",
    );
    let o = mindartc(&[
        "experiment",
        "--fit",
        &bad.to_string_lossy(),
        "--quiet",
        "--out",
        &dir.path().join("bad").to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("bad.toml:1:8"), "{}", stderr(&o));
    let out = dir.path().join("named");
    let o = mindartc(&[
        "experiment",
        &plan.to_string_lossy(),
        "--scenario",
        "paper-fit",
        "--runs",
        "1",
        "--quiet",
        "--out",
        &out.to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let echo = std::fs::read_to_string(out.join("plan.toml")).unwrap_or_default();
    assert!(echo.contains("scenario = \"paper-fit\""), "{echo}");
}
