//! Test support: source text of a `Hal` implementation backed by a `mindart_runtime`
//! `RobotPort`, and of the map from the emitted crate's `Event` to the interpreter's, for the
//! differential tests (`firmware-tests`). Emitted beside a program module as its sibling.
//!
//! Knows the runtime's port and trace vocabulary by name only (as text); it does not link the
//! runtime.

use super::hal;
use super::layout::value_ty;
use super::names::snake;
use super::writer::Writer;
use crate::ir::Module;
use crate::types::Type;

fn from_ir(ty: &Type, v: &str) -> String {
    match ty {
        Type::Bool => format!("{v}.as_bool()"),
        Type::Int => format!("{v}.as_i32()"),
        Type::Color => format!("match {v} {{ IrValue::Color(c) => c, _ => 0 }}"),
        Type::Pos => format!("match {v} {{ IrValue::Pos(x, y) | IrValue::Pose(x, y, _) => fw::Pos {{ x, y }}, _ => fw::Pos::default() }}"),
        Type::Pose => format!("match {v} {{ IrValue::Pose(x, y, theta) => fw::Pose {{ x, y, theta }}, _ => fw::Pose::default() }}"),
        Type::Option(inner) => format!(
            "match {v} {{ IrValue::None => None, inner => Some({}) }}",
            from_ir(inner, "inner")
        ),
        Type::Unit | Type::Error | Type::NoneLit | Type::Stack(..) => "()".into(),
        _ => format!("{v}.as_f32()"),
    }
}

/// Value form of a stored field (an `Opt` for an option).
fn load(v: String, ty: &Type) -> String {
    match ty {
        Type::Option(_) => format!("{v}.get()"),
        _ => v,
    }
}

fn to_ir(ty: &Type, v: &str) -> String {
    match ty {
        Type::Bool => format!("IrValue::Bool({v})"),
        Type::Int => format!("IrValue::Int({v})"),
        Type::Color => format!("IrValue::Color({v})"),
        Type::Pos => format!("IrValue::Pos({v}.x, {v}.y)"),
        Type::Pose => format!("IrValue::Pose({v}.x, {v}.y, {v}.theta)"),
        Type::Option(inner) => format!(
            "match {v} {{ Some(x) => {}, None => IrValue::None }}",
            to_ir(inner, "x")
        ),
        _ => format!("IrValue::Num({v})"),
    }
}

