//! The experiment's real [`Runner`]: one condition of the grid as a team run on the simulator
//! (rules TEAM-9..TEAM-11 of `docs/spec.md`).
//!
//! Owns the mapping from a [`Condition`] to a team run: which lowered module (one per
//! localization strategy), which layout, how many robots, the cap, and how the world's
//! metrics become a [`RunOutcome`]. Must not know how programs are compiled (the command line
//! lowers the program once per strategy with `Localization::param_overrides`) nor how
//! outcomes are aggregated (the rest of `experiment`).

use super::{Condition, Layout, Localization, RunOutcome, Runner};
use crate::sim::{self, BindError, Scenario};
use crate::team::{run_team, TeamConfig};
use crate::trace::NoTrace;
use mindart_lang::ir::Module;

/// Runs conditions on the simulator.
pub struct SimRunner {
    modules: Vec<(Localization, Module)>,
    scenario: Scenario,
    cap_ms: u32,
    dt_ms: Option<u32>,
}

/// Why a [`SimRunner`] cannot run a plan.
#[derive(Clone, Debug, PartialEq)]
pub enum SimRunnerError {
    /// The plan asks for a strategy no module was lowered for.
    MissingModule(Localization),
    /// A module's platform does not bind to the simulator.
    Bind(Localization, BindError),
}

impl std::fmt::Display for SimRunnerError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SimRunnerError::MissingModule(l) => {
                write!(f, "no program was lowered for localization `{l}`")
            }
            SimRunnerError::Bind(l, e) => write!(f, "localization `{l}`: {e}"),
        }
    }
}

impl std::error::Error for SimRunnerError {}

fn sim_layout(l: Layout) -> sim::Layout {
    match l {
        Layout::Uniform => sim::Layout::Uniform,
        Layout::Clumped => sim::Layout::Clumped,
    }
}

impl SimRunner {
    /// `targets` overrides the scenario's target count (the plan's figure wins). The cap is
    /// in simulated seconds; negative or NaN caps run nothing, huge ones saturate.
    pub fn new(
        modules: Vec<(Localization, Module)>,
        scenario: Scenario,
        cap_s: f64,
        targets: u32,
    ) -> Self {
        let mut scenario = scenario;
        scenario.targets.count = targets as usize;
        let cap_ms = if cap_s.is_finite() && cap_s > 0.0 {
            (cap_s * 1000.0).round().min(f64::from(u32::MAX)) as u32
        } else {
            0
        };
        SimRunner {
            modules,
            scenario,
            cap_ms,
            dt_ms: None,
        }
    }

    /// Run with another tick length (D-1's `dt`; the module's tick by default).
    pub fn with_dt_ms(mut self, dt_ms: u32) -> Self {
        self.dt_ms = Some(dt_ms.max(1));
        self
    }

    /// Check, before a sweep, that every strategy of `strategies` has a module and that each
    /// binds to the simulator, so no run of the sweep can fail.
    pub fn validate(&self, strategies: &[Localization]) -> Result<(), SimRunnerError> {
        for &l in strategies {
            let m = self.module(l).ok_or(SimRunnerError::MissingModule(l))?;
            sim::World::bind(&m.platform).map_err(|e| SimRunnerError::Bind(l, e))?;
        }
        Ok(())
    }

    fn module(&self, l: Localization) -> Option<&Module> {
        self.modules.iter().find(|(k, _)| *k == l).map(|(_, m)| m)
    }

    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }
}

impl Runner for SimRunner {
    /// TEAM-10: a run is a pure function of (condition, seed) and the runner's modules and
    /// scenario. A strategy without a module, or a platform that does not bind, gives a run
    /// censored at time 0 with nothing returned ([`SimRunner::validate`] rules both out).
    fn run(&self, condition: &Condition, run: u32, seed: u64) -> RunOutcome {
        let empty = RunOutcome {
            condition: *condition,
            run,
            seed,
            last_return_s: None,
            returned: 0,
            drop_to_grab_s: Vec::new(),
            collisions: 0,
            sim_time_s: 0.0,
        };
        let Some(module) = self.module(condition.localization) else {
            return empty;
        };
        let cfg = TeamConfig {
            robots: condition.robots as usize,
            layout: sim_layout(condition.layout),
            seed,
            until_ms: self.cap_ms,
            dt_ms: self.dt_ms,
            record_paths: false,
        };
        let Ok(team) = run_team(module, &self.scenario, &cfg, &mut NoTrace) else {
            return empty;
        };
        let r = team.report;
        RunOutcome {
            condition: *condition,
            run,
            seed,
            last_return_s: r.last_return_s,
            returned: r.returned as u32,
            drop_to_grab_s: r.drop_to_grab_s,
            collisions: u64::from(r.collisions),
            sim_time_s: r.sim_time_s,
        }
    }
}
