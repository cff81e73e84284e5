//! The emitted firmware of the example and test programs, compiled as modules of this crate
//! (each `program` module under `#[deny(warnings)]`), with a `Hal` over the runtime's
//! `RobotPort` for the differential tests against the interpreter.
//!
//! Owns nothing of the compiler: it only includes what `build.rs` emitted.

#[path = "../fixtures.rs"]
pub mod fixtures;

/// A deterministic stream of board answers and a hash of what the program does (for the
/// qemu comparison, `tests/qemu_equivalence.rs`).
#[path = "../qemu/det.rs"]
pub mod det;

include!(concat!(env!("OUT_DIR"), "/programs.rs"));

/// Where `build.rs` wrote the stand-alone crate of a program.
pub fn crate_dir(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("OUT_DIR"))
        .join("crates")
        .join(name)
}

/// Where `build.rs` wrote the link test's `Hal` of a program (`adapter::probe_board`).
pub fn probe_board_file(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("OUT_DIR"))
        .join(name)
        .join("board.rs")
}

/// Where two traces first differ (the interpreter's first), or `None` when they are equal
/// event for event: the comparison every differential test makes.
pub fn first_difference(
    interp: &[mindart_runtime::trace::TraceEvent],
    firmware: &[mindart_runtime::trace::TraceEvent],
) -> Option<String> {
    let i = interp
        .iter()
        .zip(firmware)
        // `NaN != NaN`: events that differ only by NaN arguments are equal here (their
        // Debug texts agree); the port logs compare those arguments bit for bit.
        .position(|(x, y)| x != y && format!("{x:?}") != format!("{y:?}"))
        .unwrap_or(interp.len().min(firmware.len()));
    (i < interp.len().max(firmware.len())).then(|| {
        format!(
            "event {i} of {}/{}:\n  interp:   {:?}\n  firmware: {:?}",
            interp.len(),
            firmware.len(),
            interp.get(i).map(|e| e.to_json_line()),
            firmware.get(i).map(|e| e.to_json_line())
        )
    })
}

/// One call a program made of its port (rule F-2: the port sees the same calls in the same
/// order). Compared bit for bit ([`PortCall::key`]): `NaN`s and signed zeros included.
#[derive(Clone, Debug)]
pub enum PortCall {
    /// A tick begins at this time (marked by the test driver, not by the program).
    Tick(u32),
    Read(usize, mindart_lang::ir::Value),
    /// The read failed (rule D-sensor-fault).
    ReadFault(usize),
    Command(usize, Vec<mindart_lang::ir::Value>),
    OpStart(usize, Vec<mindart_lang::ir::Value>, u32, u32),
    OpPoll(usize, u32, Option<mindart_lang::ir::Value>),
    /// The poll found the op failed (rule D-op-fault).
    OpFailed(usize, u32),
    OpAbort(usize),
    Save(usize, f32),
    Restore(usize, f32),
    Random(f32),
}

fn value_key(v: &mindart_lang::ir::Value) -> String {
    use mindart_lang::ir::Value as V;
    let b = |x: &f32| format!("{:08x}", x.to_bits());
    match v {
        V::Unit => "unit".into(),
        V::Bool(x) => format!("bool:{x}"),
        V::Int(i) => format!("int:{i}"),
        V::Num(x) => format!("num:{}", b(x)),
        V::Pos(x, y) => format!("pos:{},{}", b(x), b(y)),
        V::Pose(x, y, t) => format!("pose:{},{},{}", b(x), b(y), b(t)),
        V::Color(c) => format!("color:{c}"),
        V::None => "none".into(),
    }
}

impl PortCall {
    /// A canonical text of the call with every `f32` as its bits.
    pub fn key(&self) -> String {
        let vs =
            |xs: &[mindart_lang::ir::Value]| xs.iter().map(value_key).collect::<Vec<_>>().join(" ");
        match self {
            PortCall::Tick(t) => format!("tick {t}"),
            PortCall::Read(s, v) => format!("read {s} {}", value_key(v)),
            PortCall::ReadFault(s) => format!("read {s} fault"),
            PortCall::Command(a, args) => format!("command {a} [{}]", vs(args)),
            PortCall::OpStart(o, args, now, bound) => {
                format!("op_start {o} [{}] {now} {bound}", vs(args))
            }
            PortCall::OpPoll(o, now, r) => format!(
                "op_poll {o} {now} {}",
                r.as_ref().map_or("running".into(), value_key)
            ),
            PortCall::OpFailed(o, now) => format!("op_poll {o} {now} failed"),
            PortCall::OpAbort(o) => format!("op_abort {o}"),
            PortCall::Save(d, s) => format!("save {d} {:08x}", s.to_bits()),
            PortCall::Restore(d, s) => format!("restore {d} {:08x}", s.to_bits()),
            PortCall::Random(u) => format!("random {:08x}", u.to_bits()),
        }
    }
}

/// A port that records every call made of the port it wraps, with arguments and answers:
/// the full command log the differential tests compare (commands, op starts, polls and
/// aborts, device saves and restores, random draws, sensor reads).
pub struct LogPort<P> {
    pub inner: P,
    pub log: Vec<PortCall>,
}

