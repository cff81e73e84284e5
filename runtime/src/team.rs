//! Team runs: N robots, each running its own [`Interp`] of one lowered module on its own body
//! in one simulated [`World`], tick by tick (rules TEAM-1..TEAM-8 of `docs/spec.md`), and
//! the report `mindartc run` prints: the paper's metrics plus the blocking each behavior saw.
//!
//! Owns the order of a tick across robots, the merge of world events into the trace, the stop
//! condition and the report. Must not know how a behavior is scheduled (the interpreter's
//! business) nor how a sensor or op is simulated (the world's); it reaches both only through
//! their public APIs, and the analysis only through its plain data (bounds to print).

use crate::interp::Interp;
use crate::observe::ProgramObserver;
use crate::sim::{BindError, Binding, Layout, Scenario, World, WorldEvent};
use crate::summary::{summarize, Dist, RobotSummary, RunFacts, StateTime, VarFinal};
use crate::trace::{header_tables, rounded_pose, Event, TraceSink};
use mindart_lang::analysis::Analysis;
use mindart_lang::ir::{Bound, Module};
use serde::Serialize;
use std::fmt::Write as _;

/// How one team run is set up (the scenario gives the world's figures).
#[derive(Clone, Debug, PartialEq)]
pub struct TeamConfig {
    /// Team size (at least 1; 0 is run as 1, as the world does).
    pub robots: usize,
    pub layout: Layout,
    /// Master seed: the layout, the starts and every robot's camera, dropout and program
    /// streams derive from (seed, robot, stream) (TEAM-7).
    pub seed: u64,
    /// Simulated-time cap, ms: the run stops here if some target is not home.
    pub until_ms: u32,
    /// Tick length, ms (D-1's `dt`); `None`: the module's tick (`Module::tick_ms`, rule
    /// H-time), the one its blocking bounds are counted in.
    pub dt_ms: Option<u32>,
    /// Keep each robot's path for the SVG (costs memory on long or large runs).
    pub record_paths: bool,
}

impl Default for TeamConfig {
    fn default() -> Self {
        TeamConfig {
            robots: 1,
            layout: Layout::Uniform,
            seed: 0,
            until_ms: 3_600_000,
            dt_ms: None,
            record_paths: false,
        }
    }
}

/// The finished run: its report, and the world as it ended (targets, paths) for the SVG.
pub struct TeamRun {
    pub report: TeamReport,
    pub world: World,
}

/// Blocking one behavior saw, summed over the team (rule D-20 measured; H-block bounded).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BlockingRow {
    pub state: String,
    pub behavior: String,
    pub priority: u32,
    /// Ticks it waited while lower-priority work ran, summed over robots, ms.
    pub total_blocked_ms: u64,
    /// The longest blocking within one activation, over all robots, ms.
    pub longest_episode_ms: u64,
    /// Starts later than the behavior's `deadline`, summed over robots.
    pub deadline_misses: u64,
    pub starts: u64,
    /// Starts per robot.
    pub starts_per_robot: Option<Dist>,
    /// The analysis' B(H) in ms (`None`: not attached, or unbounded: see `bound_unbounded`).
    pub bound_ms: Option<u64>,
    pub bound_unbounded: bool,
}

