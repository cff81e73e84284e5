//! A mock board for host tests of program `Forager`: set what the sensors answer and how each
//! op ends, tick the program, then look at the calls it made and the events it recorded.
//! Compiled for this crate's tests and with the `mock` feature (it uses `std`).

extern crate std;

#[allow(unused_imports)]
use super::program::*;
use std::vec::Vec;

/// The error every failing answer of the mock gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MockError;

/// How the next run of an op ends, counted from its start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome<T> {
    /// Done (`Ok`) or failed (`Err`, rule D-op-fault) at the first poll `ms` or more after the start.
    After { ms: u32, result: Result<T, MockError> },
    /// Never done: the kernel cuts it off at its bound (rule D-takes).
    Never,
}

/// One op of the mock: the outcome of every run, the run in progress, the last arguments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MockOp<T, A> {
    pub outcome: Outcome<T>,
    /// When the run in progress started, if one is.
    pub started_ms: Option<u32>,
    /// The arguments of the last start.
    pub last_args: Option<A>,
}

impl<T: Copy, A> MockOp<T, A> {
    /// Done with `result` at once.
    pub fn done(result: T) -> Self {
        MockOp { outcome: Outcome::After { ms: 0, result: Ok(result) }, started_ms: None, last_args: None }
    }
    #[allow(dead_code)] // a platform without ops polls nothing
    fn poll(&mut self, now_ms: u32) -> core::task::Poll<Result<T, MockError>> {
        match (self.outcome, self.started_ms) {
            (Outcome::After { ms, result }, Some(t0)) if now_ms >= t0.saturating_add(ms) => {
                self.started_ms = None;
                core::task::Poll::Ready(result)
            }
            _ => core::task::Poll::Pending,
        }
    }
}

/// One call the program made of the board, in order (sensor reads included).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Call {
    Read(Sensor),
    Command(Command),
    OpStart { op: Op, now_ms: u32, bound_ms: u32 },
    OpPoll { op: Op, now_ms: u32 },
    OpAbort(Op),
    Save(Device),
    Restore(Device, f32),
    Random,
}

/// The mock board. Every field is the test's to set or read between ticks.
#[derive(Debug)]
pub struct MockHal {
    /// What sensor `ir_front` answers at each read (kept until changed).
    pub ir_front: Result<bool, MockError>,
    /// What sensor `ir_left` answers at each read (kept until changed).
    pub ir_left: Result<bool, MockError>,
    /// What sensor `ir_right` answers at each read (kept until changed).
    pub ir_right: Result<bool, MockError>,
    /// What sensor `bump_front` answers at each read (kept until changed).
    pub bump_front: Result<bool, MockError>,
    /// What sensor `bump_rear` answers at each read (kept until changed).
    pub bump_rear: Result<bool, MockError>,
    /// What sensor `in_gripper` answers at each read (kept until changed).
    pub in_gripper: Result<bool, MockError>,
    /// What sensor `holding` answers at each read (kept until changed).
    pub holding: Result<bool, MockError>,
    /// Op `localize`.
    pub localize: MockOp<Option<Pose>, ()>,
    /// Op `find_beacon`.
    pub find_beacon: MockOp<Option<f32>, ()>,
    /// Op `sight_landmark`.
    pub sight_landmark: MockOp<Option<f32>, (u8,)>,
    /// Op `landmark_size`.
    pub landmark_size: MockOp<f32, (u8,)>,
    /// Op `home_direction`.
    pub home_direction: MockOp<Option<f32>, ()>,
    /// Op `aim_turret`.
    pub aim_turret: MockOp<(), (f32,)>,
    /// Op `turn`.
    pub turn: MockOp<(), (f32,)>,
    /// The state of device `turret` (what a save reads and a restore writes).
    pub turret_state: f32,
    /// What `random_unit` answers.
    pub random: f32,
    /// Every call, in order.
    pub calls: Vec<Call>,
    /// Every event, with the tick's `now`.
    pub events: Vec<(u32, Event)>,
}

impl Default for MockHal {
    /// Every sensor reads its zero, every op is done at once with its zero, `random` is 0.5.
    fn default() -> MockHal {
        MockHal {
            ir_front: Ok(false),
            ir_left: Ok(false),
            ir_right: Ok(false),
            bump_front: Ok(false),
            bump_rear: Ok(false),
            in_gripper: Ok(false),
            holding: Ok(false),
            localize: MockOp::done(None),
            find_beacon: MockOp::done(None),
            sight_landmark: MockOp::done(None),
            landmark_size: MockOp::done(0.0),
            home_direction: MockOp::done(None),
            aim_turret: MockOp::done(()),
            turn: MockOp::done(()),
            turret_state: 0.0,
            random: 0.5,
            calls: Vec::new(),
            events: Vec::new(),
        }
    }
}

