//! `mindartc experiment`: the paper's grid of conditions (team size × target layout ×
//! localization strategy), many seeded runs of each in parallel, and Tables 1 and 2 with
//! one-tailed Welch t-tests against "no localize", CSV, JSON and SVG plots.
//!
//! Owns the plan, the jobs and their seeds, parallel and sharded execution, merging shards,
//! the statistics and the output files. Must not know how a run is simulated: a team run is
//! reached only through the [`Runner`] trait, so the simulator and the interpreter plug in
//! as one implementation of it.

pub mod csv;
pub mod fit;
pub mod output;
pub mod places;
pub mod plan;
pub mod plot;
pub mod runner;
pub mod shard;
pub mod stats;
pub mod study;
pub mod synthesis;
pub mod tables;

use std::fmt;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use csv::CsvError;
pub use output::{
    claim_dir, merge_dirs, output_names, read_dir, shard_names, write_atomic, write_output,
    write_output_with, write_plots, write_shard_output, write_shard_output_with, OutputError,
    MARKER,
};
pub use plan::{Plan, PlanError, DEFAULT_PLAN_TOML};
pub use shard::{Shard, ShardError};
pub use stats::{summarize, welch_one_tailed_less, Summary, Welch};
pub use tables::{paper_figures, render_table, render_tables, Cell, PaperFigure, Table};

/// A localization strategy of the paper's experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Localization {
    /// Never localize: random search only (the paper's "no localize").
    #[serde(rename = "none")]
    None,
    /// The first implementation's 18-second landmark scan.
    #[serde(rename = "18s")]
    Secs18,
    /// The CMUCam's 5-second scan.
    #[serde(rename = "5s")]
    Secs5,
    /// Localization that costs no time (the paper's theoretical bound).
    #[serde(rename = "instant")]
    Instant,
}

impl Localization {
    pub const ALL: [Localization; 4] = [
        Localization::None,
        Localization::Secs18,
        Localization::Secs5,
        Localization::Instant,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Localization::None => "none",
            Localization::Secs18 => "18s",
            Localization::Secs5 => "5s",
            Localization::Instant => "instant",
        }
    }

    /// The paper's row label.
    pub fn paper_label(self) -> &'static str {
        match self {
            Localization::None => "no localize",
            Localization::Secs18 => "18-sec localize",
            Localization::Secs5 => "5-sec localize",
            Localization::Instant => "instant localize",
        }
    }

    /// Time one landmark scan takes, in milliseconds; `None` for the no-localize strategy,
    /// which never scans.
    pub fn localize_time_ms(self) -> Option<u32> {
        match self {
            Localization::None => None,
            Localization::Secs18 => Some(18_000),
            Localization::Secs5 => Some(5_000),
            Localization::Instant => Some(0),
        }
    }

    /// The program parameters that select this strategy, as (name, MBL literal) pairs in the
    /// form `mindartc run --set NAME=VALUE` takes: `localize_time` and `no_localize`.
    pub fn param_overrides(self) -> Vec<(&'static str, String)> {
        match self.localize_time_ms() {
            None => vec![("no_localize", "true".to_string())],
            Some(ms) => vec![
                ("localize_time", format!("{}s", ms / 1000)),
                ("no_localize", "false".to_string()),
            ],
        }
    }

    fn code(self) -> u64 {
        match self {
            Localization::None => 0,
            Localization::Secs18 => 1,
            Localization::Secs5 => 2,
            Localization::Instant => 3,
        }
    }
}

impl fmt::Display for Localization {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Localization {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Localization::ALL
            .into_iter()
            .find(|l| l.as_str() == s)
            .ok_or_else(|| {
                format!("unknown localization `{s}` (expected none, 18s, 5s or instant)")
            })
    }
}

/// How the targets are laid out in the arena.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Layout {
    /// Spread uniformly over the arena.
    #[serde(rename = "uniform")]
    Uniform,
    /// All in one cache (the paper's "non-uniform").
    #[serde(rename = "clumped", alias = "non-uniform")]
    Clumped,
}

impl Layout {
    pub const ALL: [Layout; 2] = [Layout::Uniform, Layout::Clumped];

    pub fn as_str(self) -> &'static str {
        match self {
            Layout::Uniform => "uniform",
            Layout::Clumped => "clumped",
        }
    }

    fn code(self) -> u64 {
        match self {
            Layout::Uniform => 0,
            Layout::Clumped => 1,
        }
    }
}

