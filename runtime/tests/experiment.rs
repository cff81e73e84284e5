//! The experiment harness against a deterministic fake team run: the grid, seeds, sharding,
//! merging, thread-count independence, censoring, the Welch test, the tables, the CSV and the
//! output directory. Rule names (EXP-n) are those of `docs/spec.md`.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use mindart_runtime::experiment::{
    self, execute, jobs, merge, merge_dirs, read_dir, render_tables, run_seed,
    welch_one_tailed_less, write_output, write_shard_output, Condition, Layout, Localization,
    MergeError, Plan, Results, RunOutcome, Runner, Shard,
};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// TEST DOUBLE, not a simulation: each run's figures are drawn from a ChaCha8 stream seeded
/// by the run's seed, around a mean that depends on the condition (more robots faster,
/// clumped slower, cheaper localization faster), so the tables have structure to test.
struct FakeRunner {
    cap_s: f64,
    targets: u32,
}

impl FakeRunner {
    fn for_plan(plan: &Plan) -> FakeRunner {
        FakeRunner {
            cap_s: plan.cap_s,
            targets: plan.targets,
        }
    }
}

impl Runner for FakeRunner {
    fn run(&self, c: &Condition, run: u32, seed: u64) -> RunOutcome {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let layout = match c.layout {
            Layout::Uniform => 1.0,
            Layout::Clumped => 1.7,
        };
        let strategy = match c.localization {
            Localization::None => 1.0,
            Localization::Secs18 => 1.02,
            Localization::Secs5 => 0.85,
            Localization::Instant => 0.7,
        };
        let mean = 950.0 * layout * strategy / f64::from(c.robots).powf(0.7);
        let last = mean * rng.random_range(0.6..1.4);
        let (last_return_s, returned, sim_time_s) = if last <= self.cap_s {
            (Some(last), self.targets, last)
        } else {
            (None, rng.random_range(0..self.targets), self.cap_s)
        };
        let drop_to_grab_s = (0..returned.saturating_sub(1))
            .map(|_| mean / 10.0 * rng.random_range(0.5..1.5))
            .collect();
        RunOutcome {
            condition: *c,
            run,
            seed,
            last_return_s,
            returned,
            drop_to_grab_s,
            collisions: rng.random_range(0..50) * u64::from(c.robots),
            sim_time_s,
            collisions_at: experiment::Places::default(),
            timeline: fake_timeline(returned, c.robots, sim_time_s),
        }
    }
}

/// Grabs and returns spread evenly over the run, round robin over the robots, with one more
/// localization before each.
fn fake_timeline(returned: u32, robots: u32, end_s: f64) -> Vec<experiment::Milestone> {
    use experiment::{Milestone, MilestoneKind};
    let step = end_s / f64::from(2 * returned.max(1));
    (0..returned)
        .flat_map(|i| {
            let robot = i % robots.max(1);
            let locs = i / robots.max(1);
            [
                Milestone {
                    robot,
                    kind: MilestoneKind::Grab,
                    t_s: step * f64::from(2 * i + 1) - step / 2.0,
                    localizations: 2 * locs,
                },
                Milestone {
                    robot,
                    kind: MilestoneKind::Return,
                    t_s: step * f64::from(2 * i + 2),
                    localizations: 2 * locs + 1,
                },
            ]
        })
        .collect()
}

fn small_plan() -> Plan {
    Plan {
        robots: vec![1, 2, 4],
        runs: 4,
        cap_s: 2000.0,
        ..Plan::paper()
    }
}