impl MockHal {
    /// The commands the program sent, in order.
    pub fn commands(&self) -> Vec<Command> {
        self.calls.iter().filter_map(|c| match c { Call::Command(x) => Some(*x), _ => None }).collect()
    }
    /// Tick `program` at `0, dt, 2dt, ...` below `until_ms`, calling `before(self, now)` first each time.
    pub fn run(&mut self, program: &mut Program, until_ms: u32, dt_ms: u32, before: &mut dyn FnMut(&mut MockHal, u32)) {
        let mut now = 0u32;
        while now < until_ms {
            before(self, now);
            program.tick(self, now);
            now = match now.checked_add(dt_ms.max(1)) {
                Some(t) => t,
                None => break,
            };
        }
    }
}

impl Hal for MockHal {
    type Error = MockError;
    fn ir_front(&mut self) -> Result<bool, MockError> {
        self.calls.push(Call::Read(Sensor::IrFront));
        self.ir_front
    }
    fn ir_left(&mut self) -> Result<bool, MockError> {
        self.calls.push(Call::Read(Sensor::IrLeft));
        self.ir_left
    }
    fn ir_right(&mut self) -> Result<bool, MockError> {
        self.calls.push(Call::Read(Sensor::IrRight));
        self.ir_right
    }
    fn bump_front(&mut self) -> Result<bool, MockError> {
        self.calls.push(Call::Read(Sensor::BumpFront));
        self.bump_front
    }
    fn bump_rear(&mut self) -> Result<bool, MockError> {
        self.calls.push(Call::Read(Sensor::BumpRear));
        self.bump_rear
    }
    fn in_gripper(&mut self) -> Result<bool, MockError> {
        self.calls.push(Call::Read(Sensor::InGripper));
        self.in_gripper
    }
    fn holding(&mut self) -> Result<bool, MockError> {
        self.calls.push(Call::Read(Sensor::Holding));
        self.holding
    }
    fn drive(&mut self, left: f32, right: f32) {
        self.calls.push(Call::Command(Command::Drive { left, right }));
    }
    fn gripper(&mut self, closed: bool) {
        self.calls.push(Call::Command(Command::Gripper { closed }));
    }
    fn beacon(&mut self, on: bool) {
        self.calls.push(Call::Command(Command::Beacon { on }));
    }
    fn localize_start(&mut self, now_ms: u32, bound_ms: u32) {
        self.calls.push(Call::OpStart { op: Op::Localize, now_ms, bound_ms });
        self.localize.started_ms = Some(now_ms);
        self.localize.last_args = Some(());
    }
    fn localize_poll(&mut self, now_ms: u32) -> Poll<Result<Option<Pose>, MockError>> {
        self.calls.push(Call::OpPoll { op: Op::Localize, now_ms });
        self.localize.poll(now_ms)
    }
    fn localize_abort(&mut self) {
        self.calls.push(Call::OpAbort(Op::Localize));
        self.localize.started_ms = None;
    }
    fn find_beacon_start(&mut self, now_ms: u32, bound_ms: u32) {
        self.calls.push(Call::OpStart { op: Op::FindBeacon, now_ms, bound_ms });
        self.find_beacon.started_ms = Some(now_ms);
        self.find_beacon.last_args = Some(());
    }
    fn find_beacon_poll(&mut self, now_ms: u32) -> Poll<Result<Option<f32>, MockError>> {
        self.calls.push(Call::OpPoll { op: Op::FindBeacon, now_ms });
        self.find_beacon.poll(now_ms)
    }
    fn find_beacon_abort(&mut self) {
        self.calls.push(Call::OpAbort(Op::FindBeacon));
        self.find_beacon.started_ms = None;
    }
    fn sight_landmark_start(&mut self, c: u8, now_ms: u32, bound_ms: u32) {
        self.calls.push(Call::OpStart { op: Op::SightLandmark, now_ms, bound_ms });
        self.sight_landmark.started_ms = Some(now_ms);
        self.sight_landmark.last_args = Some((c,));
    }
    fn sight_landmark_poll(&mut self, now_ms: u32) -> Poll<Result<Option<f32>, MockError>> {
        self.calls.push(Call::OpPoll { op: Op::SightLandmark, now_ms });
        self.sight_landmark.poll(now_ms)
    }
    fn sight_landmark_abort(&mut self) {
        self.calls.push(Call::OpAbort(Op::SightLandmark));
        self.sight_landmark.started_ms = None;
    }
    fn landmark_size_start(&mut self, c: u8, now_ms: u32, bound_ms: u32) {
        self.calls.push(Call::OpStart { op: Op::LandmarkSize, now_ms, bound_ms });
        self.landmark_size.started_ms = Some(now_ms);
        self.landmark_size.last_args = Some((c,));
    }
    fn landmark_size_poll(&mut self, now_ms: u32) -> Poll<Result<f32, MockError>> {
        self.calls.push(Call::OpPoll { op: Op::LandmarkSize, now_ms });
        self.landmark_size.poll(now_ms)
    }
    fn landmark_size_abort(&mut self) {
        self.calls.push(Call::OpAbort(Op::LandmarkSize));
        self.landmark_size.started_ms = None;
    }
    fn home_direction_start(&mut self, now_ms: u32, bound_ms: u32) {
        self.calls.push(Call::OpStart { op: Op::HomeDirection, now_ms, bound_ms });
        self.home_direction.started_ms = Some(now_ms);
        self.home_direction.last_args = Some(());
    }
    fn home_direction_poll(&mut self, now_ms: u32) -> Poll<Result<Option<f32>, MockError>> {
        self.calls.push(Call::OpPoll { op: Op::HomeDirection, now_ms });
        self.home_direction.poll(now_ms)
    }
    fn home_direction_abort(&mut self) {
        self.calls.push(Call::OpAbort(Op::HomeDirection));
        self.home_direction.started_ms = None;
    }
    fn aim_turret_start(&mut self, a: f32, now_ms: u32, bound_ms: u32) {
        self.calls.push(Call::OpStart { op: Op::AimTurret, now_ms, bound_ms });
        self.aim_turret.started_ms = Some(now_ms);
        self.aim_turret.last_args = Some((a,));
    }
    fn aim_turret_poll(&mut self, now_ms: u32) -> Poll<Result<(), MockError>> {
        self.calls.push(Call::OpPoll { op: Op::AimTurret, now_ms });
        self.aim_turret.poll(now_ms)
    }
    fn aim_turret_abort(&mut self) {
        self.calls.push(Call::OpAbort(Op::AimTurret));
        self.aim_turret.started_ms = None;
    }
    fn turn_start(&mut self, by: f32, now_ms: u32, bound_ms: u32) {
        self.calls.push(Call::OpStart { op: Op::Turn, now_ms, bound_ms });
        self.turn.started_ms = Some(now_ms);
        self.turn.last_args = Some((by,));
    }
    fn turn_poll(&mut self, now_ms: u32) -> Poll<Result<(), MockError>> {
        self.calls.push(Call::OpPoll { op: Op::Turn, now_ms });
        self.turn.poll(now_ms)
    }
    fn turn_abort(&mut self) {
        self.calls.push(Call::OpAbort(Op::Turn));
        self.turn.started_ms = None;
    }
    fn save_turret(&mut self) -> f32 {
        self.calls.push(Call::Save(Device::Turret));
        self.turret_state
    }
    fn restore_turret(&mut self, state: f32) {
        self.calls.push(Call::Restore(Device::Turret, state));
        self.turret_state = state;
    }
    fn random_unit(&mut self) -> f32 {
        self.calls.push(Call::Random);
        self.random
    }
    fn event(&mut self, now_ms: u32, e: Event) {
        self.events.push((now_ms, e));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rule D-2 on the mock: each tick reads every sensor once, in sensor order, first.
    #[test]
    fn each_tick_reads_every_sensor_once_in_order() {
        let mut program = Program::new(Params::default());
        let mut hal = MockHal::default();
        for tick in 0..3u32 {
            hal.calls.clear();
            program.tick(&mut hal, tick * 100);
            let reads: Vec<Call> = hal.calls.iter().copied().take(N_SENSORS).collect();
            let want: Vec<Call> = Sensor::ALL.iter().map(|&s| Call::Read(s)).collect();
            assert_eq!(reads, want);
            assert!(hal.calls[N_SENSORS..].iter().all(|c| !matches!(c, Call::Read(_))));
        }
    }

    /// Rule D-sensor-fault on the mock: a failing read is recorded once per tick, per sensor.
    #[test]
    fn a_failing_sensor_is_a_fault_event_each_tick() {
        let mut program = Program::new(Params::default());
        let mut hal = MockHal::default();
        hal.ir_front = Err(MockError);
        hal.run(&mut program, 500, 100, &mut |_, _| {});
        let faults = hal.events.iter().filter(|(_, e)| *e == Event::SensorFault { sensor: Sensor::IrFront }).count();
        assert_eq!(faults, 5);
    }
}