/// Source of a module (sibling of the emitted `program` module) that implements the program's
/// `Hal` over any `mindart_runtime::port::RobotPort` and maps its events to the interpreter's.
/// The port sees exactly the calls the interpreter would make, in the same order.
pub fn port_adapter(module: &Module) -> String {
    let n = hal::names(module);
    let p = &module.platform;
    let mut w = Writer::new();
    w.line(format!(
        "//! `Hal` of program `{}` over a `RobotPort`, and its events as the interpreter's.",
        module.name
    ));
    w.line("use super::program as fw;");
    w.line("#[allow(unused_imports)]\nuse super::program::{Pos, Pose};");
    w.line("use mindart_lang::ir::Value as IrValue;");
    w.line(
        "#[allow(unused_imports)]\nuse mindart_runtime::port::{DeviceState, OpStatus, RobotPort};",
    );
    w.line("use mindart_runtime::trace::{Event as RtEvent, TraceEvent};");
    w.line(
        "#[allow(unused_imports)] // a platform without ops polls nothing\nuse core::task::Poll;",
    );
    w.blank();
    w.line("/// A board made of a `RobotPort`; keeps the program's events (when `record`).");
    w.open("pub struct PortHal<'a> {");
    w.line("pub port: &'a mut dyn RobotPort,\npub record: bool,\npub events: Vec<TraceEvent>,\npub robot: u32,");
    w.close("}");
    w.blank();
    w.open("impl fw::Hal for PortHal<'_> {");
    w.line("type Error = ();");
    for (i, (s, name)) in p.sensors.iter().zip(&n.sensors).enumerate() {
        w.open(format!(
            "fn {name}(&mut self) -> Result<{}, ()> {{",
            value_ty(&s.ty)
        ));
        w.line(format!(
            "let v = self.port.try_read_sensor({i}).ok_or(())?;"
        ));
        w.line(format!("Ok({})", from_ir(&s.ty, "v")));
        w.close("}");
    }
    for (i, (a, name)) in p.actuators.iter().zip(&n.actuators).enumerate() {
        let params: Vec<String> = a
            .params
            .iter()
            .map(|(pn, t)| format!("{}: {}", snake(pn), value_ty(t)))
            .collect();
        let vals: Vec<String> = a
            .params
            .iter()
            .map(|(pn, t)| to_ir(t, &snake(pn)))
            .collect();
        let sep = if params.is_empty() { "" } else { ", " };
        w.open(format!("fn {name}(&mut self{sep}{}) {{", params.join(", ")));
        w.line(format!("self.port.command({i}, &[{}]);", vals.join(", ")));
        w.close("}");
    }
    for (i, (o, (start, poll, abort))) in p.ops.iter().zip(&n.ops).enumerate() {
        let mut params: Vec<String> = o
            .params
            .iter()
            .map(|(pn, t)| format!("{}: {}", snake(pn), value_ty(t)))
            .collect();
        params.push("now_ms: u32".into());
        params.push("bound_ms: u32".into());
        let vals: Vec<String> = o
            .params
            .iter()
            .map(|(pn, t)| to_ir(t, &snake(pn)))
            .collect();
        w.open(format!("fn {start}(&mut self, {}) {{", params.join(", ")));
        w.line(format!(
            "self.port.op_start({i}, &[{}], now_ms, bound_ms);",
            vals.join(", ")
        ));
        w.close("}");
        w.open(format!(
            "fn {poll}(&mut self, now_ms: u32) -> Poll<Result<{}, ()>> {{",
            hal::op_result_ty(o)
        ));
        w.open(format!("match self.port.op_poll({i}, now_ms) {{"));
        w.line("OpStatus::Running => Poll::Pending,");
        w.line("OpStatus::Failed => Poll::Ready(Err(())),");
        let ret = o.ret.clone().unwrap_or(Type::Unit);
        let bind = if o.ret.is_some() { "v" } else { "_" };
        w.line(format!(
            "OpStatus::Done({bind}) => Poll::Ready(Ok({})),",
            from_ir(&ret, "v")
        ));
        w.close("}");
        w.close("}");
        w.open(format!("fn {abort}(&mut self) {{"));
        w.line(format!("self.port.op_abort({i});"));
        w.close("}");
    }
    for (i, d) in n.devices.iter().enumerate() {
        if let Some((save, restore)) = d {
            w.open(format!("fn {save}(&mut self) -> f32 {{"));
            w.line(format!("self.port.save_device({i}).0"));
            w.close("}");
            w.open(format!("fn {restore}(&mut self, state: f32) {{"));
            w.line(format!(
                "self.port.restore_device({i}, DeviceState(state));"
            ));
            w.close("}");
        }
    }
    w.open("fn random_unit(&mut self) -> f32 {");
    w.line("self.port.random_unit()");
    w.close("}");
    w.open("fn event(&mut self, now_ms: u32, e: fw::Event) {");
    w.open("if self.record {");
    w.line("self.events.push(TraceEvent { t_ms: now_ms, robot: self.robot, event: event(e) });");
    w.close("}");
    w.close("}");
    w.close("}");
    w.blank();
    w.line("/// A command's arguments as the interpreter's trace values.");
    w.open("fn args(c: fw::Command) -> Vec<IrValue> {");
    w.open("match c {");
    for (a, v) in p.actuators.iter().zip(&n.actuator_variants) {
        let fields: Vec<String> = a.params.iter().map(|(pn, _)| snake(pn)).collect();
        let vals: Vec<String> = a
            .params
            .iter()
            .map(|(pn, t)| to_ir(t, &load(snake(pn), t)))
            .collect();
        w.line(format!(
            "fw::Command::{v} {{ {} }} => vec![{}],",
            fields.join(", "),
            vals.join(", ")
        ));
    }
    w.close("}");
    w.close("}");
    w.blank();
    w.line(ADAPTER_TAIL);
    w.finish()
}

