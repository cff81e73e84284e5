//! The forager's generated `Hal` over embedded-hal 1.0 traits: any board whose digital inputs
//! implement `InputPin`, whose motor and servo outputs implement `SetDutyCycle` and whose
//! direction and beacon lines implement `OutputPin` can run it. `main.rs` wires it to an
//! STM32F411; another board only builds a `Board` from its own pins.
//!
//! What is real here: the seven switches and detectors, the two tracks (PWM speed plus a
//! direction line each), the gripper and turret servos, the beacon, and the ops `aim_turret`
//! (a servo move that settles in its 300 ms) and `turn` (timed spin in place). What is not:
//! this board has no CMUCam driver, so the camera ops (`localize`, `find_beacon`,
//! `sight_landmark`, `landmark_size`, `home_direction`) report failure at their first poll
//! (`Err(BoardError::NoCamera)`, rule D-op-fault): the program records `OpFault` and takes
//! their failure value (`none`, `0.0`), and every bound `mindartc check` proved still holds.
//! Put your camera driver in their `_start`/`_poll` (never blocking: see docs/firmware.md).

use core::f32::consts::PI;
use core::task::Poll;
use embedded_hal::digital::{InputPin, OutputPin};
use embedded_hal::pwm::SetDutyCycle;
use forager_firmware::{Event, Hal};

/// Why a read or an op failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoardError {
    /// A digital input could not be read.
    Input,
    /// The op needs the camera, which this board has no driver for.
    NoCamera,
}

/// The seven inputs, in the platform's sensor order: `ir_front`, `ir_left`, `ir_right`,
/// `bump_front`, `bump_rear`, `in_gripper`, `holding`. Each is a switch or an IR detector
/// pulling its line low when it sees something (pull-ups on).
pub const N_INPUTS: usize = 7;

/// Turn rate of the tracks spinning in place at full power, rad/s (`turn`).
const TURN_RATE: f32 = 1.2;
/// Servo pulses, in µs of the 20 ms (50 Hz) period.
const SERVO_PERIOD_US: u16 = 20_000;
const GRIPPER_OPEN_US: u16 = 1_000;
const GRIPPER_CLOSED_US: u16 = 2_000;
/// The turret's servo time to settle, ms: the platform's `aim_turret ... takes 300ms`.
const TURRET_SETTLE_MS: u32 = 300;

/// A timed op in progress: when it is done.
#[derive(Clone, Copy)]
struct Timed {
    done_ms: u32,
}

/// The robot's body, generic over its pins.
pub struct Board<I, M, O, S> {
    inputs: [I; N_INPUTS],
    /// Track speed, left and right.
    motors: [M; 2],
    /// Track direction, left and right (high: forward).
    directions: [O; 2],
    gripper: S,
    turret: S,
    beacon: O,
    /// The turret's angle as last commanded, radians relative to the heading.
    turret_angle: f32,
    aim: Option<Timed>,
    turn: Option<Timed>,
    /// xorshift32 state of `random_unit`.
    seed: u32,
    /// Trace events seen (the `event` hook): a cheap liveness count for a debugger.
    pub events: u32,
}

impl<I, M, O, S> Board<I, M, O, S>
where
    I: InputPin,
    M: SetDutyCycle,
    O: OutputPin,
    S: SetDutyCycle,
{
    /// A board from its pins; `seed` (non-zero) seeds `random_unit`.
    pub fn new(
        inputs: [I; N_INPUTS],
        motors: [M; 2],
        directions: [O; 2],
        gripper: S,
        turret: S,
        beacon: O,
        seed: u32,
    ) -> Self {
        let mut b = Board {
            inputs,
            motors,
            directions,
            gripper,
            turret,
            beacon,
            turret_angle: 0.0,
            aim: None,
            turn: None,
            seed: seed.max(1),
            events: 0,
        };
        b.stop();
        b.point_turret(0.0);
        b
    }

    fn input(&mut self, k: usize) -> Result<bool, BoardError> {
        match self.inputs.get_mut(k) {
            Some(pin) => pin.is_low().map_err(|_| BoardError::Input),
            None => Err(BoardError::Input),
        }
    }

    /// Track `side` at power `p` in [-1, 1]. An output error cannot be reported (a command
    /// has no result): the next command sets the line again.
    fn track(&mut self, side: usize, p: f32) {
        let p = if p.is_nan() { 0.0 } else { p.clamp(-1.0, 1.0) };
        if let Some(d) = self.directions.get_mut(side) {
            let _ = if p >= 0.0 { d.set_high() } else { d.set_low() };
        }
        if let Some(m) = self.motors.get_mut(side) {
            let _ = m.set_duty_cycle_fraction((p.abs() * 1000.0) as u16, 1000);
        }
    }

    fn stop(&mut self) {
        self.track(0, 0.0);
        self.track(1, 0.0);
    }

    fn point_turret(&mut self, a: f32) {
        let a = if a.is_nan() {
            0.0
        } else {
            a.clamp(-PI / 2.0, PI / 2.0)
        };
        self.turret_angle = a;
        // 1.5 ms centred, ±0.5 ms for ±90°.
        let us = 1_500.0 + a / (PI / 2.0) * 500.0;
        let _ = self
            .turret
            .set_duty_cycle_fraction(us as u16, SERVO_PERIOD_US);
    }
}

