//! The boundary between a robot's program and its body: what the interpreter (and the emitted
//! firmware, through its generated `Hal`) may ask of the world. The simulator implements it for
//! each simulated robot; the scripted-sensor test harness implements it from a timeline.
//!
//! Ids are the IR's platform indices (`ir::SensorId` ...). An implementation binds them by name
//! once, before the run, and refuses a platform member it does not implement.

use mindart_lang::ir::{ActuatorId, DeviceId, OpId, SensorId, Value};

/// A device's saved state (for `preserves`): for the turret, its angle in radians.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize)]
pub struct DeviceState(pub f32);

/// Result of polling an op in progress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OpStatus {
    Running,
    Done(Value),
    /// The driver reports that the op failed: it is over and yields its failure value, with
    /// an `OpFault` event (rule D-op-fault; the firmware's `Poll::Ready(Err(_))`).
    Failed,
}

pub trait RobotPort {
    /// The sensor's value at the start of this tick (rule D-2).
    fn read_sensor(&mut self, sensor: SensorId) -> Value;
    /// The sensor's value, or `None` when the read failed (the driver reported an error;
    /// rule D-sensor-fault). A port whose reads cannot fail keeps this default.
    fn try_read_sensor(&mut self, sensor: SensorId) -> Option<Value> {
        Some(self.read_sensor(sensor))
    }
    /// Latch an actuator command.
    fn command(&mut self, actuator: ActuatorId, args: &[Value]);
    /// Start an op at `now_ms`; `bound_ms` is its `takes` bound (the op must end by then).
    fn op_start(&mut self, op: OpId, args: &[Value], now_ms: u32, bound_ms: u32);
    /// Poll the op started last; `Done` (or `Failed`) at or before `start + bound_ms`.
    fn op_poll(&mut self, op: OpId, now_ms: u32) -> OpStatus;
    /// Abort the op in progress (its behavior was preempted; rule D-7).
    fn op_abort(&mut self, op: OpId);
    /// Save a stateful device's state (its behavior is being preempted and `preserves` it).
    fn save_device(&mut self, device: DeviceId) -> DeviceState;
    /// Put a stateful device back (on resume).
    fn restore_device(&mut self, device: DeviceId, state: DeviceState);
    /// Uniform in [0, 1), from this robot's own seeded stream (for `random`).
    fn random_unit(&mut self) -> f32;
}