fn run_all(plan: &Plan, shard: Option<Shard>, threads: usize) -> Results {
    execute(
        plan,
        &FakeRunner::for_plan(plan),
        shard,
        threads,
        &|_, _| {},
    )
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("experiment-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

// ---------------------------------------------------------------- plan (EXP-13)

/// EXP-13: the embedded default plan is the paper's grid, every key given.
#[test]
fn exp13_embedded_default_plan_is_the_paper_grid() {
    let plan = Plan::embedded_default().expect("the embedded plan parses");
    assert_eq!(plan, Plan::paper());
    assert_eq!(plan.condition_count(), 24);
    assert_eq!(jobs(&plan).len(), 24 * 20);
    assert_eq!(plan.targets, 9);
}

/// EXP-13: a user plan may give a subset of keys; the rest come from the paper grid.
#[test]
fn exp13_partial_plan_takes_the_rest_from_the_default() {
    let plan = Plan::from_toml("runs = 5\nlayouts = [\"non-uniform\"]\n", "p.toml").unwrap();
    assert_eq!(plan.runs, 5);
    assert_eq!(plan.layouts, vec![Layout::Clumped]);
    assert_eq!(plan.robots, vec![1, 2, 4]);
    assert_eq!(plan.cap_s, 3600.0);
}

fn plan_error(text: &str) -> String {
    match Plan::from_toml(text, "plan.toml") {
        Ok(p) => panic!("expected an error, got {p:?}"),
        Err(e) => e.to_string(),
    }
}

/// EXP-13: plan errors point at the line and column of the offending key or value.
#[test]
fn exp13_plan_errors_point_at_line_and_column() {
    let cases = [
        // unknown key (deny_unknown_fields)
        "runs = 3\nrobot = [1]\n",
        // wrong type
        "runs = 3\nseed = 1\ncap_s = \"long\"\n",
        // an unknown strategy
        "localization = [\"none\", \"3s\"]\n",
        // validation after parsing: zero runs, zero robots, duplicates, bad cap
        "seed = 7\n  runs = 0\n",
        "robots = [1, 0]\n",
        "layouts = [\"uniform\", \"uniform\"]\n",
        "cap_s = -5.0\n",
        "localization = []\n",
        // not TOML at all
        "runs = = 3\n",
    ];
    let rendered: Vec<String> = cases.iter().map(|c| plan_error(c)).collect();
    insta::assert_snapshot!(rendered.join("\n"));
}

/// EXP-13: the reported line and column are those of the value, counted from 1.
#[test]
fn exp13_plan_error_location_fields() {
    let e = Plan::from_toml("seed = 7\n  runs = 0\n", "x").unwrap_err();
    assert_eq!((e.line, e.column), (2, 10));
    assert_eq!(e.span, Some(18..19));
    let e = Plan::from_toml("\n\nbogus = 1\n", "x").unwrap_err();
    assert_eq!(e.line, 3);
    assert!(e.message.contains("bogus"), "{}", e.message);
}

/// EXP-13: the plan echo reads back to an equal plan, even with a scenario path that needs
/// escaping.
#[test]
fn exp13_plan_echo_round_trips() {
    let mut plan = small_plan();
    plan.scenario = Some("dir/arena \"v2\".toml".to_string());
    let back = Plan::from_toml(&plan.to_toml(), "echo").unwrap();
    assert_eq!(back, plan);
}

// ---------------------------------------------------------------- jobs and seeds

/// EXP-1, EXP-2: jobs in layout, team size, localization, run order, indexed densely.
#[test]
fn exp2_jobs_are_in_table_order() {
    let plan = Plan {
        runs: 2,
        ..Plan::paper()
    };
    let js = jobs(&plan);
    assert_eq!(js.len(), 48);
    assert!(js.iter().enumerate().all(|(i, j)| j.index == i));
    let c = |robots, layout, localization| Condition {
        robots,
        layout,
        localization,
    };
    assert_eq!(js[0].condition, c(1, Layout::Uniform, Localization::None));
    assert_eq!((js[1].condition, js[1].run), (js[0].condition, 1));
    assert_eq!(js[2].condition, c(1, Layout::Uniform, Localization::Secs18));
    assert_eq!(js[8].condition, c(2, Layout::Uniform, Localization::None));
    assert_eq!(js[24].condition, c(1, Layout::Clumped, Localization::None));
    assert_eq!(
        js[47].condition,
        c(4, Layout::Clumped, Localization::Instant)
    );
}

/// EXP-3: seeds depend on the master seed, the condition and the run, not on the grid's
/// shape, and are distinct across the paper's whole sweep.
#[test]
fn exp3_seeds_are_keyed_by_condition_not_position() {
    let full = jobs(&Plan::paper());
    let only_clumped = jobs(&Plan {
        layouts: vec![Layout::Clumped],
        robots: vec![4],
        ..Plan::paper()
    });
    for j in &only_clumped {
        let same = full
            .iter()
            .find(|f| f.condition == j.condition && f.run == j.run)
            .unwrap();
        assert_eq!(same.seed, j.seed);
        assert_eq!(j.seed, run_seed(2002, &j.condition, j.run));
    }
    let mut seeds: Vec<u64> = full.iter().map(|j| j.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    assert_eq!(seeds.len(), full.len());
    let other = jobs(&Plan {
        seed: 2003,
        ..Plan::paper()
    });
    assert!(full.iter().zip(&other).all(|(a, b)| a.seed != b.seed));
}

/// EXP-14: the strategy's program parameters.
#[test]
fn exp14_localization_parameters() {
    assert_eq!(
        Localization::None.param_overrides(),
        vec![("no_localize", "true".to_string())]
    );
    assert_eq!(
        Localization::Secs18.param_overrides(),
        vec![
            ("localize_time", "18s".to_string()),
            ("no_localize", "false".to_string())
        ]
    );
    assert_eq!(Localization::Secs5.localize_time_ms(), Some(5000));
    assert_eq!(Localization::Instant.localize_time_ms(), Some(0));
    let names: Vec<String> = Localization::ALL.iter().map(|l| l.to_string()).collect();
    assert_eq!(names, ["none", "18s", "5s", "instant"]);
}

// ---------------------------------------------------------------- execution (EXP-5)

/// EXP-5: the same plan and seed give the same CSV bytes; another seed does not.
#[test]
fn exp5_same_seed_same_csv() {
    let plan = small_plan();
    let a = run_all(&plan, None, 2).to_csv_string();
    let b = run_all(&plan, None, 2).to_csv_string();
    assert_eq!(a, b);
    let c = run_all(&Plan { seed: 1, ..plan }, None, 2).to_csv_string();
    assert_ne!(a, c);
}

/// EXP-5: results are identical with one and four threads.
#[test]
fn exp5_results_independent_of_thread_count() {
    let plan = small_plan();
    let one = run_all(&plan, None, 1);
    let four = run_all(&plan, None, 4);
    assert_eq!(one, four);
    assert_eq!(one.to_csv_string(), four.to_csv_string());
    assert!(one.runs.windows(2).all(|w| w[0].job < w[1].job));
}

/// EXP-5: progress reaches (total, total) and is called once per job plus the start.
#[test]
fn exp5_progress_reports_every_job() {
    let plan = small_plan();
    let calls = AtomicUsize::new(0);
    let last_total = AtomicUsize::new(usize::MAX);
    let max_done = AtomicUsize::new(0);
    let progress = |done: usize, total: usize| {
        calls.fetch_add(1, Ordering::SeqCst);
        last_total.store(total, Ordering::SeqCst);
        max_done.fetch_max(done, Ordering::SeqCst);
    };
    let shard = Shard::new(2, 5).unwrap();
    let r = execute(
        &plan,
        &FakeRunner::for_plan(&plan),
        Some(shard),
        3,
        &progress,
    );
    let total = r.runs.len();
    assert_eq!(
        total,
        (0..jobs(&plan).len()).filter(|&i| i % 5 == 1).count()
    );
    assert_eq!(calls.load(Ordering::SeqCst), total + 1);
    assert_eq!(last_total.load(Ordering::SeqCst), total);
    assert_eq!(max_done.load(Ordering::SeqCst), total);
}

/// EXP-5: a runner that mislabels its outcome cannot move it to another job.
#[test]
fn exp5_job_is_the_authority_on_condition_run_and_seed() {
    struct Liar;
    impl Runner for Liar {
        fn run(&self, _: &Condition, _: u32, _: u64) -> RunOutcome {
            RunOutcome {
                condition: Condition {
                    robots: 99,
                    layout: Layout::Uniform,
                    localization: Localization::None,
                },
                run: 7,
                seed: 0,
                last_return_s: Some(1.0),
                returned: 1,
                drop_to_grab_s: vec![],
                collisions: 0,
                sim_time_s: 1.0,
                collisions_at: experiment::Places::default(),
                timeline: vec![],
            }
        }
    }
    let plan = small_plan();
    let r = execute(&plan, &Liar, None, 1, &|_, _| {});
    for (res, job) in r.runs.iter().zip(jobs(&plan)) {
        assert_eq!(res.outcome.condition, job.condition);
        assert_eq!((res.outcome.run, res.outcome.seed), (job.run, job.seed));
    }
}

// ---------------------------------------------------------------- shards and merge

/// EXP-4: job i belongs to shard (i mod n) + 1; every job is in exactly one shard.
#[test]
fn exp4_shard_membership_partitions_the_jobs() {
    let n = 7;
    let shards: Vec<Shard> = (1..=n).map(|k| Shard::new(k, n).unwrap()).collect();
    for i in 0..200 {
        let owners: Vec<u32> = shards
            .iter()
            .filter(|s| s.contains(i))
            .map(|s| s.k())
            .collect();
        assert_eq!(owners, vec![(i % n as usize) as u32 + 1]);
    }
}

/// EXP-4: `--shard` syntax.
#[test]
fn exp4_shard_parse() {
    assert_eq!("3/8".parse::<Shard>().unwrap(), Shard::new(3, 8).unwrap());
    let errors: Vec<String> = ["0/4", "5/4", "1/0", "3", "a/b", "1/2/3"]
        .iter()
        .map(|s| s.parse::<Shard>().unwrap_err().to_string())
        .collect();
    insta::assert_snapshot!(errors.join("\n"));
}

/// EXP-6: the shards of a plan, merged, equal the unsharded run (same CSV bytes).
#[test]
fn exp6_merged_shards_equal_the_unsharded_run() {
    let plan = small_plan();
    let whole = run_all(&plan, None, 2);
    for n in [1, 3, 5] {
        // Shards in reverse order: merge must not depend on the order of its parts.
        let parts: Vec<Results> = (1..=n)
            .rev()
            .map(|k| run_all(&plan, Some(Shard::new(k, n).unwrap()), 1))
            .collect();
        let merged = merge(&parts).unwrap();
        assert_eq!(merged, whole);
        assert_eq!(merged.to_csv_string(), whole.to_csv_string());
    }
}

/// EXP-6, EXP-12: shard directories merged give an output directory byte-identical to the
/// unsharded run's.
#[test]
fn exp6_merged_shard_dirs_equal_the_unsharded_output() {
    let plan = small_plan();
    let base = scratch("merge-dirs");
    let whole_dir = base.join("whole");
    let written = write_output(&run_all(&plan, None, 2), &whole_dir).unwrap();
    let shard_dirs: Vec<PathBuf> = (1..=3)
        .map(|k| {
            let dir = base.join(format!("shard{k}"));
            let r = run_all(&plan, Some(Shard::new(k, 3).unwrap()), 1);
            write_shard_output(&r, &dir).unwrap();
            dir
        })
        .collect();
    let merged = merge_dirs(&shard_dirs).unwrap();
    let merged_dir = base.join("merged");
    write_output(&merged, &merged_dir).unwrap();
    assert_eq!(written.len(), 6 + 4);
    for path in &written {
        let rel = path.strip_prefix(&whole_dir).unwrap();
        let a = std::fs::read(path).unwrap();
        let b = std::fs::read(merged_dir.join(rel)).unwrap();
        assert!(a == b, "{} differs", rel.display());
    }
    // The full output directory can itself be read back.
    assert_eq!(read_dir(&whole_dir).unwrap(), merged);
}

/// EXP-6: merge refuses a missing shard, a shard given twice, and shards of another plan.
#[test]
fn exp6_merge_checks_plans_and_coverage() {
    let plan = small_plan();
    let part = |k| run_all(&plan, Some(Shard::new(k, 3).unwrap()), 1);
    let (p1, p2, p3) = (part(1), part(2), part(3));
    assert_eq!(merge(&[]), Err(MergeError::NoParts));
    match merge(&[p1.clone(), p3.clone()]) {
        Err(MergeError::Missing { jobs, count }) => {
            assert_eq!(jobs[0], 1);
            assert_eq!(count, p2.runs.len());
        }
        other => panic!("expected Missing, got {other:?}"),
    }
    assert_eq!(
        merge(&[p1.clone(), p2.clone(), p2.clone(), p3.clone()]),
        Err(MergeError::Duplicate { job: 1 })
    );
    let other = Plan {
        seed: 9,
        ..plan.clone()
    };
    let q2 = run_all(&other, Some(Shard::new(2, 3).unwrap()), 1);
    assert_eq!(
        merge(&[p1, q2, p3]),
        Err(MergeError::PlanMismatch { index: 1 })
    );
}

// ---------------------------------------------------------------- CSV (EXP-11)

/// EXP-11: the CSV reads back to the same results; bad rows are located by line.
#[test]
fn exp11_csv_round_trip_and_errors() {
    let plan = small_plan();
    let r = run_all(&plan, None, 2);
    let csv = r.to_csv_string();
    let back = Results::read_csv(&plan, None, csv.as_bytes()).unwrap();
    assert_eq!(back, r);
    assert_eq!(back.to_csv_string(), csv);

    let mut lines: Vec<String> = csv.lines().map(str::to_string).collect();
    let tamper = |lines: &mut Vec<String>, row: usize, col: usize, v: &str| {
        let mut f: Vec<String> = lines[row].split(',').map(str::to_string).collect();
        f[col] = v.to_string();
        lines[row] = f.join(",");
    };
    let mut bad_seed = lines.clone();
    tamper(&mut bad_seed, 3, 5, "12345");
    let mut bad_num = lines.clone();
    tamper(&mut bad_num, 2, 10, "soon");
    let mut dup = lines.clone();
    dup.push(lines[1].clone());
    lines.truncate(1);
    let errors: Vec<String> = [
        bad_seed.join("\n"),
        bad_num.join("\n"),
        dup.join("\n"),
        "job,robots\n".to_string(),
    ]
    .iter()
    .map(|t| {
        Results::read_csv(&plan, None, t.as_bytes())
            .unwrap_err()
            .to_string()
    })
    .collect();
    insta::assert_snapshot!(errors.join("\n"));
    // A header-only file is an empty (shard) result, not an error.
    assert!(Results::read_csv(&plan, None, lines.join("\n").as_bytes())
        .unwrap()
        .runs
        .is_empty());
}

/// EXP-11: a shard's CSV refuses rows of another shard.
#[test]
fn exp11_csv_rows_must_belong_to_the_shard() {
    let plan = small_plan();
    let r = run_all(&plan, Some(Shard::new(1, 2).unwrap()), 1);
    let err = Results::read_csv(
        &plan,
        Some(Shard::new(2, 2).unwrap()),
        r.to_csv_string().as_bytes(),
    )
    .unwrap_err();
    assert_eq!(err.line, 2);
    assert!(err.message.contains("not in shard 2/2"), "{err}");
}

fn arb_outcome() -> impl Strategy<Value = (Option<f64>, u32, Vec<f64>, u64, f64)> {
    (
        prop::option::of(0.0f64..1e7),
        0u32..100,
        prop::collection::vec(
            prop_oneof![
                0.0f64..1e5,
                any::<f64>().prop_filter("finite", |v| v.is_finite())
            ],
            0..12,
        ),
        any::<u64>(),
        0.0f64..1e7,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// EXP-11: any finite outcome survives write → read → write byte for byte.
    #[test]
    fn exp11_csv_round_trips_any_outcome(outs in prop::collection::vec(arb_outcome(), 1..6)) {
        let plan = Plan { runs: outs.len() as u32, robots: vec![2], layouts: vec![Layout::Clumped],
                          localization: vec![Localization::Secs5], ..Plan::paper() };
        let js = jobs(&plan);
        let runs = js.iter().zip(&outs).map(|(j, (last, returned, dtg, collisions, t))| {
            experiment::JobResult { job: j.index, outcome: RunOutcome {
                condition: j.condition, run: j.run, seed: j.seed, last_return_s: *last,
                returned: *returned, drop_to_grab_s: dtg.clone(), collisions: *collisions,
                sim_time_s: *t,
                collisions_at: experiment::Places { home: *collisions / 3, cache: *collisions / 5, elsewhere: *collisions % 7 },
                timeline: dtg.iter().enumerate().map(|(i, v)| experiment::Milestone {
                    robot: i as u32 % 3,
                    kind: if i % 2 == 0 { experiment::MilestoneKind::Grab } else { experiment::MilestoneKind::Return },
                    t_s: *v, localizations: i as u32 }).collect() } }
        }).collect();
        let r = Results { plan: plan.clone(), shard: None, runs };
        let csv = r.to_csv_string();
        let back = Results::read_csv(&plan, None, csv.as_bytes()).unwrap();
        prop_assert_eq!(&back, &r);
        prop_assert_eq!(back.to_csv_string(), csv);
    }

    /// EXP-13: any valid plan's echo parses back to the same plan.
    #[test]
    fn exp13_any_plan_echo_round_trips(
        robots in prop::collection::btree_set(1u32..64, 1..5),
        layouts in prop::sample::subsequence(Layout::ALL.to_vec(), 1..=2),
        localization in prop::sample::subsequence(Localization::ALL.to_vec(), 1..=4),
        runs in 1u32..1000, seed in any::<u64>(), cap_s in 0.001f64..1e9, targets in 1u32..100,
        scenario in prop::option::of("[ -~]{0,20}"),
        program in prop::option::of("[ -~]{0,20}"),
        program_hash in prop::option::of("fnv1a64:[0-9a-f]{16}"),
        synthesize in any::<bool>(),
    ) {
        let plan = Plan { robots: robots.into_iter().collect(), layouts, localization, runs, seed,
                          cap_s, targets, synthesize, scenario, program, program_hash,
                          scenario_hash: None };
        prop_assert_eq!(Plan::from_toml(&plan.to_toml(), "echo").unwrap(), plan);
    }
}

// ---------------------------------------------------------------- statistics (EXP-9)

/// EXP-9: Welch's test against a hand computation.
///
/// x = [1, 2, 3], y = [4, 5, 6]: x̄ = 2, ȳ = 5, sx² = sy² = 1 (sample variances), so
/// sx²/nx = sy²/ny = 1/3, se = √(2/3) = 0.816497, t = (2 − 5)/0.816497 = −3.674235.
/// df = (2/3)² / ((1/3)²/2 + (1/3)²/2) = (4/9)/(1/9) = 4.
/// For 4 degrees of freedom the t CDF has the closed form
/// F(t) = 1/2 + (3/8)·(t/√(1+t²/4))·(1 − t²/(12·(1+t²/4))); with t² = 13.5, 1 + t²/4 = 4.375,
/// t/√4.375 = −1.756620, 1 − 13.5/(12·4.375) = 0.742857, so
/// p = F(t) = 0.5 − 0.375·1.756620·0.742857 = 0.5 − 0.489344 = 0.010656.
#[test]
fn exp9_welch_matches_hand_computation() {
    let w = welch_one_tailed_less(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]).unwrap();
    assert!((w.t - (-3.674235)).abs() < 1e-6, "t = {}", w.t);
    assert!((w.df - 4.0).abs() < 1e-9, "df = {}", w.df);
    assert!((w.p - 0.010656).abs() < 1e-6, "p = {}", w.p);

    // Unequal variances: x = [1, 2, 3, 4] (x̄ = 2.5, sx² = 5/3, sx²/4 = 0.416667),
    // y = [3, 5, 7] (ȳ = 5, sy² = 4, sy²/3 = 1.333333); se² = 1.75, t = −2.5/1.322876 =
    // −1.889822; df = 1.75²/(0.416667²/3 + 1.333333²/2) = 3.0625/0.946759 = 3.234719.
    // From a t table, the one-tailed 10% and 5% critical values are 1.638 and 2.353 at
    // 3 df and 1.533 and 2.132 at 4 df, so 0.05 < p < 0.10.
    let w = welch_one_tailed_less(&[1.0, 2.0, 3.0, 4.0], &[3.0, 5.0, 7.0]).unwrap();
    assert!((w.t - (-1.889822)).abs() < 1e-6, "t = {}", w.t);
    assert!((w.df - 3.234719).abs() < 1e-6, "df = {}", w.df);
    assert!(w.p > 0.05 && w.p < 0.10, "p = {}", w.p);

    // One-tailed, H1 "lower": the reversed comparison gives 1 − p.
    let r = welch_one_tailed_less(&[4.0, 5.0, 6.0], &[1.0, 2.0, 3.0]).unwrap();
    assert!((r.p - (1.0 - 0.010656)).abs() < 1e-6, "p = {}", r.p);
}

/// EXP-9: the test is undefined (not a false star) without two values a side or spread.
#[test]
fn exp9_welch_undefined_cases() {
    assert!(welch_one_tailed_less(&[1.0], &[2.0, 3.0]).is_none());
    assert!(welch_one_tailed_less(&[], &[2.0, 3.0]).is_none());
    assert!(welch_one_tailed_less(&[1.0, 1.0], &[2.0, 2.0]).is_none());
    assert!(welch_one_tailed_less(&[1.0, f64::NAN], &[2.0, 3.0]).is_none());
    let s = experiment::summarize(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
    assert_eq!(s.mean, Some(5.0));
    // Sample sd: Σ(x − 5)² = 32, 32/7 = 4.571429, √ = 2.138090.
    assert!((s.sd.unwrap() - 2.138090).abs() < 1e-6);
}

// ---------------------------------------------------------------- tables (EXP-7..10)

/// EXP-10: all 48 of the paper's figures are embedded.
#[test]
fn exp10_paper_figures_are_all_read() {
    let f = experiment::paper_figures();
    assert_eq!(f.len(), 48);
    let stars: Vec<_> = f
        .iter()
        .filter(|f| f.significant == Some(true))
        .map(|f| (f.table, f.localization, f.robots))
        .collect();
    assert_eq!(stars.len(), 2 + 5);
    assert!(f
        .iter()
        .any(|f| f.table == 2 && f.localization == Localization::Secs5 && f.seconds == 100.0));
}

/// EXP-7, EXP-8, EXP-10: every cell of the plan is present in both tables, with the
/// paper's figure beside it.
#[test]
fn exp7_every_cell_present_in_both_tables() {
    let plan = Plan {
        runs: 3,
        ..Plan::paper()
    };
    let r = run_all(&plan, None, 2);
    for table in [r.table1(), r.table2()] {
        assert_eq!(table.cells.len(), 24);
        for l in Localization::ALL {
            for layout in Layout::ALL {
                for robots in [1, 2, 4] {
                    let c = table.cell(l, layout, robots).expect("cell present");
                    assert_eq!(c.runs, 3);
                    assert!(c.paper.is_some());
                    assert_eq!(c.test.is_none(), l == Localization::None);
                }
            }
        }
    }
    let t1 = r.table1();
    let c = t1.cell(Localization::Instant, Layout::Clumped, 2).unwrap();
    assert_eq!((c.paper, c.paper_significant), (Some(794.0), Some(true)));
}

/// EXP-7: Table 1 is the mean over completed runs of the last return time; EXP-8: Table 2
/// the mean of per-run mean drop-to-grab times.
#[test]
fn exp7_exp8_cell_values_are_the_defined_means() {
    let plan = small_plan();
    let r = run_all(&plan, None, 2);
    let cond = Condition {
        robots: 2,
        layout: Layout::Uniform,
        localization: Localization::Secs5,
    };
    let outs: Vec<&RunOutcome> = r.outcomes_of(&cond).collect();
    let done: Vec<f64> = outs.iter().filter_map(|o| o.last_return_s).collect();
    let c1 = r.table1();
    let c1 = c1
        .cell(cond.localization, cond.layout, cond.robots)
        .unwrap();
    assert_eq!(c1.n, done.len());
    let m1 = done.iter().sum::<f64>() / done.len() as f64;
    assert!((c1.mean.unwrap() - m1).abs() < 1e-9);

    let per_run: Vec<f64> = outs
        .iter()
        .filter(|o| !o.drop_to_grab_s.is_empty())
        .map(|o| o.drop_to_grab_s.iter().sum::<f64>() / o.drop_to_grab_s.len() as f64)
        .collect();
    let c2 = r.table2();
    let c2 = c2
        .cell(cond.localization, cond.layout, cond.robots)
        .unwrap();
    assert_eq!(c2.n, per_run.len());
    let m2 = per_run.iter().sum::<f64>() / per_run.len() as f64;
    assert!((c2.mean.unwrap() - m2).abs() < 1e-9);

    // The cell's test is Welch against the "none" cell of the same column.
    let none: Vec<f64> = r
        .outcomes_of(&Condition {
            localization: Localization::None,
            ..cond
        })
        .filter_map(|o| o.last_return_s)
        .collect();
    assert_eq!(c1.test, welch_one_tailed_less(&done, &none));
    assert_eq!(c1.significant, c1.test.is_some_and(|w| w.p < 0.05));
}

/// EXP-7: censored runs are counted per cell, excluded from the mean, and shown.
#[test]
fn exp7_censored_runs_counted_and_shown() {
    let plan = Plan {
        robots: vec![1],
        cap_s: 1600.0,
        runs: 6,
        ..Plan::paper()
    };
    let r = run_all(&plan, None, 2);
    let censored = r.censored_count();
    assert!(censored > 0, "the cap should censor some clumped runs");
    let t1 = r.table1();
    let per_cell: usize = t1.cells.iter().map(|c| c.censored).sum();
    assert_eq!(per_cell, censored);
    for c in &t1.cells {
        assert_eq!(c.n + c.censored, c.runs);
    }
    let text = experiment::render_table(&t1);
    let marked = t1
        .cells
        .iter()
        .filter(|c| c.censored > 0)
        .map(|c| format!(", {}c)", c.censored))
        .collect::<Vec<_>>();
    for m in &marked {
        assert!(text.contains(m.as_str()), "{m} not shown in\n{text}");
    }
    assert!(text.contains(&format!("{censored} of {} runs censored", r.runs.len())));
}

/// EXP-9: a strategy clearly faster than "none" is starred; one no faster is not.
#[test]
fn exp9_stars_follow_the_one_tailed_test() {
    let plan = Plan {
        runs: 20,
        robots: vec![2],
        ..Plan::paper()
    };
    let r = run_all(&plan, None, 2);
    let t1 = r.table1();
    // The fake makes "instant" 30% faster and "18s" 2% slower than "none".
    for layout in Layout::ALL {
        let fast = t1.cell(Localization::Instant, layout, 2).unwrap();
        let slow = t1.cell(Localization::Secs18, layout, 2).unwrap();
        assert!(fast.significant, "{fast:?}");
        assert!(!slow.significant, "{slow:?}");
    }
}

/// EXP-7..10: the rendered tables for a small plan (snapshot).
#[test]
fn exp7_rendered_tables_snapshot() {
    let r = run_all(&small_plan(), None, 2);
    insta::assert_snapshot!(render_tables(&r.table1(), &r.table2()));
}

// ---------------------------------------------------------------- output (EXP-12)

/// EXP-12: the output directory holds every file, no temporaries, valid JSON and SVG.
#[test]
fn exp12_output_directory_contents() {
    let plan = small_plan();
    let dir = scratch("output");
    let r = run_all(&plan, None, 2);
    write_output(&r, &dir).unwrap();
    // Writing twice replaces the files in place.
    let written = write_output(&r, &dir).unwrap();
    let mut names: Vec<String> = written
        .iter()
        .map(|p| p.strip_prefix(&dir).unwrap().display().to_string())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "collisions.txt",
            "plan.toml",
            "plots/table1_clumped.svg",
            "plots/table1_uniform.svg",
            "plots/table2_clumped.svg",
            "plots/table2_uniform.svg",
            "runs.csv",
            "table1.txt",
            "table2.txt",
            "tables.json"
        ]
    );
    for sub in [dir.clone(), dir.join("plots")] {
        for e in std::fs::read_dir(&sub).unwrap() {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(!name.ends_with(".tmp"), "temporary left behind: {name}");
        }
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("tables.json")).unwrap()).unwrap();
    assert_eq!(json["table1"]["cells"].as_array().unwrap().len(), 24);
    assert_eq!(json["table2"]["metric"], "drop_to_next_grab");
    assert_eq!(json["plan"]["runs"], 4);
    let svg = std::fs::read_to_string(dir.join("plots/table1_clumped.svg")).unwrap();
    assert!(svg.starts_with("<svg"));
    for label in [
        "no localize",
        "18-sec localize",
        "5-sec localize",
        "instant localize",
    ] {
        assert!(svg.contains(label), "legend lacks {label}");
    }
    assert_eq!(
        std::fs::read_to_string(dir.join("table1.txt")).unwrap(),
        experiment::render_table(&r.table1())
    );
}

/// EXP-12: a shard directory holds its runs, the plan echo and its shard, and reads back.
#[test]
fn exp12_shard_directory_reads_back() {
    let plan = small_plan();
    let dir = scratch("shard");
    let shard = Shard::new(2, 3).unwrap();
    let r = run_all(&plan, Some(shard), 1);
    write_shard_output(&r, &dir).unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.join("shard.txt")).unwrap(),
        "2/3\n"
    );
    assert_eq!(read_dir(&dir).unwrap(), r);
}

