//! The runs of a plan for any program: each condition's lowered module and scenario, a team
//! run per job, and the metrics a run yields (EXP-23): the built-ins every program has (time
//! per state, starts and blocking per behavior, deadline misses, distance), the target
//! metrics, and the final values of the vars the plan names.
//!
//! Owns the metric names and how a `TeamReport` becomes a row of numbers. Must not compile
//! programs nor write files.

use super::{Job, StudyPlan};
use crate::sim::{BindError, Scenario, World};
use crate::team::{commands_gripper, run_team, TeamConfig, TeamReport};
use crate::trace::NoTrace;
use mindart_lang::ir::Module;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// One condition, ready to run: its module (the program with the condition's params) and
/// scenario (with its scenario keys).
pub struct Cell {
    pub module: Module,
    pub scenario: Scenario,
}

/// A run's metrics, in [`StudyRunner::metric_names`] order; `None` where a metric has no
/// value in that run (no last return when a target is left, no drop-to-grab interval).
pub type Row = Vec<Option<f64>>;

/// Runs the jobs of a plan.
pub struct StudyRunner {
    cells: Vec<Cell>,
    cap_ms: u32,
    metrics: Vec<String>,
    vars: Vec<usize>,
    /// Whether the target metrics are columns.
    targets: bool,
}

/// Why a plan cannot run.
#[derive(Debug)]
pub enum StudyError {
    /// A condition's platform does not bind to the simulator.
    Bind(String, BindError),
    /// A var named in `vars` is not one of the program's.
    UnknownVar(String, Vec<String>),
    /// The conditions' modules differ in states, behaviors or vars (a param cannot change
    /// them, so this is a bug worth reporting rather than a mixed table).
    Shape(String),
}

impl std::fmt::Display for StudyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StudyError::Bind(c, e) => write!(f, "condition `{c}`: {e}"),
            StudyError::UnknownVar(v, known) => write!(
                f,
                "`vars`: the program has no var `{v}` (its vars: {})",
                if known.is_empty() {
                    "none".to_string()
                } else {
                    known.join(", ")
                }
            ),
            StudyError::Shape(c) => write!(
                f,
                "condition `{c}` lowers to other states, behaviors or vars than the first"
            ),
        }
    }
}

impl std::error::Error for StudyError {}

/// The target metrics, for programs that command the `gripper` (TEAM-8's `forager`).
const TARGET_METRICS: [&str; 5] = [
    "returned",
    "all_returned",
    "last_return_s",
    "drop_to_grab_s",
    "localizations_ok",
];

/// The metrics every program has.
const COMMON_METRICS: [&str; 6] = [
    "collisions",
    "wall_contacts",
    "distance_m",
    "deadline_misses",
    "deaths",
    "sim_time_s",
];

/// The metric names for a module: the target metrics if it commands the gripper, the common
/// ones, then per state, per behavior, per named var.
pub fn metric_names(module: &Module, vars: &[String]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    if commands_gripper(module) {
        names.extend(TARGET_METRICS.iter().map(|s| s.to_string()));
    }
    names.extend(COMMON_METRICS.iter().map(|s| s.to_string()));
    for s in &module.states {
        names.push(format!("state_s.{}", s.name));
    }
    for s in &module.states {
        for b in &s.behaviors {
            names.push(format!("starts.{}.{}", s.name, b.name));
        }
    }
    for s in &module.states {
        for b in &s.behaviors {
            names.push(format!("blocked_ms.{}.{}", s.name, b.name));
        }
    }
    for v in vars {
        names.push(format!("var.{v}"));
    }
    names
}