impl fmt::Display for Layout {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Layout {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "uniform" => Ok(Layout::Uniform),
            "clumped" | "non-uniform" => Ok(Layout::Clumped),
            _ => Err(format!(
                "unknown layout `{s}` (expected uniform or clumped)"
            )),
        }
    }
}

/// One cell of the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Condition {
    pub robots: u32,
    pub layout: Layout,
    pub localization: Localization,
}

impl fmt::Display for Condition {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} robot{}, {}, localize {}",
            self.robots,
            if self.robots == 1 { "" } else { "s" },
            self.layout,
            self.localization
        )
    }
}

/// What one team run measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunOutcome {
    pub condition: Condition,
    pub run: u32,
    pub seed: u64,
    /// Simulated time the last target reached home; `None` = censored (the cap was reached
    /// before every target was home).
    pub last_return_s: Option<f64>,
    /// Targets brought home.
    pub returned: u32,
    /// Each completed interval from a robot's drop at home to that same robot's next grab,
    /// seconds, in the order the grabs happened. A drop with no later grab is no interval.
    pub drop_to_grab_s: Vec<f64>,
    pub collisions: u64,
    /// Simulated time at which the run ended (the last return, or the cap).
    pub sim_time_s: f64,
    /// The robot-robot contacts of `collisions` by where they happened (F5 of
    /// `docs/replication.md`: do robots interfere around a cache?).
    #[serde(default)]
    pub collisions_at: Places,
    /// Every grab and every return home, in time order, each with its robot's localizations
    /// so far: what the paper's synthesis of its 5 s and instant rows needs ([`synthesis`]).
    #[serde(default)]
    pub timeline: Vec<Milestone>,
}

/// Robot-robot contacts by place (EXP-11): at home (within the home disc's radius plus
/// [`PLACE_MARGIN_M`] of its centre), at the cache (clumped layouts: within the cache radius
/// plus the margin of the targets' mean start position), or elsewhere. Home wins where the
/// two overlap.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Places {
    pub home: u64,
    pub cache: u64,
    pub elsewhere: u64,
}

/// How far beyond the home disc or the cache a contact still counts as there: about two
/// robot radii, so two robots touching at the rim (their midpoint outside) count.
pub const PLACE_MARGIN_M: f64 = 0.3;

/// What happened at a milestone of a robot's trips.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MilestoneKind {
    /// The robot picked a target up.
    Grab,
    /// The robot dropped a target at home (a drop elsewhere is no milestone).
    Return,
}

/// One pick-up or drop-off at home by one robot, with the number of localizations that robot
/// had finished by then (every scan, with or without a fix: each cost its scan time).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Milestone {
    pub robot: u32,
    pub kind: MilestoneKind,
    pub t_s: f64,
    pub localizations: u32,
}

impl RunOutcome {
    pub fn censored(&self) -> bool {
        self.last_return_s.is_none()
    }

    /// The run's mean drop-to-grab time: the sum of its intervals over their number (the
    /// paper: "calculated by the number of targets actually returned during the run").
    pub fn mean_drop_to_grab_s(&self) -> Option<f64> {
        if self.drop_to_grab_s.is_empty() {
            None
        } else {
            Some(self.drop_to_grab_s.iter().sum::<f64>() / self.drop_to_grab_s.len() as f64)
        }
    }
}

/// A team run of one condition. The real implementation joins the simulator and the
/// interpreter; tests use deterministic doubles. Must be a pure function of its arguments
/// (and of what it was built with) so results do not depend on scheduling.
pub trait Runner: Sync {
    /// Run `condition` with the run's own seed, to the plan's cap.
    fn run(&self, condition: &Condition, run: u32, seed: u64) -> RunOutcome;
}

/// One (condition, run) of a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Job {
    /// Position in [`jobs`]' order; shards and output rows are keyed by it.
    pub index: usize,
    pub condition: Condition,
    pub run: u32,
    pub seed: u64,
}

/// The splitmix64 finalizer: a bijective mixer with good avalanche, so nearby inputs give
/// unrelated seeds.
pub(crate) fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of one run: the master seed folded with the condition's identity (team size,
/// layout, localization) and the run number. Keyed by the condition itself rather than its
/// position in the grid, so adding or removing a row or column of the plan leaves every
/// other run's seed, and so its outcome, unchanged.
pub fn run_seed(master: u64, condition: &Condition, run: u32) -> u64 {
    [
        u64::from(condition.robots),
        condition.layout.code(),
        condition.localization.code(),
        u64::from(run),
    ]
    .into_iter()
    .fold(mix64(master), |h, w| mix64(h ^ w))
}

