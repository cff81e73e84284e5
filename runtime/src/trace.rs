//! The event trace of a robot's program (rule D-21): what the interpreter reports, tick by tick,
//! and what the emitted firmware must reproduce exactly. Sinks: an in-memory `Vec`, a no-op sink
//! (for speed: the interpreter builds no event when the sink is disabled) and a JSON-lines
//! writer.
//!
//! Owns the event vocabulary and its JSON form; must not know how events are produced.

use crate::observe::Observation;
use mindart_lang::ir::{ActuatorId, BehaviorId, DeviceId, Module, OpId, SensorId, StateId, Value};
use serde::Serialize;
use std::io::Write;

/// A behavior named by `(state, index in the state)`.
pub type BehaviorRef = (StateId, BehaviorId);

/// One thing that happened to the program, in the order rules D-2..D-19 produce them.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "event")]
pub enum Event {
    /// D-19: the state switched at the end of the tick.
    StateChange {
        from: StateId,
        to: StateId,
    },
    /// D-3: the trigger of an idle behavior holds.
    Ready {
        b: BehaviorRef,
    },
    /// D-3: the trigger of a ready behavior stopped holding before it could start.
    Unready {
        b: BehaviorRef,
    },
    /// D-8: a ready behavior won and started at pc 0.
    Start {
        b: BehaviorRef,
    },
    /// D-7: a started behavior was paused so that `by` can run.
    Preempt {
        b: BehaviorRef,
        by: BehaviorRef,
    },
    /// D-8: a paused behavior runs again.
    Resume {
        b: BehaviorRef,
    },
    /// D-17: the behavior reached `End` or `Goto`.
    Finish {
        b: BehaviorRef,
    },
    /// D-19: the behavior was stopped by a state change.
    Stop {
        b: BehaviorRef,
    },
    /// D-13: the behavior waits in a `Lock` for a resource another behavior holds.
    Block {
        b: BehaviorRef,
        resource: DeviceId,
    },
    /// D-4: the resources it waited for are free.
    Unblock {
        b: BehaviorRef,
        resource: DeviceId,
    },
    /// D-13: the behaviors blocked on each other's locks form a cycle through `b`.
    Deadlock {
        b: BehaviorRef,
    },
    LockTake {
        b: BehaviorRef,
        resources: Vec<DeviceId>,
    },
    LockRelease {
        b: BehaviorRef,
        resources: Vec<DeviceId>,
    },
    OpStart {
        b: BehaviorRef,
        op: OpId,
    },
    OpEnd {
        b: BehaviorRef,
        op: OpId,
    },
    OpAbort {
        b: BehaviorRef,
        op: OpId,
    },
    /// D-sensor-fault: reading `sensor` failed this tick; the program sees its zero.
    SensorFault {
        sensor: SensorId,
    },
    /// D-takes: the op was still running at its bound; it was aborted and gave its failure
    /// value. D-op-fault: the driver reported that it failed; it gave its failure value.
    OpFault {
        b: BehaviorRef,
        op: OpId,
    },
    Command {
        b: BehaviorRef,
        actuator: ActuatorId,
        args: Vec<Value>,
    },
    /// D-7: a `preserves` device's state was saved on preemption.
    Save {
        b: BehaviorRef,
        device: DeviceId,
    },
    /// D-9: it was put back on resume.
    Restore {
        b: BehaviorRef,
        device: DeviceId,
    },
    /// A world event merged in by the team runner (never produced by the interpreter, so the
    /// firmware's trace has none): this robot closed its gripper on `target`.
    Grab {
        target: usize,
    },
    /// World event: this robot opened its gripper on `target`.
    Drop {
        target: usize,
    },
    /// World event: this robot's drop of `target` was within the home radius.
    Returned {
        target: usize,
    },
    /// World event: this robot came into contact with robot `with` (one per episode).
    Collision {
        with: usize,
    },
    /// World event: this robot's `localize` ended, with a fix or without: the fix
    /// (`[x, y, heading]`, world frame, m and rad; `null` without one) and the true pose.
    Localized {
        ok: bool,
        estimate: Option<[f64; 3]>,
        truth: [f64; 3],
    },
    /// Team event (before the first tick): target `target` lies at `(x, y)`, m.
    TargetAppear {
        target: usize,
        x: f64,
        y: f64,
    },
    /// Team event: this robot died (scenario `faults.deaths`); it no longer ticks or moves.
    Death,
    /// World event: a fault (scenario `faults.sensor_dropout`) lost this read or op: `what`
    /// names the sensor or op.
    Dropout {
        what: &'static str,
    },
}

