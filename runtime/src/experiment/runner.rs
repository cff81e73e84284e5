//! The experiment's real [`Runner`]: one condition of the grid as a team run on the simulator
//! (rules TEAM-9..TEAM-11 of `docs/spec.md`).
//!
//! Owns the mapping from a [`Condition`] to a team run: which lowered module (one per
//! localization strategy), which layout, how many robots, the cap, and how the world's
//! metrics become a [`RunOutcome`]. Must not know how programs are compiled (the command line
//! lowers the program once per strategy with `Localization::param_overrides`) nor how
//! outcomes are aggregated (the rest of `experiment`).

use super::{
    Condition, Layout, Localization, Milestone, MilestoneKind, Places, RunOutcome, Runner,
    PLACE_MARGIN_M,
};
use crate::sim::{self, BindError, Scenario, World, WorldEvent};
use crate::team::{Team, TeamConfig};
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
            collisions_at: Places::default(),
            timeline: Vec::new(),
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
        let Ok(mut team) = Team::new(module, &self.scenario, &cfg) else {
            return empty;
        };
        team.keep_events(true);
        let mut log = Log::new(team.world(), condition.layout);
        while !team.done() {
            team.tick(&mut NoTrace);
            for ev in team.take_events() {
                log.record(ev, team.world());
            }
        }
        let r = team.finish().report;
        RunOutcome {
            condition: *condition,
            run,
            seed,
            last_return_s: r.last_return_s,
            returned: r.returned as u32,
            drop_to_grab_s: r.drop_to_grab_s,
            collisions: u64::from(r.collisions),
            sim_time_s: r.sim_time_s,
            collisions_at: log.places,
            timeline: log.timeline,
        }
    }
}

/// What a run's world events add to its outcome: the milestones with each robot's
/// localizations so far, and where the contacts happened.
struct Log {
    localizations: Vec<u32>,
    timeline: Vec<Milestone>,
    places: Places,
    /// The drop-off zones' centres (one, or one per landmark) and their reach.
    home: (Vec<(f64, f64)>, f64),
    /// The cache's centre and reach (clumped layouts only): the targets' mean start position.
    cache: Option<((f64, f64), f64)>,
}

impl Log {
    fn new(world: &World, layout: Layout) -> Log {
        let sc = world.scenario();
        let targets = world.targets();
        let cache = (layout == Layout::Clumped && !targets.is_empty()).then(|| {
            let n = targets.len() as f64;
            let (sx, sy) = targets
                .iter()
                .fold((0.0, 0.0), |(x, y), ((tx, ty), _)| (x + tx, y + ty));
            ((sx / n, sy / n), sc.targets.cache_radius + PLACE_MARGIN_M)
        });
        Log {
            localizations: vec![0; world.robots()],
            timeline: Vec::new(),
            places: Places::default(),
            home: (world.drop_off_zones(), sc.home.radius + PLACE_MARGIN_M),
            cache,
        }
    }

    fn milestone(&mut self, robot: usize, kind: MilestoneKind, t_ms: u32) {
        self.timeline.push(Milestone {
            robot: robot as u32,
            kind,
            t_s: f64::from(t_ms) / 1000.0,
            localizations: self.localizations.get(robot).copied().unwrap_or(0),
        });
    }

    fn record(&mut self, ev: WorldEvent, world: &World) {
        match ev {
            WorldEvent::Grab { robot, t_ms, .. } => {
                self.milestone(robot, MilestoneKind::Grab, t_ms)
            }
            WorldEvent::Returned { robot, t_ms, .. } => {
                self.milestone(robot, MilestoneKind::Return, t_ms)
            }
            WorldEvent::Localized { robot, .. } => {
                if let Some(n) = self.localizations.get_mut(robot) {
                    *n += 1;
                }
            }
            WorldEvent::Collision { a, b, .. } => {
                let (pa, pb) = (world.robot_pose(a), world.robot_pose(b));
                let mid = ((pa.0 + pb.0) / 2.0, (pa.1 + pb.1) / 2.0);
                let within = |(c, r): ((f64, f64), f64)| (mid.0 - c.0).hypot(mid.1 - c.1) <= r;
                if self.home.0.iter().any(|&c| within((c, self.home.1))) {
                    self.places.home += 1;
                } else if self.cache.is_some_and(within) {
                    self.places.cache += 1;
                } else {
                    self.places.elsewhere += 1;
                }
            }
            WorldEvent::Drop { .. } | WorldEvent::Dropout { .. } => {}
        }
    }
}
