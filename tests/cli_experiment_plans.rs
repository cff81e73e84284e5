//! Experiment plans for any program (EXP-20..EXP-29), used as a new user would: a program and
//! a plan copied into a temporary directory outside the repository, run whole, sharded,
//! merged, resumed; merge refusing foreign or incomplete shards; the cluster scripts; the
//! paper's plan running the embedded forager from anywhere.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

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

fn ok(o: &Output) -> String {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn refused(o: &Output) -> String {
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// A temp dir with `proj/patrol.mbl` and `proj/plan.toml` (runs from the dir's root).
fn project(plan: &str) -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let proj = d.path().join("proj");
    std::fs::create_dir(&proj).unwrap_or_else(|e| panic!("{e}"));
    std::fs::copy(repo("examples/patrol.mbl"), proj.join("patrol.mbl"))
        .unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(proj.join("plan.toml"), plan).unwrap_or_else(|e| panic!("{e}"));
    d
}

const PLAN: &str = r#"
program = "patrol.mbl"
runs = 2
seed = 3
cap = "30s"
vars = ["legs"]
baseline = "leg_time=2s robots=1"

[factors]
leg_time = ["2s", "6s"]
robots = [1, 2]
"#;

#[test]
fn exp20_a_plan_with_factors_runs_any_program_from_outside_the_repo() {
    let d = project(PLAN);
    let out = ok(&mindartc_in(
        d.path(),
        &["experiment", "proj/plan.toml", "--quiet", "--out", "o"],
    ));
    assert!(out.contains("4 conditions, 2 runs each"), "{out}");
    let o = d.path().join("o");
    let csv = read(&o.join("runs.csv"));
    let header = csv.lines().next().unwrap_or("");
    assert!(header.starts_with("job,condition,run,seed,"), "{header}");
    for col in [
        "state_s.Patrol",
        "starts.Patrol.Leg",
        "blocked_ms.Rest.Pause",
        "var.legs",
        "distance_m",
    ] {
        assert!(header.split(',').any(|c| c == col), "{col}: {header}");
    }
    // Not a forager: no target columns.
    assert!(!header.contains("returned"), "{header}");
    assert_eq!(csv.lines().count(), 1 + 8);
    // The factors are honored: 6 s legs are longer, so fewer of them fit in 30 s.
    let tables: serde_json::Value =
        serde_json::from_str(&read(&o.join("tables.json"))).unwrap_or_else(|e| panic!("{e}"));
    let legs = tables["tables"]
        .as_array()
        .and_then(|t| t.iter().find(|x| x["metric"] == "var.legs").cloned())
        .unwrap_or_default();
    let mean = |c: &str| {
        legs["cells"]
            .as_array()
            .and_then(|cs| cs.iter().find(|x| x["condition"] == c))
            .and_then(|x| x["mean"].as_f64())
            .unwrap_or(f64::NAN)
    };
    assert!(
        mean("leg_time=2s robots=1") > mean("leg_time=6s robots=1"),
        "{legs}"
    );
    assert_eq!(tables["baseline"], "leg_time=2s robots=1");
    // The echo records the program and its content hash; no paper figures anywhere.
    let echo = read(&o.join("plan.toml"));
    assert!(
        echo.contains("program = \"patrol.mbl\"") && echo.contains("program_hash = \"fnv1a64:"),
        "{echo}"
    );
    let txt = read(&o.join("tables.txt"));
    assert!(!txt.contains('['), "no paper figures: {txt}");
    assert!(o.join("plots/var.legs.svg").exists());
    assert!(!o.join("runs.partial.csv").exists());
}

#[test]
fn exp20_named_conditions_and_set() {
    let plan = r#"
program = "patrol.mbl"
runs = 2
cap = "20s"
baseline = "slow"
set = { turn_by = "45deg" }

[[conditions]]
name = "slow"
set = { leg_time = "6s" }

[[conditions]]
name = "fast pair"
set = { leg_time = "2s", "robots.count" = 2, layout = "clumped" }
"#;
    let d = project(plan);
    let out = ok(&mindartc_in(
        d.path(),
        &["experiment", "proj/plan.toml", "--quiet", "--out", "o"],
    ));
    assert!(
        out.contains("fast pair") && out.contains("baseline"),
        "{out}"
    );
    let csv = read(&d.path().join("o/runs.csv"));
    assert_eq!(
        csv.lines().filter(|l| l.contains(",fast pair,")).count(),
        2,
        "{csv}"
    );
}

#[test]
fn exp20_plan_errors_are_located() {
    let d =
        project("program = \"patrol.mbl\"\nbaseline = \"nope\"\n[factors]\nleg_time = [\"2s\"]\n");
    let e = refused(&mindartc_in(
        d.path(),
        &["experiment", "proj/plan.toml", "--out", "o"],
    ));
    assert!(
        e.contains("plan.toml:2:") && e.contains("no condition is named `nope`"),
        "{e}"
    );
    let d = project("program = \"patrol.mbl\"\n[factors]\nleg_time = \"2s\"\n");
    let e = refused(&mindartc_in(
        d.path(),
        &["experiment", "proj/plan.toml", "--out", "o"],
    ));
    assert!(
        e.contains("plan.toml:3:1:") && e.contains("list of values"),
        "{e}"
    );
    // A factor that is not a param of the program: the compiler's E0601, and the condition.
    let d = project("program = \"patrol.mbl\"\n[factors]\nleg_tme = [\"2s\"]\n");
    let o = mindartc_in(d.path(), &["experiment", "proj/plan.toml", "--out", "o"]);
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("E0601") && e.contains("leg_tme=2s"), "{e}");
    // A var the program does not have.
    let d =
        project("program = \"patrol.mbl\"\nvars = [\"legz\"]\n[factors]\nleg_time = [\"2s\"]\n");
    let e = refused(&mindartc_in(
        d.path(),
        &["experiment", "proj/plan.toml", "--out", "o"],
    ));
    assert!(e.contains("no var `legz`") && e.contains("legs"), "{e}");
}

