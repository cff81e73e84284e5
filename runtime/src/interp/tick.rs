//! One tick (rules D-2 to D-20 in order): sampling, readiness and triggers, unblocking,
//! effective priorities, the winner, preemption with its op abort and device saves, starting
//! or resuming the winner (its restore step), the measurements, lock release and state
//! changes. What the winner then executes in its turn is `turn`'s.

use super::*;

impl<'m> Interp<'m> {
    /// One tick of `dt_ms` at wall-clock `now_ms`: rules D-2 to D-20 in order.
    pub fn tick(
        &mut self,
        port: &mut impl RobotPort,
        now_ms: u32,
        dt_ms: u32,
        trace: &mut impl TraceSink,
    ) {
        self.now = now_ms;
        self.stopped_at = None;
        self.entered.get_or_insert(now_ms);
        // D-2 sample
        let n_sens = self.shape.n_sens;
        for (i, slot) in self.vals[..n_sens].iter_mut().enumerate() {
            *slot = match port.try_read_sensor(i) {
                Some(v) => v,
                None => {
                    // D-sensor-fault: a failed read is the sensor type's zero, never stale.
                    trace_ev(trace, now_ms, || Event::SensorFault { sensor: i });
                    self.m
                        .platform
                        .sensors
                        .get(i)
                        .map_or(Value::Unit, |s| Value::zero(&s.ty))
                }
            };
        }
        let (lo, hi) = (self.lo, self.hi);
        let base = lo;
        let state = self.state;
        // D-3 ready
        for bi in lo..hi {
            let st = self.rt[bi].status;
            if st == Status::Started {
                continue;
            }
            let holds = self.trigger_holds(bi, port);
            match (st, holds) {
                (Status::Idle, true) => {
                    let r = &mut self.rt[bi];
                    r.status = Status::Ready;
                    r.ready_since = now_ms;
                    r.activation_blocking = 0;
                    trace_ev(trace, now_ms, || Event::Ready {
                        b: (state, bi - base),
                    });
                }
                (Status::Ready, false) => {
                    self.rt[bi].status = Status::Idle;
                    trace_ev(trace, now_ms, || Event::Unready {
                        b: (state, bi - base),
                    });
                }
                _ => {}
            }
        }
        // D-4 unblock
        for bi in lo..hi {
            if let Some(r) = self.rt[bi].blocked_on {
                match self.first_foreign_held(bi) {
                    None => {
                        self.rt[bi].blocked_on = None;
                        trace_ev(trace, now_ms, || Event::Unblock {
                            b: (state, bi - base),
                            resource: r as DeviceId,
                        });
                    }
                    Some(r2) => self.rt[bi].blocked_on = Some(r2 as u32),
                }
            }
        }
        // D-5 effective priority: with no lock held every behavior's is its base priority,
        // which `pick_winner` reads directly.
        if self.held_total > 0 {
            self.compute_eff(lo, hi);
        }
        // D-6 winner
        let winner = self.pick_winner(lo, hi);
        if let Some(w) = winner {
            // D-7 preempt
            if let Some(p) = self.current {
                if p != w && self.rt[p].status == Status::Started && !self.rt[p].paused {
                    self.pause(p, w, port, trace);
                }
            }
            // D-8 run
            let end = self.run(w, port, trace);
            self.current = if end == TurnEnd::Finished {
                None
            } else {
                Some(w)
            };
        }
        // D-20 measurement
        let wprio = winner.map(|w| self.rt[w].prio);
        for bi in lo..hi {
            if Some(bi) == winner || self.rt[bi].status == Status::Idle {
                continue;
            }
            let stats = &mut self.stats[bi];
            stats.waiting_ms += dt_ms as u64;
            if let Some(wp) = wprio {
                if wp < self.rt[bi].prio {
                    let r = &mut self.rt[bi];
                    r.activation_blocking += dt_ms as u64;
                    stats.blocked_ms += dt_ms as u64;
                    stats.max_blocking_ms = stats.max_blocking_ms.max(r.activation_blocking);
                }
            }
        }
        // D-19 goto
        if let Some(to) = self.pending_goto.take() {
            self.switch_state(to, port, trace);
        }
    }

