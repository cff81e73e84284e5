//! Issue 18, held out: one fresh reproducer per class of hostile input (panics and aborts,
//! floods, bad values, clobbered files, unlocated errors, `fmt` idempotence), generated here
//! with sizes, shapes and keys other than the minimized ones in `cli_hostile.rs`,
//! `syntax_robust.rs`, `check_hostile.rs` and `scenario_hostile.rs`. Each runs the real binary
//! and asserts the contract of docs/spec.md CLI-1..3: exit 0, 1 or 2 (never a panic or a
//! signal), a located message, bounded output, no hang, and every user file as it was.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Far more than any honest report of these inputs (100 diagnostics, each a few lines).
const MAX_OUTPUT: usize = 256 * 1024;
/// A hang guard, not a speed claim: a debug build on a loaded machine.
const MAX_TIME: Duration = Duration::from_secs(60);

/// A small deterministic generator, so the inputs vary by seed and not by file.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0 >> 33
    }
    /// In `lo..=hi`.
    fn range(&mut self, lo: u64, hi: u64) -> u64 {
        lo + self.next() % (hi - lo + 1)
    }
    fn ident(&mut self) -> String {
        let letters = b"abcdefghijklmnopqrstuvwxyz";
        let n = self.range(3, 9) as usize;
        (0..n)
            .map(|_| letters[self.next() as usize % letters.len()] as char)
            .collect::<String>()
            + "_q"
    }
}

struct Run {
    code: i32,
    stdout: String,
    stderr: String,
}

/// Run mindartc in `dir` and check what every command owes hostile input: it ends in time,
/// with 0, 1 or 2, and with bounded output.
fn run_in(dir: &Path, args: &[&str]) -> Run {
    let t = Instant::now();
    let out: Output = Command::new(env!("CARGO_BIN_EXE_mindartc"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .unwrap_or_else(|e| panic!("cannot run mindartc: {e}"));
    let took = t.elapsed();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let code = out
        .status
        .code()
        .unwrap_or_else(|| panic!("{args:?}: killed by a signal ({:?})\n{stderr}", out.status));
    assert!(
        matches!(code, 0..=2),
        "{args:?}: exit {code}\n{}",
        tail(&stderr)
    );
    assert!(
        stdout.len() + stderr.len() <= MAX_OUTPUT,
        "{args:?}: {} bytes of output",
        stdout.len() + stderr.len()
    );
    assert!(took < MAX_TIME, "{args:?}: took {took:?}");
    Run {
        code,
        stdout,
        stderr,
    }
}

fn tail(s: &str) -> &str {
    let start = s.len().saturating_sub(2_000);
    let mut i = start;
    while !s.is_char_boundary(i) {
        i += 1;
    }
    &s[i..]
}

/// `NAME:LINE:COL` for some line and column.
fn located(text: &str, name: &str) -> bool {
    text.match_indices(name).any(|(i, _)| {
        let rest = &text[i + name.len()..];
        let mut parts = rest.splitn(3, ':');
        let _ = parts.next();
        let line = parts.next().unwrap_or("");
        let col: String = parts
            .next()
            .unwrap_or("")
            .chars()
            .take_while(char::is_ascii_digit)
            .collect();
        !line.is_empty() && line.chars().all(|c| c.is_ascii_digit()) && !col.is_empty()
    })
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    if let Some(parent) = p.parent() {
        std::fs::create_dir_all(parent).unwrap_or_else(|e| panic!("{e}"));
    }
    std::fs::write(&p, bytes).unwrap_or_else(|e| panic!("write {}: {e}", p.display()));
    p
}

/// Every file under `dir` with its bytes, to compare before and after a command.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in rd.flatten() {
            let p = e.path();
            match std::fs::symlink_metadata(&p) {
                Ok(m) if m.is_dir() => todo.push(p),
                Ok(m) if m.is_file() => {
                    out.insert(p.clone(), std::fs::read(&p).unwrap_or_default());
                }
                _ => {}
            }
        }
    }
    out
}

fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"))
}

const PROGRAM_HEAD: &str = "import \"mindart\"\n\nprogram Fresh on MinDART {\n";