/// Source of a module that implements the program's `Hal` for the no-panic link test
/// (`firmware-tests/tests/no_panic_link.rs`): every sensor reading, op result and device state
/// is `Opaque::opaque()` and every argument goes to `sink`, both defined by the enclosing
/// `#![no_std]` binary so the optimizer can assume nothing about what the board answers.
/// Expects `fw` to name the firmware crate in the parent module.
pub fn probe_board(module: &Module) -> String {
    let n = hal::names(module);
    let p = &module.platform;
    let mut w = Writer::new();
    w.line(format!(
        "//! `Hal` of program `{}` whose answers the optimizer cannot know.",
        module.name
    ));
    w.line("use super::{fw, sink, Opaque};");
    w.line("#[allow(unused_imports)] // a platform without ops polls nothing");
    w.line("use core::task::Poll;");
    w.line("#[allow(unused_imports)]\nuse fw::{Pos, Pose};");
    w.blank();
    w.open("impl Opaque for fw::Pos {");
    w.line("fn opaque() -> Self {\n    fw::Pos { x: Opaque::opaque(), y: Opaque::opaque() }\n}");
    w.close("}");
    w.open("impl Opaque for fw::Pose {");
    w.line("fn opaque() -> Self {\n    fw::Pose { x: Opaque::opaque(), y: Opaque::opaque(), theta: Opaque::opaque() }\n}");
    w.close("}");
    w.blank();
    w.line("pub struct Board;");
    w.blank();
    w.open("impl fw::Hal for Board {");
    // Reads and ops may fail too, so the failure paths are in the link (F-7).
    w.line("type Error = ();");
    for (s, name) in p.sensors.iter().zip(&n.sensors) {
        w.open(format!(
            "fn {name}(&mut self) -> Result<{}, Self::Error> {{",
            value_ty(&s.ty)
        ));
        w.line("Opaque::opaque()");
        w.close("}");
    }
    let sig = |params: &[(String, Type)]| -> (Vec<String>, Vec<String>) {
        params
            .iter()
            .map(|(pn, t)| (format!("{}: {}", snake(pn), value_ty(t)), snake(pn)))
            .unzip()
    };
    for (a, name) in p.actuators.iter().zip(&n.actuators) {
        let (params, vals) = sig(&a.params);
        let sep = if params.is_empty() { "" } else { ", " };
        w.open(format!("fn {name}(&mut self{sep}{}) {{", params.join(", ")));
        w.line(format!("sink(({},));", vals.join(", ")));
        w.close("}");
    }
    for (o, (start, poll, abort)) in p.ops.iter().zip(&n.ops) {
        let (mut params, mut vals) = sig(&o.params);
        params.push("now_ms: u32".into());
        params.push("bound_ms: u32".into());
        vals.push("now_ms".into());
        vals.push("bound_ms".into());
        w.open(format!("fn {start}(&mut self, {}) {{", params.join(", ")));
        w.line(format!("sink(({},));", vals.join(", ")));
        w.close("}");
        w.open(format!(
            "fn {poll}(&mut self, now_ms: u32) -> Poll<Result<{}, Self::Error>> {{",
            hal::op_result_ty(o)
        ));
        w.line("sink(now_ms);");
        w.line("Opaque::opaque()");
        w.close("}");
        w.open(format!("fn {abort}(&mut self) {{"));
        w.line("sink(());");
        w.close("}");
    }
    for (save, restore) in n.devices.iter().flatten() {
        w.open(format!("fn {save}(&mut self) -> f32 {{"));
        w.line("Opaque::opaque()");
        w.close("}");
        w.open(format!("fn {restore}(&mut self, state: f32) {{"));
        w.line("sink(state);");
        w.close("}");
    }
    w.open("fn random_unit(&mut self) -> f32 {");
    w.line("Opaque::opaque()");
    w.close("}");
    w.open("fn event(&mut self, now_ms: u32, e: fw::Event) {");
    w.line("sink((now_ms, e));");
    w.close("}");
    w.close("}");
    w.finish()
}