    pub(super) fn trigger_holds(&mut self, bi: usize, port: &mut impl RobotPort) -> bool {
        let beh = self.behavior(bi);
        match &beh.trigger {
            Trigger::Always => true,
            Trigger::When(e) => self.eval(e, bi, port).as_bool(),
            Trigger::Every { period, when } => {
                let p = secs_to_ms(self.eval(period, bi, port).as_f32());
                let due = match self.rt[bi].last_start {
                    None => true,
                    Some(t) => self.now.saturating_sub(t) >= p,
                };
                due && match when {
                    Some(e) => self.eval(e, bi, port).as_bool(),
                    None => true,
                }
            }
            Trigger::After { delay_ms } => {
                let entered = self.entered.unwrap_or(self.now);
                self.rt[bi].last_start.is_none() && self.now.saturating_sub(entered) >= *delay_ms
            }
        }
    }

    /// The first resource of the `Lock` at `bi`'s pc held by another behavior.
    pub(super) fn first_foreign_held(&self, bi: usize) -> Option<DeviceId> {
        let beh = self.behavior(bi);
        match beh.code.get(self.rt[bi].pc) {
            Some(Instr::Lock { resources }) => resources
                .iter()
                .copied()
                .find(|&r| matches!(self.holder(r), Some(h) if h != bi)),
            _ => None,
        }
    }

    /// D-5, only called while some lock is held.
    pub(super) fn compute_eff(&mut self, lo: usize, hi: usize) {
        let st = &self.m.states[self.state];
        for r in &mut self.rt[lo..hi] {
            r.eff = r.prio;
        }
        for (r, d) in self.devs.iter().enumerate() {
            if let Some(h) = d.holder {
                if d.protocol == Protocol::Ceiling {
                    if let Some(Some(c)) = st.ceilings.get(r) {
                        let e = &mut self.rt[h as usize].eff;
                        *e = (*e).max(*c);
                    }
                }
            }
        }
        // Inheritance along blocked-on chains, to a fixed point (D-5); each round raises at
        // least one value to one of finitely many priorities, so `hi - lo + 1` rounds suffice.
        for _ in 0..=(hi - lo) {
            let mut changed = false;
            for w in lo..hi {
                if let Some(r) = self.rt[w].blocked_on {
                    if let Some(d) = self.devs.get(r as usize) {
                        if d.protocol == Protocol::Inherit {
                            if let Some(h) = d.holder {
                                let we = self.rt[w].eff;
                                let he = &mut self.rt[h as usize].eff;
                                if *he < we {
                                    *he = we;
                                    changed = true;
                                }
                            }
                        }
                    }
                }
            }
            if !changed {
                break;
            }
        }
    }

    /// The timing model's classification of the instruction at `bi`'s pc (`STEP`-like and
    /// inert past the end of the code).
    pub(super) fn timing_at(&self, bi: usize, pc: Pc) -> InstrTiming {
        let sh = &*self.shape;
        let base = sh.beh.get(bi).map_or(usize::MAX, |b| b.code_base as usize);
        let len = self.behavior(bi).code.len();
        match (pc < len).then(|| sh.timing.get(base + pc)).flatten() {
            Some(t) => *t,
            None => InstrTiming::STEP,
        }
    }

    /// D-6: an op in progress that keeps its behavior the winner (`keeps_winner`).
    pub(super) fn in_atomic_op(&self, bi: usize) -> bool {
        let r = &self.rt[bi];
        r.status == Status::Started && r.op_active && self.timing_at(bi, r.pc).keeps_winner
    }

