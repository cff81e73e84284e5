//! The paper's method for its 5 s and instant rows (EXP-15): they were not run but derived
//! from the 18 s runs, "per robot, subtracting 13 s (or 18 s) for every localization before
//! each pick-up and drop-off time", and both tables recomputed. Here the same arithmetic runs
//! on each simulated 18 s run's timeline, and since those rows are also simulated, the
//! difference synthesized − simulated per cell measures the bias the paper could not.
//!
//! Owns the arithmetic and the comparison; reads [`Results`] and their timelines, and builds
//! its tables with [`super::tables`]. Knows nothing of how the runs were made.

use serde::Serialize;

use super::stats::{summarize, welch_two_sided, Welch, ALPHA};
use super::tables::Table;
use super::{jobs, Condition, JobResult, Localization, MilestoneKind, Results, RunOutcome};

/// The strategy the paper synthesized from.
pub const SOURCE: Localization = Localization::Secs18;

/// Seconds saved per localization when a run of `from` is re-timed as `to`: the difference of
/// their scan times (18 s → 5 s: 13 s; 18 s → instant: 18 s). `None` when either never scans.
pub fn saved_per_localization_s(from: Localization, to: Localization) -> Option<f64> {
    let (a, b) = (from.localize_time_ms()?, to.localize_time_ms()?);
    Some((f64::from(a) - f64::from(b)) / 1000.0)
}

/// Why the synthesis cannot be made.
#[derive(Clone, Debug, PartialEq)]
pub enum SynthesisError {
    /// The plan has no 18 s row to synthesize from, or no 5 s or instant row to compare.
    NoRows,
    /// A run's timeline does not account for its returns (a `runs.csv` of an older version,
    /// which recorded no timeline).
    NoTimeline { condition: Condition, run: u32 },
}

impl std::fmt::Display for SynthesisError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SynthesisError::NoRows => write!(
                f,
                "the synthesis needs the 18s row and a 5s or instant row in the plan's \
                 `localization`"
            ),
            SynthesisError::NoTimeline { condition, run } => write!(
                f,
                "run {run} of ({condition}) has no timeline of grabs and returns to re-time \
                 (written by an older mindartc?); rerun the plan"
            ),
        }
    }
}

impl std::error::Error for SynthesisError {}

/// One run re-timed as the paper did: every grab and return of robot r at time t moves to
/// t − saved × (r's localizations by then). Table 1's value is the latest re-timed return
/// (none for a censored run: what it would have returned is unknown); Table 2's intervals
/// pair each robot's return with its own next grab, as the world does. The timeline keeps
/// the re-timed milestones.
pub fn retime(o: &RunOutcome, saved_s: f64, to: Localization) -> RunOutcome {
    let at = |t: f64, locs: u32| t - saved_s * f64::from(locs);
    let robots = o
        .timeline
        .iter()
        .map(|m| m.robot as usize + 1)
        .max()
        .unwrap_or(0);
    let mut pending: Vec<Option<f64>> = vec![None; robots];
    let mut drop_to_grab_s = Vec::new();
    let mut latest_return: Option<f64> = None;
    let mut timeline = Vec::with_capacity(o.timeline.len());
    for m in &o.timeline {
        let t = at(m.t_s, m.localizations);
        let slot = &mut pending[m.robot as usize];
        match m.kind {
            MilestoneKind::Return => {
                *slot = Some(t);
                latest_return = Some(latest_return.map_or(t, |l: f64| l.max(t)));
            }
            MilestoneKind::Grab => {
                if let Some(r) = slot.take() {
                    drop_to_grab_s.push(t - r);
                }
            }
        }
        timeline.push(super::Milestone { t_s: t, ..*m });
    }
    let last_return_s = if o.censored() { None } else { latest_return };
    RunOutcome {
        condition: Condition {
            localization: to,
            ..o.condition
        },
        last_return_s,
        drop_to_grab_s,
        sim_time_s: last_return_s.unwrap_or(o.sim_time_s),
        timeline,
        ..o.clone()
    }
}