/// The version of the trace file format (docs/spec.md, "The trace file"); bumped whenever a
/// record's meaning or shape changes, so a viewer can refuse what it does not know.
pub const TRACE_FORMAT_VERSION: u32 = 1;

/// The minor version within [`TRACE_FORMAT_VERSION`]: bumped when records or fields are
/// added that a reader of an older minor may ignore (1: program observations, TEAM-5b).
pub const TRACE_FORMAT_MINOR: u32 = 2;

/// The header record's fields every trace has, team run or scripted (TEAM-5a): the format and
/// its version, the program's and platform's names, the team size and tick, and the tables
/// that name the indices events carry, with each behavior's priority and deadline (TEAM-5b).
pub fn header_tables(m: &Module, dt_ms: u32, robots: usize) -> serde_json::Value {
    let p = &m.platform;
    let names = |v: Vec<&str>| serde_json::json!(v);
    let per_behavior = |f: &dyn Fn(&mindart_lang::ir::BehaviorIr) -> serde_json::Value| {
        m.states
            .iter()
            .map(|s| s.behaviors.iter().map(f).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    };
    serde_json::json!({
        "record": "header",
        "format": "mindartc-trace",
        "version": TRACE_FORMAT_VERSION,
        "minor": TRACE_FORMAT_MINOR,
        "program": { "name": m.name },
        "platform": p.name,
        "robots": robots,
        "dt_ms": dt_ms,
        "states": names(m.states.iter().map(|s| s.name.as_str()).collect()),
        "behaviors": per_behavior(&|b| b.name.as_str().into()),
        "sensors": names(p.sensors.iter().map(|s| s.name.as_str()).collect()),
        "actuators": names(p.actuators.iter().map(|a| a.name.as_str()).collect()),
        "ops": names(p.ops.iter().map(|o| o.name.as_str()).collect()),
        "devices": names(p.devices.iter().map(|d| d.name.as_str()).collect()),
        "vars": names(m.vars.iter().map(|v| v.name.as_str()).collect()),
        "priorities": per_behavior(&|b| b.priority.into()),
        "deadlines_ms": per_behavior(&|b| b.deadline_ms.into()),
    })
}

/// A pose rounded for the trace: millimetres and milliradians are finer than the simulator's
/// noise, and keep a long trace small.
pub fn rounded_pose(p: (f64, f64, f64)) -> [f64; 3] {
    let r = |v: f64| (v * 1000.0).round() / 1000.0;
    [r(p.0), r(p.1), r(p.2)]
}

/// One line of the trace.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TraceEvent {
    pub t_ms: u32,
    pub robot: u32,
    #[serde(flatten)]
    pub event: Event,
}

impl TraceEvent {
    /// The event as one JSON line (without the newline).
    pub fn to_json_line(&self) -> String {
        // Serializing plain data with string keys cannot fail; an empty line would show it did.
        serde_json::to_string(self).unwrap_or_default()
    }
}

