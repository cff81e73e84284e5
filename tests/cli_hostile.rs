//! Issue 18, the CLI's side: hostile input never panics, aborts, floods, hangs or leaves an
//! error without a location; exit codes stay 0/1/2 (docs/spec.md, "Diagnostics contract").
//! Each test is the fuzz campaign's minimized reproducer.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn mindartc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mindartc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap_or_else(|e| panic!("cannot run mindartc: {e}"))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn temp_file(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap_or_else(|e| panic!("write {}: {e}", p.display()));
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap_or_default()
}

#[test]
fn error_past_column_65535_is_located_not_a_panic() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let wide = format!("{}@\n", " ".repeat(65_536));
    let f = temp_file(dir.path(), "wide.mbl", wide.as_bytes());
    let o = mindartc(&["check", s(&f)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("wide.mbl:1:65537"), "{}", stderr(&o));
    assert!(stderr(&o).len() < 4_000);
}

#[test]
fn unclosed_brackets_do_not_flood() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    for (name, text) in [
        ("one_line.mbl", "[".repeat(10_000)),
        ("lines.mbl", "[\n".repeat(10_000)),
        ("deep.mbl", "[".repeat(100_000)),
    ] {
        let f = temp_file(dir.path(), name, text.as_bytes());
        let o = mindartc(&["check", s(&f)]);
        assert_eq!(o.status.code(), Some(1));
        assert!(
            stderr(&o).len() < 10_000,
            "{name}: {} bytes",
            stderr(&o).len()
        );
    }
}

#[test]
fn diagnostics_are_capped_with_a_count_of_the_rest() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let f = temp_file(dir.path(), "at.mbl", "@\n".repeat(200_000).as_bytes());
    let o = mindartc(&["check", s(&f)]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("and 199,901 more (199,901 errors, 0 warnings) not shown"),
        "{err}"
    );
    assert!(err.contains("200001 errors"), "{err}");
    let o = mindartc(&["check", "--format", "json", s(&f)]);
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 100);
}

#[test]
fn closed_pipe_ends_quietly() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let f = temp_file(dir.path(), "at.mbl", "@\n".repeat(1_000).as_bytes());
    for args in [
        vec!["check", s(&f)],
        vec!["check", "--format", "json", s(&f)],
        vec!["explain", "E0101"],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_mindartc"))
            .args(&args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("{e}"));
        drop(child.stdout.take());
        drop(child.stderr.take());
        let status = child.wait().unwrap_or_else(|e| panic!("{e}"));
        // 101 would be a panic, a signal no code at all.
        assert_eq!(status.code(), Some(0), "{args:?}: {status:?}");
    }
}

#[cfg(unix)]
#[test]
fn check_and_fmt_refuse_a_fifo() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let fifo = dir.path().join("pipe.mbl");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        return; // no mkfifo here: nothing to test
    }
    for cmd in ["check", "fmt"] {
        let o = mindartc(&[cmd, s(&fifo)]);
        assert_eq!(o.status.code(), Some(2), "{cmd}");
        assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
    }
}

