//! Typed ids: one enum per kind of platform member (sensors, actuators, ops, devices) and per
//! kind of program member (states, behaviors), named after the members, so the generated
//! tables, the trace and the `Hal`'s callers say `Device::Turret` where the IR says `1`. Also
//! `Slot`, a behavior's place in its state's table (D-3's index order), and `Command`, an
//! actuator command with its typed arguments (what a `for` keeps, rule D-12).
//!
//! Each enum is `#[repr(u8)]` in platform (or source) order, so `index()` is the IR's id and
//! an `Option` of one costs no more than the `u8` sentinel it replaces (the niche).

use super::*;
use crate::emit::names::variants;

/// Variant names of every id enum, chosen once (CamelCase, unique within the enum).
pub(super) struct Ids {
    pub sensors: Vec<String>,
    pub actuators: Vec<String>,
    pub ops: Vec<String>,
    pub devices: Vec<String>,
    pub states: Vec<String>,
    /// Per state, per behavior: the `Behavior` variant.
    pub behaviors: Vec<Vec<String>>,
}

pub(super) fn ids(m: &Module) -> Ids {
    let p = &m.platform;
    let mut ns = Namespace::default();
    Ids {
        sensors: variants(p.sensors.iter().map(|s| s.name.as_str())),
        actuators: hal::names(m).actuator_variants,
        ops: variants(p.ops.iter().map(|o| o.name.as_str())),
        devices: variants(p.devices.iter().map(|d| d.name.as_str())),
        states: variants(m.states.iter().map(|s| s.name.as_str())),
        behaviors: m
            .states
            .iter()
            .map(|s| {
                s.behaviors
                    .iter()
                    .map(|b| ns.fresh(format!("{}{}", camel(&s.name), camel(&b.name))))
                    .collect()
            })
            .collect(),
    }
}

fn members(vs: &[String], it: Vec<(String, String)>) -> Vec<Member<'_>> {
    vs.iter()
        .zip(it)
        .map(|(v, (name, doc))| Member {
            variant: v.as_str(),
            name,
            doc,
        })
        .collect()
}

/// One variant of an id enum: its Rust name, its MBL name, its doc line.
struct Member<'a> {
    variant: &'a str,
    name: String,
    doc: String,
}