impl StudyRunner {
    /// Check that every cell binds, that the cells agree in shape, and that `vars` are the
    /// program's. `cells` are in the plan's condition order.
    pub fn new(plan: &StudyPlan, cells: Vec<Cell>) -> Result<StudyRunner, StudyError> {
        let shape = |m: &Module| {
            (
                m.states
                    .iter()
                    .map(|s| {
                        (
                            s.name.clone(),
                            s.behaviors
                                .iter()
                                .map(|b| b.name.clone())
                                .collect::<Vec<_>>(),
                        )
                    })
                    .collect::<Vec<_>>(),
                m.vars.iter().map(|v| v.name.clone()).collect::<Vec<_>>(),
            )
        };
        let Some(first) = cells.first() else {
            return Err(StudyError::Shape("(none)".into()));
        };
        let first_shape = shape(&first.module);
        for (cell, cond) in cells.iter().zip(&plan.conditions) {
            World::bind(&cell.module.platform)
                .map_err(|e| StudyError::Bind(cond.name.clone(), e))?;
            if shape(&cell.module) != first_shape {
                return Err(StudyError::Shape(cond.name.clone()));
            }
        }
        let known: Vec<String> = first.module.vars.iter().map(|v| v.name.clone()).collect();
        let mut vars = Vec::new();
        for v in &plan.vars {
            match known.iter().position(|k| k == v) {
                Some(i) => vars.push(i),
                None => return Err(StudyError::UnknownVar(v.clone(), known)),
            }
        }
        let metrics = metric_names(&first.module, &plan.vars);
        let cap_ms = (plan.cap_s * 1000.0)
            .round()
            .clamp(0.0, f64::from(u32::MAX)) as u32;
        let targets = commands_gripper(&first.module);
        Ok(StudyRunner {
            cells,
            cap_ms,
            metrics,
            vars,
            targets,
        })
    }

    pub fn metric_names(&self) -> &[String] {
        &self.metrics
    }

    /// One job's team run and its metrics. A pure function of the job (TEAM-7).
    pub fn run(&self, job: &Job) -> Row {
        let Some(cell) = self.cells.get(job.condition) else {
            return vec![None; self.metrics.len()];
        };
        let cfg = TeamConfig {
            robots: cell.scenario.robots.count.max(1),
            layout: cell.scenario.targets.layout,
            seed: job.seed,
            until_ms: self.cap_ms,
            dt_ms: None,
            record_paths: false,
        };
        match run_team(&cell.module, &cell.scenario, &cfg, &mut NoTrace) {
            Ok(team) => self.row(&team.report),
            // `new` checked the binding: unreachable in practice, and a row of blanks if not.
            Err(_) => vec![None; self.metrics.len()],
        }
    }

    fn row(&self, r: &TeamReport) -> Row {
        let f = |x: u64| Some(x as f64);
        let mut row: Row = Vec::with_capacity(self.metrics.len());
        if self.targets {
            row.extend([
                f(r.returned as u64),
                Some(if r.all_returned { 1.0 } else { 0.0 }),
                r.last_return_s,
                r.mean_drop_to_grab_s,
                f(u64::from(r.localizations_ok)),
            ]);
        }
        row.extend([
            f(u64::from(r.collisions)),
            f(u64::from(r.wall_contacts)),
            r.distance.as_ref().map(|d| d.mean),
            f(r.deadline_misses),
            f(r.deaths as u64),
            Some(r.sim_time_s),
        ]);
        row.extend(
            r.states
                .iter()
                .map(|s| s.per_robot_s.as_ref().map(|d| d.mean)),
        );
        row.extend(r.blocking.iter().map(|b| f(b.starts)));
        row.extend(r.blocking.iter().map(|b| f(b.total_blocked_ms)));
        // From the team's summary of each var, not per robot: large teams list no robots.
        for &v in &self.vars {
            row.push(r.vars.get(v).and_then(|fin| match &fin.numeric {
                Some(d) => Some(d.mean),
                None => {
                    let total: usize = fin.values.iter().map(|(_, n)| n).sum();
                    let yes: usize = fin
                        .values
                        .iter()
                        .filter(|(x, _)| *x == serde_json::Value::Bool(true))
                        .map(|(_, n)| n)
                        .sum();
                    let bools = fin.values.iter().all(|(x, _)| x.is_boolean());
                    (bools && total > 0).then(|| yes as f64 / total as f64)
                }
            }));
        }
        row
    }

    /// Run `jobs` on `threads` threads (0: one per core), calling `done(job, row)` as each
    /// finishes (from any thread) and `progress(done, total)`. Rows come back in job order.
    pub fn execute(
        &self,
        jobs: &[Job],
        threads: usize,
        done: &(dyn Fn(&Job, &Row) + Sync),
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Vec<(Job, Row)> {
        let total = jobs.len();
        let count = AtomicUsize::new(0);
        progress(0, total);
        let one = |job: &Job| {
            let row = self.run(job);
            done(job, &row);
            progress(count.fetch_add(1, Ordering::Relaxed) + 1, total);
            (*job, row)
        };
        match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
            Ok(pool) => pool.install(|| jobs.par_iter().map(one).collect()),
            Err(_) => jobs.iter().map(one).collect(),
        }
    }
}
