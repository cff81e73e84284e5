//! Dispatch: the generated glue between the kernel (`kernel.rs.in`) and the behaviors —
//! sampling, triggers, running the winner's state machine, saving and restoring devices,
//! re-latching `for` commands, lock tables, op aborts and actuator latches.

use super::*;

impl Gen<'_> {
    pub(super) fn dispatch(&self, w: &mut Writer) {
        let m = self.m;
        w.line("// ---------------------------------------------------------------------------------------------");
        w.line("// Dispatch: the program-specific parts of the scheduler.");
        w.line("// ---------------------------------------------------------------------------------------------");
        w.blank();
        w.open("impl Program {");
        // sample
        w.line("/// D-2: read every sensor, in sensor order (a failed read: D-sensor-fault).");
        w.open("fn sample(&mut self, hal: &mut impl Hal, now_ms: u32) {");
        for (i, (sn, name)) in m.platform.sensors.iter().zip(&self.hal.sensors).enumerate() {
            w.open(format!("self.sensors.{name} = match hal.{name}() {{"));
            w.line(format!("Ok(v) => {},", store("v".into(), &sn.ty)));
            w.open("Err(_) => {");
            w.line(format!(
                "hal.event(now_ms, Event::SensorFault {{ sensor: Sensor::{} }});",
                self.ids.sensors[i]
            ));
            w.line(stored_lit(&Value::zero(&sn.ty), &sn.ty));
            w.close("}");
            w.close("};");
        }
        if m.platform.sensors.is_empty() {
            w.line("let _ = (hal, now_ms);");
        }
        w.close("}");
        w.blank();
        // trigger
        w.line("/// D-3: whether the trigger of behavior `b` of state `s` holds.");
        w.open(
            "fn trigger(&mut self, hal: &mut impl Hal, now_ms: u32, s: State, b: Slot) -> bool {",
        );
        w.line("let _ = (&hal, now_ms);");
        w.open("match (s, b) {");
        for (s, st) in m.states.iter().enumerate() {
            for (b, beh) in st.behaviors.iter().enumerate() {
                w.line(format!("// {}.{}", st.name, beh.name));
                let arm = self.arm(s, b);
                match &beh.trigger {
                    Trigger::Always => w.line(format!("{arm} => true,")),
                    Trigger::When(e) => w.line(format!("{arm} => {},", bare(&self.expr(e, s, b)))),
                    Trigger::Every { period, when } => {
                        w.open(format!("{arm} => {{"));
                        w.line(format!(
                            "let period_ms = secs_to_ms({});",
                            bare(&self.expr(period, s, b))
                        ));
                        w.line(format!("let t = self.tasks[{b}];"));
                        w.line("let due = !t.flags.has(Flags::EVER_STARTED) || now_ms.saturating_sub(t.last_start_ms) >= period_ms;");
                        match when {
                            Some(c) => w.line(format!("due && {}", self.expr(c, s, b))),
                            None => w.line("due"),
                        }
                        w.close("}");
                    }
                    Trigger::After { delay_ms } => {
                        // The first evaluation is in the state's first tick (all idle at entry):
                        // it arms the timer in `last_start_ms`, which a start then overwrites.
                        w.open(format!("{arm} => {{"));
                        w.line(format!("let t = &mut self.tasks[{b}];"));
                        w.open("if !t.flags.has(Flags::ARMED) {");
                        w.line("t.flags.set(Flags::ARMED);");
                        w.line("t.last_start_ms = now_ms;");
                        w.close("}");
                        w.line(format!("!t.flags.has(Flags::EVER_STARTED) && now_ms.saturating_sub(t.last_start_ms) >= {delay_ms}"));
                        w.close("}");
                    }
                }
            }
        }
        self.wildcard_unless(w, self.n_behaviors(), "_ => false,");
        w.close("}");
        w.close("}");
        w.blank();
        // reset locals
        w.line("/// D-8: a starting behavior's locals are reset to their zero values.");
        w.open("fn reset_locals(&mut self, s: State, b: Slot) {");
        w.open("match (s, b) {");
        for (s, st) in m.states.iter().enumerate() {
            for (b, beh) in st.behaviors.iter().enumerate() {
                let bn = &self.behaviors[s][b];
                if let Some(field) = &bn.locals_field {
                    let ty = format!("{}{}Locals", camel(&st.name), camel(&beh.name));
                    w.open(format!("{} => {{", self.arm(s, b)));
                    w.open(format!("self.{field} = {ty} {{"));
                    for (l, name) in beh.locals.iter().zip(&bn.locals) {
                        w.line(format!("{name}: {},", zero_stored(&l.ty)));
                    }
                    w.close("};");
                    w.close("}");
                }
            }
        }
        let with_locals = self
            .behaviors
            .iter()
            .flatten()
            .filter(|b| b.locals_field.is_some())
            .count();
        self.wildcard_unless(w, with_locals, "_ => {}");
        w.close("}");
        w.close("}");
        w.blank();
        // run
        w.line("/// D-8: run behavior `b` of state `s` to its next yield point.");
        w.open("fn run(&mut self, hal: &mut impl Hal, now_ms: u32, s: State, b: Slot) {");
        w.open("match (s, b) {");
        for (s, st) in m.states.iter().enumerate() {
            for b in 0..st.behaviors.len() {
                w.line(format!(
                    "{} => self.{}(hal, now_ms),",
                    self.arm(s, b),
                    self.behaviors[s][b].run_fn
                ));
            }
        }
        self.wildcard_unless(w, self.n_behaviors(), "_ => {}");
        w.close("}");
        w.close("}");
        w.blank();
        // save / restore
        let saved: Vec<(usize, &(String, String))> = self
            .hal
            .devices
            .iter()
            .enumerate()
            .filter_map(|(d, n)| n.as_ref().map(|n| (d, n)))
            .collect();
        w.line("/// D-7: save each device `b` preserves (not during its restore step).");
        w.open("fn save_devices(&mut self, hal: &mut impl Hal, now_ms: u32, s: State, b: Slot) {");
        if self.m.platform.devices.is_empty() {
            // No devices, nothing preserved (an empty `match d {}` would make the rest unreachable).
            w.line("let _ = (hal, now_ms, preserves(s, b));");
        } else {
            w.open("for &d in preserves(s, b) {");
            w.open("match d {");
            for (d, (save, _)) in &saved {
                w.line(format!(
                    "{} => self.tasks[b.index()].saved[{d}] = hal.{save}(),",
                    self.device(*d)
                ));
            }
            if saved.len() < self.m.platform.devices.len() {
                w.line("_ => {}");
            }
            w.close("}");
            w.line("hal.event(now_ms, Event::Save { b: self.at(b), device: d });");
            w.close("}");
        }
        w.close("}");
        w.blank();
        w.line("/// D-9: put each preserved device back; returns the restore step's length in ms.");
        w.open("fn restore_devices(&mut self, hal: &mut impl Hal, now_ms: u32, s: State, b: Slot) -> u32 {");
        if self.m.platform.devices.is_empty() {
            w.line("let _ = (hal, now_ms, preserves(s, b));\n0");
        } else {
            w.line("let mut ms: u32 = 0;");
            w.open("for &d in preserves(s, b) {");
            w.open("match d {");
            for (d, (_, restore)) in &saved {
                w.line(format!(
                    "{} => hal.{restore}(self.tasks[b.index()].saved[{d}]),",
                    self.device(*d)
                ));
            }
            if saved.len() < self.m.platform.devices.len() {
                w.line("_ => {}");
            }
            w.close("}");
            w.line("hal.event(now_ms, Event::Restore { b: self.at(b), device: d });");
            w.line("ms = ms.saturating_add(RESTORE_MS[d.index()]);");
            w.close("}");
            w.line("ms");
        }
        w.close("}");
        w.blank();
        w.line("/// D-9: a `for` whose time has not run out latches its command again.");
        w.open("fn relatch(&mut self, hal: &mut impl Hal, now_ms: u32, b: Slot) {");
        w.line("let t = self.tasks[b.index()];");
        w.open("if let Some(command) = t.for_command {");
        w.open("if t.flags.has(Flags::STEP) && now_ms < t.wake_ms {");
        w.line("latch(hal, command);");
        w.line("hal.event(now_ms, Event::Command { b: self.at(b), command });");
        w.close("}");
        w.close("}");
        w.close("}");
        w.close("}");
        w.blank();
        // lock resources
        w.line("/// The resources of the `Lock` at `pc` of behavior `b` of state `s` (rule D-4).");
        w.open("fn lock_resources(s: State, b: Slot, pc: usize) -> &'static [Device] {");
        w.open("match (s, b, pc) {");
        for (s, st) in m.states.iter().enumerate() {
            for (b, beh) in st.behaviors.iter().enumerate() {
                for (pc, ins) in beh.code.iter().enumerate() {
                    if let Instr::Lock { resources } = ins {
                        w.line(format!(
                            "({}, Slot::S{b}, {pc}) => &{},",
                            self.state_id(s),
                            self.devices_list(resources)
                        ));
                    }
                }
            }
        }
        w.line("_ => &[],");
        w.close("}");
        w.close("}");
        w.blank();
        // abort
        w.line("/// D-7, D-19: give up op `op` in progress.");
        // A platform without ops names no `hal` method here (F-1: no unused variable).
        let hal_arg = if self.hal.ops.is_empty() {
            "_hal"
        } else {
            "hal"
        };
        w.open(format!("fn abort_op({hal_arg}: &mut impl Hal, op: Op) {{"));
        w.open("match op {");
        for (i, (_, _, abort)) in self.hal.ops.iter().enumerate() {
            w.line(format!("Op::{} => hal.{abort}(),", self.ids.ops[i]));
        }
        w.close("}");
        w.close("}");
        w.blank();
        // latch
        w.line("/// D-9: latch a kept command again.");
        let hal_arg = if m.platform.actuators.is_empty() {
            "_hal"
        } else {
            "hal"
        };
        w.open(format!(
            "fn latch({hal_arg}: &mut impl Hal, command: Command) {{"
        ));
        w.open("match command {");
        for (i, (a, name)) in m
            .platform
            .actuators
            .iter()
            .zip(&self.hal.actuators)
            .enumerate()
        {
            let fields: Vec<String> = a.params.iter().map(|(pn, _)| snake(pn)).collect();
            let args: Vec<String> = a.params.iter().map(|(pn, t)| load(snake(pn), t)).collect();
            let v = &self.ids.actuators[i];
            if fields.is_empty() {
                w.line(format!("Command::{v} => hal.{name}(),"));
            } else {
                w.line(format!(
                    "Command::{v} {{ {} }} => hal.{name}({}),",
                    fields.join(", "),
                    args.join(", ")
                ));
            }
        }
        w.close("}");
        w.close("}");
    }

    /// The pattern of behavior `b` of state `s` in a `match (s, b)`.
    pub(super) fn arm(&self, s: usize, b: usize) -> String {
        format!("({}, Slot::S{b})", self.state_id(s))
    }

    /// Behaviors of the program, over all states.
    pub(super) fn n_behaviors(&self) -> usize {
        self.m.states.iter().map(|s| s.behaviors.len()).sum()
    }

    /// A `match (s, b)` arm for the pairs not covered, unless `covered` arms cover all of them
    /// (an unreachable pattern would be a warning, F-1).
    pub(super) fn wildcard_unless(&self, w: &mut Writer, covered: usize, arm: &str) {
        if covered < self.m.states.len() * self.max_behaviors {
            w.line(arm);
        }
    }
}
