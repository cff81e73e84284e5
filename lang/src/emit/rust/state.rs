//! The program's storage: the `Task` record of every behavior, the `Program` struct with its
//! params, vars, sensor snapshot and locals (laid out by `emit::layout`, so `STATE_BYTES` is
//! known before the crate is compiled), `Params::default` and `Program::new`.

use super::*;

impl Gen<'_> {
    pub(super) fn task_def(&self) -> StructDef {
        let n_dev = self.m.platform.devices.len();
        let mut t = StructDef::new("Task");
        t.field(
            "wake_ms",
            "u32",
            U32,
            "End of the timed step (`wait`, `for`; D-10) or due time of the op (D-takes) at `pc`.",
        );
        t.field(
            "restore_until_ms",
            "u32",
            U32,
            "End of the restore step after a resume (rule D-9).",
        );
        t.field(
            "last_start_ms",
            "u32",
            U32,
            "`now` of the tick it last started in (`every`), or of the state's first tick until then (`after`, rule D-3).",
        );
        t.field(
            "saved",
            "[f32; N_DEVICES]",
            array(layout::F32, n_dev),
            "Saved state of each preserved device (rule D-7).",
        );
        let command = self.command_def().layout();
        t.field(
            "for_command",
            "Option<Command>",
            // The niche: `Option<Command>` is the size of `Command`, its tag has spare values
            // (none for a platform without actuators: then both are empty).
            command,
            "The command of the `for` in progress, re-latched on resume (rule D-12).",
        );
        t.field("pc", "u16", U16, "Next instruction (rule D-8).");
        t.field("status", "Status", U8, "Idle, ready or started (rule D-3).");
        t.field(
            "flags",
            "Flags",
            U8,
            "What it is in the middle of: paused, a timed step, its restore step; started or armed since its state was entered.",
        );
        t.field(
            "blocked_on",
            "Option<Device>",
            self.opt_id(self.m.platform.devices.len()),
            "The resource it is blocked on, if it is (rule D-13).",
        );
        t.field(
            "op",
            "Option<Op>",
            self.opt_id(self.m.platform.ops.len()),
            "The op in progress, if one is (rules D-15, D-takes).",
        );
        t
    }

    pub(super) fn structs(&self) -> (StructDef, Vec<StructDef>) {
        let m = self.m;
        let mut defs = Vec::new();
        let mut params = StructDef::new("Params");
        for (p, name) in m.params.iter().zip(&self.params) {
            let (ty, l) = stored(&p.ty);
            let origin = match p.origin {
                ParamOrigin::Platform => "platform",
                ParamOrigin::Program => "program",
            };
            let at = self
                .loc(p.span)
                .map(|l| format!(" ({l})"))
                .unwrap_or_default();
            params.field(
                name,
                ty,
                l,
                format!("{origin} param `{}: {}`{at}", p.name, p.ty),
            );
        }
        let mut vars = StructDef::new("Vars");
        for (v, name) in m.vars.iter().zip(&self.vars) {
            let (ty, l) = stored(&v.ty);
            let at = self
                .loc(v.span)
                .map(|l| format!(" ({l})"))
                .unwrap_or_default();
            vars.field(name, ty, l, format!("`var {}: {}`{at}", v.name, v.ty));
        }
        let mut sensors = StructDef::new("Sensors");
        for (s, name) in m.platform.sensors.iter().zip(&self.hal.sensors) {
            let (ty, l) = stored(&s.ty);
            sensors.field(name, ty, l, format!("`sensor {}: {}`", s.name, s.ty));
        }
        let task = self.task_def();
        let mut program = StructDef::new("Program");
        program.field(
            "tasks",
            "[Task; MAX_BEHAVIORS]",
            array(task.layout(), self.max_behaviors),
            "Scheduling state of the current state's behaviors, by index (reset by `goto`).",
        );
        program.field(
            "params",
            "Params",
            params.layout(),
            "The parameters it was made with.",
        );
        program.field("vars", "Vars", vars.layout(), "Program memory (`var`).");
        let mut local_defs = Vec::new();
        for (s, st) in m.states.iter().enumerate() {
            for (b, beh) in st.behaviors.iter().enumerate() {
                let bn = &self.behaviors[s][b];
                if let Some(field) = &bn.locals_field {
                    let mut d =
                        StructDef::new(format!("{}{}Locals", camel(&st.name), camel(&beh.name)));
                    for (l, name) in beh.locals.iter().zip(&bn.locals) {
                        let (ty, lay) = stored(&l.ty);
                        d.field(name, ty, lay, format!("`let {}: {}`", l.name, l.ty));
                    }
                    program.field(
                        field,
                        d.name.clone(),
                        d.layout(),
                        format!("Locals of `{}.{}`.", st.name, beh.name),
                    );
                    local_defs.push(d);
                }
            }
        }
        program.field(
            "sensors",
            "Sensors",
            sensors.layout(),
            "This tick's sensor snapshot (rule D-2).",
        );
        program.field(
            "holder",
            "[Option<Slot>; N_DEVICES]",
            array(U8, m.platform.devices.len()),
            "The behavior holding each resource, if one does.",
        );
        program.field("state", "State", U8, "The current state.");
        program.field(
            "goto",
            "Option<State>",
            U8,
            "The state a `goto` of this tick switches to, if one did (rule D-19).",
        );
        program.field(
            "last",
            "Option<Slot>",
            U8,
            "The behavior that ran most recently (rules D-6, D-7).",
        );
        defs.push(task);
        defs.push(params);
        defs.push(vars);
        defs.push(sensors);
        defs.extend(local_defs);
        (program, defs)
    }

    pub(super) fn write_struct(&self, w: &mut Writer, d: &StructDef) {
        let doc = match d.name.as_str() {
            "Task" => "Scheduling state of one behavior slot.".to_string(),
            "Params" => {
                "Parameters: `Default` gives the values the program was compiled with.".to_string()
            }
            "Vars" => "The program's `var`s.".to_string(),
            "Sensors" => "One tick's sensor snapshot.".to_string(),
            "Program" => format!(
                "All state of program `{}`: the whole RAM it needs.",
                self.m.name
            ),
            _ => "A behavior's locals (reset when it starts).".to_string(),
        };
        w.line(format!("/// {doc}"));
        w.line("#[repr(C)]");
        if d.name != "Program" {
            w.line("#[derive(Clone, Copy, Debug, PartialEq)]");
        }
        w.open(format!("pub struct {} {{", d.name));
        for f in &d.fields {
            if !f.doc.is_empty() {
                w.line(format!("/// {}", f.doc));
            }
            let vis = if d.name == "Program" && !matches!(f.name.as_str(), "params" | "vars") {
                ""
            } else {
                "pub "
            };
            w.line(format!("{vis}{}: {},", f.name, f.rust_ty));
        }
        w.close("}");
        if d.name == "Task" {
            w.blank();
            w.line(TASK_TYPES);
        }
    }

    /// Layout of `Option<E>` for an id enum of `n` members: one byte (the niche), none for an
    /// empty enum.
    pub(super) fn opt_id(&self, n: usize) -> layout::Layout {
        if n == 0 {
            layout::Layout::new(0, 1)
        } else {
            U8
        }
    }

    pub(super) fn params_default(&self, w: &mut Writer) {
        w.open("impl Default for Params {");
        w.line("/// The values `mindartc build` was given (defaults or `--set`).");
        w.open("fn default() -> Params {");
        w.open("Params {");
        for (p, name) in self.m.params.iter().zip(&self.params) {
            w.line(format!("{name}: {},", bare(&stored_lit(&p.value, &p.ty))));
        }
        w.close("}");
        w.close("}");
        w.close("}");
    }

    pub(super) fn constructor(&self, w: &mut Writer) {
        let m = self.m;
        w.open("impl Program {");
        w.line("/// The program before its first tick: the initial state, every behavior idle, every var at");
        w.line("/// its initial value (rule D-1).");
        w.open("pub fn new(params: Params) -> Program {");
        w.open("Program {");
        w.line("tasks: [Task::IDLE; MAX_BEHAVIORS],");
        w.line("params,");
        w.open("vars: Vars {");
        for (v, name) in m.vars.iter().zip(&self.vars) {
            w.line(format!("{name}: {},", bare(&stored_lit(&v.init, &v.ty))));
        }
        w.close("},");
        for (s, st) in m.states.iter().enumerate() {
            for (b, beh) in st.behaviors.iter().enumerate() {
                let bn = &self.behaviors[s][b];
                if let Some(field) = &bn.locals_field {
                    let ty = format!("{}{}Locals", camel(&st.name), camel(&beh.name));
                    w.open(format!("{field}: {ty} {{"));
                    for (l, name) in beh.locals.iter().zip(&bn.locals) {
                        w.line(format!("{name}: {},", zero_stored(&l.ty)));
                    }
                    w.close("},");
                }
            }
        }
        w.open("sensors: Sensors {");
        for (sn, name) in m.platform.sensors.iter().zip(&self.hal.sensors) {
            w.line(format!("{name}: {},", zero_stored(&sn.ty)));
        }
        w.close("},");
        w.line("holder: [None; N_DEVICES],");
        w.line(format!("state: {},", self.state_id(m.initial)));
        w.line("goto: None,");
        w.line("last: None,");
        w.close("}");
        w.close("}");
        w.blank();
        w.line("/// The current state.");
        w.open("pub fn state(&self) -> State {");
        w.line("self.state");
        w.close("}");
        w.close("}");
    }
}