const ADAPTER_TAIL: &str = r#"fn b(x: fw::BehaviorRef) -> (usize, usize) {
    (x.state.index(), x.slot.index())
}

fn devices(r: &fw::Resources) -> Vec<usize> {
    r.iter().map(fw::Device::index).collect()
}

/// The firmware's event as the interpreter's `trace::Event`.
pub fn event(e: fw::Event) -> RtEvent {
    use fw::Event as E;
    match e {
        E::StateChange { from, to } => RtEvent::StateChange { from: from.index(), to: to.index() },
        E::Ready { b: x } => RtEvent::Ready { b: b(x) },
        E::Unready { b: x } => RtEvent::Unready { b: b(x) },
        E::Start { b: x } => RtEvent::Start { b: b(x) },
        E::Preempt { b: x, by } => RtEvent::Preempt { b: b(x), by: b(by) },
        E::Resume { b: x } => RtEvent::Resume { b: b(x) },
        E::Finish { b: x } => RtEvent::Finish { b: b(x) },
        E::Stop { b: x } => RtEvent::Stop { b: b(x) },
        E::Block { b: x, resource } => RtEvent::Block { b: b(x), resource: resource.index() },
        E::Unblock { b: x, resource } => RtEvent::Unblock { b: b(x), resource: resource.index() },
        E::Deadlock { b: x } => RtEvent::Deadlock { b: b(x) },
        E::LockTake { b: x, resources } => RtEvent::LockTake { b: b(x), resources: devices(&resources) },
        E::LockRelease { b: x, resources } => RtEvent::LockRelease { b: b(x), resources: devices(&resources) },
        E::OpStart { b: x, op } => RtEvent::OpStart { b: b(x), op: op.index() },
        E::OpEnd { b: x, op } => RtEvent::OpEnd { b: b(x), op: op.index() },
        E::OpAbort { b: x, op } => RtEvent::OpAbort { b: b(x), op: op.index() },
        E::SensorFault { sensor } => RtEvent::SensorFault { sensor: sensor.index() },
        E::OpFault { b: x, op } => RtEvent::OpFault { b: b(x), op: op.index() },
        E::Command { b: x, command } => RtEvent::Command {
            b: b(x),
            actuator: command.actuator().index(),
            args: args(command),
        },
        E::Save { b: x, device } => RtEvent::Save { b: b(x), device: device.index() },
        E::Restore { b: x, device } => RtEvent::Restore { b: b(x), device: device.index() },
    }
}

/// Runs the firmware on `port` for ticks `0, dt, 2dt, ...` below `until_ms` (as
/// `run_scripted` runs the interpreter), calling `before(port, now)` before each tick; returns
/// its trace.
pub fn run<P: RobotPort>(
    port: &mut P,
    until_ms: u32,
    dt_ms: u32,
    robot: u32,
    before: &mut dyn FnMut(&mut P, u32),
) -> Vec<TraceEvent> {
    let mut program = fw::Program::new(fw::Params::default());
    let mut events = Vec::new();
    let dt = dt_ms.max(1);
    let mut now = 0u32;
    while now < until_ms {
        before(port, now);
        let mut hal = PortHal { port: &mut *port, record: true, events: std::mem::take(&mut events), robot };
        program.tick(&mut hal, now);
        events = hal.events;
        now = match now.checked_add(dt) {
            Some(n) => n,
            None => break,
        };
    }
    events
}"#;