/// What `mindartc run` reports, for any program (TEAM-8): time per state, behavior starts,
/// blocking and deadline misses, final var values, per robot and over the team; and the
/// paper's Table 1 and 2 metrics, which [`TeamReport::forager`] says apply.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TeamReport {
    /// The program's and platform's names.
    pub program: String,
    pub platform: String,
    pub robots: usize,
    pub layout: String,
    pub seed: u64,
    /// Per target: when it reached home, seconds (`None`: not returned).
    pub return_times_s: Vec<Option<f64>>,
    /// When the last target reached home (Table 1); `None` unless every target is home.
    pub last_return_s: Option<f64>,
    pub returned: usize,
    pub targets: usize,
    /// Each interval from a robot's return of a target to its own next grab, seconds.
    pub drop_to_grab_s: Vec<f64>,
    /// Their mean (Table 2); `None` when there is none.
    pub mean_drop_to_grab_s: Option<f64>,
    pub grabs: u32,
    pub drops: u32,
    /// Robot-robot contact episodes (interference).
    pub collisions: u32,
    pub wall_contacts: u32,
    /// Metres driven, per robot.
    pub distance_m: Vec<f64>,
    pub localizations_tried: u32,
    pub localizations_ok: u32,
    /// Per (state, behavior), in state then source order.
    pub blocking: Vec<BlockingRow>,
    pub ticks: u64,
    /// Program ticks actually run (dead robots do not tick).
    pub robot_ticks: u64,
    pub sim_time_s: f64,
    pub all_returned: bool,
    /// Whether the target metrics apply: the program commands the `gripper`, or some robot
    /// grabbed a target. The text report shows them only then; JSON always has them.
    pub forager: bool,
    /// Robots that died (scenario `faults.deaths`) before the run ended.
    pub deaths: usize,
    /// Deadline misses over every behavior and robot.
    pub deadline_misses: u64,
    /// Per state: time current, summed and per robot, and robots that ended in it.
    pub states: Vec<StateTime>,
    /// Per var: its final values over the team.
    pub vars: Vec<VarFinal>,
    /// Distance driven per robot, summarized.
    pub distance: Option<Dist>,
    /// Return times of the returned targets, summarized.
    pub return_time: Option<Dist>,
    /// Each robot at the end, for teams of at most [`PER_ROBOT_RECORDS`] robots (the text
    /// report lists them for teams of at most [`PER_ROBOT_LINES`]); larger teams have only
    /// the aggregates, so a report stays small at a million robots.
    pub per_robot: Vec<RobotSummary>,
}

/// Teams up to this size get a per-robot record in the report (and its JSON).
pub const PER_ROBOT_RECORDS: usize = 10_000;

/// Teams up to this size get one line per robot in the text report; larger teams only the
/// aggregates (the JSON keeps every robot).
pub const PER_ROBOT_LINES: usize = 8;

/// Runs with up to this many targets list every return time in the text report.
pub const TARGET_LIST_LINES: usize = 20;

/// A team run in progress, one tick at a time (what [`run_team`] loops over; benches and
/// tools that watch the world between ticks drive it directly).
pub struct Team<'m> {
    module: &'m Module,
    cfg: TeamConfig,
    binding: Binding,
    world: World,
    programs: Vec<Interp<'m>>,
    dt_ms: u32,
    now_ms: u32,
    ticks: u64,
    robot_ticks: u64,
    /// Poses go to the trace every this many ticks (at least 1).
    trace_every: u64,
    next_poses_tick: u64,
    /// Scenario deaths of this team's robots, by time: (at_ms, robot); `next_death` is the
    /// first not yet reached.
    deaths: Vec<(u32, usize)>,
    next_death: usize,
    /// `state_ms[r * states + s]`: robot r's time in state s, ms (one add per robot-tick).
    state_ms: Vec<u32>,
    nstates: usize,
    /// TEAM-5b: what the trace has been told of the programs, when its sink observes them.
    observer: Option<ProgramObserver>,
    /// The world's events since the last [`Team::take_events`], when kept (`keep_events`):
    /// the experiment's runner reads grabs, returns, localizations and contacts from them.
    kept_events: Option<Vec<WorldEvent>>,
}

impl<'m> Team<'m> {
    /// Bind the platform (TEAM-4) and build the world and one program per robot.
    pub fn new(
        module: &'m Module,
        scenario: &Scenario,
        cfg: &TeamConfig,
    ) -> Result<Self, BindError> {
        let binding = World::bind(&module.platform)?;
        let mut world = World::new(scenario, cfg.robots, cfg.layout, cfg.seed);
        world.set_path_recording(cfg.record_paths);
        // Clones of one program share its layout (what never changes), so a large team keeps
        // one copy of it in cache.
        let programs = vec![Interp::new(module); world.robots()];
        let mut deaths: Vec<(u32, usize)> = scenario
            .faults
            .deaths
            .iter()
            .filter(|d| d.robot < world.robots())
            .map(|d| (d.at_ms, d.robot))
            .collect();
        // A robot listed twice dies at its first time (as the world has it).
        deaths.sort_unstable_by_key(|&(at, r)| (r, at));
        deaths.dedup_by_key(|d| d.1);
        deaths.sort_unstable();
        let state_ms = vec![0; programs.len() * module.states.len().max(1)];
        Ok(Team {
            module,
            cfg: cfg.clone(),
            binding,
            world,
            programs,
            // A zero tick would never advance time (TEAM-1): run it as 1 ms.
            dt_ms: cfg.dt_ms.unwrap_or(module.tick_ms).max(1),
            now_ms: 0,
            ticks: 0,
            robot_ticks: 0,
            trace_every: 1,
            next_poses_tick: 0,
            state_ms,
            nstates: module.states.len().max(1),
            deaths,
            next_death: 0,
            observer: None,
            kept_events: None,
        })
    }