/// The results the paper would have tabled: every simulated row but the synthesized ones as
/// run, and each 5 s and instant row of the plan replaced by the re-timed 18 s runs of its
/// column (run k of the 18 s cell becomes run k of the synthesized cell, keeping its seed).
pub fn synthesize(results: &Results) -> Result<Results, SynthesisError> {
    let plan = &results.plan;
    let targets: Vec<Localization> = plan
        .localization
        .iter()
        .copied()
        .filter(|&l| l != SOURCE && saved_per_localization_s(SOURCE, l).is_some())
        .collect();
    if !plan.localization.contains(&SOURCE) || targets.is_empty() {
        return Err(SynthesisError::NoRows);
    }
    let index = jobs(plan);
    let mut runs: Vec<JobResult> = results
        .runs
        .iter()
        .filter(|r| !targets.contains(&r.outcome.condition.localization))
        .cloned()
        .collect();
    for r in &results.runs {
        let o = &r.outcome;
        if o.condition.localization != SOURCE {
            continue;
        }
        let returns = o
            .timeline
            .iter()
            .filter(|m| m.kind == MilestoneKind::Return)
            .count();
        if returns != o.returned as usize {
            return Err(SynthesisError::NoTimeline {
                condition: o.condition,
                run: o.run,
            });
        }
        for &to in &targets {
            let saved = saved_per_localization_s(SOURCE, to).unwrap_or(0.0);
            let outcome = retime(o, saved, to);
            let job = index
                .iter()
                .find(|j| j.condition == outcome.condition && j.run == o.run)
                .map_or(r.job, |j| j.index);
            runs.push(JobResult { job, outcome });
        }
    }
    runs.sort_by_key(|r| r.job);
    Ok(Results {
        plan: plan.clone(),
        shard: results.shard,
        runs,
    })
}

/// Both tables of the synthesized results, titled and footed as such.
pub fn synthesized_tables(results: &Results) -> Result<(Table, Table), SynthesisError> {
    let synth = synthesize(results)?;
    let mark = |mut t: Table| {
        t.title = format!("{} — 5s and instant synthesized from the 18s runs", t.title);
        if let Some(line) = t.footer.get_mut(1) {
            *line = "[ ] the paper's figure (mean of 5 real runs; * its star). Rows 5s and instant \
                     synthesized as the paper did: each 18s run re-timed, per robot, 13 s (5s) or \
                     18 s (instant) off every pick-up and drop-off for each localization before it."
                .to_string();
        }
        t
    };
    Ok((mark(synth.table1()), mark(synth.table2())))
}

/// A synthesized cell beside the simulated one.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Difference {
    pub table: u8,
    pub localization: Localization,
    pub layout: super::Layout,
    pub robots: u32,
    pub simulated: Option<f64>,
    pub synthesized: Option<f64>,
    /// synthesized − simulated, seconds.
    pub difference: Option<f64>,
    /// The difference over the simulated mean.
    pub relative: Option<f64>,
    /// Two-sided Welch test, synthesized against simulated (independent runs: the
    /// synthesized cell's runs are the 18 s cell's seeds).
    pub test: Option<Welch>,
    /// p < 0.05: the synthesis is biased here beyond the runs' noise.
    pub significant: bool,
}

fn value(table: u8, o: &RunOutcome) -> Option<f64> {
    if table == 1 {
        o.last_return_s
    } else {
        o.mean_drop_to_grab_s()
    }
}

/// Per synthesized cell of both tables: synthesized − simulated, with a two-sided test.
pub fn differences(results: &Results) -> Result<Vec<Difference>, SynthesisError> {
    let synth = synthesize(results)?;
    let plan = &results.plan;
    let mut out = Vec::new();
    for table in [1u8, 2] {
        for &localization in &plan.localization {
            if localization == SOURCE || saved_per_localization_s(SOURCE, localization).is_none() {
                continue;
            }
            for &layout in &plan.layouts {
                for &robots in &plan.robots {
                    let c = Condition {
                        robots,
                        layout,
                        localization,
                    };
                    let sim: Vec<f64> = results
                        .outcomes_of(&c)
                        .filter_map(|o| value(table, o))
                        .collect();
                    let syn: Vec<f64> = synth
                        .outcomes_of(&c)
                        .filter_map(|o| value(table, o))
                        .collect();
                    let (a, b) = (summarize(&sim).mean, summarize(&syn).mean);
                    let difference = a.zip(b).map(|(a, b)| b - a);
                    let test = welch_two_sided(&syn, &sim);
                    out.push(Difference {
                        table,
                        localization,
                        layout,
                        robots,
                        simulated: a,
                        synthesized: b,
                        difference,
                        relative: difference
                            .zip(a)
                            .and_then(|(d, a)| (a != 0.0).then(|| d / a)),
                        significant: test.is_some_and(|w| w.p < ALPHA),
                        test,
                    });
                }
            }
        }
    }
    Ok(out)
}