impl<P> LogPort<P> {
    pub fn new(inner: P) -> LogPort<P> {
        LogPort {
            inner,
            log: Vec::new(),
        }
    }
}

impl<P: mindart_runtime::port::RobotPort> mindart_runtime::port::RobotPort for LogPort<P> {
    fn read_sensor(&mut self, s: usize) -> mindart_lang::ir::Value {
        let v = self.inner.read_sensor(s);
        self.log.push(PortCall::Read(s, v));
        v
    }
    fn try_read_sensor(&mut self, s: usize) -> Option<mindart_lang::ir::Value> {
        let v = self.inner.try_read_sensor(s);
        self.log.push(match v {
            Some(v) => PortCall::Read(s, v),
            None => PortCall::ReadFault(s),
        });
        v
    }
    fn command(&mut self, a: usize, args: &[mindart_lang::ir::Value]) {
        self.log.push(PortCall::Command(a, args.to_vec()));
        self.inner.command(a, args)
    }
    fn op_start(&mut self, op: usize, args: &[mindart_lang::ir::Value], now: u32, bound: u32) {
        self.log
            .push(PortCall::OpStart(op, args.to_vec(), now, bound));
        self.inner.op_start(op, args, now, bound)
    }
    fn op_poll(&mut self, op: usize, now: u32) -> mindart_runtime::port::OpStatus {
        let r = self.inner.op_poll(op, now);
        self.log.push(match r {
            mindart_runtime::port::OpStatus::Done(v) => PortCall::OpPoll(op, now, Some(v)),
            mindart_runtime::port::OpStatus::Running => PortCall::OpPoll(op, now, None),
            mindart_runtime::port::OpStatus::Failed => PortCall::OpFailed(op, now),
        });
        r
    }
    fn op_abort(&mut self, op: usize) {
        self.log.push(PortCall::OpAbort(op));
        self.inner.op_abort(op)
    }
    fn save_device(&mut self, d: usize) -> mindart_runtime::port::DeviceState {
        let s = self.inner.save_device(d);
        self.log.push(PortCall::Save(d, s.0));
        s
    }
    fn restore_device(&mut self, d: usize, s: mindart_runtime::port::DeviceState) {
        self.log.push(PortCall::Restore(d, s.0));
        self.inner.restore_device(d, s)
    }
    fn random_unit(&mut self) -> f32 {
        let u = self.inner.random_unit();
        self.log.push(PortCall::Random(u));
        u
    }
}

/// Where two port logs first differ (the interpreter's first), or `None` when they are equal
/// call for call, bit for bit.
pub fn first_log_difference(interp: &[PortCall], firmware: &[PortCall]) -> Option<String> {
    let i = interp
        .iter()
        .zip(firmware)
        .position(|(x, y)| x.key() != y.key())
        .unwrap_or(interp.len().min(firmware.len()));
    (i < interp.len().max(firmware.len())).then(|| {
        format!(
            "port call {i} of {}/{}:\n  interp:   {:?}\n  firmware: {:?}",
            interp.len(),
            firmware.len(),
            interp.get(i).map(PortCall::key),
            firmware.get(i).map(PortCall::key)
        )
    })
}

/// A port whose op `op` fails instead of finishing: each poll that would answer `Done` answers
/// `Failed` (rule D-op-fault), the driver of a camera that reports an error, say.
pub struct FailingOp<P> {
    pub inner: P,
    pub op: usize,
}

impl<P: mindart_runtime::port::RobotPort> mindart_runtime::port::RobotPort for FailingOp<P> {
    fn read_sensor(&mut self, s: usize) -> mindart_lang::ir::Value {
        self.inner.read_sensor(s)
    }
    fn try_read_sensor(&mut self, s: usize) -> Option<mindart_lang::ir::Value> {
        self.inner.try_read_sensor(s)
    }
    fn command(&mut self, a: usize, args: &[mindart_lang::ir::Value]) {
        self.inner.command(a, args)
    }
    fn op_start(&mut self, op: usize, args: &[mindart_lang::ir::Value], now: u32, bound: u32) {
        self.inner.op_start(op, args, now, bound)
    }
    fn op_poll(&mut self, op: usize, now: u32) -> mindart_runtime::port::OpStatus {
        match self.inner.op_poll(op, now) {
            mindart_runtime::port::OpStatus::Done(_) if op == self.op => {
                mindart_runtime::port::OpStatus::Failed
            }
            r => r,
        }
    }
    fn op_abort(&mut self, op: usize) {
        self.inner.op_abort(op)
    }
    fn save_device(&mut self, d: usize) -> mindart_runtime::port::DeviceState {
        self.inner.save_device(d)
    }
    fn restore_device(&mut self, d: usize, s: mindart_runtime::port::DeviceState) {
        self.inner.restore_device(d, s)
    }
    fn random_unit(&mut self) -> f32 {
        self.inner.random_unit()
    }
}