    /// Keep each tick's world events for [`Team::take_events`] (off by default: a run that
    /// nobody reads them from keeps nothing).
    pub fn keep_events(&mut self, on: bool) {
        self.kept_events = on.then(Vec::new);
    }

    /// The world events kept since the last call, in the order they happened; empty unless
    /// [`Team::keep_events`] is on. Read them after each tick to see the world as they left it.
    pub fn take_events(&mut self) -> Vec<WorldEvent> {
        self.kept_events
            .as_mut()
            .map(std::mem::take)
            .unwrap_or_default()
    }

    /// Record the robots' poses in the trace every `k`-th tick (`--trace-every`; 0 is 1).
    pub fn set_trace_every(&mut self, k: u64) {
        self.trace_every = k.max(1);
    }

    /// The trace file's header record (docs/spec.md, "The trace file"): the format and its
    /// version, the run's inputs, and the tables that name the indices events carry (states,
    /// behaviors per state, sensors, actuators, ops, devices, vars), so a reader needs
    /// nothing else to replay the run. The command line adds the program's and scenario's
    /// path and content hash.
    pub fn trace_header(&self) -> serde_json::Value {
        let m = self.module;
        let sc = self.world.scenario();
        let xy = |q: (f64, f64)| [q.0, q.1];
        let landmarks: Vec<serde_json::Value> = self
            .world
            .landmark_positions()
            .iter()
            .zip(sc.landmarks.colors)
            .map(|(q, c)| {
                serde_json::json!({
                    "position": xy(*q),
                    "color": mindart_lang::types::COLORS.get(usize::from(c)).copied().unwrap_or("?"),
                })
            })
            .collect();
        let mut h = header_tables(m, self.dt_ms, self.world.robots());
        let run = serde_json::json!({
            "layout": self.cfg.layout.name(),
            "seed": self.cfg.seed,
            "until_ms": self.cfg.until_ms,
            "trace_every": self.trace_every,
            "scenario": {
                "name": sc.name,
                "arena": {
                    "origin": xy(sc.arena.origin),
                    "width": sc.arena.width,
                    "height": sc.arena.height,
                    "obstacles": sc.arena.obstacles.iter().map(|o| serde_json::json!({"min": xy(o.min), "max": xy(o.max)})).collect::<Vec<_>>(),
                },
                "home": { "position": xy(sc.home.position), "radius": sc.home.radius },
                "landmarks": landmarks,
                "robot_radius": sc.robots.radius,
                "ir_range": sc.ir.range,
                "camera": { "fov": sc.camera.fov, "max_view_distance": sc.camera.max_view_distance },
                "targets": self.world.targets().len(),
                "deaths": self.deaths.iter().map(|&(at, r)| serde_json::json!({"robot": r, "at_ms": at})).collect::<Vec<_>>(),
            },
        });
        if let (Some(h), serde_json::Value::Object(run)) = (h.as_object_mut(), run) {
            h.extend(run);
        }
        h
    }

    /// Whether the run is over (TEAM-6): every target home, or the cap reached.
    pub fn done(&self) -> bool {
        self.now_ms >= self.cfg.until_ms || self.world.all_returned()
    }