/// A program on the stdlib platform whose one behavior has `body` (indented by the caller).
fn behavior_program(header: &str, body: &str) -> String {
    format!(
        "{PROGRAM_HEAD}    initial state Roam {{\n        behavior Go priority 1 {header} {{\n{body}        }}\n    }}\n}}\n"
    )
}

// ---------------------------------------------------------------------------------------
// Panics and aborts.

#[test]
fn panics_and_aborts_become_located_errors() {
    let dir = tempdir();
    let d = dir.path();
    let mut rng = Lcg(0x5eed_0001);
    // An error far past column 65,535, after a valid prefix, with a tab-indented stray char.
    let col = rng.range(70_000, 90_000) as usize;
    let wide = format!("import \"mindart\"\n{}$ extra\n", "\t".repeat(col));
    write(d, "wide.mbl", wide.as_bytes());
    // Brackets of another kind, many, unclosed, across lines.
    let n = rng.range(120_000, 150_000) as usize;
    write(d, "parens.mbl", "(\n".repeat(n).as_bytes());
    // An `else if` chain longer than any earlier reproducer, inside a real behavior.
    let links = rng.range(9_000, 12_000) as usize;
    let mut body = String::from("            if ir_front {\n                grab()\n");
    for i in 0..links {
        body.push_str(&format!("            }} else if count == {i} {{\n"));
    }
    body.push_str("            }\n");
    let chain = format!(
        "{PROGRAM_HEAD}    var count: int = 0\n    initial state Roam {{\n        behavior Go priority 1 always {{\n{body}        }}\n    }}\n}}\n"
    );
    write(d, "chain.mbl", chain.as_bytes());
    // `if let` nested deep, and a type nested through stacks and options.
    let depth = rng.range(8_000, 9_000) as usize;
    let mut nest = String::new();
    for i in 0..depth {
        nest.push_str(&format!("if let a{i} = localize() {{\n"));
    }
    nest.push_str(&"}\n".repeat(depth));
    write(d, "iflet.mbl", behavior_program("always", &nest).as_bytes());
    let ty = format!(
        "{}int{}",
        "option<stack<".repeat(6_000),
        ", 4>>".repeat(6_000)
    );
    write(
        d,
        "type.mbl",
        format!("{PROGRAM_HEAD}    var v: {ty}\n    initial state S {{\n        behavior B priority 1 always {{\n            wait 1s\n        }}\n    }}\n}}\n").as_bytes(),
    );
    let before = snapshot(d);
    for name in [
        "wide.mbl",
        "parens.mbl",
        "chain.mbl",
        "iflet.mbl",
        "type.mbl",
    ] {
        for json in [false, true] {
            let mut args = vec!["check", name];
            if json {
                args.extend(["--format", "json"]);
            }
            let r = run_in(d, &args);
            assert_eq!(r.code, 1, "{name}: {}", tail(&r.stderr));
            if json {
                assert!(
                    r.stdout.contains("\"start\""),
                    "{name}: {}",
                    tail(&r.stdout)
                );
            } else {
                assert!(located(&r.stderr, name), "{name}: {}", tail(&r.stderr));
            }
        }
        let r = run_in(d, &["fmt", "--check", name]);
        assert_eq!(r.code, 1, "{name}: {}", tail(&r.stderr));
    }
    assert_eq!(snapshot(d), before, "a user file changed");
}