#[test]
fn exp27_shards_merge_to_the_unsharded_output_and_resume_skips_finished_runs() {
    let d = project(PLAN);
    let run = |args: &[&str]| ok(&mindartc_in(d.path(), args));
    run(&["experiment", "proj/plan.toml", "--quiet", "--out", "full"]);
    run(&[
        "experiment",
        "proj/plan.toml",
        "--quiet",
        "--shard",
        "1/2",
        "--out",
        "s1",
    ]);
    run(&[
        "experiment",
        "proj/plan.toml",
        "--quiet",
        "--shard",
        "2/2",
        "--out",
        "s2",
    ]);
    run(&["merge", "s1", "s2", "--out", "merged"]);
    let p = d.path();
    assert_eq!(
        read(&p.join("merged/runs.csv")),
        read(&p.join("full/runs.csv"))
    );
    assert_eq!(
        read(&p.join("merged/tables.txt")),
        read(&p.join("full/tables.txt"))
    );

    // Resume: a directory holding shard 1's runs finishes with only the other runs.
    let out = run(&[
        "experiment",
        "proj/plan.toml",
        "--quiet",
        "--resume",
        "--out",
        "s1",
    ]);
    assert!(out.contains("8 runs, 4 of them kept from before"), "{out}");
    assert_eq!(read(&p.join("s1/runs.csv")), read(&p.join("full/runs.csv")));
    assert!(!p.join("s1/shard.txt").exists());
    // A killed run leaves partial rows (a torn last line included); resume keeps the good ones.
    let csv = read(&p.join("full/runs.csv"));
    let mut partial: String = csv.lines().take(4).map(|l| format!("{l}\n")).collect();
    partial.push_str("3,leg_time=2s rob");
    std::fs::create_dir(p.join("killed")).unwrap_or_else(|e| panic!("{e}"));
    std::fs::copy(p.join("full/plan.toml"), p.join("killed/plan.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(p.join("killed/runs.partial.csv"), partial).unwrap_or_else(|e| panic!("{e}"));
    let out = run(&[
        "experiment",
        "proj/plan.toml",
        "--quiet",
        "--resume",
        "--force",
        "--out",
        "killed",
    ]);
    assert!(out.contains("8 runs, 3 of them kept from before"), "{out}");
    assert_eq!(read(&p.join("killed/runs.csv")), csv);
}

#[test]
fn exp27_merge_refuses_other_programs_and_reports_missing_and_duplicated_runs() {
    let d = project(PLAN);
    let p = d.path();
    let run = |args: &[&str]| ok(&mindartc_in(p, args));
    run(&[
        "experiment",
        "proj/plan.toml",
        "--quiet",
        "--shard",
        "1/3",
        "--out",
        "s1",
    ]);
    run(&[
        "experiment",
        "proj/plan.toml",
        "--quiet",
        "--shard",
        "2/3",
        "--out",
        "s2",
    ]);
    let e = refused(&mindartc_in(p, &["merge", "s1", "s2", "--out", "m"]));
    assert!(e.contains("missing") && e.contains("job 2 "), "{e}");
    let e = refused(&mindartc_in(p, &["merge", "s1", "s2", "s1", "--out", "m"]));
    assert!(e.contains("duplicated") && e.contains("missing"), "{e}");
    // The same plan with an edited program is another experiment.
    let prog = p.join("proj/patrol.mbl");
    let text = read(&prog).replace("param rest_every: int = 4", "param rest_every: int = 5");
    std::fs::write(&prog, text).unwrap_or_else(|e| panic!("{e}"));
    run(&[
        "experiment",
        "proj/plan.toml",
        "--quiet",
        "--shard",
        "3/3",
        "--out",
        "s3",
    ]);
    let e = refused(&mindartc_in(p, &["merge", "s1", "s2", "s3", "--out", "m"]));
    assert!(
        e.contains("s3") && e.contains("program") && e.contains("fnv1a64:"),
        "{e}"
    );
    // And --resume refuses a directory of the old program's runs.
    let e = refused(&mindartc_in(
        p,
        &[
            "experiment",
            "proj/plan.toml",
            "--quiet",
            "--resume",
            "--out",
            "s1",
        ],
    ));
    assert!(e.contains("another plan") && e.contains("program"), "{e}");
}

#[test]
fn exp29_emit_slurm_writes_an_array_a_dependent_merge_and_a_parallel_file() {
    let d = project(PLAN);
    let p = d.path();
    let out = ok(&mindartc_in(
        p,
        &[
            "experiment",
            "proj/plan.toml",
            "--emit-slurm",
            "cluster",
            "--shards",
            "4",
            "--out",
            "res",
        ],
    ));
    assert!(
        out.contains("sh ") && out.contains("submit.sh") && out.contains("parallel -j"),
        "{out}"
    );
    let array = read(&p.join("cluster/shard.sbatch"));
    assert!(array.contains("#SBATCH --array=1-4"), "{array}");
    assert!(
        array.contains("--shard ${SLURM_ARRAY_TASK_ID}/4") && array.contains("--resume"),
        "{array}"
    );
    assert!(
        array.contains("plan.toml") && !array.contains("--threads"),
        "{array}"
    );
    let submit = read(&p.join("cluster/submit.sh"));
    assert!(
        submit.contains("--dependency=afterok:") && submit.contains("--parsable"),
        "{submit}"
    );
    let merge = read(&p.join("cluster/merge.sbatch"));
    assert!(
        merge.contains(" merge ") && merge.contains("res/shards/4"),
        "{merge}"
    );
    // The parallel file's commands, run in order, then the merge, give the whole output.
    let cmds = read(&p.join("cluster/parallel.txt"));
    assert_eq!(cmds.lines().count(), 4);
    for (k, line) in cmds.lines().enumerate() {
        assert!(line.contains(&format!("--shard {}/4", k + 1)), "{line}");
        let status = Command::new("sh")
            .arg("-c")
            .arg(line.replacen("mindartc", env!("CARGO_BIN_EXE_mindartc"), 1))
            .current_dir(p)
            .status()
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(status.success(), "{line}");
    }
    let shards: Vec<String> = (1..=4).map(|k| format!("res/shards/{k}")).collect();
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(String::as_str));
    args.extend(["--out", "res/merged"]);
    ok(&mindartc_in(p, &args));
    ok(&mindartc_in(
        p,
        &["experiment", "proj/plan.toml", "--quiet", "--out", "full"],
    ));
    assert_eq!(
        read(&p.join("res/merged/runs.csv")),
        read(&p.join("full/runs.csv"))
    );
}

#[test]
fn exp20_the_paper_plan_runs_the_embedded_forager_from_anywhere() {
    let d = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(
        d.path().join("paper.toml"),
        "robots = [1]\nlayouts = [\"uniform\"]\nlocalization = [\"none\", \"5s\"]\nruns = 2\ncap_s = 30.0\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let out = ok(&mindartc_in(
        d.path(),
        &["experiment", "paper.toml", "--quiet", "--out", "o"],
    ));
    assert!(out.contains("Table 1"), "{out}");
    // Another program under the paper's plan gets a hint, not a --set the user never typed.
    let p = repo("examples/patrol.mbl").display().to_string();
    let o = mindartc_in(
        d.path(),
        &["experiment", "paper.toml", "--program", &p, "--out", "o2"],
    );
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("factors") && e.contains("EXP-20"), "{e}");
}

