//! The generated `Hal` trait: what the firmware asks of the board, one method per platform
//! member. Sensors are read, actuators commanded, ops started and polled (never blocking: the
//! tick must return), stateful devices saved and restored for `preserves`, and `random_unit`
//! and `event` connect the program to the robot's random stream and to a trace.
//!
//! Knows the platform part of the IR and the stored-type mapping; must not know the scheduler.

use super::layout::value_ty;
use super::names::{snake, variants};
use super::writer::Writer;
use crate::ir::{Module, OpIr};

/// Method names for one platform member, shared by the trait and the code that calls it.
pub struct HalNames {
    pub sensors: Vec<String>,
    pub actuators: Vec<String>,
    /// `(start, poll, abort)` per op.
    pub ops: Vec<(String, String, String)>,
    /// `(save, restore)` per device; `None` unless the device is stateful and preserved.
    pub devices: Vec<Option<(String, String)>>,
    /// The `Actuator` (and `Command`) variant of each actuator.
    pub actuator_variants: Vec<String>,
}

pub fn names(module: &Module) -> HalNames {
    let p = &module.platform;
    let preserved = |d: usize| {
        module
            .states
            .iter()
            .flat_map(|s| &s.behaviors)
            .any(|b| b.preserves.contains(&d))
    };
    HalNames {
        sensors: p.sensors.iter().map(|s| snake(&s.name)).collect(),
        actuators: p.actuators.iter().map(|a| snake(&a.name)).collect(),
        actuator_variants: variants(p.actuators.iter().map(|a| a.name.as_str())),
        ops: p
            .ops
            .iter()
            .map(|o| {
                let n = snake(&o.name);
                (
                    format!("{n}_start"),
                    format!("{n}_poll"),
                    format!("{n}_abort"),
                )
            })
            .collect(),
        devices: p
            .devices
            .iter()
            .enumerate()
            .map(|(i, d)| {
                (d.stateful && preserved(i)).then(|| {
                    let n = snake(&d.name);
                    (format!("save_{n}"), format!("restore_{n}"))
                })
            })
            .collect(),
    }
}

/// Rust type an op's poll returns when done.
pub fn op_result_ty(op: &OpIr) -> String {
    match &op.ret {
        Some(t) => value_ty(t),
        None => "()".into(),
    }
}

pub fn write_trait(w: &mut Writer, module: &Module, n: &HalNames) {
    let p = &module.platform;
    w.line(format!(
        "/// The board under program `{}`: one method per member of platform `{}`.",
        module.name, p.name
    ));
    w.line("///");
    w.line(
        "/// Nothing here may block: an op is started, then polled once per tick until it is done,",
    );
    w.line(
        "/// and must be done by `start + bound_ms`; the kernel aborts one still pending a tick's",
    );
    w.line(
        "/// rounding later and gives its failure value (rule D-takes). Time is supplied by the",
    );
    w.line("/// caller of `tick`.");
    w.open("pub trait Hal {");
    w.line("/// A driver's error. A failed sensor read is recorded (`Event::SensorFault`) and the");
    w.line(
        "/// program sees the sensor type's zero for that tick (rule D-sensor-fault); a failed op",
    );
    w.line("/// is recorded (`Event::OpFault`) and yields its failure value (rule D-op-fault).");
    w.line("type Error;");
    for (s, name) in p.sensors.iter().zip(&n.sensors) {
        w.line(format!(
            "/// sensor `{}: {}`, sampled once at the start of each tick.",
            s.name, s.ty
        ));
        w.line(format!(
            "fn {name}(&mut self) -> Result<{}, Self::Error>;",
            value_ty(&s.ty)
        ));
    }
    for (a, name) in p.actuators.iter().zip(&n.actuators) {
        let params: Vec<String> = a
            .params
            .iter()
            .map(|(pn, t)| format!("{}: {}", snake(pn), value_ty(t)))
            .collect();
        w.line(format!(
            "/// actuator `{}`: latch the command until the next one.",
            a.name
        ));
        let sep = if params.is_empty() { "" } else { ", " };
        w.line(format!("fn {name}(&mut self{sep}{});", params.join(", ")));
    }
    for (o, (start, poll, abort)) in p.ops.iter().zip(&n.ops) {
        let mut params: Vec<String> = o
            .params
            .iter()
            .map(|(pn, t)| format!("{}: {}", snake(pn), value_ty(t)))
            .collect();
        params.push("now_ms: u32".into());
        params.push("bound_ms: u32".into());
        let atomic = if o.atomic { ", atomic" } else { "" };
        w.line(format!(
            "/// op `{}` (takes {} ms{atomic}): begin it.",
            o.name, o.takes_ms
        ));
        w.line(format!("fn {start}(&mut self, {});", params.join(", ")));
        w.line(format!(
            "/// op `{}`: `Ready(Ok(_))` once it is done, `Ready(Err(_))` if it failed (rule D-op-fault).",
            o.name
        ));
        w.line(format!(
            "fn {poll}(&mut self, now_ms: u32) -> Poll<Result<{}, Self::Error>>;",
            op_result_ty(o)
        ));
        w.line(format!(
            "/// op `{}`: give up the op in progress (its behavior was preempted or stopped).",
            o.name
        ));
        w.line(format!("fn {abort}(&mut self);"));
    }
    for (d, names) in p.devices.iter().zip(&n.devices) {
        if let Some((save, restore)) = names {
            w.line(format!(
                "/// device `{}`: its state, saved when a behavior that preserves it is preempted.",
                d.name
            ));
            w.line(format!("fn {save}(&mut self) -> f32;"));
            w.line(format!(
                "/// device `{}`: put a saved state back (on resume).",
                d.name
            ));
            w.line(format!("fn {restore}(&mut self, state: f32);"));
        }
    }
    w.line("/// Uniform in [0, 1), from this robot's own seeded stream (`random`).");
    w.line("fn random_unit(&mut self) -> f32;");
    w.line("/// Trace hook: the events the interpreter records (rule D-21). Default: ignore them.");
    w.line("fn event(&mut self, _now_ms: u32, _e: Event) {}");
    w.close("}");
}