/// `Status`, `Flags` and `Task::IDLE`, the same for every program.
const TASK_TYPES: &str = r#"/// Where a behavior is in its life (rule D-3).
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Its trigger does not hold (or it has not been evaluated).
    Idle,
    /// Its trigger holds; it has not started.
    Ready,
    /// It has started and not finished: it may be running, paused or blocked.
    Started,
}

/// What a started behavior is in the middle of, one bit each (a `Task` keeps them in one
/// byte; the op in progress and the resource it is blocked on are `Task::op` and
/// `Task::blocked_on`).
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Flags(u8);

impl Flags {
    pub const NONE: Flags = Flags(0);
    /// Paused by a preemption since it last ran (rule D-7).
    pub const PAUSED: Flags = Flags(1);
    /// A timed step at `pc` has begun (rule D-10): `wake_ms` is its end.
    pub const STEP: Flags = Flags(2);
    /// In its restore step (rule D-9): `restore_until_ms` is its end.
    pub const RESTORING: Flags = Flags(4);
    /// Started since its state was entered (`every`, `after`, rule D-3).
    pub const EVER_STARTED: Flags = Flags(8);
    /// `last_start_ms` holds the state's entry time, until the first start (`after`, rule D-3).
    pub const ARMED: Flags = Flags(16);
    pub const fn has(self, f: Flags) -> bool {
        self.0 & f.0 != 0
    }
    pub fn set(&mut self, f: Flags) {
        self.0 |= f.0;
    }
    pub fn clear(&mut self, f: Flags) {
        self.0 &= !f.0;
    }
    /// Only those of `f` that are set.
    pub const fn only(self, f: Flags) -> Flags {
        Flags(self.0 & f.0)
    }
}

impl Task {
    pub const IDLE: Task = Task {
        wake_ms: 0,
        restore_until_ms: 0,
        last_start_ms: 0,
        saved: [0.0; N_DEVICES],
        for_command: None,
        pc: 0,
        status: Status::Idle,
        flags: Flags::NONE,
        blocked_on: None,
        op: None,
    };
}"#;