/// The differences as text: one line per cell, then how many are significant.
pub fn render_differences(diffs: &[Difference]) -> String {
    let mut s = String::from(
        "Synthesized minus simulated (the synthesis' bias; two-sided Welch, * p < 0.05):\n\n\
         table | localization | layout  | robots | simulated | synthesized | difference |  p\n\
         ------+--------------+---------+--------+-----------+-------------+------------+-------\n",
    );
    let num = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.0}"));
    for d in diffs {
        s.push_str(&format!(
            "{:>5} | {:<12} | {:<7} | {:>6} | {:>9} | {:>11} | {:>10} | {}\n",
            d.table,
            d.localization.as_str(),
            d.layout.as_str(),
            d.robots,
            num(d.simulated),
            num(d.synthesized),
            match (d.difference, d.relative) {
                (Some(v), Some(r)) => format!("{v:+.0} ({:+.0}%)", r * 100.0),
                (v, _) => num(v),
            },
            d.test.map_or_else(
                || "n/a".to_string(),
                |w| format!("{:.4}{}", w.p, if d.significant { "*" } else { "" })
            ),
        ));
    }
    let n = diffs.iter().filter(|d| d.significant).count();
    s.push_str(&format!(
        "\n{n} of {} synthesized cells differ significantly from the simulated ones.\n",
        diffs.len()
    ));
    s
}

#[cfg(test)]
mod tests {
    //! EXP-15: the synthesis arithmetic on a hand-made run.
    use super::*;
    use crate::experiment::{Layout, Milestone, Places};

    fn m(robot: u32, kind: MilestoneKind, t_s: f64, localizations: u32) -> Milestone {
        Milestone {
            robot,
            kind,
            t_s,
            localizations,
        }
    }

    /// Two robots; robot 0 localizes once before its first grab and twice more before its
    /// return, robot 1 never.
    fn hand_made() -> RunOutcome {
        use MilestoneKind::{Grab, Return};
        RunOutcome {
            condition: Condition {
                robots: 2,
                layout: Layout::Clumped,
                localization: Localization::Secs18,
            },
            run: 0,
            seed: 7,
            last_return_s: Some(300.0),
            returned: 3,
            drop_to_grab_s: vec![60.0, 50.0],
            collisions: 0,
            sim_time_s: 300.0,
            collisions_at: Places::default(),
            timeline: vec![
                m(0, Grab, 40.0, 1),
                m(1, Grab, 50.0, 0),
                m(1, Return, 100.0, 0),
                m(0, Return, 140.0, 3),
                m(1, Grab, 160.0, 0),
                m(0, Grab, 190.0, 4),
                m(1, Return, 250.0, 0),
                m(0, Return, 300.0, 5),
            ],
        }
    }

    #[test]
    fn exp15_saved_time_per_localization() {
        let s = |to| saved_per_localization_s(Localization::Secs18, to);
        assert_eq!(s(Localization::Secs5), Some(13.0));
        assert_eq!(s(Localization::Instant), Some(18.0));
        assert_eq!(s(Localization::None), None);
    }

    #[test]
    fn exp15_retime_subtracts_per_robot_localizations() {
        let o = hand_made();
        let same = retime(&o, 0.0, Localization::Secs18);
        assert_eq!(same.last_return_s, o.last_return_s);
        assert_eq!(
            same.drop_to_grab_s, o.drop_to_grab_s,
            "pairs as the world does"
        );
        let five = retime(&o, 13.0, Localization::Secs5);
        assert_eq!(five.condition.localization, Localization::Secs5);
        // Robot 0's last return: 300 − 13·5 = 235; robot 1's: 250. The latest is robot 1's.
        assert_eq!(five.last_return_s, Some(250.0));
        // Robot 1 never localized: 160 − 100 = 60; robot 0: (190 − 52) − (140 − 39) = 37.
        assert_eq!(five.drop_to_grab_s, vec![60.0, 37.0]);
        let instant = retime(&o, 18.0, Localization::Instant);
        assert_eq!(instant.last_return_s, Some(250.0));
        assert_eq!(instant.drop_to_grab_s, vec![60.0, 50.0 - 18.0]);
        assert_eq!(instant.timeline[0].t_s, 22.0);
    }

    #[test]
    fn exp15_censored_run_stays_censored() {
        let mut o = hand_made();
        o.last_return_s = None;
        let five = retime(&o, 13.0, Localization::Secs5);
        assert_eq!(five.last_return_s, None);
        assert_eq!(five.sim_time_s, o.sim_time_s);
        assert_eq!(
            five.drop_to_grab_s.len(),
            2,
            "completed intervals still count"
        );
    }
}