/// The conditions of the plan in table order: layout, then team size, then localization.
pub fn conditions(plan: &Plan) -> Vec<Condition> {
    let mut out = Vec::with_capacity(plan.condition_count());
    for &layout in &plan.layouts {
        for &robots in &plan.robots {
            for &localization in &plan.localization {
                out.push(Condition {
                    robots,
                    layout,
                    localization,
                });
            }
        }
    }
    out
}

/// Every (condition, run) of the plan, in a fixed order (conditions as [`conditions`], runs
/// innermost), each with its derived seed.
pub fn jobs(plan: &Plan) -> Vec<Job> {
    let mut out = Vec::with_capacity(plan.condition_count() * plan.runs as usize);
    for condition in conditions(plan) {
        for run in 0..plan.runs {
            out.push(Job {
                index: out.len(),
                condition,
                run,
                seed: run_seed(plan.seed, &condition, run),
            });
        }
    }
    out
}

/// One finished job.
#[derive(Clone, Debug, PartialEq)]
pub struct JobResult {
    pub job: usize,
    pub outcome: RunOutcome,
}

/// The outcomes of (a shard of) a plan, sorted by job index.
#[derive(Clone, Debug, PartialEq)]
pub struct Results {
    pub plan: Plan,
    /// `Some` when these are one shard's results.
    pub shard: Option<Shard>,
    pub runs: Vec<JobResult>,
}

impl Results {
    /// Outcomes of one condition, in run order.
    pub fn outcomes_of<'a>(
        &'a self,
        condition: &'a Condition,
    ) -> impl Iterator<Item = &'a RunOutcome> + 'a {
        self.runs
            .iter()
            .map(|r| &r.outcome)
            .filter(move |o| o.condition == *condition)
    }

    /// Runs that reached the cap before every target was home.
    pub fn censored_count(&self) -> usize {
        self.runs.iter().filter(|r| r.outcome.censored()).count()
    }

    pub fn table1(&self) -> Table {
        tables::table1(self)
    }

    pub fn table2(&self) -> Table {
        tables::table2(self)
    }

    /// One row per run; see [`csv`].
    pub fn write_csv<W: std::io::Write>(&self, w: W) -> std::io::Result<()> {
        csv::write(self, w)
    }

    /// Read rows written by [`Results::write_csv`] back, checking each against `plan`'s jobs.
    pub fn read_csv<R: std::io::Read>(
        plan: &Plan,
        shard: Option<Shard>,
        r: R,
    ) -> Result<Results, CsvError> {
        csv::read(plan, shard, r)
    }

    pub fn to_csv_string(&self) -> String {
        let mut buf = Vec::new();
        // Writing into a Vec cannot fail.
        let _ = csv::write(self, &mut buf);
        String::from_utf8_lossy(&buf).into_owned()
    }
}

/// Run the jobs of `shard` (all jobs when `None`) on a local pool of `threads` threads (0 =
/// one per core), calling `progress(done, total)` as jobs finish. The results are sorted by
/// job index, so they are identical whatever the thread count.
pub fn execute(
    plan: &Plan,
    runner: &dyn Runner,
    shard: Option<Shard>,
    threads: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Results {
    let mine: Vec<Job> = jobs(plan)
        .into_iter()
        .filter(|j| match shard {
            Some(s) => s.contains(j.index),
            None => true,
        })
        .collect();
    let total = mine.len();
    let done = AtomicUsize::new(0);
    progress(0, total);
    let one = |job: &Job| {
        let mut outcome = runner.run(&job.condition, job.run, job.seed);
        // The job, not the runner, is the authority on which run this is.
        outcome.condition = job.condition;
        outcome.run = job.run;
        outcome.seed = job.seed;
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        progress(n, total);
        JobResult {
            job: job.index,
            outcome,
        }
    };
    let runs: Vec<JobResult> = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(pool) => pool.install(|| mine.par_iter().map(one).collect()),
        // Without a pool the same jobs run in order on this thread: slower, same results.
        Err(_) => mine.iter().map(one).collect(),
    };
    Results {
        plan: plan.clone(),
        shard,
        runs,
    }
}