/// `Ready` once `op` is due, clearing it.
fn timed(op: &mut Option<Timed>, now_ms: u32) -> Poll<Result<(), BoardError>> {
    match *op {
        Some(t) if now_ms < t.done_ms => Poll::Pending,
        _ => {
            *op = None;
            Poll::Ready(Ok(()))
        }
    }
}

impl<I, M, O, S> Hal for Board<I, M, O, S>
where
    I: InputPin,
    M: SetDutyCycle,
    O: OutputPin,
    S: SetDutyCycle,
{
    type Error = BoardError;

    fn ir_front(&mut self) -> Result<bool, BoardError> {
        self.input(0)
    }
    fn ir_left(&mut self) -> Result<bool, BoardError> {
        self.input(1)
    }
    fn ir_right(&mut self) -> Result<bool, BoardError> {
        self.input(2)
    }
    fn bump_front(&mut self) -> Result<bool, BoardError> {
        self.input(3)
    }
    fn bump_rear(&mut self) -> Result<bool, BoardError> {
        self.input(4)
    }
    fn in_gripper(&mut self) -> Result<bool, BoardError> {
        self.input(5)
    }
    fn holding(&mut self) -> Result<bool, BoardError> {
        self.input(6)
    }

    fn drive(&mut self, left: f32, right: f32) {
        self.track(0, left);
        self.track(1, right);
    }
    fn gripper(&mut self, closed: bool) {
        let us = if closed {
            GRIPPER_CLOSED_US
        } else {
            GRIPPER_OPEN_US
        };
        let _ = self.gripper.set_duty_cycle_fraction(us, SERVO_PERIOD_US);
    }
    fn beacon(&mut self, on: bool) {
        let _ = if on {
            self.beacon.set_high()
        } else {
            self.beacon.set_low()
        };
    }

    // The camera ops: no driver on this board (see the module comment).
    fn localize_start(&mut self, _now_ms: u32, _bound_ms: u32) {}
    fn localize_poll(
        &mut self,
        _now_ms: u32,
    ) -> Poll<Result<Option<forager_firmware::Pose>, BoardError>> {
        Poll::Ready(Err(BoardError::NoCamera))
    }
    fn localize_abort(&mut self) {}
    fn find_beacon_start(&mut self, _now_ms: u32, _bound_ms: u32) {}
    fn find_beacon_poll(&mut self, _now_ms: u32) -> Poll<Result<Option<f32>, BoardError>> {
        Poll::Ready(Err(BoardError::NoCamera))
    }
    fn find_beacon_abort(&mut self) {}
    fn sight_landmark_start(&mut self, _c: u8, _now_ms: u32, _bound_ms: u32) {}
    fn sight_landmark_poll(&mut self, _now_ms: u32) -> Poll<Result<Option<f32>, BoardError>> {
        Poll::Ready(Err(BoardError::NoCamera))
    }
    fn sight_landmark_abort(&mut self) {}
    fn landmark_size_start(&mut self, _c: u8, _now_ms: u32, _bound_ms: u32) {}
    fn landmark_size_poll(&mut self, _now_ms: u32) -> Poll<Result<f32, BoardError>> {
        Poll::Ready(Err(BoardError::NoCamera))
    }
    fn landmark_size_abort(&mut self) {}
    fn home_direction_start(&mut self, _now_ms: u32, _bound_ms: u32) {}
    fn home_direction_poll(&mut self, _now_ms: u32) -> Poll<Result<Option<f32>, BoardError>> {
        Poll::Ready(Err(BoardError::NoCamera))
    }
    fn home_direction_abort(&mut self) {}

    fn aim_turret_start(&mut self, a: f32, now_ms: u32, bound_ms: u32) {
        self.point_turret(a);
        let settle = TURRET_SETTLE_MS.min(bound_ms);
        self.aim = Some(Timed {
            done_ms: now_ms.saturating_add(settle),
        });
    }
    fn aim_turret_poll(&mut self, now_ms: u32) -> Poll<Result<(), BoardError>> {
        timed(&mut self.aim, now_ms)
    }
    fn aim_turret_abort(&mut self) {
        self.aim = None;
    }

    fn turn_start(&mut self, by: f32, now_ms: u32, bound_ms: u32) {
        let by = if by.is_nan() { 0.0 } else { by };
        let ms = ((by.abs() / TURN_RATE) * 1000.0) as u32;
        let s = if by >= 0.0 { 1.0 } else { -1.0 };
        // Counter-clockwise: left track back, right track forward.
        self.track(0, -s);
        self.track(1, s);
        self.turn = Some(Timed {
            done_ms: now_ms.saturating_add(ms.min(bound_ms)),
        });
    }
    fn turn_poll(&mut self, now_ms: u32) -> Poll<Result<(), BoardError>> {
        let r = timed(&mut self.turn, now_ms);
        if r.is_ready() {
            self.stop();
        }
        r
    }
    fn turn_abort(&mut self) {
        self.turn = None;
        self.stop();
    }

    fn save_turret(&mut self) -> f32 {
        self.turret_angle
    }
    fn restore_turret(&mut self, state: f32) {
        self.point_turret(state);
    }

    fn random_unit(&mut self) -> f32 {
        let mut x = self.seed;
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        self.seed = x;
        (x >> 8) as f32 / 16_777_216.0
    }

    fn event(&mut self, _now_ms: u32, _e: Event) {
        self.events = self.events.wrapping_add(1);
    }
}