#[test]
fn exp13_paper_plan_echo_records_the_program_and_merge_refuses_another() {
    let d = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let p = d.path();
    std::fs::write(
        p.join("paper.toml"),
        "robots = [1]\nlayouts = [\"uniform\"]\nlocalization = [\"none\"]\nruns = 2\ncap_s = 20.0\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let other =
        read(&repo("examples/forager.mbl")).replace("// Figure 4.", "// Figure 4 (edited).");
    std::fs::write(p.join("mine.mbl"), other).unwrap_or_else(|e| panic!("{e}"));
    ok(&mindartc_in(
        p,
        &[
            "experiment",
            "paper.toml",
            "--quiet",
            "--shard",
            "1/2",
            "--out",
            "s1",
        ],
    ));
    ok(&mindartc_in(
        p,
        &[
            "experiment",
            "paper.toml",
            "--quiet",
            "--shard",
            "2/2",
            "--program",
            "mine.mbl",
            "--out",
            "s2",
        ],
    ));
    let echo = read(&p.join("s2/plan.toml"));
    assert!(
        echo.contains("program = \"mine.mbl\"") && echo.contains("program_hash = \"fnv1a64:"),
        "{echo}"
    );
    let e = refused(&mindartc_in(p, &["merge", "s1", "s2", "--out", "m"]));
    assert!(e.contains("program"), "{e}");
}