    /// One tick (TEAM-2, TEAM-3, TEAM-5): every live robot ticks its program in index order
    /// on its own port, then the world steps, then the step's world events join the trace.
    pub fn tick(&mut self, trace: &mut impl TraceSink) {
        let now = self.now_ms;
        let mut sampled = false;
        // Team events, before the programs tick: where the targets start (first tick), who
        // died since the last tick, and every pose each `trace_every`-th tick. Nothing is
        // built when the sink is off.
        while let Some(&(at, robot)) = self.deaths.get(self.next_death) {
            if at > now {
                break;
            }
            self.next_death += 1;
            if trace.enabled() {
                trace.set_robot(robot as u32);
                trace.record(at, Event::Death);
            }
        }
        if trace.enabled() {
            if self.ticks == 0 {
                for (target, (q, _)) in self.world.targets().into_iter().enumerate() {
                    let [x, y, _] = rounded_pose((q.0, q.1, 0.0));
                    trace.set_robot(0);
                    trace.record(now, Event::TargetAppear { target, x, y });
                }
            }
            if self.ticks == 0 && trace.observes() {
                let mut o = ProgramObserver::new(self.module, self.programs.len());
                for (r, p) in self.programs.iter().enumerate() {
                    o.start(now, r, p, trace);
                }
                self.observer = Some(o);
            }
            if self.ticks >= self.next_poses_tick {
                sampled = true;
                self.next_poses_tick = self.ticks + self.trace_every;
                let poses: Vec<[f64; 4]> = (0..self.world.robots())
                    .map(|r| {
                        let [x, y, h] = rounded_pose(self.world.robot_pose(r));
                        let turret = (self.world.turret_angle(r) * 1000.0).round() / 1000.0;
                        [x, y, h, turret]
                    })
                    .collect();
                trace.poses(now, &poses);
            }
        }
        for r in 0..self.programs.len() {
            // Ask for the next robot's records now: with thousands of robots they are no
            // longer in cache, and the hint lets the misses overlap this robot's work.
            if let Some(after) = self.programs.get(r + 2) {
                after.prefetch_self();
            }
            if let Some(next) = self.programs.get(r + 1) {
                next.prefetch();
                self.world.prefetch_robot(r + 1);
            }
            if !self.world.is_alive(r, now) {
                continue;
            }
            let Some(program) = self.programs.get_mut(r) else {
                break;
            };
            trace.set_robot(r as u32);
            // The tick is spent in the state it starts in (a `goto` switches at its end).
            let state = program.state();
            let mut port = self.world.port(&self.binding, r, now);
            program.tick(&mut port, now, self.dt_ms, trace);
            if let Some(o) = self.observer.as_mut().filter(|_| trace.observes()) {
                o.after_tick(now, r, program, trace);
            }
            self.robot_ticks += 1;
            if let Some(t) = self.state_ms.get_mut(r * self.nstates + state) {
                *t = t.saturating_add(self.dt_ms);
            }
        }
        if let Some(o) = self
            .observer
            .as_mut()
            .filter(|_| sampled && trace.observes())
        {
            o.programs(now, self.programs.iter(), trace);
        }
        self.world.step(now, self.dt_ms);
        let events = self.world.drain_events();
        if let Some(kept) = self.kept_events.as_mut() {
            kept.extend_from_slice(&events);
        }
        if trace.enabled() {
            for ev in events {
                record_world_event(trace, ev);
            }
        }
        self.now_ms = now.saturating_add(self.dt_ms);
        self.ticks += 1;
    }