/// Where the interpreter reports events. `enabled() == false` lets the interpreter skip
/// building events (and their allocations) altogether.
pub trait TraceSink {
    fn record(&mut self, t_ms: u32, event: Event);
    fn enabled(&self) -> bool;
    /// The robot the next events belong to (a team run interleaves robots in one sink).
    /// Single-robot sinks may ignore it.
    fn set_robot(&mut self, _robot: u32) {}
    /// Every robot's pose at `t_ms` (`[x, y, heading, turret]` by robot index, the turret's
    /// angle relative to the heading), when the team runner samples them (`--trace-every`).
    /// Sinks that keep only program events ignore it.
    fn poses(&mut self, _t_ms: u32, _poses: &[[f64; 4]]) {}
    /// Whether the runner should observe the programs for this sink (TEAM-5b: pcs, var
    /// changes, deadline misses); the runner keeps nothing for it otherwise.
    fn observes(&self) -> bool {
        false
    }
    /// What the runner observed of the programs at `t_ms` (only called when [`Self::observes`]).
    fn observe(&mut self, _t_ms: u32, _what: Observation<'_>) {}
}

/// Discards everything; the interpreter builds no events for it.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoTrace;

impl TraceSink for NoTrace {
    fn record(&mut self, _t_ms: u32, _event: Event) {}
    fn enabled(&self) -> bool {
        false
    }
}

/// Keeps the events in memory, stamped with one robot's id.
#[derive(Clone, Debug, Default)]
pub struct VecTrace {
    pub robot: u32,
    pub events: Vec<TraceEvent>,
}

impl VecTrace {
    pub fn new(robot: u32) -> VecTrace {
        VecTrace {
            robot,
            events: Vec::new(),
        }
    }
    /// The whole trace as JSON lines, each ending in a newline.
    pub fn to_jsonl(&self) -> String {
        let mut s = String::new();
        for e in &self.events {
            s.push_str(&e.to_json_line());
            s.push('\n');
        }
        s
    }
}

impl TraceSink for VecTrace {
    fn record(&mut self, t_ms: u32, event: Event) {
        self.events.push(TraceEvent {
            t_ms,
            robot: self.robot,
            event,
        });
    }
    fn enabled(&self) -> bool {
        true
    }
    fn set_robot(&mut self, robot: u32) {
        self.robot = robot;
    }
}

/// Writes one JSON line per event. The first write error is kept (see [`JsonlTrace::finish`])
/// and later events are dropped, so a full disk does not abort a run.
pub struct JsonlTrace<W: Write> {
    pub robot: u32,
    out: W,
    error: Option<std::io::Error>,
}

impl<W: Write> JsonlTrace<W> {
    pub fn new(robot: u32, out: W) -> JsonlTrace<W> {
        JsonlTrace {
            robot,
            out,
            error: None,
        }
    }
    /// Write one JSON object as a line of its own (the trace file's header record).
    pub fn write_record(&mut self, record: &serde_json::Value) {
        if self.error.is_some() {
            return;
        }
        if let Err(e) = writeln!(self.out, "{record}") {
            self.error = Some(e);
        }
    }

    /// Flushes and returns the writer, or the first error met.
    pub fn finish(mut self) -> std::io::Result<W> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out.flush()?;
        Ok(self.out)
    }
}

impl<W: Write> TraceSink for JsonlTrace<W> {
    fn record(&mut self, t_ms: u32, event: Event) {
        if self.error.is_some() {
            return;
        }
        let line = TraceEvent {
            t_ms,
            robot: self.robot,
            event,
        }
        .to_json_line();
        if let Err(e) = writeln!(self.out, "{line}") {
            self.error = Some(e);
        }
    }
    fn enabled(&self) -> bool {
        self.error.is_none()
    }
    fn set_robot(&mut self, robot: u32) {
        self.robot = robot;
    }
    fn poses(&mut self, t_ms: u32, poses: &[[f64; 4]]) {
        let record = serde_json::json!({ "t_ms": t_ms, "event": "Poses", "poses": poses });
        self.write_record(&record);
    }
    fn observes(&self) -> bool {
        self.error.is_none()
    }
    fn observe(&mut self, t_ms: u32, what: Observation<'_>) {
        self.write_record(&observation_record(t_ms, what));
    }
}

/// The trace record of an observation (TEAM-5b).
pub fn observation_record(t_ms: u32, what: Observation<'_>) -> serde_json::Value {
    use serde_json::json;
    match what {
        Observation::Programs(points) => {
            let programs: Vec<_> = points
                .iter()
                .map(|p| json!([p.state, p.behavior, p.pc]))
                .collect();
            json!({ "t_ms": t_ms, "event": "Programs", "programs": programs })
        }
        Observation::Vars { robot, changed } => {
            let vars: Vec<_> = changed.iter().map(|(v, x)| json!([v, x])).collect();
            json!({ "t_ms": t_ms, "robot": robot, "event": "Vars", "vars": vars })
        }
        Observation::DeadlineMiss { robot, b } => {
            json!({ "t_ms": t_ms, "robot": robot, "event": "DeadlineMiss", "b": b })
        }
        Observation::Inversion { robot, b } => {
            json!({ "t_ms": t_ms, "robot": robot, "event": "Inversion", "b": b })
        }
    }
}