/// `mindartc experiment` end to end: run the plan (or one shard of it) and write the output
/// directory: the full output for a whole plan, runs and plan echo for a shard. The command
/// line supplies the runner (the simulator and interpreter team run) and the progress bar.
pub fn run_to_dir(
    plan: &Plan,
    runner: &dyn Runner,
    shard: Option<Shard>,
    threads: usize,
    out: &std::path::Path,
    force: bool,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Results, OutputError> {
    // Refuse a directory that is not ours before the runs, not after them.
    let names = match shard {
        Some(_) => shard_names(true),
        None => output_names(plan),
    };
    claim_dir(out, &names, force)?;
    let results = execute(plan, runner, shard, threads, progress);
    if shard.is_some() {
        write_shard_output_with(&results, out, force)?;
    } else {
        write_output_with(&results, out, force)?;
    }
    Ok(results)
}

/// Why shards could not be merged.
#[derive(Clone, Debug, PartialEq)]
pub enum MergeError {
    NoParts,
    /// Part `index` (0-based) was run with a different plan than part 0.
    PlanMismatch {
        index: usize,
    },
    /// Part `index` (0-based) is a shard of another split (`K/N` with another N) than the
    /// first shard among the parts.
    SplitMismatch {
        index: usize,
        shard: Shard,
        first_index: usize,
        first: Shard,
    },
    /// Two parts both hold this job.
    Duplicate {
        job: usize,
    },
    /// No part holds these jobs (the first few, and how many in all).
    Missing {
        jobs: Vec<usize>,
        count: usize,
    },
    /// A row does not match the plan's job of that index.
    Foreign {
        job: usize,
    },
}

impl fmt::Display for MergeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MergeError::NoParts => write!(f, "nothing to merge"),
            MergeError::PlanMismatch { index } => write!(
                f,
                "part {} was run with a different plan, program or scenario than part 1 (compare \
                 their plan.toml: program_hash and scenario_hash name the program and scenario)",
                index + 1
            ),
            MergeError::SplitMismatch {
                index,
                shard,
                first_index,
                first,
            } => write!(
                f,
                "part {} is shard {shard} but part {} is shard {first}: the shards of one merge \
                 split the plan the same way (K/{} for every part)",
                index + 1,
                first_index + 1,
                first.n()
            ),
            MergeError::Duplicate { job } => write!(
                f,
                "job {job} appears in two parts (a shard given twice, or shards that overlap)"
            ),
            MergeError::Missing { jobs, count } => {
                let list: Vec<String> = jobs.iter().map(|j| j.to_string()).collect();
                write!(
                    f,
                    "{count} job(s) missing from every part (first: {}); is a shard absent?",
                    list.join(", ")
                )
            }
            MergeError::Foreign { job } => write!(
                f,
                "job {job} does not match the plan's job of that index (condition, run or seed differ)"
            ),
        }
    }
}

impl std::error::Error for MergeError {}

/// Combine shard results into the results of the whole plan: the plans must match and every
/// job must appear exactly once.
pub fn merge(parts: &[Results]) -> Result<Results, MergeError> {
    let first = parts.first().ok_or(MergeError::NoParts)?;
    if let Some(index) = parts.iter().position(|p| p.plan != first.plan) {
        return Err(MergeError::PlanMismatch { index });
    }
    let mut split: Option<(usize, Shard)> = None;
    for (index, p) in parts.iter().enumerate() {
        let Some(shard) = p.shard else { continue };
        match split {
            None => split = Some((index, shard)),
            Some((first_index, first)) if first.n() != shard.n() => {
                return Err(MergeError::SplitMismatch {
                    index,
                    shard,
                    first_index,
                    first,
                })
            }
            Some(_) => {}
        }
    }
    let expected = jobs(&first.plan);
    let mut slots: Vec<Option<JobResult>> = vec![None; expected.len()];
    for part in parts {
        for r in &part.runs {
            let job = expected
                .get(r.job)
                .ok_or(MergeError::Foreign { job: r.job })?;
            let o = &r.outcome;
            if o.condition != job.condition || o.run != job.run || o.seed != job.seed {
                return Err(MergeError::Foreign { job: r.job });
            }
            let slot = &mut slots[r.job];
            if slot.is_some() {
                return Err(MergeError::Duplicate { job: r.job });
            }
            *slot = Some(r.clone());
        }
    }
    let missing: Vec<usize> = slots
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(i, _)| i)
        .collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing {
            count: missing.len(),
            jobs: missing.into_iter().take(8).collect(),
        });
    }
    Ok(Results {
        plan: first.plan.clone(),
        shard: None,
        runs: slots.into_iter().flatten().collect(),
    })
}
