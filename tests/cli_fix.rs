//! Diagnostics an editor can apply (rules CLI-4, CLI-5, CLI-6): `--format json`'s end positions and `suggestions`,
//! `check --fix` (atomic, idempotent, clean of the fixed codes), and `check -` / `fmt -`
//! reading standard input.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};

fn mindartc(args: &[&str], stdin: Option<&str>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mindartc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run mindartc: {e}"));
    if let (Some(text), Some(mut pipe)) = (stdin, child.stdin.take()) {
        // A command that refuses its flags exits before reading its input: that is a
        // closed pipe, not a failure of the test.
        if let Err(e) = pipe.write_all(text.as_bytes()) {
            assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe, "write stdin: {e}");
        }
    }
    child
        .wait_with_output()
        .unwrap_or_else(|e| panic!("wait for mindartc: {e}"))
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn codes(json: &str) -> Vec<String> {
    json.lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter_map(|v| v["code"].as_str().map(str::to_owned))
        .collect()
}

const EQ_INSTEAD_OF_EQEQ: &str = "import \"mindart\"\n\nprogram P on MinDART {\n    initial state S {\n        behavior A priority 1 when holding = true {\n            drive(0, 0)\n        }\n    }\n}\n";

const NO_INITIAL: &str = "import \"mindart\"\n\nprogram P on MinDART {\n    state S {\n        behavior A priority 1 always {\n            drive(0, 0)\n        }\n    }\n}\n";

const MAYBE: &str = "import \"mindart\"\n\nprogram P on MinDART {\n    initial state S {\n        behavior A priority 1 when ir_frnt {\n            drive(0, 0) for 2\n        }\n    }\n}\n";

#[test]
fn json_has_end_positions_and_suggestions() {
    for (name, src) in [
        ("eq.mbl", EQ_INSTEAD_OF_EQEQ),
        ("no_initial.mbl", NO_INITIAL),
        ("maybe.mbl", MAYBE),
    ] {
        let o = mindartc(
            &["check", "--format", "json", "--stdin-filename", name, "-"],
            Some(src),
        );
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        let all: Vec<serde_json::Value> = stdout(&o)
            .lines()
            .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON: {l}: {e}")))
            .collect();
        insta::assert_json_snapshot!(format!("json_{name}"), all);
    }
}

#[test]
fn json_of_every_hazard_example() {
    for code in ["e0301", "e0302", "e0303", "e0304", "e0305", "e0306"] {
        let path = format!("examples/hazards/{code}_fail.mbl");
        let o = mindartc(&["check", "--format", "json", &path], None);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        let all: Vec<serde_json::Value> = stdout(&o)
            .lines()
            .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON: {l}: {e}")))
            .collect();
        insta::assert_json_snapshot!(format!("json_{code}_fail"), all);
    }
}

/// `--fix` on a copy of `src`: the fixed text, after checking that a second run changes
/// nothing and that none of `fixed` is reported any more.
fn fix_copy(dir: &Path, name: &str, src: &str, fixed: &[&str]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, src).unwrap_or_else(|e| panic!("write {}: {e}", p.display()));
    let ps = p.display().to_string();
    let o = mindartc(&["check", "--fix", &ps], None);
    assert!(stderr(&o).contains("applied"), "{}", stderr(&o));
    let once = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("read: {e}"));
    let o = mindartc(&["check", "--fix", &ps], None);
    assert!(
        !stderr(&o).contains("applied"),
        "not idempotent: {}",
        stderr(&o)
    );
    let twice = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("read: {e}"));
    assert_eq!(once, twice);
    let o = mindartc(&["check", "--format", "json", &ps], None);
    let left = codes(&stdout(&o));
    for c in fixed {
        assert!(!left.iter().any(|l| l == c), "{c} still reported: {left:?}");
    }
    once
}

#[test]
fn fix_applies_machine_applicable_suggestions_only() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("tempdir: {e}"));
    let eq = fix_copy(dir.path(), "eq.mbl", EQ_INSTEAD_OF_EQEQ, &["E0101"]);
    assert!(eq.contains("when holding == true {"), "{eq}");
    let init = fix_copy(dir.path(), "init.mbl", NO_INITIAL, &["E0216"]);
    assert!(init.contains("    initial state S {"), "{init}");
    // A guessed name or unit is never applied.
    let p = dir.path().join("maybe.mbl");
    std::fs::write(&p, MAYBE).unwrap_or_else(|e| panic!("write: {e}"));
    let o = mindartc(&["check", "--fix", &p.display().to_string()], None);
    assert_eq!(o.status.code(), Some(1));
    let after = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("read: {e}"));
    assert_eq!(after, MAYBE);
}

#[test]
fn fix_repairs_e0301_and_e0303_examples() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("tempdir: {e}"));
    for (code, upper) in [("e0301", "E0301"), ("e0303", "E0303")] {
        let src = std::fs::read_to_string(format!(
            "{}/examples/hazards/{code}_fail.mbl",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap_or_else(|e| panic!("read: {e}"));
        let fixed = fix_copy(dir.path(), &format!("{code}.mbl"), &src, &[upper]);
        insta::assert_snapshot!(format!("fixed_{code}"), fixed);
    }
}

#[test]
fn fix_of_stdin_prints_the_fixed_text() {
    let o = mindartc(&["check", "--fix", "-"], Some(EQ_INSTEAD_OF_EQEQ));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        stdout(&o),
        EQ_INSTEAD_OF_EQEQ.replace(" = true", " == true")
    );
    let o = mindartc(
        &["check", "--fix", "--format", "json", "-"],
        Some(NO_INITIAL),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot be combined"), "{}", stderr(&o));
}

#[test]
fn check_and_fmt_read_stdin_with_a_name() {
    let o = mindartc(
        &["check", "--stdin-filename", "buffer.mbl", "-"],
        Some(NO_INITIAL),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("[buffer.mbl:3:9]"), "{}", stderr(&o));
    assert!(stderr(&o).contains("buffer.mbl: 1 error"), "{}", stderr(&o));

    let messy = NO_INITIAL.replace("    state S {", "  state   S {");
    let o = mindartc(&["fmt", "-"], Some(&messy));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(stdout(&o), NO_INITIAL);
    let o = mindartc(&["fmt", "--check", "-"], Some(&messy));
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stdout(&o).trim(), "<stdin>");
    let o = mindartc(
        &["fmt", "--stdin-filename", "b.mbl", "-"],
        Some("program {"),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("b.mbl"), "{}", stderr(&o));
}