    pub fn now_ms(&self) -> u32 {
        self.now_ms
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    /// The robots' programs, by robot index (their state and measurements).
    pub fn programs(&self) -> &[Interp<'m>] {
        &self.programs
    }

    /// The report so far (final once [`Team::done`]).
    pub fn report(&self) -> TeamReport {
        build_report(self, self.ticks, self.robot_ticks, self.now_ms)
    }

    pub fn finish(self) -> TeamRun {
        let report = self.report();
        TeamRun {
            report,
            world: self.world,
        }
    }
}

/// Run one team (TEAM-1..TEAM-6) to the first tick boundary where every target is home, or
/// to `until_ms`. Errors: the platform does not bind to the simulator.
pub fn run_team(
    module: &Module,
    scenario: &Scenario,
    cfg: &TeamConfig,
    trace: &mut impl TraceSink,
) -> Result<TeamRun, BindError> {
    let mut team = Team::new(module, scenario, cfg)?;
    while !team.done() {
        team.tick(trace);
    }
    Ok(team.finish())
}

/// TEAM-5: a world event becomes a trace line of the robot it happened to.
fn record_world_event(trace: &mut impl TraceSink, ev: WorldEvent) {
    let (robot, t_ms, event) = match ev {
        WorldEvent::Grab {
            robot,
            target,
            t_ms,
        } => (robot, t_ms, Event::Grab { target }),
        WorldEvent::Drop {
            robot,
            target,
            t_ms,
        } => (robot, t_ms, Event::Drop { target }),
        WorldEvent::Returned {
            target,
            robot,
            t_ms,
        } => (robot, t_ms, Event::Returned { target }),
        WorldEvent::Collision { a, b, t_ms } => (a, t_ms, Event::Collision { with: b }),
        WorldEvent::Localized {
            robot,
            ok,
            estimate,
            truth,
            t_ms,
        } => (
            robot,
            t_ms,
            Event::Localized {
                ok,
                estimate: estimate.map(rounded_pose),
                truth: rounded_pose(truth),
            },
        ),
        WorldEvent::Dropout { robot, what, t_ms } => (robot, t_ms, Event::Dropout { what }),
    };
    trace.set_robot(robot as u32);
    trace.record(t_ms, event);
}

fn secs(ms: u32) -> f64 {
    f64::from(ms) / 1000.0
}

/// Whether the program commands an actuator named `gripper` (the target metrics apply).
pub fn commands_gripper(module: &Module) -> bool {
    use mindart_lang::ir::Instr;
    let is_gripper = |a: usize| {
        module
            .platform
            .actuators
            .get(a)
            .is_some_and(|x| x.name == "gripper")
    };
    module.states.iter().flat_map(|s| &s.behaviors).any(|b| {
        b.code.iter().any(|i| match i {
            Instr::Command { actuator, .. } | Instr::CommandFor { actuator, .. } => {
                is_gripper(*actuator)
            }
            _ => false,
        })
    })
}

fn build_report(team: &Team<'_>, ticks: u64, robot_ticks: u64, now: u32) -> TeamReport {
    let (module, cfg, world, programs) = (team.module, &team.cfg, &team.world, &team.programs);
    let m = world.metrics();
    let mut blocking: Vec<BlockingRow> = Vec::new();
    for s in &module.states {
        for b in &s.behaviors {
            blocking.push(BlockingRow {
                state: s.name.clone(),
                behavior: b.name.clone(),
                priority: b.priority,
                total_blocked_ms: 0,
                longest_episode_ms: 0,
                deadline_misses: 0,
                starts: 0,
                starts_per_robot: None,
                bound_ms: None,
                bound_unbounded: false,
            });
        }
    }
    for p in programs {
        // `stats` is in state order then behavior order, the same order as `blocking`.
        for (row, st) in blocking.iter_mut().zip(p.stats()) {
            row.total_blocked_ms += st.blocked_ms;
            row.longest_episode_ms = row.longest_episode_ms.max(st.max_blocking_ms);
            row.deadline_misses += st.deadline_misses;
            row.starts += st.starts;
        }
    }
    let starts: Vec<Vec<u64>> = programs
        .iter()
        .map(|p| p.stats().iter().map(|st| st.starts).collect())
        .collect();
    for (i, row) in blocking.iter_mut().enumerate() {
        row.starts_per_robot = Dist::of(starts.iter().map(|s| s.get(i).map_or(0.0, |&n| n as f64)));
    }
    let mut died_ms: Vec<Option<u32>> = vec![None; programs.len()];
    for &(at, r) in &team.deaths {
        if at < now {
            if let Some(d) = died_ms.get_mut(r) {
                *d = Some(at);
            }
        }
    }
    let facts = RunFacts {
        module,
        state_ms: &team.state_ms,
        final_state: programs.iter().map(|p| p.state()).collect(),
        vars: programs
            .iter()
            .map(|p| {
                (0..module.vars.len())
                    .map(|v| p.var(v).unwrap_or(mindart_lang::ir::Value::None))
                    .collect()
            })
            .collect(),
        starts,
        misses: programs
            .iter()
            .map(|p| p.stats().iter().map(|st| st.deadline_misses).sum())
            .collect(),
        died_ms: died_ms.clone(),
        distance_m: &m.distance_m,
    };
    let (states, vars, mut per_robot) = summarize(&facts);
    if per_robot.len() > PER_ROBOT_RECORDS {
        per_robot = Vec::new();
    }
    let return_times_s: Vec<Option<f64>> = m.return_times_ms.iter().map(|t| t.map(secs)).collect();
    TeamReport {
        program: module.name.clone(),
        platform: module.platform.name.clone(),
        robots: world.robots(),
        layout: match cfg.layout {
            Layout::Uniform => "uniform".into(),
            Layout::Clumped => "clumped".into(),
        },
        seed: cfg.seed,
        return_time: Dist::of(return_times_s.iter().flatten().copied()),
        return_times_s,
        last_return_s: m.last_return_ms().map(secs),
        returned: m.returned(),
        targets: m.return_times_ms.len(),
        drop_to_grab_s: m.drop_to_grab_ms.iter().map(|&t| secs(t)).collect(),
        mean_drop_to_grab_s: m.mean_drop_to_grab_s(),
        grabs: m.grabs,
        drops: m.drops,
        collisions: m.collisions,
        wall_contacts: m.wall_contacts,
        distance: Dist::of(m.distance_m.iter().copied()),
        distance_m: m.distance_m.clone(),
        localizations_tried: m.localizations_attempted,
        localizations_ok: m.localizations_succeeded,
        deadline_misses: blocking.iter().map(|r| r.deadline_misses).sum(),
        blocking,
        ticks,
        robot_ticks,
        sim_time_s: secs(now),
        all_returned: world.all_returned(),
        forager: m.grabs > 0 || commands_gripper(module),
        deaths: died_ms.iter().flatten().count(),
        states,
        vars,
        per_robot,
    }
}

fn fmt_opt_s(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |s| format!("{s:.1} s"))
}

