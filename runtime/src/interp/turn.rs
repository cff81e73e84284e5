//! A behavior's turn (rules D-9 to D-17): executing its instructions from its pc until one
//! ends the turn, with D-17's budget. Where an op's start or a back-edge ends the turn is the
//! timing model's classification (`Shape::timing`), never decided here again.

use super::*;

impl<'m> Interp<'m> {
    /// D-9: latch again the command of a `CommandFor` whose time has not run out.
    pub(super) fn relatch(
        &mut self,
        w: usize,
        port: &mut impl RobotPort,
        trace: &mut impl TraceSink,
    ) {
        let beh = self.behavior(w);
        let r = &self.rt[w];
        if let (Some(Instr::CommandFor { actuator, .. }), Some(wake)) = (beh.code.get(r.pc), r.wake)
        {
            if self.now < wake {
                let (cb, cl) = (self.shape.beh[w].cmd_base as usize, r.cmd_len as usize);
                let args = self.vals.get(cb..cb + cl).unwrap_or(&[]);
                port.command(*actuator, args);
                let b = self.bref(w);
                trace_ev(trace, self.now, || Event::Command {
                    b,
                    actuator: *actuator,
                    args: args.to_vec(),
                });
            }
        }
    }

    /// D-10..D-17: execute from the pc until the turn ends.
    pub(super) fn turn(
        &mut self,
        bi: usize,
        port: &mut impl RobotPort,
        trace: &mut impl TraceSink,
    ) -> TurnEnd {
        let now = self.now;
        let beh = self.behavior(bi);
        let b = self.bref(bi);
        let mut fuel = turn_fuel(beh);
        loop {
            if fuel == 0 {
                return TurnEnd::Yield;
            }
            fuel -= 1;
            let pc = self.rt[bi].pc;
            let Some(ins) = beh.code.get(pc) else {
                // falling off the code is `End`
                self.finish(bi, port, trace);
                return TurnEnd::Finished;
            };
            match ins {
                Instr::Assign { place, value } => {
                    // Lowering converted the value to the place's type (D-11).
                    let v = self.eval(value, bi, port);
                    self.write_place(*place, bi, v);
                    self.rt[bi].pc = pc + 1;
                }
                Instr::Command { actuator, args } => {
                    let base = self.shape.scratch_off;
                    let n = self.eval_args(args, base, bi, port);
                    let buf = &self.vals[base..base + n];
                    port.command(*actuator, buf);
                    trace_ev(trace, now, || Event::Command {
                        b,
                        actuator: *actuator,
                        args: buf.to_vec(),
                    });
                    self.rt[bi].pc = pc + 1;
                }
                Instr::CommandFor {
                    actuator,
                    args,
                    duration,
                } => {
                    if self.rt[bi].wake.is_none() {
                        let base = self.shape.beh[bi].cmd_base as usize;
                        let n = self.eval_args(args, base, bi, port);
                        self.rt[bi].cmd_len = n as u32;
                        let d = secs_to_ms(self.eval(duration, bi, port).as_f32());
                        let buf = &self.vals[base..base + n];
                        port.command(*actuator, buf);
                        trace_ev(trace, now, || Event::Command {
                            b,
                            actuator: *actuator,
                            args: buf.to_vec(),
                        });
                        self.rt[bi].wake = Some(now.saturating_add(d));
                    }
                    if !self.timed_step_done(bi) {
                        return TurnEnd::Yield;
                    }
                }
                Instr::Call { op, args, dest } => {
                    if !self.rt[bi].op_active {
                        let takes = self.m.platform.ops.get(*op).map_or(0, |o| o.takes_ms);
                        let base = self.shape.scratch_off;
                        let n = self.eval_args(args, base, bi, port);
                        port.op_start(*op, &self.vals[base..base + n], now, takes);
                        trace_ev(trace, now, || Event::OpStart { b, op: *op });
                        self.rt[bi].op_active = true;
                        let due = self.shape.op_due.get(*op).copied().unwrap_or(0);
                        self.rt[bi].wake = Some(now.saturating_add(due));
                        if self.timing_at(bi, pc).ends_turn {
                            return TurnEnd::Yield;
                        }
                    }
                    let ret = self.m.platform.ops.get(*op).and_then(|o| o.ret.as_ref());
                    let v = match port.op_poll(*op, now) {
                        OpStatus::Running if self.rt[bi].wake.is_some_and(|d| now < d) => {
                            return TurnEnd::Yield
                        }
                        OpStatus::Running => {
                            // D-takes: past its bound the op is cut off, so the bounds the
                            // analysis proved from `takes` hold whatever the driver does.
                            port.op_abort(*op);
                            trace_ev(trace, now, || Event::OpFault { b, op: *op });
                            ret.map_or(Value::Unit, Value::zero)
                        }
                        OpStatus::Done(v) => {
                            trace_ev(trace, now, || Event::OpEnd { b, op: *op });
                            v
                        }
                        OpStatus::Failed => {
                            // D-op-fault: the driver says it failed; the op is over (nothing
                            // to abort) and yields the same failure value as a cut-off one.
                            trace_ev(trace, now, || Event::OpFault { b, op: *op });
                            ret.map_or(Value::Unit, Value::zero)
                        }
                    };
                    self.rt[bi].op_active = false;
                    self.rt[bi].wake = None;
                    if let (Some(d), Some(ret)) = (dest, ret) {
                        self.write_converted(*d, bi, v, ret);
                    }
                    self.rt[bi].pc = pc + 1;
                }
                Instr::Push { stack, value } => {
                    let v = self.eval(value, bi, port);
                    self.push(*stack, bi, v);
                    self.rt[bi].pc = pc + 1;
                }
                Instr::Pop { stack, dest } => {
                    let v = self.pop(*stack, bi);
                    if let (Some(d), Some(Type::Stack(elem, _))) =
                        (dest, self.place_type(*stack, bi))
                    {
                        self.write_converted(*d, bi, v, elem);
                    }
                    self.rt[bi].pc = pc + 1;
                }
                Instr::Wait { duration } => {
                    if self.rt[bi].wake.is_none() {
                        let d = secs_to_ms(self.eval(duration, bi, port).as_f32());
                        self.rt[bi].wake = Some(now.saturating_add(d));
                    }
                    if !self.timed_step_done(bi) {
                        return TurnEnd::Yield;
                    }
                }
                Instr::WaitUntil { cond } => {
                    if self.eval(cond, bi, port).as_bool() {
                        self.rt[bi].pc = pc + 1;
                    } else {
                        return TurnEnd::Yield;
                    }
                }
                Instr::Jump { target } => self.rt[bi].pc = *target,
                Instr::Branch { cond, then, els } => {
                    let c = self.eval(cond, bi, port).as_bool();
                    self.rt[bi].pc = if c { *then } else { *els };
                }
                Instr::BranchSome {
                    value,
                    bind,
                    some,
                    none,
                } => {
                    let v = self.eval(value, bi, port);
                    if v == Value::None {
                        self.rt[bi].pc = *none;
                    } else {
                        self.write_place(Place::Local(*bind), bi, v);
                        self.rt[bi].pc = *some;
                    }
                }
                Instr::Yield { target } => {
                    self.rt[bi].pc = *target;
                    if self.timing_at(bi, pc).ends_turn {
                        self.stopped_at = Some((bi as u32, pc));
                        return TurnEnd::Yield;
                    }
                }
                Instr::Lock { resources } => {
                    self.rt[bi].blocked_on = None;
                    if let Some(r) = self.first_foreign_held(bi) {
                        self.rt[bi].blocked_on = Some(r as u32);
                        trace_ev(trace, now, || Event::Block { b, resource: r });
                        if self.closes_cycle(bi, r) {
                            self.deadlocks += 1;
                            trace_ev(trace, now, || Event::Deadlock { b });
                        }
                        return TurnEnd::Yield;
                    }
                    for &r in resources {
                        if let Some(d) = self.devs.get_mut(r) {
                            if d.holder.is_none() {
                                d.holder = Some(bi as u32);
                                self.rt[bi].held_count += 1;
                                self.held_total += 1;
                            }
                        }
                    }
                    trace_ev(trace, now, || Event::LockTake {
                        b,
                        resources: resources.clone(),
                    });
                    self.rt[bi].pc = pc + 1;
                }
                Instr::Unlock { resources } => {
                    let mut released = trace.enabled().then(Vec::new);
                    for &r in resources {
                        if self.release(bi, r) {
                            if let Some(v) = released.as_mut() {
                                v.push(r);
                            }
                        }
                    }
                    if let Some(resources) = released.filter(|v| !v.is_empty()) {
                        trace.record(now, Event::LockRelease { b, resources });
                    }
                    self.rt[bi].pc = pc + 1;
                }
                Instr::Goto { state } => {
                    self.finish(bi, port, trace);
                    self.pending_goto = Some(*state);
                    return TurnEnd::Finished;
                }
                Instr::End => {
                    self.finish(bi, port, trace);
                    return TurnEnd::Finished;
                }
            }
        }
    }

    /// D-10: completes the timed step at the pc if its time has come (and moves past it).
    pub(super) fn timed_step_done(&mut self, bi: usize) -> bool {
        let r = &mut self.rt[bi];
        match r.wake {
            Some(t) if self.now < t => false,
            _ => {
                r.wake = None;
                r.pc += 1;
                true
            }
        }
    }
}