    pub(super) fn pick_winner(&self, lo: usize, hi: usize) -> Option<usize> {
        if let Some(c) = self.current {
            if self.in_atomic_op(c) {
                return Some(c);
            }
        }
        let locks = self.held_total > 0;
        let mut best: Option<(usize, (u32, bool, u32))> = None;
        for (bi, r) in self.rt[lo..hi].iter().enumerate() {
            let eligible = match r.status {
                Status::Ready => true,
                Status::Started => r.blocked_on.is_none(),
                Status::Idle => false,
            };
            if !eligible {
                continue;
            }
            let eff = if locks { r.eff } else { r.prio };
            let key = (eff, r.held_count > 0, r.prio);
            match best {
                Some((_, k)) if key <= k => {}
                _ => best = Some((lo + bi, key)),
            }
        }
        best.map(|(bi, _)| bi)
    }

    /// D-7: pause `p` so that `by` can run.
    pub(super) fn pause(
        &mut self,
        p: usize,
        by: usize,
        port: &mut impl RobotPort,
        trace: &mut impl TraceSink,
    ) {
        let now = self.now;
        let (bp, bby) = (self.bref(p), self.bref(by));
        trace_ev(trace, now, || Event::Preempt { b: bp, by: bby });
        self.stats[p].preemptions += 1;
        let beh = self.behavior(p);
        if self.rt[p].op_active && !self.in_atomic_op(p) {
            if let Some(Instr::Call { op, .. }) = beh.code.get(self.rt[p].pc) {
                port.op_abort(*op);
                let op = *op;
                trace_ev(trace, now, || Event::OpAbort { b: bp, op });
            }
            self.rt[p].op_active = false;
            self.rt[p].wake = None;
        }
        if self.rt[p].restore_wake.is_none() {
            for (i, &d) in beh.preserves.iter().enumerate() {
                let saved = port.save_device(d);
                let k = self.shape.beh[p].saved_base as usize + i;
                if let Some(x) = self.vals.get_mut(k) {
                    *x = Value::Num(saved.0);
                }
                trace_ev(trace, now, || Event::Save { b: bp, device: d });
            }
        }
        self.rt[p].paused = true;
    }

    /// D-8: start or resume `w`, then run its turn.
    pub(super) fn run(
        &mut self,
        w: usize,
        port: &mut impl RobotPort,
        trace: &mut impl TraceSink,
    ) -> TurnEnd {
        let now = self.now;
        let bw = self.bref(w);
        let beh = self.behavior(w);
        if self.rt[w].status == Status::Ready {
            trace_ev(trace, now, || Event::Start { b: bw });
            let r = &mut self.rt[w];
            r.status = Status::Started;
            r.pc = 0;
            r.paused = false;
            r.blocked_on = None;
            r.wake = None;
            r.restore_wake = None;
            r.op_active = false;
            r.last_start = Some(now);
            let wait = now.saturating_sub(r.ready_since) as u64;
            let sh = &*self.shape;
            let b = &sh.beh[w];
            let (base, len) = (b.local_base as usize, b.local_len as usize);
            let to = sh.locals_off + base;
            if let (Some(dst), Some(src)) = (
                self.vals.get_mut(to..to + len),
                sh.zero.get(base..base + len),
            ) {
                dst.copy_from_slice(src);
            }
            let s = &mut self.stats[w];
            s.starts += 1;
            s.max_ready_to_start_ms = s.max_ready_to_start_ms.max(wait);
            if beh.deadline_ms.is_some_and(|d| wait > d as u64) {
                s.deadline_misses += 1;
            }
        } else if self.rt[w].paused {
            self.rt[w].paused = false;
            trace_ev(trace, now, || Event::Resume { b: bw });
            let mut restore_ms: u32 = 0;
            for (i, &d) in beh.preserves.iter().enumerate() {
                let k = self.shape.beh[w].saved_base as usize + i;
                let saved = self.vals.get(k).map_or(0.0, |v| v.as_f32());
                port.restore_device(d, DeviceState(saved));
                trace_ev(trace, now, || Event::Restore { b: bw, device: d });
                let ms = self.m.platform.devices.get(d).map_or(0, |x| x.restore_ms);
                restore_ms = restore_ms.saturating_add(ms);
            }
            if restore_ms > 0 {
                self.rt[w].restore_wake = Some(now.saturating_add(restore_ms));
            } else {
                self.relatch(w, port, trace);
            }
        }
        if let Some(t) = self.rt[w].restore_wake {
            if now < t {
                return TurnEnd::Yield;
            }
            self.rt[w].restore_wake = None;
            self.relatch(w, port, trace);
        }
        let end = self.turn(w, port, trace);
        if end == TurnEnd::Yield && self.stopped_at.is_none() {
            // Every instruction but a back-edge stays at its own pc when it ends the turn.
            self.stopped_at = Some((w as u32, self.rt[w].pc));
        }
        end
    }