#[test]
fn invalid_utf8_names_the_byte() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let f = temp_file(dir.path(), "bad.mbl", b"program\n P \xff\n");
    let o = mindartc(&["check", s(&f)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("invalid UTF-8 at byte 11 (line 2, column 4)"),
        "{}",
        stderr(&o)
    );
    let sc = temp_file(dir.path(), "bad.toml", b"[arena]\n\xfe = 1\n");
    let o = mindartc(&["run", "examples/forager.mbl", "--scenario", s(&sc)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("invalid UTF-8 at byte 8 (line 2, column 1)"),
        "{}",
        stderr(&o)
    );
    let o = mindartc(&["experiment", "--quiet", s(&sc)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("invalid UTF-8 at byte 8"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn robots_is_bounded_before_allocating() {
    for n in ["0", "18446744073709551615", "100000000", "-1"] {
        let o = mindartc(&["run", "examples/forager.mbl", &format!("--robots={n}")]);
        assert_eq!(o.status.code(), Some(2), "{n}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("a team has 1 to 1000000 robots"),
            "{}",
            stderr(&o)
        );
    }
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let plan = temp_file(dir.path(), "p.toml", b"robots = [100000000]\n");
    let o = mindartc(&["experiment", "--quiet", s(&plan)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("p.toml:1:10"), "{}", stderr(&o));
}

#[test]
fn experiment_refuses_zero_runs_and_bad_caps() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let out = dir.path().join("out");
    let o = mindartc(&["experiment", "--quiet", "--runs", "0", "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!out.exists());
    for cap in ["nan", "-5", "0", "inf"] {
        let o = mindartc(&[
            "experiment",
            "--quiet",
            &format!("--cap={cap}"),
            "--out",
            s(&out),
        ]);
        assert_eq!(o.status.code(), Some(2), "{cap}: {}", stderr(&o));
        assert!(stderr(&o).contains("--cap"), "{}", stderr(&o));
    }
    let plan = temp_file(dir.path(), "p.toml", b"seed = 1.5\n");
    let o = mindartc(&["experiment", "--quiet", s(&plan)]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("p.toml:1:8") && err.contains("whole number"),
        "{err}"
    );
}

#[test]
fn run_refuses_an_unwritable_trace_before_simulating() {
    let t = std::time::Instant::now();
    let o = mindartc(&[
        "run",
        "examples/forager.mbl",
        "--trace",
        "no/such/dir/t.jsonl",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("cannot write no/such/dir/t.jsonl"),
        "{}",
        stderr(&o)
    );
    assert!(t.elapsed().as_secs() < 20);
}

#[test]
fn a_death_outside_the_team_is_located() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let sc = temp_file(
        dir.path(),
        "d.toml",
        b"[faults]\ndeaths = [ { robot = 99, at = \"5s\" } ]\n",
    );
    let o = mindartc(&["run", "examples/forager.mbl", "--scenario", s(&sc)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("d.toml:2:22: faults.deaths[0].robot"),
        "{}",
        stderr(&o)
    );
}

const UNFORMATTED: &str = "import \"mindart\"\nprogram P on MinDART {\n initial state S {\n  behavior B priority 1 always {\n   wait 1s\n  }\n }\n}\n";

#[cfg(unix)]
#[test]
fn fmt_edits_through_symlinks_keeps_mode_and_refuses_to_split_links() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    // A symlink stays a symlink; its target is formatted, with its mode.
    let real = temp_file(dir.path(), "real.mbl", UNFORMATTED.as_bytes());
    let _ = std::fs::set_permissions(&real, std::fs::Permissions::from_mode(0o640));
    let link = dir.path().join("link.mbl");
    std::os::unix::fs::symlink(&real, &link).unwrap_or_else(|e| panic!("{e}"));
    let o = mindartc(&["fmt", s(&link)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let lm = std::fs::symlink_metadata(&link).unwrap_or_else(|e| panic!("{e}"));
    assert!(lm.file_type().is_symlink());
    let text = std::fs::read_to_string(&real).unwrap_or_default();
    assert!(text.contains("\n    initial state S"), "{text}");
    let mode = std::fs::metadata(&real).map(|m| m.permissions().mode() & 0o777);
    assert_eq!(mode.ok(), Some(0o640));
    // Hard links are not split, a read-only file is not forced: refused, left as it was.
    let a = temp_file(dir.path(), "a.mbl", UNFORMATTED.as_bytes());
    let b = dir.path().join("b.mbl");
    std::fs::hard_link(&a, &b).unwrap_or_else(|e| panic!("{e}"));
    let o = mindartc(&["fmt", s(&a)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("hard links"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&b).unwrap_or_default(), UNFORMATTED);
    let ro = temp_file(dir.path(), "ro.mbl", UNFORMATTED.as_bytes());
    let _ = std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444));
    let o = mindartc(&["fmt", s(&ro)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("read-only"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(&ro).unwrap_or_default(),
        UNFORMATTED
    );
}

/// Issue 18, class 4: `fmt` run by another user (root here) gave the file to that user. The
/// file keeps its owner, group and mode. Needs root to give a file away; skipped (loudly)
/// otherwise.
#[cfg(unix)]
#[test]
fn fmt_keeps_another_users_owner_group_and_mode() {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let f = temp_file(dir.path(), "theirs.mbl", UNFORMATTED.as_bytes());
    let me = std::fs::metadata(&f).map(|m| m.uid()).unwrap_or(u32::MAX);
    if me != 0 {
        eprintln!("SKIPPED fmt_keeps_another_users_owner_group_and_mode: not root (uid {me}), cannot chown");
        return;
    }
    std::os::unix::fs::chown(&f, Some(65534), Some(65534)).unwrap_or_else(|e| panic!("{e}"));
    let _ = std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o604));
    let o = mindartc(&["fmt", s(&f)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&f).unwrap_or_default();
    assert!(text.contains("\n    initial state S"), "{text}");
    let m = std::fs::metadata(&f).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        (m.uid(), m.gid(), m.permissions().mode() & 0o7777),
        (65534, 65534, 0o604)
    );
}

/// EXP-12: an output directory holds only what mindartc wrote (its marker lists it); a user's
/// file is never overwritten without `--force`, and a merge into a shard directory leaves no
/// stale `shard.txt`.
#[test]
fn experiment_and_merge_do_not_clobber_user_files() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let plan = temp_file(
        dir.path(),
        "plan.toml",
        b"robots = [1]\nlayouts = [\"uniform\"]\nlocalization = [\"none\"]\nruns = 2\ncap_s = 60\n",
    );
    // A directory with the user's own runs.csv is refused, before any run, and kept.
    let user = dir.path().join("user");
    std::fs::create_dir(&user).unwrap_or_else(|e| panic!("{e}"));
    let mine = temp_file(&user, "runs.csv", b"my data\n");
    let o = mindartc(&["experiment", s(&plan), "--quiet", "--out", s(&user)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&mine).unwrap_or_default(), b"my data\n");
    // Shards, then a merge into the first shard's directory.
    let mut shards = Vec::new();
    for k in 1..=2 {
        let d = dir.path().join(format!("s{k}"));
        let o = mindartc(&[
            "experiment",
            s(&plan),
            "--quiet",
            "--jobs",
            "1",
            "--shard",
            &format!("{k}/2"),
            "--out",
            s(&d),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        shards.push(d);
    }
    let o = mindartc(&[
        "merge",
        s(&shards[0]),
        s(&shards[1]),
        "--out",
        s(&shards[0]),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!shards[0].join("shard.txt").exists(), "stale shard.txt");
    assert!(shards[0].join("table1.txt").exists());
    // Again into the same directory: it is mindartc's, so it is replaced in place.
    let o = mindartc(&[
        "merge",
        s(&shards[0]),
        s(&shards[1]),
        "--out",
        s(&shards[0]),
    ]);
    assert_ne!(o.status.code(), Some(101), "{}", stderr(&o));
    // A user file dropped into an output directory under a name mindartc writes is kept.
    let full = dir.path().join("full");
    let o = mindartc(&["experiment", s(&plan), "--quiet", "--out", s(&full)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::remove_file(full.join("table2.txt")).unwrap_or_else(|e| panic!("{e}"));
    let marker = std::fs::read_to_string(full.join(".mindartc-output")).unwrap_or_default();
    assert!(marker.contains("runs.csv"), "{marker}");
    let text = marker.replace("table2.txt\n", "");
    std::fs::write(full.join(".mindartc-output"), text).unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(full.join("table2.txt"), "mine").unwrap_or_else(|e| panic!("{e}"));
    let o = mindartc(&["experiment", s(&plan), "--quiet", "--out", s(&full)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(full.join("table2.txt")).unwrap_or_default(),
        "mine"
    );
    let o = mindartc(&[
        "experiment",
        s(&plan),
        "--quiet",
        "--force",
        "--out",
        s(&full),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// `build -o DIR` into a crate it wrote earlier replaces its own files and keeps the user's.
#[test]
fn build_keeps_files_it_did_not_write() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let out = dir.path().join("fw");
    let o = mindartc(&["build", "examples/forager.mbl", "-o", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::write(out.join("src/extra.rs"), "// mine").unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(out.join("NOTES.md"), "mine").unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(out.join("src/program.rs"), "stale").unwrap_or_else(|e| panic!("{e}"));
    let o = mindartc(&["build", "examples/forager.mbl", "-o", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(out.join("src/extra.rs")).unwrap_or_default(),
        "// mine"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("NOTES.md")).unwrap_or_default(),
        "mine"
    );
    assert_ne!(
        std::fs::read_to_string(out.join("src/program.rs")).unwrap_or_default(),
        "stale"
    );
}