impl Gen<'_> {
    /// `Sensor::IrFront`, ... as code.
    pub(super) fn device(&self, d: usize) -> String {
        format!("Device::{}", self.ids.devices[d])
    }
    pub(super) fn state_id(&self, s: usize) -> String {
        // Out of range only in hand-built IR: the first state, as the interpreter restarts it.
        let v = self.ids.states.get(s).or(self.ids.states.first());
        format!("State::{}", v.map_or("_", |v| v.as_str()))
    }
    pub(super) fn devices_list(&self, ds: &[usize]) -> String {
        let v: Vec<String> = ds.iter().map(|&d| self.device(d)).collect();
        format!("[{}]", v.join(", "))
    }
    /// `BehaviorRef` of behavior `b` of state `s`, as a constant expression.
    pub(super) fn behavior_ref(&self, s: usize, b: usize) -> String {
        format!(
            "BehaviorRef {{ state: {}, slot: Slot::S{b} }}",
            self.state_id(s)
        )
    }

    pub(super) fn id_enums(&self, w: &mut Writer) {
        let m = self.m;
        let p = &m.platform;
        let ids = &self.ids;
        w.line("// ---------------------------------------------------------------------------------------------");
        w.line(
            "// Ids: the platform's and the program's members by name, in platform (source) order.",
        );
        w.line("// ---------------------------------------------------------------------------------------------");
        w.blank();
        let sensors = members(
            &ids.sensors,
            p.sensors
                .iter()
                .map(|s| (s.name.clone(), format!("sensor `{}: {}`", s.name, s.ty)))
                .collect(),
        );
        self.id_enum(
            w,
            "Sensor",
            "N_SENSORS",
            "A sensor of the platform.",
            &sensors,
        );
        let actuators = members(
            &ids.actuators,
            p.actuators
                .iter()
                .map(|a| (a.name.clone(), format!("actuator `{}`", a.name)))
                .collect(),
        );
        self.id_enum(
            w,
            "Actuator",
            "N_ACTUATORS",
            "An actuator of the platform.",
            &actuators,
        );
        let ops = members(
            &ids.ops,
            p.ops
                .iter()
                .map(|o| {
                    (
                        o.name.clone(),
                        format!("op `{}` (takes {} ms)", o.name, o.takes_ms),
                    )
                })
                .collect(),
        );
        self.id_enum(w, "Op", "N_OPS", "An op of the platform.", &ops);
        // D-6: an atomic op that takes time keeps its behavior the winner (the timing model's
        // `keeps_winner`, which depends on the op alone).
        let clock = crate::ir::timing::Clock::of(m);
        let keeps: Vec<usize> = (0..p.ops.len())
            .filter(|&op| {
                clock
                    .instr(&Instr::Call {
                        op,
                        args: Vec::new(),
                        dest: None,
                    })
                    .keeps_winner
            })
            .collect();
        w.open("impl Op {");
        w.line("/// In progress, it keeps its behavior the winner: atomic and timed (rule D-6).");
        w.open("pub const fn keeps_winner(self) -> bool {");
        if keeps.is_empty() {
            w.line("let _ = self;\nfalse");
        } else {
            let v: Vec<String> = keeps
                .iter()
                .map(|&o| format!("Op::{}", ids.ops[o]))
                .collect();
            w.line(format!("matches!(self, {})", v.join(" | ")));
        }
        w.close("}");
        w.close("}");
        w.blank();
        let devices = members(
            &ids.devices,
            p.devices
                .iter()
                .map(|d| {
                    let st = if d.stateful { ", stateful" } else { "" };
                    (d.name.clone(), format!("device `{}`{st}", d.name))
                })
                .collect(),
        );
        self.id_enum(
            w,
            "Device",
            "N_DEVICES",
            "A device of the platform: each is a resource behaviors lock (rule D-13).",
            &devices,
        );
        let states = members(
            &ids.states,
            m.states
                .iter()
                .map(|s| (s.name.clone(), format!("state `{}`", s.name)))
                .collect(),
        );
        self.id_enum(w, "State", "N_STATES", "A state of the program.", &states);
        let slots: Vec<String> = (0..self.max_behaviors).map(|i| format!("S{i}")).collect();
        let slot_members: Vec<Member> = slots
            .iter()
            .enumerate()
            .map(|(i, v)| Member {
                variant: v,
                name: i.to_string(),
                doc: format!("the behavior at index {i} of the current state"),
            })
            .collect();
        self.id_enum(
            w,
            "Slot",
            "MAX_BEHAVIORS",
            "A behavior's place in its state, by index in source order (rule D-3): the same slots serve every state.",
            &slot_members,
        );
        let all: Vec<(usize, usize)> = m
            .states
            .iter()
            .enumerate()
            .flat_map(|(s, st)| (0..st.behaviors.len()).map(move |b| (s, b)))
            .collect();
        let behaviors: Vec<Member> = all
            .iter()
            .map(|&(s, b)| {
                let st = &m.states[s];
                let beh = &st.behaviors[b];
                Member {
                    variant: &ids.behaviors[s][b],
                    name: format!("{}.{}", st.name, beh.name),
                    doc: format!(
                        "behavior `{}.{}`, priority {}",
                        st.name, beh.name, beh.priority
                    ),
                }
            })
            .collect();
        self.id_enum(
            w,
            "Behavior",
            "N_BEHAVIORS_ALL",
            "A behavior of the program.",
            &behaviors,
        );
        w.line("/// A behavior as the trace names it: its state and its slot there (rule D-21).");
        w.line("#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]");
        w.open("pub struct BehaviorRef {");
        w.line("pub state: State,\npub slot: Slot,");
        w.close("}");
        w.blank();
        w.open("impl BehaviorRef {");
        w.line("/// The behavior at this slot of this state, if the state has that many.");
        w.open("pub const fn behavior(self) -> Option<Behavior> {");
        if all.is_empty() {
            w.line("let _ = self;\nNone");
        } else {
            w.open("match (self.state, self.slot) {");
            for &(s, b) in &all {
                w.line(format!(
                    "({}, Slot::S{b}) => Some(Behavior::{}),",
                    self.state_id(s),
                    ids.behaviors[s][b]
                ));
            }
            if all.len() < m.states.len() * self.max_behaviors {
                w.line("_ => None,");
            }
            w.close("}");
        }
        w.close("}");
        w.close("}");
        w.blank();
        w.open("impl Behavior {");
        w.line("/// Where it is: its state and slot.");
        w.open("pub const fn at(self) -> BehaviorRef {");
        if all.is_empty() {
            w.line("match self {}");
        } else {
            w.open("match self {");
            for &(s, b) in &all {
                w.line(format!(
                    "Behavior::{} => {},",
                    ids.behaviors[s][b],
                    self.behavior_ref(s, b)
                ));
            }
            w.close("}");
        }
        w.close("}");
        w.close("}");
        w.blank();
        self.command_enum(w);
    }

    /// `pub enum NAME { ... }` with `ALL`, `index()` and `name()`, and the count constant.
    fn id_enum(&self, w: &mut Writer, name: &str, count: &str, doc: &str, members: &[Member]) {
        w.line(format!("pub const {count}: usize = {};", members.len()));
        w.line(format!("/// {doc}"));
        if !members.is_empty() {
            // A zero-variant enum cannot have a `repr`.
            w.line("#[repr(u8)]");
        }
        w.line("#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]");
        w.open(format!("pub enum {name} {{"));
        for mb in members {
            w.line(format!("/// {}", mb.doc));
            w.line(format!("{},", mb.variant));
        }
        w.close("}");
        w.blank();
        w.open(format!("impl {name} {{"));
        let all: Vec<String> = members
            .iter()
            .map(|mb| format!("{name}::{}", mb.variant))
            .collect();
        w.line("/// Every one, in order (`ALL[x.index()] == x`).");
        w.line(format!(
            "pub const ALL: [{name}; {count}] = [{}];",
            all.join(", ")
        ));
        w.line("/// Its index in platform (source) order: the IR's id.");
        w.open("pub const fn index(self) -> usize {");
        if members.is_empty() {
            w.line("match self {}");
        } else {
            w.line("self as usize");
        }
        w.close("}");
        w.line("/// Its name in the `.mbl` source.");
        w.open("pub const fn name(self) -> &'static str {");
        if members.is_empty() {
            w.line("match self {}");
        } else {
            w.open("match self {");
            for mb in members {
                w.line(format!("{name}::{} => {:?},", mb.variant, mb.name));
            }
            w.close("}");
        }
        w.close("}");
        w.close("}");
        w.blank();
    }

    /// `Command`: one variant per actuator with its arguments in their stored types (what a
    /// `for` keeps to re-latch on resume, D-12, and what the trace reports, D-21).
    pub(super) fn command_def(&self) -> StructDef {
        // The layout of a `#[repr(C, u8)]` enum is that of a struct of the `u8` tag and the
        // union of the variants' repr(C) field structs.
        let mut union = Layout::new(0, 1);
        for a in &self.m.platform.actuators {
            let mut v = StructDef::new("");
            for (pn, t) in &a.params {
                let (ty, l) = stored(t);
                v.field(snake(pn), ty, l, "");
            }
            let l = v.layout();
            union = Layout::new(union.size.max(l.size), union.align.max(l.align));
        }
        let mut d = StructDef::new("Command");
        if !self.m.platform.actuators.is_empty() {
            d.field("tag", "u8", U8, "");
            d.field("args", "", union, "");
        }
        d
    }

    fn command_enum(&self, w: &mut Writer) {
        let p = &self.m.platform;
        w.line(
            "/// An actuator command with its arguments (rule D-11: each in its declared type).",
        );
        if !p.actuators.is_empty() {
            w.line("#[repr(C, u8)]");
        }
        w.line("#[derive(Clone, Copy, Debug, PartialEq)]");
        w.open("pub enum Command {");
        for (a, v) in p.actuators.iter().zip(&self.ids.actuators) {
            let fields: Vec<String> = a
                .params
                .iter()
                .map(|(pn, t)| format!("{}: {}", snake(pn), stored(t).0))
                .collect();
            w.line(format!("/// `{}`", a.name));
            if fields.is_empty() {
                w.line(format!("{v},"));
            } else {
                w.line(format!("{v} {{ {} }},", fields.join(", ")));
            }
        }
        w.close("}");
        w.blank();
        w.open("impl Command {");
        w.line("/// The actuator it commands.");
        w.open("pub const fn actuator(&self) -> Actuator {");
        if p.actuators.is_empty() {
            w.line("match *self {}");
        } else {
            w.open("match self {");
            for v in &self.ids.actuators {
                w.line(format!("Command::{v} {{ .. }} => Actuator::{v},"));
            }
            w.close("}");
        }
        w.close("}");
        w.close("}");
        w.blank();
    }
}
