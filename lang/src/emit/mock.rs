//! The generated mock board (`src/mock.rs` of an emitted crate, compiled for the crate's own
//! tests and behind its `mock` feature): a `Hal` for host tests of a program whose sensor
//! answers and op outcomes the test sets, and which records every call the program makes
//! (`Call`) and every event (rule F-8).
//!
//! Knows the platform part of the IR and the stored-type mapping; must not know the scheduler.

use super::hal::{self, op_result_ty};
use super::layout::value_ty;
use super::names::{snake, variants};
use super::writer::Writer;
use crate::ir::Module;
use crate::types::Type;

/// `Default::default()`-free zero of a value type, as code.
fn zero(ty: &Type) -> String {
    match ty {
        Type::Option(_) | Type::NoneLit => "None".into(),
        Type::Bool => "false".into(),
        Type::Int => "0".into(),
        Type::Color => "0".into(),
        Type::Pos => "Pos::ZERO".into(),
        Type::Pose => "Pose::ZERO".into(),
        Type::Unit | Type::Error | Type::Stack(..) => "()".into(),
        _ => "0.0".into(),
    }
}

/// Source of `src/mock.rs` for `module`.
pub fn mock_board(module: &Module) -> String {
    let n = hal::names(module);
    let p = &module.platform;
    let sensor_v = variants(p.sensors.iter().map(|s| s.name.as_str()));
    let op_v = variants(p.ops.iter().map(|o| o.name.as_str()));
    let device_v = variants(p.devices.iter().map(|d| d.name.as_str()));
    let mut w = Writer::new();
    w.line(format!(
        "//! A mock board for host tests of program `{}`: set what the sensors answer and how each",
        module.name
    ));
    w.line(
        "//! op ends, tick the program, then look at the calls it made and the events it recorded.",
    );
    w.line("//! Compiled for this crate's tests and with the `mock` feature (it uses `std`).");
    w.blank();
    w.line("extern crate std;");
    w.blank();
    w.line("#[allow(unused_imports)]\nuse super::program::*;");
    w.line("use std::vec::Vec;");
    w.blank();
    w.line("/// The error every failing answer of the mock gives.");
    w.line("#[derive(Clone, Copy, Debug, PartialEq, Eq)]");
    w.line("pub struct MockError;");
    w.blank();
    w.line("/// How the next run of an op ends, counted from its start.");
    w.line("#[derive(Clone, Copy, Debug, PartialEq)]");
    w.open("pub enum Outcome<T> {");
    w.line("/// Done (`Ok`) or failed (`Err`, rule D-op-fault) at the first poll `ms` or more after the start.");
    w.line("After { ms: u32, result: Result<T, MockError> },");
    w.line("/// Never done: the kernel cuts it off at its bound (rule D-takes).");
    w.line("Never,");
    w.close("}");
    w.blank();
    w.line("/// One op of the mock: the outcome of every run, the run in progress, the last arguments.");
    w.line("#[derive(Clone, Copy, Debug, PartialEq)]");
    w.open("pub struct MockOp<T, A> {");
    w.line("pub outcome: Outcome<T>,");
    w.line("/// When the run in progress started, if one is.");
    w.line("pub started_ms: Option<u32>,");
    w.line("/// The arguments of the last start.");
    w.line("pub last_args: Option<A>,");
    w.close("}");
    w.blank();
    w.open("impl<T: Copy, A> MockOp<T, A> {");
    w.line("/// Done with `result` at once.");
    w.open("pub fn done(result: T) -> Self {");
    w.line("MockOp { outcome: Outcome::After { ms: 0, result: Ok(result) }, started_ms: None, last_args: None }");
    w.close("}");
    w.line("#[allow(dead_code)] // a platform without ops polls nothing");
    w.open("fn poll(&mut self, now_ms: u32) -> core::task::Poll<Result<T, MockError>> {");
    w.open("match (self.outcome, self.started_ms) {");
    w.open("(Outcome::After { ms, result }, Some(t0)) if now_ms >= t0.saturating_add(ms) => {");
    w.line("self.started_ms = None;");
    w.line("core::task::Poll::Ready(result)");
    w.close("}");
    w.line("_ => core::task::Poll::Pending,");
    w.close("}");
    w.close("}");
    w.close("}");
    w.blank();
    w.line("/// One call the program made of the board, in order (sensor reads included).");
    w.line("#[derive(Clone, Copy, Debug, PartialEq)]");
    w.open("pub enum Call {");
    w.line("Read(Sensor),\nCommand(Command),\nOpStart { op: Op, now_ms: u32, bound_ms: u32 },\nOpPoll { op: Op, now_ms: u32 },\nOpAbort(Op),\nSave(Device),\nRestore(Device, f32),\nRandom,");
    w.close("}");
    w.blank();
    w.line("/// The mock board. Every field is the test's to set or read between ticks.");
    w.line("#[derive(Debug)]");
    w.open("pub struct MockHal {");
    for (s, name) in p.sensors.iter().zip(&n.sensors) {
        w.line(format!(
            "/// What sensor `{}` answers at each read (kept until changed).",
            s.name
        ));
        w.line(format!(
            "pub {name}: Result<{}, MockError>,",
            value_ty(&s.ty)
        ));
    }
    for (o, (start, _, _)) in p.ops.iter().zip(&n.ops) {
        let field = start.trim_end_matches("_start");
        let args: Vec<String> = o.params.iter().map(|(_, t)| value_ty(t)).collect();
        w.line(format!("/// Op `{}`.", o.name));
        w.line(format!(
            "pub {field}: MockOp<{}, ({}{})>,",
            op_result_ty(o),
            args.join(", "),
            if args.len() == 1 { "," } else { "" }
        ));
    }
    for (d, names) in p.devices.iter().zip(&n.devices) {
        if names.is_some() {
            w.line(format!(
                "/// The state of device `{}` (what a save reads and a restore writes).",
                d.name
            ));
            w.line(format!("pub {}_state: f32,", snake(&d.name)));
        }
    }
    w.line("/// What `random_unit` answers.");
    w.line("pub random: f32,");
    w.line("/// Every call, in order.");
    w.line("pub calls: Vec<Call>,");
    w.line("/// Every event, with the tick's `now`.");
    w.line("pub events: Vec<(u32, Event)>,");
    w.close("}");
    w.blank();
    w.open("impl Default for MockHal {");
    w.line(
        "/// Every sensor reads its zero, every op is done at once with its zero, `random` is 0.5.",
    );
    w.open("fn default() -> MockHal {");
    w.open("MockHal {");
    for (s, name) in p.sensors.iter().zip(&n.sensors) {
        w.line(format!("{name}: Ok({}),", zero(&s.ty)));
    }
    for (o, (start, _, _)) in p.ops.iter().zip(&n.ops) {
        let field = start.trim_end_matches("_start");
        let r = o.ret.clone().unwrap_or(Type::Unit);
        w.line(format!("{field}: MockOp::done({}),", zero(&r)));
    }
    for (d, names) in p.devices.iter().zip(&n.devices) {
        if names.is_some() {
            w.line(format!("{}_state: 0.0,", snake(&d.name)));
        }
    }
    w.line("random: 0.5,\ncalls: Vec::new(),\nevents: Vec::new(),");
    w.close("}");
    w.close("}");
    w.close("}");
    w.blank();
    w.open("impl MockHal {");
    w.line("/// The commands the program sent, in order.");
    w.open("pub fn commands(&self) -> Vec<Command> {");
    w.line("self.calls.iter().filter_map(|c| match c { Call::Command(x) => Some(*x), _ => None }).collect()");
    w.close("}");
    w.line("/// Tick `program` at `0, dt, 2dt, ...` below `until_ms`, calling `before(self, now)` first each time.");
    w.open("pub fn run(&mut self, program: &mut Program, until_ms: u32, dt_ms: u32, before: &mut dyn FnMut(&mut MockHal, u32)) {");
    w.line("let mut now = 0u32;");
    w.open("while now < until_ms {");
    w.line("before(self, now);");
    w.line("program.tick(self, now);");
    w.open("now = match now.checked_add(dt_ms.max(1)) {");
    w.line("Some(t) => t,\nNone => break,");
    w.close("};");
    w.close("}");
    w.close("}");
    w.close("}");
    w.blank();
    w.open("impl Hal for MockHal {");
    w.line("type Error = MockError;");
    for (i, (s, name)) in p.sensors.iter().zip(&n.sensors).enumerate() {
        w.open(format!(
            "fn {name}(&mut self) -> Result<{}, MockError> {{",
            value_ty(&s.ty)
        ));
        w.line(format!(
            "self.calls.push(Call::Read(Sensor::{}));",
            sensor_v[i]
        ));
        w.line(format!("self.{name}"));
        w.close("}");
    }
    let act_v = &n.actuator_variants;
    for (i, (a, name)) in p.actuators.iter().zip(&n.actuators).enumerate() {
        let params: Vec<String> = a
            .params
            .iter()
            .map(|(pn, t)| format!("{}: {}", snake(pn), value_ty(t)))
            .collect();
        let fields: Vec<String> = a
            .params
            .iter()
            .map(|(pn, t)| match t {
                Type::Option(_) => format!("{0}: Opt::from({0})", snake(pn)),
                _ => snake(pn),
            })
            .collect();
        let sep = if params.is_empty() { "" } else { ", " };
        w.open(format!("fn {name}(&mut self{sep}{}) {{", params.join(", ")));
        if fields.is_empty() {
            w.line(format!(
                "self.calls.push(Call::Command(Command::{}));",
                act_v[i]
            ));
        } else {
            w.line(format!(
                "self.calls.push(Call::Command(Command::{} {{ {} }}));",
                act_v[i],
                fields.join(", ")
            ));
        }
        w.close("}");
    }
    for (i, (o, (start, poll, abort))) in p.ops.iter().zip(&n.ops).enumerate() {
        let field = start.trim_end_matches("_start");
        let mut params: Vec<String> = o
            .params
            .iter()
            .map(|(pn, t)| format!("{}: {}", snake(pn), value_ty(t)))
            .collect();
        let names: Vec<String> = o.params.iter().map(|(pn, _)| snake(pn)).collect();
        params.push("now_ms: u32".into());
        params.push("bound_ms: u32".into());
        let v = &op_v[i];
        w.open(format!("fn {start}(&mut self, {}) {{", params.join(", ")));
        w.line(format!(
            "self.calls.push(Call::OpStart {{ op: Op::{v}, now_ms, bound_ms }});"
        ));
        w.line(format!("self.{field}.started_ms = Some(now_ms);"));
        w.line(format!(
            "self.{field}.last_args = Some(({}{}));",
            names.join(", "),
            if names.len() == 1 { "," } else { "" }
        ));
        w.close("}");
        w.open(format!(
            "fn {poll}(&mut self, now_ms: u32) -> Poll<Result<{}, MockError>> {{",
            op_result_ty(o)
        ));
        w.line(format!(
            "self.calls.push(Call::OpPoll {{ op: Op::{v}, now_ms }});"
        ));
        w.line(format!("self.{field}.poll(now_ms)"));
        w.close("}");
        w.open(format!("fn {abort}(&mut self) {{"));
        w.line(format!("self.calls.push(Call::OpAbort(Op::{v}));"));
        w.line(format!("self.{field}.started_ms = None;"));
        w.close("}");
    }
    for (i, (d, names)) in p.devices.iter().zip(&n.devices).enumerate() {
        if let Some((save, restore)) = names {
            let f = format!("{}_state", snake(&d.name));
            let v = &device_v[i];
            w.open(format!("fn {save}(&mut self) -> f32 {{"));
            w.line(format!("self.calls.push(Call::Save(Device::{v}));"));
            w.line(format!("self.{f}"));
            w.close("}");
            w.open(format!("fn {restore}(&mut self, state: f32) {{"));
            w.line(format!(
                "self.calls.push(Call::Restore(Device::{v}, state));"
            ));
            w.line(format!("self.{f} = state;"));
            w.close("}");
        }
    }
    w.open("fn random_unit(&mut self) -> f32 {");
    w.line("self.calls.push(Call::Random);");
    w.line("self.random");
    w.close("}");
    w.open("fn event(&mut self, now_ms: u32, e: Event) {");
    w.line("self.events.push((now_ms, e));");
    w.close("}");
    w.close("}");
    w.blank();
    w.line("#[cfg(test)]");
    w.open("mod tests {");
    w.line("use super::*;");
    w.blank();
    w.line("/// Rule D-2 on the mock: each tick reads every sensor once, in sensor order, first.");
    w.line("#[test]");
    w.open("fn each_tick_reads_every_sensor_once_in_order() {");
    w.line("let mut program = Program::new(Params::default());");
    w.line("let mut hal = MockHal::default();");
    w.open("for tick in 0..3u32 {");
    w.line("hal.calls.clear();");
    w.line("program.tick(&mut hal, tick * 100);");
    w.line("let reads: Vec<Call> = hal.calls.iter().copied().take(N_SENSORS).collect();");
    w.line("let want: Vec<Call> = Sensor::ALL.iter().map(|&s| Call::Read(s)).collect();");
    w.line("assert_eq!(reads, want);");
    w.line("assert!(hal.calls[N_SENSORS..].iter().all(|c| !matches!(c, Call::Read(_))));");
    w.close("}");
    w.close("}");
    w.blank();
    w.line("/// Rule D-sensor-fault on the mock: a failing read is recorded once per tick, per sensor.");
    w.line("#[test]");
    w.open("fn a_failing_sensor_is_a_fault_event_each_tick() {");
    match p.sensors.first() {
        Some(_) => {
            let first = &n.sensors[0];
            w.line("let mut program = Program::new(Params::default());");
            w.line("let mut hal = MockHal::default();");
            w.line(format!("hal.{first} = Err(MockError);"));
            w.line("hal.run(&mut program, 500, 100, &mut |_, _| {});");
            w.line(format!(
                "let faults = hal.events.iter().filter(|(_, e)| *e == Event::SensorFault {{ sensor: Sensor::{} }}).count();",
                sensor_v[0]
            ));
            w.line("assert_eq!(faults, 5);");
        }
        None => w.line("// The platform has no sensors."),
    }
    w.close("}");
    w.close("}");
    w.finish()
}