#[test]
fn huge_figures_and_teams_are_refused_before_allocating() {
    let dir = tempdir();
    let d = dir.path();
    let prog = behavior_program("always", "            wait 1s\n");
    write(d, "p.mbl", prog.as_bytes());
    for (key, value) in [
        ("arena", "width = \"3e250m\""),
        ("arena", "height = \"123456789012345678901234567890m\""),
        ("robots", "radius = \"42m\""),
        ("robots", "speed = \"7e200m/s\""),
        ("robots", "turn_rate = \"1e40deg/s\""),
        ("camera", "fov = \"1000deg\""),
        ("targets", "count = 77777777"),
        ("robots", "count = 9999999999"),
    ] {
        let text = format!("# fresh\n[{key}]\n{value}\n");
        write(d, "s.toml", text.as_bytes());
        let r = run_in(
            d,
            &["run", "p.mbl", "--scenario", "s.toml", "--until", "1s"],
        );
        assert_eq!(r.code, 2, "{value}: {}", tail(&r.stderr));
        assert!(located(&r.stderr, "s.toml"), "{value}: {}", r.stderr);
    }
    for n in ["4294967296", "1000001", "0", "+7x"] {
        let r = run_in(d, &["run", "p.mbl", "--robots", n, "--until", "1s"]);
        assert_eq!(r.code, 2, "--robots {n}: {}", tail(&r.stderr));
        assert!(r.stderr.contains("--robots"), "{}", r.stderr);
    }
    write(
        d,
        "plan.toml",
        b"# fresh\nruns = 1\nrobots = [2, 3000000]\n",
    );
    let r = run_in(d, &["experiment", "--quiet", "plan.toml", "--out", "o"]);
    assert_eq!(r.code, 2, "{}", tail(&r.stderr));
    assert!(located(&r.stderr, "plan.toml"), "{}", r.stderr);
    assert!(!d.join("o").exists());
}

#[test]
fn a_closed_pipe_ends_any_command_quietly() {
    let dir = tempdir();
    let d = dir.path();
    write(d, "many.mbl", "$ #\n".repeat(3_000).as_bytes());
    write(
        d,
        "ok.mbl",
        behavior_program("always", "            wait 1s\n").as_bytes(),
    );
    for args in [
        vec!["check", "many.mbl"],
        vec!["fmt", "--check", "many.mbl"],
        vec!["run", "ok.mbl", "--until", "20s", "--json"],
        vec!["explain", "E0204"],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_mindartc"))
            .args(&args)
            .current_dir(d)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("{e}"));
        drop(child.stdout.take());
        drop(child.stderr.take());
        let status = child.wait().unwrap_or_else(|e| panic!("{e}"));
        assert!(matches!(status.code(), Some(0..=2)), "{args:?}: {status:?}");
    }
}

// ---------------------------------------------------------------------------------------
// Floods and blow-ups.

#[test]
fn floods_are_capped_and_blowups_bounded() {
    let dir = tempdir();
    let d = dir.path();
    let mut rng = Lcg(0x5eed_0002);
    // Many stray characters of several kinds, on lines of varying width.
    let mut text = String::new();
    while text.len() < 3_000_000 {
        let w = rng.range(1, 40) as usize;
        let c = ["$", "`", "?", "~"][rng.range(0, 3) as usize];
        text.push_str(&c.repeat(w));
        text.push('\n');
    }
    write(d, "stray.mbl", text.as_bytes());
    // Braces, unclosed, on one line.
    write(d, "braces.mbl", "{".repeat(30_000).as_bytes());
    // Thousands of warnings (statements without effect), rendered for a human.
    let warns = rng.range(12_000, 15_000) as usize;
    let body = "            1 + 2\n".repeat(warns);
    write(d, "warn.mbl", behavior_program("always", &body).as_bytes());
    // Tens of thousands of locals in one behavior, with fresh names, then uses of names
    // that are almost theirs (every one an E0204 with a did-you-mean search).
    let n = rng.range(30_000, 40_000) as usize;
    let mut names = Vec::with_capacity(n);
    let mut body = String::new();
    for i in 0..n {
        let name = format!("{}{i}", rng.ident());
        body.push_str(&format!("            let {name} = {i}\n"));
        names.push(name);
    }
    write(
        d,
        "locals.mbl",
        behavior_program("always", &body).as_bytes(),
    );
    for (i, name) in names.iter().enumerate().take(20_000) {
        body.push_str(&format!("            let u{i} = {name}x\n"));
    }
    write(d, "typos.mbl", behavior_program("always", &body).as_bytes());
    // Many behaviors in one state (hazard analysis).
    let nb = rng.range(600, 800) as usize;
    let mut states =
        format!("{PROGRAM_HEAD}    resource camera: ceiling\n    initial state Crowd {{\n");
    for b in 0..nb {
        states.push_str(&format!(
            "        behavior B{b} priority {} when ir_front {{\n            lock camera {{\n                wait 10ms\n            }}\n        }}\n",
            1 + b % 7
        ));
    }
    states.push_str("    }\n}\n");
    write(d, "crowd.mbl", states.as_bytes());
    let before = snapshot(d);
    for (name, code) in [
        ("stray.mbl", 1),
        ("braces.mbl", 1),
        ("warn.mbl", 0),
        ("locals.mbl", 0),
        ("typos.mbl", 1),
        ("crowd.mbl", 0),
    ] {
        let r = run_in(d, &["check", name]);
        assert!(
            r.code == code || (code == 0 && r.code == 1),
            "{name}: exit {}: {}",
            r.code,
            tail(&r.stderr)
        );
        if r.code == 1 {
            assert!(located(&r.stderr, name), "{name}: {}", tail(&r.stderr));
        }
        let r = run_in(d, &["check", "--format", "json", name]);
        assert!(r.stdout.lines().count() <= 100, "{name}");
    }
    let r = run_in(d, &["check", "stray.mbl"]);
    assert!(r.stderr.contains("more"), "{}", tail(&r.stderr));
    assert_eq!(snapshot(d), before, "a user file changed");
}