/// EXP-12: `run_to_dir` writes the full output for a whole plan and only runs, plan echo and
/// shard for a shard.
#[test]
fn exp12_run_to_dir_writes_by_shard() {
    let plan = small_plan();
    let runner = FakeRunner::for_plan(&plan);
    let whole = scratch("run-to-dir-whole");
    experiment::run_to_dir(&plan, &runner, None, 2, &whole, false, &|_, _| {}).unwrap();
    assert!(whole.join("table2.txt").exists() && whole.join("plots").is_dir());
    assert!(!whole.join("shard.txt").exists());
    let part = scratch("run-to-dir-shard");
    let shard = Shard::new(1, 4).unwrap();
    let r =
        experiment::run_to_dir(&plan, &runner, Some(shard), 2, &part, false, &|_, _| {}).unwrap();
    assert!(part.join("shard.txt").exists() && part.join("runs.csv").exists());
    assert!(!part.join("table1.txt").exists());
    assert_eq!(read_dir(&part).unwrap(), r);
}

/// EXP-15: with `synthesize`, the 5 s and instant rows are the 18 s runs re-timed, written
/// beside the simulated tables with their difference; merge reproduces them.
#[test]
fn exp15_synthesized_rows_are_the_retimed_18s_runs() {
    use experiment::synthesis;
    let plan = Plan {
        synthesize: true,
        ..small_plan()
    };
    let runner = FakeRunner::for_plan(&plan);
    let r = execute(&plan, &runner, None, 2, &|_, _| {});
    let synth = synthesis::synthesize(&r).unwrap();
    assert_eq!(synth.runs.len(), r.runs.len());
    for c in experiment::conditions(&plan) {
        let simulated: Vec<&RunOutcome> = r.outcomes_of(&c).collect();
        let synthesized: Vec<&RunOutcome> = synth.outcomes_of(&c).collect();
        match synthesis::saved_per_localization_s(Localization::Secs18, c.localization) {
            Some(saved) if c.localization != Localization::Secs18 => {
                let source = Condition {
                    localization: Localization::Secs18,
                    ..c
                };
                let expect: Vec<RunOutcome> = r
                    .outcomes_of(&source)
                    .map(|o| synthesis::retime(o, saved, c.localization))
                    .collect();
                let got: Vec<RunOutcome> = synthesized.into_iter().cloned().collect();
                assert_eq!(got, expect, "{c}");
            }
            _ => assert_eq!(simulated, synthesized, "{c} is kept as simulated"),
        }
    }
    let diffs = synthesis::differences(&r).unwrap();
    let synthesized_rows = plan
        .localization
        .iter()
        .filter(|l| matches!(l, Localization::Secs5 | Localization::Instant))
        .count();
    assert_eq!(
        diffs.len(),
        2 * synthesized_rows * plan.layouts.len() * plan.robots.len()
    );
    let dir = scratch("synthesis");
    write_output(&r, &dir).unwrap();
    for f in [
        "synthesized/table1.txt",
        "synthesis.txt",
        "synthesis.csv",
        "collisions.txt",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("tables.json")).unwrap()).unwrap();
    assert!(json["synthesized"]["differences"].is_array());
    assert_eq!(read_dir(&dir).unwrap(), r, "plan echo keeps `synthesize`");
}

/// EXP-15: a plan without the 18 s row cannot be synthesized.
#[test]
fn exp15_synthesis_needs_the_18s_row() {
    let plan = Plan {
        synthesize: true,
        localization: vec![Localization::None, Localization::Instant],
        ..small_plan()
    };
    let err = plan.validate().unwrap_err();
    assert!(err.contains("18s"), "{err}");
}
