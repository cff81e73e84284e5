//! Behaviors: one resumable state machine per behavior, a `match pc` with one arm per IR
//! instruction; where an arm ends the turn and whether an op keeps the robot is the timing
//! model's classification (`ir::timing`), the one the interpreter reads.

use super::*;

impl Gen<'_> {
    pub(super) fn behavior(&self, w: &mut Writer, s: usize, b: usize) {
        let st = &self.m.states[s];
        let beh = &st.behaviors[b];
        let at = self
            .loc(beh.span)
            .map(|l| format!(" ({l})"))
            .unwrap_or_default();
        w.open("impl Program {");
        w.line(format!(
            "/// `{}.{}`, priority {}{at}.",
            st.name, beh.name, beh.priority
        ));
        w.open(format!(
            "fn {}(&mut self, hal: &mut impl Hal, now_ms: u32) {{",
            self.behaviors[s][b].run_fn
        ));
        w.line(format!(
            "const I: usize = {b};\nconst B: Slot = Slot::S{b};\n#[allow(dead_code)]\nconst ME: BehaviorRef = {};",
            self.behavior_ref(s, b)
        ));
        // The turn budget is the timing model's (`ir::timing::turn_fuel`), shared with the
        // interpreter.
        let fuel = grouped(crate::ir::timing::turn_fuel(beh));
        w.line(format!(
            "// D-17: a turn that reaches no yield point in {} instructions ends there.",
            fuel.replace('_', " ")
        ));
        w.open(format!("for _ in 0..{fuel} {{"));
        w.open("match self.tasks[I].pc {");
        // Where a turn ends, and whether an op keeps its behavior the winner, is the timing
        // model's classification, the table the interpreter keeps too.
        let timing = crate::ir::timing::Clock::of(self.m).body(beh);
        for (pc, (ins, t)) in beh.code.iter().zip(&timing).enumerate() {
            if let Some(c) = beh.spans.get(pc).and_then(|sp| self.src_comment(*sp)) {
                w.line(c);
            }
            w.open(format!("{pc} => {{"));
            self.instr(w, ins, *t, pc, s, b);
            w.close("}");
        }
        w.open("_ => {");
        w.line("// past the end of the body: finish (lowering always ends a body with `End`)");
        w.line("self.finish(hal, now_ms, B);");
        w.line("return;");
        w.close("}");
        w.close("}");
        w.close("}");
        w.close("}");
        w.close("}");
    }

    pub(super) fn set_pc(&self, pc: usize) -> String {
        format!("self.tasks[I].pc = {pc};")
    }

    /// Evaluate an actuator's arguments into `a0, a1, ...` (left to right) and the
    /// `Command` they make; returns the hal call's arguments.
    pub(super) fn command_args(
        &self,
        w: &mut Writer,
        actuator: ActuatorId,
        args: &[Expr],
        s: usize,
        b: usize,
    ) -> Vec<String> {
        // Lowering converted each argument to its parameter's declared type (D-11), so the
        // value is passed, kept and traced as it is.
        let a = &self.m.platform.actuators[actuator];
        let mut call = Vec::new();
        let mut fields = Vec::new();
        for (i, (e, (pn, t))) in args.iter().zip(&a.params).enumerate() {
            w.line(format!(
                "let a{i}: {} = {};",
                value_ty(&e.ty),
                bare(&self.expr(e, s, b))
            ));
            call.push(format!("a{i}"));
            fields.push(format!(
                "{}: {}",
                snake(pn),
                bare(&store(format!("a{i}"), t))
            ));
        }
        let v = &self.ids.actuators[actuator];
        if fields.is_empty() {
            w.line(format!("let command = Command::{v};"));
        } else {
            w.line(format!(
                "let command = Command::{v} {{ {} }};",
                fields.join(", ")
            ));
        }
        call
    }

    pub(super) fn instr(
        &self,
        w: &mut Writer,
        ins: &Instr,
        t: InstrTiming,
        pc: usize,
        s: usize,
        b: usize,
    ) {
        let next = self.set_pc(pc + 1);
        match ins {
            Instr::Assign { place, value } => {
                let ty = self.place_ty(*place, s, b);
                let code = self.expr(value, s, b);
                w.line(format!(
                    "{} = {};",
                    self.place_code(*place, s, b),
                    bare(&store(code, ty))
                ));
                w.line(next);
            }
            Instr::Command { actuator, args } => {
                let call = self.command_args(w, *actuator, args, s, b);
                w.line(format!(
                    "hal.{}({});",
                    self.hal.actuators[*actuator],
                    call.join(", ")
                ));
                w.line("hal.event(now_ms, Event::Command { b: ME, command });");
                w.line(next);
            }
            Instr::CommandFor {
                actuator,
                args,
                duration,
            } => {
                w.open("if !self.tasks[I].flags.has(Flags::STEP) {");
                let call = self.command_args(w, *actuator, args, s, b);
                w.line(format!(
                    "let ms = secs_to_ms({});",
                    bare(&self.expr(duration, s, b))
                ));
                w.line(format!(
                    "hal.{}({});",
                    self.hal.actuators[*actuator],
                    call.join(", ")
                ));
                w.line("hal.event(now_ms, Event::Command { b: ME, command });");
                w.line("self.tasks[I].for_command = Some(command);");
                w.line("self.begin_step(B, now_ms, ms);");
                w.close("}");
                w.open("if !self.step_done(B, now_ms) {");
                w.line("return;");
                w.close("}");
                w.line(next);
            }
            Instr::Call { op, args, dest } => {
                let o = &self.m.platform.ops[*op];
                let (start, poll, _) = &self.hal.ops[*op];
                let op_id = format!("Op::{}", self.ids.ops[*op]);
                w.open("if self.tasks[I].op.is_none() {");
                let mut call = Vec::new();
                for (i, a) in args.iter().enumerate() {
                    w.line(format!(
                        "let a{i}: {} = {};",
                        value_ty(&a.ty),
                        bare(&self.expr(a, s, b))
                    ));
                    call.push(format!("a{i}"));
                }
                call.push("now_ms".into());
                call.push(o.takes_ms.to_string());
                w.line(format!("hal.{start}({});", call.join(", ")));
                w.line(format!(
                    "self.op_started(hal, now_ms, B, {op_id}, {});",
                    crate::ir::timing::Clock::of(self.m).op_due_ms(*op)
                ));
                if t.ends_turn {
                    w.line("return; // first polled in the next turn");
                }
                w.close("}");
                let abort = &self.hal.ops[*op].2;
                let ret = o.ret.as_ref().filter(|_| dest.is_some());
                // D-takes: pending past its bound, the op is cut off with its failure value.
                let (open, bind, close) = match ret {
                    Some(_) => ("let v = match", "v", "};"),
                    None => ("match", "_", "}"),
                };
                w.open(format!("{open} hal.{poll}(now_ms) {{"));
                w.line("Poll::Pending if !self.op_overdue(B, now_ms) => return,");
                w.open("Poll::Pending => {");
                w.line(format!("hal.{abort}();"));
                w.line(format!("self.op_faulted(hal, now_ms, B, {op_id});"));
                if let Some(r) = ret {
                    w.line(value_lit(&Value::zero(r), r));
                }
                w.close("}");
                // D-op-fault: the driver says it failed: over, nothing to abort, the same value.
                w.open("Poll::Ready(Err(_)) => {");
                w.line(format!("self.op_faulted(hal, now_ms, B, {op_id});"));
                if let Some(r) = ret {
                    w.line(value_lit(&Value::zero(r), r));
                }
                w.close("}");
                w.open(format!("Poll::Ready(Ok({bind})) => {{"));
                w.line(format!("self.op_ended(hal, now_ms, B, {op_id});"));
                if ret.is_some() {
                    w.line("v");
                }
                w.close("}");
                w.close(close);
                if let (Some(d), Some(ret)) = (dest, ret) {
                    let ty = self.place_ty(*d, s, b);
                    w.line(format!(
                        "{} = {};",
                        self.place_code(*d, s, b),
                        bare(&store(conv_code("v".into(), ret, ty), ty))
                    ));
                }
                w.line(next);
            }
            Instr::Push { stack, value } => {
                let elem = match self.place_ty(*stack, s, b) {
                    Type::Stack(t, _) => (**t).clone(),
                    _ => value.ty.clone(),
                };
                let code = store(self.expr(value, s, b), &elem);
                w.line(format!("let v = {};", bare(&code)));
                w.line(format!("{}.push(v);", self.place_code(*stack, s, b)));
                w.line(next);
            }
            Instr::Pop { stack, dest } => {
                let sc = self.place_code(*stack, s, b);
                match dest {
                    Some(d) => {
                        let dty = self.place_ty(*d, s, b);
                        let elem = match self.place_ty(*stack, s, b) {
                            Type::Stack(t, _) => (**t).clone(),
                            _ => dty.clone(),
                        };
                        let v = store(
                            conv_code(load(format!("{sc}.pop()"), &elem), &elem, dty),
                            dty,
                        );
                        w.line(format!("{} = {};", self.place_code(*d, s, b), bare(&v)));
                    }
                    None => w.line(format!("{sc}.pop();")),
                }
                w.line(next);
            }
            Instr::Wait { duration } => {
                w.open("if !self.tasks[I].flags.has(Flags::STEP) {");
                w.line(format!(
                    "let ms = secs_to_ms({});",
                    bare(&self.expr(duration, s, b))
                ));
                w.line("self.begin_step(B, now_ms, ms);");
                w.close("}");
                w.open("if !self.step_done(B, now_ms) {");
                w.line("return;");
                w.close("}");
                w.line(next);
            }
            Instr::WaitUntil { cond } => {
                w.open(format!("if !{} {{", paren(self.expr(cond, s, b))));
                w.line("return;");
                w.close("}");
                w.line(next);
            }
            Instr::Jump { target } => w.line(self.set_pc(*target)),
            Instr::Branch { cond, then, els } => {
                w.line(format!(
                    "self.tasks[I].pc = if {} {{ {then} }} else {{ {els} }};",
                    bare(&self.expr(cond, s, b))
                ));
            }
            Instr::BranchSome {
                value,
                bind,
                some,
                none,
            } => {
                let p = Place::Local(*bind);
                let ty = self.place_ty(p, s, b);
                let inner = match &value.ty {
                    Type::Option(t) => (**t).clone(),
                    t => t.clone(),
                };
                let v = if matches!(value.ty, Type::Option(_) | Type::NoneLit) {
                    self.expr(value, s, b)
                } else {
                    format!("Some({})", self.expr(value, s, b))
                };
                w.open(format!("match {} {{", bare(&v)));
                w.open("Some(v) => {");
                w.line(format!(
                    "{} = {};",
                    self.place_code(p, s, b),
                    bare(&store(conv_code("v".into(), &inner, ty), ty))
                ));
                w.line(self.set_pc(*some));
                w.close("}");
                w.line(format!(
                    "None => {}",
                    self.set_pc(*none).trim_end_matches(';').to_string() + ","
                ));
                w.close("}");
            }
            Instr::Yield { target } => {
                w.line(self.set_pc(*target));
                if t.ends_turn {
                    w.line("return; // loop back-edge (rule D-17)");
                }
            }
            Instr::Lock { resources } => {
                w.open(format!(
                    "if !self.lock(hal, now_ms, B, &{}) {{",
                    self.devices_list(resources)
                ));
                w.line("return; // blocked (rule D-13)");
                w.close("}");
                w.line(next);
            }
            Instr::Unlock { resources } => {
                w.line(format!(
                    "self.unlock(hal, now_ms, B, &{});",
                    self.devices_list(resources)
                ));
                w.line(next);
            }
            Instr::Goto { state } => {
                w.line("self.finish(hal, now_ms, B);");
                // A state out of range (only hand-built IR) restarts the current one, as the
                // interpreter does.
                match self.ids.states.get(*state) {
                    Some(v) => w.line(format!("self.goto = Some(State::{v});")),
                    None => w.line("self.goto = Some(self.state);"),
                }
                w.line("return;");
            }
            Instr::End => {
                w.line("self.finish(hal, now_ms, B);");
                w.line("return;");
            }
        }
    }
}