#[cfg(unix)]
#[test]
fn fifos_and_directories_are_refused_not_waited_on() {
    let dir = tempdir();
    let d = dir.path();
    let made = Command::new("mkfifo").arg(d.join("feed.mbl")).status();
    std::fs::create_dir(d.join("folder.mbl")).unwrap_or_else(|e| panic!("{e}"));
    let mut names = vec!["folder.mbl"];
    if made.is_ok_and(|s| s.success()) {
        names.push("feed.mbl");
    }
    for name in names {
        for args in [
            vec!["check", name],
            vec!["fmt", "--check", name],
            vec!["check", "--fix", name],
        ] {
            let r = run_in(d, &args);
            assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
            assert!(r.stderr.contains(name), "{args:?}: {}", r.stderr);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Bad values accepted silently.

#[test]
fn bad_values_are_located_errors() {
    let dir = tempdir();
    let d = dir.path();
    let cases: Vec<(String, &str)> = vec![
        (
            behavior_program("always deadline 3s % 0", "            wait 1s\n"),
            "deadline",
        ),
        (
            behavior_program("always deadline 2s - 5s", "            wait 1s\n"),
            "deadline",
        ),
        (
            behavior_program("always", "            wait 1s - 3s\n"),
            "wait",
        ),
        (
            behavior_program("always", "            repeat 2 - 9 {\n                wait 1s\n            }\n"),
            "repeat",
        ),
        (
            behavior_program("always", "            wait 36893488147419103232us\n"),
            "wait",
        ),
        (
            "platform Q {\n    sensor s: bool\n    op slow() takes 1s - 2s\n}\n\nprogram P on Q {\n    initial state S {\n        behavior B priority 1 always {\n            slow()\n        }\n    }\n}\n".to_string(),
            "takes",
        ),
    ];
    for (i, (text, _what)) in cases.iter().enumerate() {
        let name = format!("v{i}.mbl");
        write(d, &name, text.as_bytes());
        let r = run_in(d, &["check", &name]);
        assert_eq!(r.code, 1, "{name}:\n{text}\n{}", r.stderr);
        assert!(located(&r.stderr, &name), "{name}: {}", r.stderr);
    }
    write(
        d,
        "p.mbl",
        behavior_program("always", "            wait 1s\n").as_bytes(),
    );
    for (i, text) in [
        "[arena]\nobstacles = [ { center = [\"6m\", \"1m\"], size = [\"0.5m\", \"-0.2m\"] } ]\n",
        "[faults]\ndeaths = [ { robot = 0, at = \"3s\" }, { robot = 0, at = \"-1ms\" } ]\n",
        "[faults]\noccluders = [ { center = [\"2m\", \"1m\"], radius = \"0.2m\", from = \"30s\", until = \"1s\" } ]\n",
        "[ir]\nside_min = \"100deg\"\nside_max = \"99deg\"\n",
        "[targets]\ncount = 200\nseparation = \"3m\"\n",
        "[landmarks]\nposition = [\"0m\", \"0m\", \"1m\"]\n",
    ]
    .iter()
    .enumerate()
    {
        let name = format!("s{i}.toml");
        write(d, &name, text.as_bytes());
        let r = run_in(d, &["run", "p.mbl", "--scenario", &name, "--until", "1s"]);
        assert_eq!(r.code, 2, "{name}: {text}\n{}", r.stderr);
        assert!(located(&r.stderr, &name), "{name}: {}", r.stderr);
    }
    for args in [
        vec!["experiment", "--quiet", "--runs", "0", "--out", "o"],
        vec!["experiment", "--quiet", "--cap=-0.5", "--out", "o"],
        vec!["experiment", "--quiet", "--cap=1e999", "--out", "o"],
    ] {
        let r = run_in(d, &args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(!d.join("o").exists(), "{args:?}");
    }
    let r = run_in(
        d,
        &[
            "run",
            "p.mbl",
            "--until",
            "1s",
            "--set",
            "robots.radius=\"0.1m\"\n[arena]\nwidth=\"1m\"",
        ],
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
}

// ---------------------------------------------------------------------------------------
// Files clobbered.

#[test]
fn user_files_are_never_clobbered() {
    let dir = tempdir();
    let d = dir.path();
    write(
        d,
        "plan.toml",
        b"robots = [1]\nlayouts = [\"clumped\"]\nlocalization = [\"none\"]\nruns = 1\ncap_s = 30\n",
    );
    // An output directory holding the user's summary and a subdirectory of their own.
    write(d, "mine/summary.md", b"# my notes\n");
    write(d, "mine/raw/runs.csv", b"keep\n");
    let before = snapshot(&d.join("mine"));
    let r = run_in(d, &["experiment", "plan.toml", "--quiet", "--out", "mine"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert_eq!(snapshot(&d.join("mine")), before);
    let r = run_in(d, &["merge", "plan.toml", "--out", "mine"]);
    assert!(r.code == 2, "{}", r.stderr);
    assert_eq!(snapshot(&d.join("mine")), before);
    // `build -o` over an earlier crate keeps the user's own files, in new places.
    write(
        d,
        "b.mbl",
        behavior_program("always", "            wait 1s\n").as_bytes(),
    );
    let r = run_in(d, &["build", "b.mbl", "-o", "fw"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    write(d, "fw/src/bin/tool.rs", b"fn main() {}\n");
    write(d, "fw/docs/wiring.txt", b"pin 3\n");
    let r = run_in(d, &["build", "b.mbl", "-o", "fw"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(
        std::fs::read(d.join("fw/src/bin/tool.rs")).unwrap_or_default(),
        b"fn main() {}\n"
    );
    assert_eq!(
        std::fs::read(d.join("fw/docs/wiring.txt")).unwrap_or_default(),
        b"pin 3\n"
    );
    // `build -o` into a directory that is the user's (no marker) is refused or kept intact.
    write(d, "theirs/README", b"theirs\n");
    let before = snapshot(&d.join("theirs"));
    let r = run_in(d, &["build", "b.mbl", "-o", "theirs"]);
    let after = snapshot(&d.join("theirs"));
    for (p, bytes) in &before {
        assert_eq!(
            after.get(p),
            Some(bytes),
            "{} changed ({})",
            p.display(),
            r.stderr
        );
    }
}

#[cfg(unix)]
#[test]
fn fmt_keeps_links_and_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempdir();
    let d = dir.path();
    let messy = "import \"mindart\"\nprogram P on MinDART {\ninitial state S {\nbehavior B priority 1 always {\nwait 2s\n}\n}\n}\n";
    // A chain of two symlinks, through a subdirectory.
    write(d, "real/prog.mbl", messy.as_bytes());
    std::os::unix::fs::symlink("real/prog.mbl", d.join("hop.mbl"))
        .unwrap_or_else(|e| panic!("{e}"));
    std::os::unix::fs::symlink("hop.mbl", d.join("entry.mbl")).unwrap_or_else(|e| panic!("{e}"));
    let r = run_in(d, &["fmt", "entry.mbl"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        std::fs::symlink_metadata(d.join("entry.mbl")).is_ok_and(|m| m.file_type().is_symlink())
    );
    assert!(std::fs::symlink_metadata(d.join("hop.mbl")).is_ok_and(|m| m.file_type().is_symlink()));
    let text = std::fs::read_to_string(d.join("real/prog.mbl")).unwrap_or_default();
    assert!(text.contains("\n        behavior B"), "{text}");
    // A file with three names is refused, all three left alone.
    write(d, "h1.mbl", messy.as_bytes());
    std::fs::hard_link(d.join("h1.mbl"), d.join("h2.mbl")).unwrap_or_else(|e| panic!("{e}"));
    std::fs::hard_link(d.join("h1.mbl"), d.join("h3.mbl")).unwrap_or_else(|e| panic!("{e}"));
    let r = run_in(d, &["fmt", "h3.mbl"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("h3.mbl"), "{}", r.stderr);
    assert_eq!(
        std::fs::read_to_string(d.join("h1.mbl")).unwrap_or_default(),
        messy
    );
    // A file the owner may not write (mode 0400) is refused and kept.
    let ro = write(d, "ro.mbl", messy.as_bytes());
    let _ = std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o400));
    let r = run_in(d, &["fmt", "ro.mbl"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert_eq!(std::fs::read_to_string(&ro).unwrap_or_default(), messy);
    let mode = std::fs::metadata(&ro).map(|m| m.permissions().mode() & 0o777);
    assert_eq!(mode.ok(), Some(0o400));
    // `check --fix` follows the same rules.
    let r = run_in(d, &["check", "--fix", "h2.mbl"]);
    assert!(r.code != 0 || std::fs::read_to_string(d.join("h1.mbl")).unwrap_or_default() == messy);
}

// ---------------------------------------------------------------------------------------
// Errors without a location.

#[test]
fn every_error_names_where() {
    let dir = tempdir();
    let d = dir.path();
    // Invalid UTF-8 deep in an otherwise valid file, of each kind.
    let mut prog = behavior_program("always", "            wait 1s\n").into_bytes();
    let at = prog.len() - 10;
    prog.splice(at..at, [0xc3, 0x28]);
    write(d, "u.mbl", &prog);
    let r = run_in(d, &["check", "u.mbl"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains(&format!("at byte {at}")), "{}", r.stderr);
    let r = run_in(d, &["check", "--format", "json", "u.mbl"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains(&format!("at byte {at}")) || r.stdout.contains(&at.to_string()));
    write(
        d,
        "p.mbl",
        behavior_program("always", "            wait 1s\n").as_bytes(),
    );
    write(
        d,
        "u.toml",
        b"[robots]\ncount = 2\nstart = \"home\xe2\x82\"\n",
    );
    let r = run_in(
        d,
        &["run", "p.mbl", "--scenario", "u.toml", "--until", "1s"],
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("at byte 32 (line 3, column 14)"),
        "{}",
        r.stderr
    );
    write(d, "u_plan.toml", b"runs = 2\n# \xff\xfe\n");
    let r = run_in(d, &["experiment", "--quiet", "u_plan.toml", "--out", "o"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("at byte 11"), "{}", r.stderr);
    // Entries missing a key, each at its index.
    for (text, key) in [
        (
            "[faults]\ndeaths = [ { robot = 0, at = \"1s\" }, { at = \"2s\" } ]\n",
            "faults.deaths[1]",
        ),
        (
            "[faults]\noccluders = [ { radius = \"0.2m\" } ]\n",
            "faults.occluders[0]",
        ),
        (
            "[arena]\nobstacles = [ { size = [\"1m\", \"1m\"] } ]\n",
            "arena.obstacles[0]",
        ),
    ] {
        write(d, "k.toml", text.as_bytes());
        let r = run_in(
            d,
            &["run", "p.mbl", "--scenario", "k.toml", "--until", "1s"],
        );
        assert_eq!(r.code, 2, "{text}\n{}", r.stderr);
        assert!(located(&r.stderr, "k.toml"), "{}", r.stderr);
        assert!(r.stderr.contains(key), "{key}: {}", r.stderr);
    }
    // A seed that is not a whole number, in a plan.
    for seed in ["\"abc\"", "-3", "[1, 2]", "2.75"] {
        write(
            d,
            "seed.toml",
            format!("runs = 1\nseed = {seed}\n").as_bytes(),
        );
        let r = run_in(d, &["experiment", "--quiet", "seed.toml", "--out", "o"]);
        assert_eq!(r.code, 2, "{seed}: {}", r.stderr);
        assert!(r.stderr.contains("seed.toml:2:"), "{seed}: {}", r.stderr);
        assert!(!r.stderr.contains("untagged"), "{seed}: {}", r.stderr);
    }
    // A trace into a directory that does not exist, refused before the run.
    let r = run_in(
        d,
        &[
            "run",
            "p.mbl",
            "--until",
            "600s",
            "--trace",
            "gone/deeper/t.jsonl",
        ],
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("gone/deeper/t.jsonl"), "{}", r.stderr);
    assert!(!d.join("gone").exists());
}

#[test]
fn declared_here_labels_end_on_their_line() {
    let dir = tempdir();
    let d = dir.path();
    // Unused locals and vars (W0412/W0413) declared with trailing spaces and comments.
    let text = format!(
        "{PROGRAM_HEAD}    var spare: int = 3   \n    initial state S {{\n        behavior B priority 1 always {{\n            let idle = 5    // never read\n            wait 1s\n        }}\n    }}\n}}\n"
    );
    write(d, "w.mbl", text.as_bytes());
    let r = run_in(d, &["check", "--format", "json", "w.mbl"]);
    for line in r.stdout.lines() {
        let v: serde_json::Value =
            serde_json::from_str(line).unwrap_or_else(|e| panic!("{e}: {line}"));
        let labels = v["labels"].as_array().cloned().unwrap_or_default();
        for l in labels {
            assert_eq!(l["line"], l["end_line"], "{line}");
        }
    }
}

// ---------------------------------------------------------------------------------------
// `fmt` idempotence.

#[test]
fn fmt_is_idempotent_on_comment_and_literal_shapes() {
    let dir = tempdir();
    let d = dir.path();
    let shapes = [
        "import \"mindart\" /* one */ /* two */ // three\n",
        "import \"mindart\" // only\n/* own line */ // after\n",
        "import \"mindart\"\n/*\n spans\n lines */ // tail\n",
    ];
    let body = "            wait 3.50s // half\n            wait 007ms\n            wait 18446744073709551615us /* big */\n            drive(0.50, -0.0) for 1.0s\n";
    for (i, head) in shapes.iter().enumerate() {
        let text = format!(
            "{head}\nprogram P on MinDART {{ // trailing\n    initial state S {{\n        behavior B priority 1 always {{\n{body}        }}\n    }}\n}}\n"
        );
        let name = format!("f{i}.mbl");
        write(d, &name, text.as_bytes());
        let r = run_in(d, &["fmt", &name]);
        if r.code != 0 {
            // Refusing is allowed (a located reason); rewriting wrongly is not.
            assert_eq!(r.code, 1, "{name}: {}", r.stderr);
            assert!(located(&r.stderr, &name), "{name}: {}", r.stderr);
            continue;
        }
        let once = std::fs::read_to_string(d.join(&name)).unwrap_or_default();
        let r = run_in(d, &["fmt", "--check", &name]);
        assert_eq!(r.code, 0, "{name}: not idempotent:\n{once}\n{}", r.stderr);
        let r = run_in(d, &["fmt", &name]);
        assert_eq!(r.code, 0);
        assert_eq!(
            std::fs::read_to_string(d.join(&name)).unwrap_or_default(),
            once
        );
        for kept in [
            "3.50s",
            "007ms",
            "18446744073709551615us",
            "// half",
            "/* big */",
            "// trailing",
        ] {
            assert!(once.contains(kept), "{name}: lost {kept}:\n{once}");
        }
    }
}
