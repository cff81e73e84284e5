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
                "hal.event(now_ms, Event::SensorFault {{ sensor: {i} }});"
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
            "fn trigger(&mut self, hal: &mut impl Hal, now_ms: u32, s: usize, b: usize) -> bool {",
        );
        w.line("let _ = (&hal, now_ms);");
        w.open("match (s, b) {");
        for (s, st) in m.states.iter().enumerate() {
            for (b, beh) in st.behaviors.iter().enumerate() {
                w.line(format!("// {}.{}", st.name, beh.name));
                match &beh.trigger {
                    Trigger::Always => w.line(format!("({s}, {b}) => true,")),
                    Trigger::When(e) => {
                        w.line(format!("({s}, {b}) => {},", bare(&self.expr(e, s, b))))
                    }
                    Trigger::Every { period, when } => {
                        w.open(format!("({s}, {b}) => {{"));
                        w.line(format!(
                            "let period_ms = secs_to_ms({});",
                            bare(&self.expr(period, s, b))
                        ));
                        w.line(format!("let t = self.tasks[{b}];"));
                        w.line("let due = t.flags & EVER_STARTED == 0 || now_ms.saturating_sub(t.last_start_ms) >= period_ms;");
                        match when {
                            Some(c) => w.line(format!("due && {}", self.expr(c, s, b))),
                            None => w.line("due"),
                        }
                        w.close("}");
                    }
                    Trigger::After { delay_ms } => {
                        // The first evaluation is in the state's first tick (all idle at entry):
                        // it arms the timer in `last_start_ms`, which a start then overwrites.
                        w.open(format!("({s}, {b}) => {{"));
                        w.line(format!("let t = &mut self.tasks[{b}];"));
                        w.open("if t.flags & ARMED == 0 {");
                        w.line("t.flags |= ARMED;");
                        w.line("t.last_start_ms = now_ms;");
                        w.close("}");
                        w.line(format!("t.flags & EVER_STARTED == 0 && now_ms.saturating_sub(t.last_start_ms) >= {delay_ms}"));
                        w.close("}");
                    }
                }
            }
        }
        w.line("_ => false,");
        w.close("}");
        w.close("}");
        w.blank();
        // reset locals
        w.line("/// D-8: a starting behavior's locals are reset to their zero values.");
        w.open("fn reset_locals(&mut self, s: usize, b: usize) {");
        w.open("match (s, b) {");
        for (s, st) in m.states.iter().enumerate() {
            for (b, beh) in st.behaviors.iter().enumerate() {
                let bn = &self.behaviors[s][b];
                if let Some(field) = &bn.locals_field {
                    let ty = format!("{}{}Locals", camel(&st.name), camel(&beh.name));
                    w.open(format!("({s}, {b}) => {{"));
                    w.open(format!("self.{field} = {ty} {{"));
                    for (l, name) in beh.locals.iter().zip(&bn.locals) {
                        w.line(format!("{name}: {},", zero_stored(&l.ty)));
                    }
                    w.close("};");
                    w.close("}");
                }
            }
        }
        w.line("_ => {}");
        w.close("}");
        w.close("}");
        w.blank();
        // run
        w.line("/// D-8: run behavior `b` of state `s` to its next yield point.");
        w.open("fn run(&mut self, hal: &mut impl Hal, now_ms: u32, s: usize, b: usize) {");
        w.open("match (s, b) {");
        for (s, st) in m.states.iter().enumerate() {
            for b in 0..st.behaviors.len() {
                w.line(format!(
                    "({s}, {b}) => self.{}(hal, now_ms),",
                    self.behaviors[s][b].run_fn
                ));
            }
        }
        w.line("_ => {}");
        w.close("}");
        w.close("}");
        w.blank();
        // save / restore
        w.line("/// D-7: save each device `b` preserves (not during its restore step).");
        w.open("fn save_devices(&mut self, hal: &mut impl Hal, now_ms: u32, s: usize, b: usize) {");
        w.open("for &d in preserves(s, b) {");
        w.open("match d {");
        for (d, names) in self.hal.devices.iter().enumerate() {
            if let Some((save, _)) = names {
                w.open(format!("{d} => {{"));
                w.line(format!("let v = hal.{save}();"));
                w.open("if let Some(t) = self.tasks.get_mut(b) {");
                w.line(format!("t.saved[{d}] = v;"));
                w.close("}");
                w.close("}");
            }
        }
        w.line("_ => {}");
        w.close("}");
        w.line("hal.event(now_ms, Event::Save { b: (s as u8, b as u8), device: d });");
        w.close("}");
        w.close("}");
        w.blank();
        w.line("/// D-9: put each preserved device back; returns the restore step's length in ms.");
        w.open("fn restore_devices(&mut self, hal: &mut impl Hal, now_ms: u32, s: usize, b: usize) -> u32 {");
        w.line("let mut ms: u32 = 0;");
        w.open("for &d in preserves(s, b) {");
        w.open("match d {");
        for (d, names) in self.hal.devices.iter().enumerate() {
            if let Some((_, restore)) = names {
                w.line(format!(
                    "{d} => hal.{restore}(self.tasks.get(b).map_or(0.0, |t| t.saved[{d}])),"
                ));
            }
        }
        w.line("_ => {}");
        w.close("}");
        w.line("hal.event(now_ms, Event::Restore { b: (s as u8, b as u8), device: d });");
        w.line("ms = ms.saturating_add(RESTORE_MS.get(d as usize).copied().unwrap_or(0));");
        w.close("}");
        w.line("ms");
        w.close("}");
        w.blank();
        w.line("/// D-9: a `for` whose time has not run out latches its command again.");
        w.open("fn relatch(&mut self, hal: &mut impl Hal, now_ms: u32, s: usize, b: usize) {");
        w.open("let Some(&t) = self.tasks.get(b) else {");
        w.line("return;");
        w.close("};");
        w.open("if t.flags & STEP != 0 && t.for_actuator != NONE && now_ms < t.wake_ms {");
        w.line("let args = t.for_args.args();");
        w.line("latch(hal, t.for_actuator, &args);");
        w.line("hal.event(now_ms, Event::Command { b: (s as u8, b as u8), actuator: t.for_actuator, args });");
        w.close("}");
        w.close("}");
        w.close("}");
        w.blank();
        // lock resources
        w.line("/// The resources of the `Lock` at `pc` of behavior `b` of state `s` (rule D-4).");
        w.open("fn lock_resources(s: usize, b: usize, pc: usize) -> &'static [u8] {");
        w.open("match (s, b, pc) {");
        for (s, st) in m.states.iter().enumerate() {
            for (b, beh) in st.behaviors.iter().enumerate() {
                for (pc, ins) in beh.code.iter().enumerate() {
                    if let Instr::Lock { resources } = ins {
                        w.line(format!("({s}, {b}, {pc}) => &{},", u8_list(resources)));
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
        w.open(format!("fn abort_op({hal_arg}: &mut impl Hal, op: u8) {{"));
        w.open("match op {");
        for (i, (_, _, abort)) in self.hal.ops.iter().enumerate() {
            w.line(format!("{i} => hal.{abort}(),"));
        }
        w.line("_ => {}");
        w.close("}");
        w.close("}");
        w.blank();
        // latch
        w.line("/// D-9: latch a kept command again.");
        w.open("fn latch(hal: &mut impl Hal, actuator: u8, args: &Args) {");
        w.open("match actuator {");
        for (i, (a, name)) in m
            .platform
            .actuators
            .iter()
            .zip(&self.hal.actuators)
            .enumerate()
        {
            let conv: Vec<String> = (0..a.params.len())
                .map(|k| format!("FromValue::from_value(args.items[{k}])"))
                .collect();
            w.line(format!("{i} => hal.{name}({}),", conv.join(", ")));
        }
        w.line("_ => {}");
        w.close("}");
        w.close("}");
    }
}