    pub(super) fn release(&mut self, bi: usize, r: DeviceId) -> bool {
        match self.devs.get_mut(r) {
            Some(d) if d.holder == Some(bi as u32) => {
                d.holder = None;
                self.rt[bi].held_count -= 1;
                self.held_total -= 1;
                true
            }
            _ => false,
        }
    }

    pub(super) fn release_all(&mut self, bi: usize, trace: &mut impl TraceSink) {
        if self.rt[bi].held_count == 0 {
            return;
        }
        let mut released = trace.enabled().then(Vec::new);
        for r in 0..self.devs.len() {
            if self.release(bi, r) {
                if let Some(v) = released.as_mut() {
                    v.push(r);
                }
            }
        }
        if let Some(resources) = released {
            let b = self.bref(bi);
            trace.record(self.now, Event::LockRelease { b, resources });
        }
    }

    /// Following blocked-on → holder from `bi` (now blocked on `r`) leads back to `bi` (D-13).
    pub(super) fn closes_cycle(&self, bi: usize, r: DeviceId) -> bool {
        let mut h = self.holder(r);
        for _ in 0..self.rt.len() {
            match h {
                Some(x) if x == bi => return true,
                Some(x) => match self.rt[x].blocked_on {
                    Some(r2) => h = self.holder(r2 as usize),
                    None => return false,
                },
                None => return false,
            }
        }
        false
    }

    /// D-17: `End` (or `Goto`): finish, release, become idle.
    pub(super) fn finish(
        &mut self,
        bi: usize,
        _port: &mut impl RobotPort,
        trace: &mut impl TraceSink,
    ) {
        let b = self.bref(bi);
        trace_ev(trace, self.now, || Event::Finish { b });
        self.release_all(bi, trace);
        self.stats[bi].finishes += 1;
        let r = &mut self.rt[bi];
        r.status = Status::Idle;
        r.paused = false;
        r.blocked_on = None;
        r.wake = None;
        r.restore_wake = None;
        r.op_active = false;
    }

    /// D-19: stop the old state's behaviors and enter `to`.
    pub(super) fn switch_state(
        &mut self,
        to: StateId,
        port: &mut impl RobotPort,
        trace: &mut impl TraceSink,
    ) {
        let from = self.state;
        let to = if to < self.m.states.len() { to } else { from };
        trace_ev(trace, self.now, || Event::StateChange { from, to });
        let (lo, hi) = (self.lo, self.hi);
        for bi in lo..hi {
            if self.rt[bi].status != Status::Started {
                self.rt[bi].status = Status::Idle;
                continue;
            }
            let b = self.bref(bi);
            if self.rt[bi].op_active {
                if let Some(Instr::Call { op, .. }) = self.behavior(bi).code.get(self.rt[bi].pc) {
                    port.op_abort(*op);
                    trace_ev(trace, self.now, || Event::OpAbort { b, op: *op });
                }
            }
            self.release_all(bi, trace);
            trace_ev(trace, self.now, || Event::Stop { b });
            let r = &mut self.rt[bi];
            r.status = Status::Idle;
            r.paused = false;
            r.blocked_on = None;
            r.wake = None;
            r.restore_wake = None;
            r.op_active = false;
        }
        self.state = to;
        let (lo, hi) = self.range_of(to);
        (self.lo, self.hi) = (lo, hi);
        for r in &mut self.rt[lo..hi] {
            r.status = Status::Idle;
            r.last_start = None;
        }
        self.entered = None;
        self.current = None;
    }

    // ---- read-only views for the model checker (`crate::verify`) ----
}