impl TeamReport {
    /// Put the analysis' B(H) beside each behavior's observed blocking. The analysis must be
    /// of the same module (states and behaviors are matched by position and name).
    pub fn attach_bounds(&mut self, analysis: &Analysis) {
        let facts = analysis.states.iter().flat_map(|s| {
            s.behaviors
                .iter()
                .map(move |b| (s.name.as_str(), b.name.as_str(), b.blocking))
        });
        for (row, (state, behavior, bound)) in self.blocking.iter_mut().zip(facts) {
            if row.state != state || row.behavior != behavior {
                continue;
            }
            match bound {
                Bound::Ms(ms) => row.bound_ms = Some(ms),
                Bound::Unbounded => row.bound_unbounded = true,
            }
        }
    }

    /// The human report `mindartc run` prints: what any program did (states, behaviors,
    /// vars, per robot for small teams), then the target metrics when they apply.
    pub fn render_text(&self) -> String {
        let mut s = String::new();
        let plural = |n: usize| if n == 1 { "" } else { "s" };
        let _ = writeln!(
            s,
            "{} on {}: team of {} robot{}, {} targets, seed {}",
            self.program,
            self.platform,
            self.robots,
            plural(self.robots),
            self.layout,
            self.seed
        );
        let _ = writeln!(
            s,
            "ran {:.1} s simulated ({} ticks{}){}",
            self.sim_time_s,
            self.ticks,
            if self.all_returned {
                ", every target home"
            } else {
                ", stopped at the cap"
            },
            if self.deaths > 0 {
                format!("; {} robot{} died", self.deaths, plural(self.deaths))
            } else {
                String::new()
            }
        );
        let per_robot = self.robots <= PER_ROBOT_LINES;
        let _ = writeln!(s, "time per state (s; total over robots, then per robot):");
        for st in &self.states {
            let dist = match (&st.per_robot_s, per_robot) {
                (Some(d), false) => format!("  {}", d.render(1)),
                _ => String::new(),
            };
            let _ = writeln!(
                s,
                "  {:<14} {:>10.1}  ended here: {}{}",
                st.state, st.total_s, st.final_robots, dist
            );
        }
        let _ = writeln!(
            s,
            "behaviors (all robots; blocking by lower-priority work, ms):"
        );
        let _ = writeln!(
            s,
            "  {:<14} {:<18} {:>4} {:>8} {:>10} {:>10} {:>10} {:>7}",
            "state", "behavior", "prio", "starts", "blocked", "longest", "bound", "misses"
        );
        for r in &self.blocking {
            let bound = match (r.bound_ms, r.bound_unbounded) {
                (Some(ms), _) => ms.to_string(),
                (None, true) => "unbounded".to_string(),
                (None, false) => "-".to_string(),
            };
            let _ = writeln!(
                s,
                "  {:<14} {:<18} {:>4} {:>8} {:>10} {:>10} {:>10} {:>7}",
                r.state,
                r.behavior,
                r.priority,
                r.starts,
                r.total_blocked_ms,
                r.longest_episode_ms,
                bound,
                r.deadline_misses
            );
        }
        if !self.vars.is_empty() && !per_robot {
            let _ = writeln!(s, "final vars (over robots):");
            for v in &self.vars {
                let text = match &v.numeric {
                    Some(d) => d.render(2),
                    None => v
                        .values
                        .iter()
                        .map(|(val, n)| format!("{val} x{n}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                };
                let _ = writeln!(s, "  {:<14} {text}", v.var);
            }
        }
        if per_robot {
            let _ = writeln!(s, "per robot:");
            for r in &self.per_robot {
                let vars: Vec<String> = self
                    .vars
                    .iter()
                    .zip(&r.vars)
                    .map(|(v, val)| format!("{}={val}", v.var))
                    .collect();
                let died = r
                    .died_s
                    .map_or_else(String::new, |t| format!(", died at {t:.1} s"));
                let times: Vec<String> = self
                    .states
                    .iter()
                    .zip(&r.state_s)
                    .map(|(st, t)| format!("{} {t:.1} s", st.state))
                    .collect();
                let _ = writeln!(
                    s,
                    "  robot {}: in {}{died}, {:.1} m, {}; {}",
                    r.robot,
                    r.final_state,
                    r.distance_m,
                    times.join(", "),
                    if vars.is_empty() {
                        "no vars".to_string()
                    } else {
                        vars.join(" ")
                    }
                );
            }
        } else if let Some(d) = &self.distance {
            let _ = writeln!(s, "distance per robot (m): {}", d.render(1));
        }
        if self.forager {
            self.render_targets(&mut s);
        }
        s
    }

    /// The paper's target metrics: returns, Table 1 and 2, contacts, localizations.
    fn render_targets(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "returned {}/{} targets{}",
            self.returned,
            self.targets,
            if self.all_returned { "" } else { " by the cap" }
        );
        let _ = writeln!(
            s,
            "last target home (Table 1): {}",
            fmt_opt_s(self.last_return_s)
        );
        let _ = writeln!(
            s,
            "mean drop to next grab (Table 2): {} over {} interval{}",
            fmt_opt_s(self.mean_drop_to_grab_s),
            self.drop_to_grab_s.len(),
            if self.drop_to_grab_s.len() == 1 {
                ""
            } else {
                "s"
            }
        );
        if self.return_times_s.len() <= TARGET_LIST_LINES {
            let times: Vec<String> = self
                .return_times_s
                .iter()
                .map(|t| t.map_or_else(|| "-".to_string(), |v| format!("{v:.1}")))
                .collect();
            let _ = writeln!(s, "return times (s, per target): {}", times.join(" "));
        } else if let Some(d) = &self.return_time {
            let _ = writeln!(s, "return times (s): {}", d.render(1));
        }
        let _ = writeln!(
            s,
            "grabs {}, drops {}, robot collisions {}, wall contacts {}",
            self.grabs, self.drops, self.collisions, self.wall_contacts
        );
        let _ = writeln!(
            s,
            "localizations: {} tried, {} ok",
            self.localizations_tried, self.localizations_ok
        );
    }

    /// The same report as JSON (`mindartc run --json`).
    pub fn to_json(&self) -> serde_json::Value {
        // Plain data with string keys and finite or null numbers: serialization cannot fail.
        serde_json::to_value(self).unwrap_or(serde_json::Value::Null)
    }
}
