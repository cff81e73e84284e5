//! Program `Forager` on platform `MinDART` (forager.mbl:13), emitted by mindartc.
//!
//! Generated code: edit the `.mbl` source and emit again. Implement [`Hal`] for the board,
//! make a [`Program`] with [`Program::new`] and call [`Program::tick`] every tick period.
//! It behaves exactly like `mindartc run` (rules D-1..D-21 of the MBL spec).

#[allow(unused_imports)]
use super::{mathf, sem};
pub use core::task::Poll;

// ---------------------------------------------------------------------------------------------
// Values (rule D-arith, D-stack): quantities are f32 in SI units (m, s, rad), options and
// stacks are fixed-size #[repr(C)] so the program's RAM is known at compile time.
// ---------------------------------------------------------------------------------------------

/// A position `(x, y)` in metres.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Pos {
    pub x: f32,
    pub y: f32,
}

/// A pose `(x, y, theta)`: metres and radians.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Pose {
    pub x: f32,
    pub y: f32,
    pub theta: f32,
}

/// Points `distance` and `bearing` accept.
pub trait Xy: Copy {
    fn xy(self) -> (f32, f32);
}

impl Xy for Pos {
    fn xy(self) -> (f32, f32) {
        (self.x, self.y)
    }
}

impl Xy for Pose {
    fn xy(self) -> (f32, f32) {
        (self.x, self.y)
    }
}

/// The zero value of a type (rule D-stack): what fresh locals hold and what `top()` and `pop()`
/// of an empty stack give.
pub trait Zero: Copy {
    const ZERO: Self;
}

impl Zero for bool {
    const ZERO: bool = false;
}
impl Zero for i32 {
    const ZERO: i32 = 0;
}
impl Zero for f32 {
    const ZERO: f32 = 0.0;
}
impl Zero for u8 {
    const ZERO: u8 = 0;
}
impl Zero for Pos {
    const ZERO: Pos = Pos { x: 0.0, y: 0.0 };
}
impl Zero for Pose {
    const ZERO: Pose = Pose { x: 0.0, y: 0.0, theta: 0.0 };
}
impl<T: Zero> Zero for Opt<T> {
    const ZERO: Opt<T> = Opt { some: false, value: T::ZERO };
}

/// A stored `option<T>`: a flag, then the value (meaningless when `some` is false).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Opt<T> {
    pub some: bool,
    pub value: T,
}

impl<T: Zero> Opt<T> {
    pub fn get(self) -> Option<T> {
        if self.some {
            Some(self.value)
        } else {
            None
        }
    }
    pub fn from(v: Option<T>) -> Opt<T> {
        match v {
            Some(value) => Opt { some: true, value },
            None => Opt::ZERO,
        }
    }
}

/// A `stack<T, N>`: bounded memory, no heap. `push` on a full stack does nothing; `top` and
/// `pop` on an empty one give the zero value.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stack<T, const N: usize> {
    pub items: [T; N],
    pub len: u32,
}

impl<T: Zero, const N: usize> Stack<T, N> {
    pub const EMPTY: Self = Stack { items: [T::ZERO; N], len: 0 };
    pub fn empty(&self) -> bool {
        self.len == 0
    }
    pub fn full(&self) -> bool {
        self.len as usize >= N
    }
    pub fn len(&self) -> i32 {
        self.len as i32
    }
    pub fn top(&self) -> T {
        match (self.len as usize).checked_sub(1) {
            Some(i) if i < N => self.items[i],
            _ => T::ZERO,
        }
    }
    pub fn push(&mut self, v: T) {
        let i = self.len as usize;
        if i < N {
            self.items[i] = v;
            self.len += 1;
        }
    }
    pub fn pop(&mut self) -> T {
        let v = self.top();
        if self.len > 0 {
            self.len -= 1;
        }
        v
    }
}

/// Seconds to whole milliseconds (rule D-time), as `sem` defines it.
pub use super::sem::secs_to_ms;

/// A pose where a pos is declared: its position (rule T-3).
pub fn pos_of(p: Pose) -> Pos {
    Pos { x: p.x, y: p.y }
}

/// `distance(a, b)` of two points (rule D-builtin, `sem::distance`).
pub fn distance(a: impl Xy, b: impl Xy) -> f32 {
    let (ax, ay) = a.xy();
    let (bx, by) = b.xy();
    super::sem::distance(ax, ay, bx, by)
}

/// `bearing(from, to)` (rule D-builtin, `sem::bearing`).
pub fn bearing(from: Pose, to: impl Xy) -> f32 {
    let (tx, ty) = to.xy();
    super::sem::bearing(from.x, from.y, from.theta, tx, ty)
}

// ---------------------------------------------------------------------------------------------
// Ids: the platform's and the program's members by name, in platform (source) order.
// ---------------------------------------------------------------------------------------------

pub const N_SENSORS: usize = 7;
/// A sensor of the platform.
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Sensor {
    /// sensor `ir_front: bool`
    IrFront,
    /// sensor `ir_left: bool`
    IrLeft,
    /// sensor `ir_right: bool`
    IrRight,
    /// sensor `bump_front: bool`
    BumpFront,
    /// sensor `bump_rear: bool`
    BumpRear,
    /// sensor `in_gripper: bool`
    InGripper,
    /// sensor `holding: bool`
    Holding,
}

impl Sensor {
    /// Every one, in order (`ALL[x.index()] == x`).
    pub const ALL: [Sensor; N_SENSORS] = [Sensor::IrFront, Sensor::IrLeft, Sensor::IrRight, Sensor::BumpFront, Sensor::BumpRear, Sensor::InGripper, Sensor::Holding];
    /// Its index in platform (source) order: the IR's id.
    pub const fn index(self) -> usize {
        self as usize
    }
    /// Its name in the `.mbl` source.
    pub const fn name(self) -> &'static str {
        match self {
            Sensor::IrFront => "ir_front",
            Sensor::IrLeft => "ir_left",
            Sensor::IrRight => "ir_right",
            Sensor::BumpFront => "bump_front",
            Sensor::BumpRear => "bump_rear",
            Sensor::InGripper => "in_gripper",
            Sensor::Holding => "holding",
        }
    }
}

pub const N_ACTUATORS: usize = 3;
/// An actuator of the platform.
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Actuator {
    /// actuator `drive`
    Drive,
    /// actuator `gripper`
    Gripper,
    /// actuator `beacon`
    Beacon,
}

impl Actuator {
    /// Every one, in order (`ALL[x.index()] == x`).
    pub const ALL: [Actuator; N_ACTUATORS] = [Actuator::Drive, Actuator::Gripper, Actuator::Beacon];
    /// Its index in platform (source) order: the IR's id.
    pub const fn index(self) -> usize {
        self as usize
    }
    /// Its name in the `.mbl` source.
    pub const fn name(self) -> &'static str {
        match self {
            Actuator::Drive => "drive",
            Actuator::Gripper => "gripper",
            Actuator::Beacon => "beacon",
        }
    }
}

pub const N_OPS: usize = 7;
/// An op of the platform.
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Op {
    /// op `localize` (takes 5000 ms)
    Localize,
    /// op `find_beacon` (takes 400 ms)
    FindBeacon,
    /// op `sight_landmark` (takes 400 ms)
    SightLandmark,
    /// op `landmark_size` (takes 400 ms)
    LandmarkSize,
    /// op `home_direction` (takes 1200 ms)
    HomeDirection,
    /// op `aim_turret` (takes 300 ms)
    AimTurret,
    /// op `turn` (takes 3000 ms)
    Turn,
}

impl Op {
    /// Every one, in order (`ALL[x.index()] == x`).
    pub const ALL: [Op; N_OPS] = [Op::Localize, Op::FindBeacon, Op::SightLandmark, Op::LandmarkSize, Op::HomeDirection, Op::AimTurret, Op::Turn];
    /// Its index in platform (source) order: the IR's id.
    pub const fn index(self) -> usize {
        self as usize
    }
    /// Its name in the `.mbl` source.
    pub const fn name(self) -> &'static str {
        match self {
            Op::Localize => "localize",
            Op::FindBeacon => "find_beacon",
            Op::SightLandmark => "sight_landmark",
            Op::LandmarkSize => "landmark_size",
            Op::HomeDirection => "home_direction",
            Op::AimTurret => "aim_turret",
            Op::Turn => "turn",
        }
    }
}

impl Op {
    /// In progress, it keeps its behavior the winner: atomic and timed (rule D-6).
    pub const fn keeps_winner(self) -> bool {
        matches!(self, Op::Localize)
    }
}

pub const N_DEVICES: usize = 2;
/// A device of the platform: each is a resource behaviors lock (rule D-13).
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Device {
    /// device `camera`
    Camera,
    /// device `turret`, stateful
    Turret,
}

impl Device {
    /// Every one, in order (`ALL[x.index()] == x`).
    pub const ALL: [Device; N_DEVICES] = [Device::Camera, Device::Turret];
    /// Its index in platform (source) order: the IR's id.
    pub const fn index(self) -> usize {
        self as usize
    }
    /// Its name in the `.mbl` source.
    pub const fn name(self) -> &'static str {
        match self {
            Device::Camera => "camera",
            Device::Turret => "turret",
        }
    }
}

pub const N_STATES: usize = 3;
/// A state of the program.
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum State {
    /// state `FindTarget`
    FindTarget,
    /// state `GrabTarget`
    GrabTarget,
    /// state `ReturnTarget`
    ReturnTarget,
}

impl State {
    /// Every one, in order (`ALL[x.index()] == x`).
    pub const ALL: [State; N_STATES] = [State::FindTarget, State::GrabTarget, State::ReturnTarget];
    /// Its index in platform (source) order: the IR's id.
    pub const fn index(self) -> usize {
        self as usize
    }
    /// Its name in the `.mbl` source.
    pub const fn name(self) -> &'static str {
        match self {
            State::FindTarget => "FindTarget",
            State::GrabTarget => "GrabTarget",
            State::ReturnTarget => "ReturnTarget",
        }
    }
}

pub const MAX_BEHAVIORS: usize = 4;
/// A behavior's place in its state, by index in source order (rule D-3): the same slots serve every state.
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Slot {
    /// the behavior at index 0 of the current state
    S0,
    /// the behavior at index 1 of the current state
    S1,
    /// the behavior at index 2 of the current state
    S2,
    /// the behavior at index 3 of the current state
    S3,
}

impl Slot {
    /// Every one, in order (`ALL[x.index()] == x`).
    pub const ALL: [Slot; MAX_BEHAVIORS] = [Slot::S0, Slot::S1, Slot::S2, Slot::S3];
    /// Its index in platform (source) order: the IR's id.
    pub const fn index(self) -> usize {
        self as usize
    }
    /// Its name in the `.mbl` source.
    pub const fn name(self) -> &'static str {
        match self {
            Slot::S0 => "0",
            Slot::S1 => "1",
            Slot::S2 => "2",
            Slot::S3 => "3",
        }
    }
}

pub const N_BEHAVIORS_ALL: usize = 12;
/// A behavior of the program.
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Behavior {
    /// behavior `FindTarget.DetectTarget`, priority 4
    FindTargetDetectTarget,
    /// behavior `FindTarget.AvoidObstacles`, priority 3
    FindTargetAvoidObstacles,
    /// behavior `FindTarget.OrientToTarget`, priority 2
    FindTargetOrientToTarget,
    /// behavior `FindTarget.SearchForTargets`, priority 1
    FindTargetSearchForTargets,
    /// behavior `GrabTarget.GrabTarget`, priority 4
    GrabTargetGrabTarget,
    /// behavior `GrabTarget.RedoApproach`, priority 3
    GrabTargetRedoApproach,
    /// behavior `GrabTarget.AvoidObstacles`, priority 2
    GrabTargetAvoidObstacles,
    /// behavior `GrabTarget.ApproachTarget`, priority 1
    GrabTargetApproachTarget,
    /// behavior `ReturnTarget.DropTarget`, priority 4
    ReturnTargetDropTarget,
    /// behavior `ReturnTarget.DetectTarget`, priority 3
    ReturnTargetDetectTarget,
    /// behavior `ReturnTarget.AvoidObstacles`, priority 2
    ReturnTargetAvoidObstacles,
    /// behavior `ReturnTarget.HeadHome`, priority 1
    ReturnTargetHeadHome,
}

impl Behavior {
    /// Every one, in order (`ALL[x.index()] == x`).
    pub const ALL: [Behavior; N_BEHAVIORS_ALL] = [Behavior::FindTargetDetectTarget, Behavior::FindTargetAvoidObstacles, Behavior::FindTargetOrientToTarget, Behavior::FindTargetSearchForTargets, Behavior::GrabTargetGrabTarget, Behavior::GrabTargetRedoApproach, Behavior::GrabTargetAvoidObstacles, Behavior::GrabTargetApproachTarget, Behavior::ReturnTargetDropTarget, Behavior::ReturnTargetDetectTarget, Behavior::ReturnTargetAvoidObstacles, Behavior::ReturnTargetHeadHome];
    /// Its index in platform (source) order: the IR's id.
    pub const fn index(self) -> usize {
        self as usize
    }
    /// Its name in the `.mbl` source.
    pub const fn name(self) -> &'static str {
        match self {
            Behavior::FindTargetDetectTarget => "FindTarget.DetectTarget",
            Behavior::FindTargetAvoidObstacles => "FindTarget.AvoidObstacles",
            Behavior::FindTargetOrientToTarget => "FindTarget.OrientToTarget",
            Behavior::FindTargetSearchForTargets => "FindTarget.SearchForTargets",
            Behavior::GrabTargetGrabTarget => "GrabTarget.GrabTarget",
            Behavior::GrabTargetRedoApproach => "GrabTarget.RedoApproach",
            Behavior::GrabTargetAvoidObstacles => "GrabTarget.AvoidObstacles",
            Behavior::GrabTargetApproachTarget => "GrabTarget.ApproachTarget",
            Behavior::ReturnTargetDropTarget => "ReturnTarget.DropTarget",
            Behavior::ReturnTargetDetectTarget => "ReturnTarget.DetectTarget",
            Behavior::ReturnTargetAvoidObstacles => "ReturnTarget.AvoidObstacles",
            Behavior::ReturnTargetHeadHome => "ReturnTarget.HeadHome",
        }
    }
}

/// A behavior as the trace names it: its state and its slot there (rule D-21).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BehaviorRef {
    pub state: State,
    pub slot: Slot,
}

impl BehaviorRef {
    /// The behavior at this slot of this state, if the state has that many.
    pub const fn behavior(self) -> Option<Behavior> {
        match (self.state, self.slot) {
            (State::FindTarget, Slot::S0) => Some(Behavior::FindTargetDetectTarget),
            (State::FindTarget, Slot::S1) => Some(Behavior::FindTargetAvoidObstacles),
            (State::FindTarget, Slot::S2) => Some(Behavior::FindTargetOrientToTarget),
            (State::FindTarget, Slot::S3) => Some(Behavior::FindTargetSearchForTargets),
            (State::GrabTarget, Slot::S0) => Some(Behavior::GrabTargetGrabTarget),
            (State::GrabTarget, Slot::S1) => Some(Behavior::GrabTargetRedoApproach),
            (State::GrabTarget, Slot::S2) => Some(Behavior::GrabTargetAvoidObstacles),
            (State::GrabTarget, Slot::S3) => Some(Behavior::GrabTargetApproachTarget),
            (State::ReturnTarget, Slot::S0) => Some(Behavior::ReturnTargetDropTarget),
            (State::ReturnTarget, Slot::S1) => Some(Behavior::ReturnTargetDetectTarget),
            (State::ReturnTarget, Slot::S2) => Some(Behavior::ReturnTargetAvoidObstacles),
            (State::ReturnTarget, Slot::S3) => Some(Behavior::ReturnTargetHeadHome),
        }
    }
}

impl Behavior {
    /// Where it is: its state and slot.
    pub const fn at(self) -> BehaviorRef {
        match self {
            Behavior::FindTargetDetectTarget => BehaviorRef { state: State::FindTarget, slot: Slot::S0 },
            Behavior::FindTargetAvoidObstacles => BehaviorRef { state: State::FindTarget, slot: Slot::S1 },
            Behavior::FindTargetOrientToTarget => BehaviorRef { state: State::FindTarget, slot: Slot::S2 },
            Behavior::FindTargetSearchForTargets => BehaviorRef { state: State::FindTarget, slot: Slot::S3 },
            Behavior::GrabTargetGrabTarget => BehaviorRef { state: State::GrabTarget, slot: Slot::S0 },
            Behavior::GrabTargetRedoApproach => BehaviorRef { state: State::GrabTarget, slot: Slot::S1 },
            Behavior::GrabTargetAvoidObstacles => BehaviorRef { state: State::GrabTarget, slot: Slot::S2 },
            Behavior::GrabTargetApproachTarget => BehaviorRef { state: State::GrabTarget, slot: Slot::S3 },
            Behavior::ReturnTargetDropTarget => BehaviorRef { state: State::ReturnTarget, slot: Slot::S0 },
            Behavior::ReturnTargetDetectTarget => BehaviorRef { state: State::ReturnTarget, slot: Slot::S1 },
            Behavior::ReturnTargetAvoidObstacles => BehaviorRef { state: State::ReturnTarget, slot: Slot::S2 },
            Behavior::ReturnTargetHeadHome => BehaviorRef { state: State::ReturnTarget, slot: Slot::S3 },
        }
    }
}

/// An actuator command with its arguments (rule D-11: each in its declared type).
#[repr(C, u8)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// `drive`
    Drive { left: f32, right: f32 },
    /// `gripper`
    Gripper { closed: bool },
    /// `beacon`
    Beacon { on: bool },
}

impl Command {
    /// The actuator it commands.
    pub const fn actuator(&self) -> Actuator {
        match self {
            Command::Drive { .. } => Actuator::Drive,
            Command::Gripper { .. } => Actuator::Gripper,
            Command::Beacon { .. } => Actuator::Beacon,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Tables: priorities and ceilings (as the analysis computed them), lock protocols, preserves.
// ---------------------------------------------------------------------------------------------

/// Lock protocol of each resource.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Protocol {
    None,
    Inherit,
    Ceiling,
}

/// Behaviors per state.
pub const N_BEHAVIORS: [usize; N_STATES] = [4, 4, 4];
/// Base priority of each behavior, per state, by index in source order.
///
/// As `mindartc check` proved them (effective priority, worst-case blocking B):
/// - `FindTarget.DetectTarget`: priority 4, effective 4, B = 5s
/// - `FindTarget.AvoidObstacles`: priority 3, effective 3, B = 5s
/// - `FindTarget.OrientToTarget`: priority 2, effective 2, B = unbounded
/// - `FindTarget.SearchForTargets`: priority 1, effective 2, B = 0s
/// - `GrabTarget.GrabTarget`: priority 4, effective 4, B = 0s
/// - `GrabTarget.RedoApproach`: priority 3, effective 3, B = 0s
/// - `GrabTarget.AvoidObstacles`: priority 2, effective 2, B = 0s
/// - `GrabTarget.ApproachTarget`: priority 1, effective 1, B = 0s
/// - `ReturnTarget.DropTarget`: priority 4, effective 4, B = 5s
/// - `ReturnTarget.DetectTarget`: priority 3, effective 3, B = unbounded
/// - `ReturnTarget.AvoidObstacles`: priority 2, effective 2, B = unbounded
/// - `ReturnTarget.HeadHome`: priority 1, effective 3, B = 0s
pub const PRIORITY: [[u32; MAX_BEHAVIORS]; N_STATES] = [
    [4, 3, 2, 1], // FindTarget
    [4, 3, 2, 1], // GrabTarget
    [4, 3, 2, 1], // ReturnTarget
];
/// ceiling(R) per state: the highest priority of a behavior of the state that locks R.
pub const CEILING: [[Option<u32>; N_DEVICES]; N_STATES] = [
    [Some(2), Some(2)], // FindTarget
    [None, None], // GrabTarget
    [Some(3), Some(3)], // ReturnTarget
];
/// Protocol per device (camera, turret).
pub const PROTOCOL: [Protocol; N_DEVICES] = [Protocol::Ceiling, Protocol::Ceiling];
/// Time to restore each device on resume (`preserves`), in ms.
pub const RESTORE_MS: [u32; N_DEVICES] = [0, 300];
/// The devices each behavior `preserves`, in list order.
pub const PRESERVES: [[&[Device]; MAX_BEHAVIORS]; N_STATES] = [
    [&[], &[], &[Device::Turret], &[Device::Turret]], // FindTarget
    [&[], &[], &[], &[]], // GrabTarget
    [&[], &[Device::Turret], &[], &[Device::Turret]], // ReturnTarget
];

// ---------------------------------------------------------------------------------------------
// The trace (rule D-21): the same events the interpreter records, without allocation.
// ---------------------------------------------------------------------------------------------

/// A set of resources (devices), in the order the event lists them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resources {
    pub items: [Option<Device>; N_DEVICES],
    pub len: u8,
}

impl Resources {
    pub const EMPTY: Resources = Resources { items: [None; N_DEVICES], len: 0 };
    pub fn of(devices: &[Device]) -> Resources {
        let mut r = Resources::EMPTY;
        for &d in devices {
            r.push(d);
        }
        r
    }
    pub fn push(&mut self, d: Device) {
        if let Some(slot) = self.items.get_mut(self.len as usize) {
            *slot = Some(d);
            self.len += 1;
        }
    }
    /// The devices, in order.
    pub fn iter(&self) -> impl Iterator<Item = Device> + '_ {
        self.items.iter().flatten().copied()
    }
}

/// One thing that happened to the program (mirrors `mindart_runtime::trace::Event`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Event {
    StateChange { from: State, to: State },
    Ready { b: BehaviorRef },
    Unready { b: BehaviorRef },
    Start { b: BehaviorRef },
    Preempt { b: BehaviorRef, by: BehaviorRef },
    Resume { b: BehaviorRef },
    Finish { b: BehaviorRef },
    Stop { b: BehaviorRef },
    Block { b: BehaviorRef, resource: Device },
    Unblock { b: BehaviorRef, resource: Device },
    Deadlock { b: BehaviorRef },
    LockTake { b: BehaviorRef, resources: Resources },
    LockRelease { b: BehaviorRef, resources: Resources },
    OpStart { b: BehaviorRef, op: Op },
    OpEnd { b: BehaviorRef, op: Op },
    OpAbort { b: BehaviorRef, op: Op },
    /// D-sensor-fault: reading the sensor failed this tick; its zero stands in.
    SensorFault { sensor: Sensor },
    /// D-takes: still running at its bound, cut off with its failure value.
    OpFault { b: BehaviorRef, op: Op },
    Command { b: BehaviorRef, command: Command },
    Save { b: BehaviorRef, device: Device },
    Restore { b: BehaviorRef, device: Device },
}

/// The board under program `Forager`: one method per member of platform `MinDART`.
///
/// Nothing here may block: an op is started, then polled once per tick until it is done,
/// and must be done by `start + bound_ms`; the kernel aborts one still pending a tick's
/// rounding later and gives its failure value (rule D-takes). Time is supplied by the
/// caller of `tick`.
pub trait Hal {
    /// A driver's error. A failed sensor read is recorded (`Event::SensorFault`) and the
    /// program sees the sensor type's zero for that tick (rule D-sensor-fault); a failed op
    /// is recorded (`Event::OpFault`) and yields its failure value (rule D-op-fault).
    type Error;
    /// sensor `ir_front: bool`, sampled once at the start of each tick.
    fn ir_front(&mut self) -> Result<bool, Self::Error>;
    /// sensor `ir_left: bool`, sampled once at the start of each tick.
    fn ir_left(&mut self) -> Result<bool, Self::Error>;
    /// sensor `ir_right: bool`, sampled once at the start of each tick.
    fn ir_right(&mut self) -> Result<bool, Self::Error>;
    /// sensor `bump_front: bool`, sampled once at the start of each tick.
    fn bump_front(&mut self) -> Result<bool, Self::Error>;
    /// sensor `bump_rear: bool`, sampled once at the start of each tick.
    fn bump_rear(&mut self) -> Result<bool, Self::Error>;
    /// sensor `in_gripper: bool`, sampled once at the start of each tick.
    fn in_gripper(&mut self) -> Result<bool, Self::Error>;
    /// sensor `holding: bool`, sampled once at the start of each tick.
    fn holding(&mut self) -> Result<bool, Self::Error>;
    /// actuator `drive`: latch the command until the next one.
    fn drive(&mut self, left: f32, right: f32);
    /// actuator `gripper`: latch the command until the next one.
    fn gripper(&mut self, closed: bool);
    /// actuator `beacon`: latch the command until the next one.
    fn beacon(&mut self, on: bool);
    /// op `localize` (takes 5000 ms, atomic): begin it.
    fn localize_start(&mut self, now_ms: u32, bound_ms: u32);
    /// op `localize`: `Ready(Ok(_))` once it is done, `Ready(Err(_))` if it failed (rule D-op-fault).
    fn localize_poll(&mut self, now_ms: u32) -> Poll<Result<Option<Pose>, Self::Error>>;
    /// op `localize`: give up the op in progress (its behavior was preempted or stopped).
    fn localize_abort(&mut self);
    /// op `find_beacon` (takes 400 ms): begin it.
    fn find_beacon_start(&mut self, now_ms: u32, bound_ms: u32);
    /// op `find_beacon`: `Ready(Ok(_))` once it is done, `Ready(Err(_))` if it failed (rule D-op-fault).
    fn find_beacon_poll(&mut self, now_ms: u32) -> Poll<Result<Option<f32>, Self::Error>>;
    /// op `find_beacon`: give up the op in progress (its behavior was preempted or stopped).
    fn find_beacon_abort(&mut self);
    /// op `sight_landmark` (takes 400 ms): begin it.
    fn sight_landmark_start(&mut self, c: u8, now_ms: u32, bound_ms: u32);
    /// op `sight_landmark`: `Ready(Ok(_))` once it is done, `Ready(Err(_))` if it failed (rule D-op-fault).
    fn sight_landmark_poll(&mut self, now_ms: u32) -> Poll<Result<Option<f32>, Self::Error>>;
    /// op `sight_landmark`: give up the op in progress (its behavior was preempted or stopped).
    fn sight_landmark_abort(&mut self);
    /// op `landmark_size` (takes 400 ms): begin it.
    fn landmark_size_start(&mut self, c: u8, now_ms: u32, bound_ms: u32);
    /// op `landmark_size`: `Ready(Ok(_))` once it is done, `Ready(Err(_))` if it failed (rule D-op-fault).
    fn landmark_size_poll(&mut self, now_ms: u32) -> Poll<Result<f32, Self::Error>>;
    /// op `landmark_size`: give up the op in progress (its behavior was preempted or stopped).
    fn landmark_size_abort(&mut self);
    /// op `home_direction` (takes 1200 ms): begin it.
    fn home_direction_start(&mut self, now_ms: u32, bound_ms: u32);
    /// op `home_direction`: `Ready(Ok(_))` once it is done, `Ready(Err(_))` if it failed (rule D-op-fault).
    fn home_direction_poll(&mut self, now_ms: u32) -> Poll<Result<Option<f32>, Self::Error>>;
    /// op `home_direction`: give up the op in progress (its behavior was preempted or stopped).
    fn home_direction_abort(&mut self);
    /// op `aim_turret` (takes 300 ms): begin it.
    fn aim_turret_start(&mut self, a: f32, now_ms: u32, bound_ms: u32);
    /// op `aim_turret`: `Ready(Ok(_))` once it is done, `Ready(Err(_))` if it failed (rule D-op-fault).
    fn aim_turret_poll(&mut self, now_ms: u32) -> Poll<Result<(), Self::Error>>;
    /// op `aim_turret`: give up the op in progress (its behavior was preempted or stopped).
    fn aim_turret_abort(&mut self);
    /// op `turn` (takes 3000 ms): begin it.
    fn turn_start(&mut self, by: f32, now_ms: u32, bound_ms: u32);
    /// op `turn`: `Ready(Ok(_))` once it is done, `Ready(Err(_))` if it failed (rule D-op-fault).
    fn turn_poll(&mut self, now_ms: u32) -> Poll<Result<(), Self::Error>>;
    /// op `turn`: give up the op in progress (its behavior was preempted or stopped).
    fn turn_abort(&mut self);
    /// device `turret`: its state, saved when a behavior that preserves it is preempted.
    fn save_turret(&mut self) -> f32;
    /// device `turret`: put a saved state back (on resume).
    fn restore_turret(&mut self, state: f32);
    /// Uniform in [0, 1), from this robot's own seeded stream (`random`).
    fn random_unit(&mut self) -> f32;
    /// Trace hook: the events the interpreter records (rule D-21). Default: ignore them.
    fn event(&mut self, _now_ms: u32, _e: Event) {}
}

/// Scheduling state of one behavior slot.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Task {
    /// End of the timed step (`wait`, `for`; D-10) or due time of the op (D-takes) at `pc`.
    pub wake_ms: u32,
    /// End of the restore step after a resume (rule D-9).
    pub restore_until_ms: u32,
    /// `now` of the tick it last started in (`every`), or of the state's first tick until then (`after`, rule D-3).
    pub last_start_ms: u32,
    /// Saved state of each preserved device (rule D-7).
    pub saved: [f32; N_DEVICES],
    /// The command of the `for` in progress, re-latched on resume (rule D-12).
    pub for_command: Option<Command>,
    /// Next instruction (rule D-8).
    pub pc: u16,
    /// Idle, ready or started (rule D-3).
    pub status: Status,
    /// What it is in the middle of: paused, a timed step, its restore step; started or armed since its state was entered.
    pub flags: Flags,
    /// The resource it is blocked on, if it is (rule D-13).
    pub blocked_on: Option<Device>,
    /// The op in progress, if one is (rules D-15, D-takes).
    pub op: Option<Op>,
}

/// Where a behavior is in its life (rule D-3).
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Its trigger does not hold (or it has not been evaluated).
    Idle,
    /// Its trigger holds; it has not started.
    Ready,
    /// It has started and not finished: it may be running, paused or blocked.
    Started,
}

/// What a started behavior is in the middle of, one bit each (a `Task` keeps them in one
/// byte; the op in progress and the resource it is blocked on are `Task::op` and
/// `Task::blocked_on`).
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Flags(u8);

impl Flags {
    pub const NONE: Flags = Flags(0);
    /// Paused by a preemption since it last ran (rule D-7).
    pub const PAUSED: Flags = Flags(1);
    /// A timed step at `pc` has begun (rule D-10): `wake_ms` is its end.
    pub const STEP: Flags = Flags(2);
    /// In its restore step (rule D-9): `restore_until_ms` is its end.
    pub const RESTORING: Flags = Flags(4);
    /// Started since its state was entered (`every`, `after`, rule D-3).
    pub const EVER_STARTED: Flags = Flags(8);
    /// `last_start_ms` holds the state's entry time, until the first start (`after`, rule D-3).
    pub const ARMED: Flags = Flags(16);
    pub const fn has(self, f: Flags) -> bool {
        self.0 & f.0 != 0
    }
    pub fn set(&mut self, f: Flags) {
        self.0 |= f.0;
    }
    pub fn clear(&mut self, f: Flags) {
        self.0 &= !f.0;
    }
    /// Only those of `f` that are set.
    pub const fn only(self, f: Flags) -> Flags {
        Flags(self.0 & f.0)
    }
}

impl Task {
    pub const IDLE: Task = Task {
        wake_ms: 0,
        restore_until_ms: 0,
        last_start_ms: 0,
        saved: [0.0; N_DEVICES],
        for_command: None,
        pc: 0,
        status: Status::Idle,
        flags: Flags::NONE,
        blocked_on: None,
        op: None,
    };
}

/// Parameters: `Default` gives the values the program was compiled with.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// platform param `localize_time: duration` (mindart.mbl:31)
    pub localize_time: f32,
    /// platform param `frame_time: duration` (mindart.mbl:33)
    pub frame_time: f32,
    /// program param `home: pos` (forager.mbl:15)
    pub home: Pos,
    /// program param `revisit_every: duration` (forager.mbl:16)
    pub revisit_every: f32,
    /// program param `secs_per_m: duration` (forager.mbl:18)
    pub secs_per_m: f32,
    /// program param `max_attempts: int` (forager.mbl:20)
    pub max_attempts: i32,
    /// program param `max_redos: int` (forager.mbl:21)
    pub max_redos: i32,
    /// program param `approach_steps: int` (forager.mbl:23)
    pub approach_steps: i32,
    /// program param `no_localize: bool` (forager.mbl:25)
    pub no_localize: bool,
    /// program param `random_turns: bool` (forager.mbl:27)
    pub random_turns: bool,
    /// program param `turn_one_in: int` (forager.mbl:28)
    pub turn_one_in: i32,
    /// program param `use_waypoints: bool` (forager.mbl:30)
    pub use_waypoints: bool,
    /// program param `wp_a: pos` (forager.mbl:31)
    pub wp_a: Pos,
    /// program param `wp_b: pos` (forager.mbl:32)
    pub wp_b: Pos,
    /// program param `wp_c: pos` (forager.mbl:33)
    pub wp_c: Pos,
    /// program param `wp_d: pos` (forager.mbl:34)
    pub wp_d: Pos,
    /// program param `home_by_position: bool` (forager.mbl:37)
    pub home_by_position: bool,
    /// program param `home_size: real` (forager.mbl:38)
    pub home_size: f32,
    /// program param `recruit: bool` (forager.mbl:41)
    pub recruit: bool,
}

/// The program's `var`s.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vars {
    /// `var seen: stack<pos, 3>` (forager.mbl:44)
    pub seen: Stack<Pos, 3>,
    /// `var fix: option<pose>` (forager.mbl:45)
    pub fix: Opt<Pose>,
    /// `var attempts: int` (forager.mbl:46)
    pub attempts: i32,
    /// `var redos: int` (forager.mbl:47)
    pub redos: i32,
    /// `var steps: int` (forager.mbl:48)
    pub steps: i32,
    /// `var leg: int` (forager.mbl:49)
    pub leg: i32,
    /// `var at_home: bool` (forager.mbl:50)
    pub at_home: bool,
    /// `var noted: bool` (forager.mbl:53)
    pub noted: bool,
}

/// One tick's sensor snapshot.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensors {
    /// `sensor ir_front: bool`
    pub ir_front: bool,
    /// `sensor ir_left: bool`
    pub ir_left: bool,
    /// `sensor ir_right: bool`
    pub ir_right: bool,
    /// `sensor bump_front: bool`
    pub bump_front: bool,
    /// `sensor bump_rear: bool`
    pub bump_rear: bool,
    /// `sensor in_gripper: bool`
    pub in_gripper: bool,
    /// `sensor holding: bool`
    pub holding: bool,
}

/// A behavior's locals (reset when it starts).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FindTargetOrientToTargetLocals {
    /// `let p: pose`
    pub p: Pose,
}

/// A behavior's locals (reset when it starts).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FindTargetSearchForTargetsLocals {
    /// `let b: option<angle>`
    pub b: Opt<f32>,
    /// `let a: angle`
    pub a: f32,
    /// `let p: pose`
    pub p: Pose,
    /// `let w: pos`
    pub w: Pos,
}

/// A behavior's locals (reset when it starts).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReturnTargetDetectTargetLocals {
    /// `let p: pose`
    pub p: Pose,
}

/// A behavior's locals (reset when it starts).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReturnTargetHeadHomeLocals {
    /// `let p: pose`
    pub p: Pose,
    /// `let g: option<angle>`
    pub g: Opt<f32>,
    /// `let size: real`
    pub size: f32,
    /// `let a: angle`
    pub a: f32,
    /// `let h: option<angle>`
    pub h: Opt<f32>,
    /// `let a: angle`
    pub a_2: f32,
}

/// All state of program `Forager`: the whole RAM it needs.
#[repr(C)]
pub struct Program {
    /// Scheduling state of the current state's behaviors, by index (reset by `goto`).
    tasks: [Task; MAX_BEHAVIORS],
    /// The parameters it was made with.
    pub params: Params,
    /// Program memory (`var`).
    pub vars: Vars,
    /// Locals of `FindTarget.OrientToTarget`.
    find_target_orient_to_target: FindTargetOrientToTargetLocals,
    /// Locals of `FindTarget.SearchForTargets`.
    find_target_search_for_targets: FindTargetSearchForTargetsLocals,
    /// Locals of `ReturnTarget.DetectTarget`.
    return_target_detect_target: ReturnTargetDetectTargetLocals,
    /// Locals of `ReturnTarget.HeadHome`.
    return_target_head_home: ReturnTargetHeadHomeLocals,
    /// This tick's sensor snapshot (rule D-2).
    sensors: Sensors,
    /// The behavior holding each resource, if one does.
    holder: [Option<Slot>; N_DEVICES],
    /// The current state.
    state: State,
    /// The state a `goto` of this tick switches to, if one did (rule D-19).
    goto: Option<State>,
    /// The behavior that ran most recently (rules D-6, D-7).
    last: Option<Slot>,
}

/// Size of [`Program`] in bytes: all of the program's static RAM (no heap; `tick` needs stack on top).
pub const STATE_BYTES: usize = 424;

impl Default for Params {
    /// The values `mindartc build` was given (defaults or `--set`).
    fn default() -> Params {
        Params {
            localize_time: 5.0f32,
            frame_time: 0.4f32,
            home: Pos { x: 1.5f32, y: 0.0f32 },
            revisit_every: 30.0f32,
            secs_per_m: 5.0f32,
            max_attempts: 3i32,
            max_redos: 2i32,
            approach_steps: 30i32,
            no_localize: false,
            random_turns: true,
            turn_one_in: 8i32,
            use_waypoints: false,
            wp_a: Pos { x: 6.0f32, y: 2.5f32 },
            wp_b: Pos { x: 6.0f32, y: (-2.5f32) },
            wp_c: Pos { x: 3.0f32, y: (-2.5f32) },
            wp_d: Pos { x: 3.0f32, y: 2.5f32 },
            home_by_position: false,
            home_size: 0.3f32,
            recruit: false,
        }
    }
}

impl Program {
    /// The program before its first tick: the initial state, every behavior idle, every var at
    /// its initial value (rule D-1).
    pub fn new(params: Params) -> Program {
        Program {
            tasks: [Task::IDLE; MAX_BEHAVIORS],
            params,
            vars: Vars {
                seen: Stack::EMPTY,
                fix: Opt::ZERO,
                attempts: 0i32,
                redos: 0i32,
                steps: 0i32,
                leg: 0i32,
                at_home: false,
                noted: false,
            },
            find_target_orient_to_target: FindTargetOrientToTargetLocals {
                p: Pose::ZERO,
            },
            find_target_search_for_targets: FindTargetSearchForTargetsLocals {
                b: Opt::ZERO,
                a: 0.0,
                p: Pose::ZERO,
                w: Pos::ZERO,
            },
            return_target_detect_target: ReturnTargetDetectTargetLocals {
                p: Pose::ZERO,
            },
            return_target_head_home: ReturnTargetHeadHomeLocals {
                p: Pose::ZERO,
                g: Opt::ZERO,
                size: 0.0,
                a: 0.0,
                h: Opt::ZERO,
                a_2: 0.0,
            },
            sensors: Sensors {
                ir_front: false,
                ir_left: false,
                ir_right: false,
                bump_front: false,
                bump_rear: false,
                in_gripper: false,
                holding: false,
            },
            holder: [None; N_DEVICES],
            state: State::FindTarget,
            goto: None,
            last: None,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }
}

#[allow(dead_code)] // shared scheduler helpers; not every program needs each one
// ---------------------------------------------------------------------------------------------
// The scheduler: one tick of rules D-2 .. D-19 of docs/spec.md, over the tables above.
// Written once in the emitter and copied into every crate; the program-specific parts are the
// tables and the `dispatch` functions generated below it.
// ---------------------------------------------------------------------------------------------

impl Program {
    /// Run one tick at wall-clock time `now_ms` (rule D-1): sample, ready, unblock, effective
    /// priorities, winner, preempt, run, state change. Successive calls must have increasing
    /// `now_ms`.
    pub fn tick(&mut self, hal: &mut impl Hal, now_ms: u32) {
        // D-2: one snapshot of every sensor.
        self.sample(hal, now_ms);
        let s = self.state;
        let slots = slots(s);
        // D-3: triggers of idle and ready behaviors, in index order.
        for &b in slots {
            let status = self.tasks[b.index()].status;
            if status == Status::Started {
                continue;
            }
            let holds = self.trigger(hal, now_ms, s, b);
            if holds && status == Status::Idle {
                self.tasks[b.index()].status = Status::Ready;
                hal.event(now_ms, Event::Ready { b: self.at(b) });
            } else if !holds && status == Status::Ready {
                self.tasks[b.index()].status = Status::Idle;
                hal.event(now_ms, Event::Unready { b: self.at(b) });
            }
        }
        // D-4: a blocked behavior whose resources are all free (or its own) is unblocked.
        for &b in slots {
            let t = self.tasks[b.index()];
            let Some(was) = t.blocked_on else {
                continue;
            };
            if t.status != Status::Started {
                continue;
            }
            match self.held_by_other(lock_resources(s, b, t.pc as usize), b) {
                Some(r) => self.tasks[b.index()].blocked_on = Some(r),
                None => {
                    self.tasks[b.index()].blocked_on = None;
                    hal.event(now_ms, Event::Unblock { b: self.at(b), resource: was });
                }
            }
        }
        // D-5: effective priorities, raised by ceiling and inheritance to a fixed point.
        let mut eff = [0u32; MAX_BEHAVIORS];
        for &b in slots {
            eff[b.index()] = PRIORITY[s.index()][b.index()];
        }
        let mut changed = true;
        while changed {
            changed = false;
            for &b in slots {
                if self.tasks[b.index()].status == Status::Idle {
                    continue;
                }
                for r in Device::ALL {
                    if self.holder[r.index()] != Some(b) {
                        continue;
                    }
                    let raise = match PROTOCOL[r.index()] {
                        Protocol::Ceiling => CEILING[s.index()][r.index()].unwrap_or(0),
                        Protocol::Inherit => {
                            let mut m = 0;
                            for &w in slots {
                                let tw = self.tasks[w.index()];
                                if tw.status == Status::Started && tw.blocked_on == Some(r) && eff[w.index()] > m {
                                    m = eff[w.index()];
                                }
                            }
                            m
                        }
                        Protocol::None => 0,
                    };
                    if raise > eff[b.index()] {
                        eff[b.index()] = raise;
                        changed = true;
                    }
                }
            }
        }
        // D-6: an atomic op in progress keeps its behavior the winner; otherwise the greatest
        // (effective priority, holds a resource, base priority) among wanting, unblocked ones.
        // (`last` is always one of this state's slots: a state change clears it.)
        let last = self.last;
        let mut winner: Option<Slot> = None;
        match last {
            Some(l) if self.tasks[l.index()].status == Status::Started && self.tasks[l.index()].op.is_some_and(Op::keeps_winner) => {
                winner = Some(l);
            }
            _ => {
                let mut best = (0u32, false, 0u32);
                for &b in slots {
                    let t = self.tasks[b.index()];
                    if t.status == Status::Idle || t.blocked_on.is_some() {
                        continue;
                    }
                    let key = (eff[b.index()], self.holds_any(b), PRIORITY[s.index()][b.index()]);
                    if winner.is_none() || key > best {
                        winner = Some(b);
                        best = key;
                    }
                }
            }
        }
        if let Some(winner) = winner {
            let w = winner.index();
            // D-7: pause the behavior that ran last (break before make).
            if let Some(l) = last {
                let t = self.tasks[l.index()];
                if l != winner && t.status == Status::Started && !t.flags.has(Flags::PAUSED) {
                    hal.event(now_ms, Event::Preempt { b: self.at(l), by: self.at(winner) });
                    if let Some(op) = t.op {
                        if !op.keeps_winner() {
                            abort_op(hal, op);
                            self.tasks[l.index()].op = None;
                            hal.event(now_ms, Event::OpAbort { b: self.at(l), op });
                        }
                    }
                    if !t.flags.has(Flags::RESTORING) {
                        self.save_devices(hal, now_ms, s, l);
                    }
                    self.tasks[l.index()].flags.set(Flags::PAUSED);
                }
            }
            // D-8: start or resume the winner, then run it to its next yield point.
            self.last = Some(winner);
            let t = self.tasks[w];
            if t.status == Status::Ready {
                hal.event(now_ms, Event::Start { b: self.at(winner) });
                self.reset_locals(s, winner);
                self.tasks[w] = Task {
                    status: Status::Started,
                    flags: Flags::EVER_STARTED,
                    last_start_ms: now_ms,
                    ..Task::IDLE
                };
            } else if t.flags.has(Flags::PAUSED) {
                self.tasks[w].flags.clear(Flags::PAUSED);
                hal.event(now_ms, Event::Resume { b: self.at(winner) });
                // D-9: put preserved devices back, then the restore step.
                let restore_ms = self.restore_devices(hal, now_ms, s, winner);
                if restore_ms > 0 {
                    self.tasks[w].flags.set(Flags::RESTORING);
                    self.tasks[w].restore_until_ms = now_ms.saturating_add(restore_ms);
                } else {
                    self.relatch(hal, now_ms, winner);
                }
            }
            if self.tasks[w].flags.has(Flags::RESTORING) {
                if now_ms < self.tasks[w].restore_until_ms {
                    return self.end_of_tick(hal, now_ms);
                }
                self.tasks[w].flags.clear(Flags::RESTORING);
                self.relatch(hal, now_ms, winner);
            }
            self.run(hal, now_ms, s, winner);
        }
        self.end_of_tick(hal, now_ms);
    }

    /// Behavior `b` of the current state, as the trace names it.
    fn at(&self, b: Slot) -> BehaviorRef {
        BehaviorRef { state: self.state, slot: b }
    }

    /// D-19: a `goto` of this tick switches the state; the old state's started behaviors stop.
    fn end_of_tick(&mut self, hal: &mut impl Hal, now_ms: u32) {
        let Some(to) = self.goto else {
            return;
        };
        let from = self.state;
        hal.event(now_ms, Event::StateChange { from, to });
        for &b in slots(from) {
            let t = self.tasks[b.index()];
            if t.status != Status::Started {
                continue;
            }
            if let Some(op) = t.op {
                abort_op(hal, op);
                hal.event(now_ms, Event::OpAbort { b: self.at(b), op });
            }
            self.release_all(hal, now_ms, b);
            hal.event(now_ms, Event::Stop { b: self.at(b) });
        }
        self.tasks = [Task::IDLE; MAX_BEHAVIORS];
        self.holder = [None; N_DEVICES];
        self.state = to;
        self.goto = None;
        self.last = None;
    }

    /// The first of `resources` held by a behavior other than `b`.
    fn held_by_other(&self, resources: &[Device], b: Slot) -> Option<Device> {
        resources
            .iter()
            .copied()
            .find(|&r| matches!(self.holder[r.index()], Some(h) if h != b))
    }

    fn holds_any(&self, b: Slot) -> bool {
        self.holder.iter().any(|&h| h == Some(b))
    }

    /// D-13: take every resource of the `Lock` at once, or block on the first one held by
    /// another behavior. Returns whether the lock was taken.
    fn lock(&mut self, hal: &mut impl Hal, now_ms: u32, b: Slot, resources: &[Device]) -> bool {
        let me = self.at(b);
        if let Some(r) = self.held_by_other(resources, b) {
            self.tasks[b.index()].blocked_on = Some(r);
            hal.event(now_ms, Event::Block { b: me, resource: r });
            // Follow "blocked on R, R held by" from b: coming back to b is a deadlock.
            let mut at = b;
            for _ in 0..MAX_BEHAVIORS {
                let Some(on) = self.tasks[at.index()].blocked_on else {
                    break;
                };
                let Some(h) = self.holder[on.index()] else {
                    break;
                };
                at = h;
                if at == b {
                    hal.event(now_ms, Event::Deadlock { b: me });
                    break;
                }
            }
            return false;
        }
        for &r in resources {
            self.holder[r.index()] = Some(b);
        }
        hal.event(now_ms, Event::LockTake { b: me, resources: Resources::of(resources) });
        true
    }

    /// D-14: release those of `resources` that `b` holds.
    fn unlock(&mut self, hal: &mut impl Hal, now_ms: u32, b: Slot, resources: &[Device]) {
        let mut released = Resources::EMPTY;
        for &r in resources {
            if self.holder[r.index()] == Some(b) {
                self.holder[r.index()] = None;
                released.push(r);
            }
        }
        if released.len > 0 {
            hal.event(now_ms, Event::LockRelease { b: self.at(b), resources: released });
        }
    }

    /// Release everything `b` holds, in device order (finish and stop).
    fn release_all(&mut self, hal: &mut impl Hal, now_ms: u32, b: Slot) {
        let mut released = Resources::EMPTY;
        for r in Device::ALL {
            if self.holder[r.index()] == Some(b) {
                self.holder[r.index()] = None;
                released.push(r);
            }
        }
        if released.len > 0 {
            hal.event(now_ms, Event::LockRelease { b: self.at(b), resources: released });
        }
    }

    /// D-17: `End` or `Goto`: the behavior finishes and becomes idle.
    fn finish(&mut self, hal: &mut impl Hal, now_ms: u32, b: Slot) {
        hal.event(now_ms, Event::Finish { b: self.at(b) });
        self.release_all(hal, now_ms, b);
        let t = &mut self.tasks[b.index()];
        *t = Task {
            flags: t.flags.only(Flags::EVER_STARTED),
            last_start_ms: t.last_start_ms,
            ..Task::IDLE
        };
    }

    /// D-10: a timed step of `ms` begun now.
    fn begin_step(&mut self, b: Slot, now_ms: u32, ms: u32) {
        let t = &mut self.tasks[b.index()];
        t.flags.set(Flags::STEP);
        t.wake_ms = now_ms.saturating_add(ms);
    }

    /// D-10: whether the timed step at `pc` is over (then it is cleared).
    fn step_done(&mut self, b: Slot, now_ms: u32) -> bool {
        let t = &mut self.tasks[b.index()];
        if now_ms < t.wake_ms {
            return false;
        }
        t.flags.clear(Flags::STEP);
        t.for_command = None;
        true
    }

    /// D-15: an op starts; its behavior remembers it (whether it keeps the behavior the
    /// winner, D-6, is the op's: `Op::keeps_winner`). `wake_ms` holds its due time (D-takes:
    /// `due_ms` is the timing model's bound); no timed step can be under way at an op's `pc`,
    /// so the field is free.
    fn op_started(&mut self, hal: &mut impl Hal, now_ms: u32, b: Slot, op: Op, due_ms: u32) {
        let t = &mut self.tasks[b.index()];
        t.op = Some(op);
        t.wake_ms = now_ms.saturating_add(due_ms);
        hal.event(now_ms, Event::OpStart { b: self.at(b), op });
    }

    /// D-takes: the op in progress is past its bound (a poll that finds it pending cuts it off).
    fn op_overdue(&self, b: Slot, now_ms: u32) -> bool {
        now_ms >= self.tasks[b.index()].wake_ms
    }

    /// D-takes: the op in progress was cut off at its bound (the caller aborted it in the HAL).
    fn op_faulted(&mut self, hal: &mut impl Hal, now_ms: u32, b: Slot, op: Op) {
        self.tasks[b.index()].op = None;
        hal.event(now_ms, Event::OpFault { b: self.at(b), op });
    }

    /// D-15: the op in progress is done.
    fn op_ended(&mut self, hal: &mut impl Hal, now_ms: u32, b: Slot, op: Op) {
        self.tasks[b.index()].op = None;
        hal.event(now_ms, Event::OpEnd { b: self.at(b), op });
    }
}

/// The devices behavior `b` of state `s` preserves.
fn preserves(s: State, b: Slot) -> &'static [Device] {
    PRESERVES[s.index()][b.index()]
}

/// The slots of state `s`'s behaviors, in index order.
fn slots(s: State) -> &'static [Slot] {
    // Rule F-7: `N_BEHAVIORS[s] <= MAX_BEHAVIORS`, the length of `Slot::ALL`; `min` says so
    // to the optimizer.
    &Slot::ALL[..N_BEHAVIORS[s.index()].min(MAX_BEHAVIORS)]
}

// ---------------------------------------------------------------------------------------------
// Dispatch: the program-specific parts of the scheduler.
// ---------------------------------------------------------------------------------------------

impl Program {
    /// D-2: read every sensor, in sensor order (a failed read: D-sensor-fault).
    fn sample(&mut self, hal: &mut impl Hal, now_ms: u32) {
        self.sensors.ir_front = match hal.ir_front() {
            Ok(v) => v,
            Err(_) => {
                hal.event(now_ms, Event::SensorFault { sensor: Sensor::IrFront });
                false
            }
        };
        self.sensors.ir_left = match hal.ir_left() {
            Ok(v) => v,
            Err(_) => {
                hal.event(now_ms, Event::SensorFault { sensor: Sensor::IrLeft });
                false
            }
        };
        self.sensors.ir_right = match hal.ir_right() {
            Ok(v) => v,
            Err(_) => {
                hal.event(now_ms, Event::SensorFault { sensor: Sensor::IrRight });
                false
            }
        };
        self.sensors.bump_front = match hal.bump_front() {
            Ok(v) => v,
            Err(_) => {
                hal.event(now_ms, Event::SensorFault { sensor: Sensor::BumpFront });
                false
            }
        };
        self.sensors.bump_rear = match hal.bump_rear() {
            Ok(v) => v,
            Err(_) => {
                hal.event(now_ms, Event::SensorFault { sensor: Sensor::BumpRear });
                false
            }
        };
        self.sensors.in_gripper = match hal.in_gripper() {
            Ok(v) => v,
            Err(_) => {
                hal.event(now_ms, Event::SensorFault { sensor: Sensor::InGripper });
                false
            }
        };
        self.sensors.holding = match hal.holding() {
            Ok(v) => v,
            Err(_) => {
                hal.event(now_ms, Event::SensorFault { sensor: Sensor::Holding });
                false
            }
        };
    }

    /// D-3: whether the trigger of behavior `b` of state `s` holds.
    fn trigger(&mut self, hal: &mut impl Hal, now_ms: u32, s: State, b: Slot) -> bool {
        let _ = (&hal, now_ms);
        match (s, b) {
            // FindTarget.DetectTarget
            (State::FindTarget, Slot::S0) => (self.sensors.ir_front || self.sensors.ir_left) || self.sensors.ir_right,
            // FindTarget.AvoidObstacles
            (State::FindTarget, Slot::S1) => self.sensors.bump_front || self.sensors.bump_rear,
            // FindTarget.OrientToTarget
            (State::FindTarget, Slot::S2) => {
                let period_ms = secs_to_ms(self.params.revisit_every);
                let t = self.tasks[2];
                let due = !t.flags.has(Flags::EVER_STARTED) || now_ms.saturating_sub(t.last_start_ms) >= period_ms;
                due && (!self.vars.seen.empty() && !self.params.no_localize)
            }
            // FindTarget.SearchForTargets
            (State::FindTarget, Slot::S3) => true,
            // GrabTarget.GrabTarget
            (State::GrabTarget, Slot::S0) => self.sensors.in_gripper,
            // GrabTarget.RedoApproach
            (State::GrabTarget, Slot::S1) => sem::i_ge(self.vars.attempts, self.params.max_attempts),
            // GrabTarget.AvoidObstacles
            (State::GrabTarget, Slot::S2) => self.sensors.bump_front,
            // GrabTarget.ApproachTarget
            (State::GrabTarget, Slot::S3) => true,
            // ReturnTarget.DropTarget
            (State::ReturnTarget, Slot::S0) => self.vars.at_home,
            // ReturnTarget.DetectTarget
            (State::ReturnTarget, Slot::S1) => (((self.sensors.ir_front || self.sensors.ir_left) || self.sensors.ir_right) && !self.params.no_localize) && !self.vars.noted,
            // ReturnTarget.AvoidObstacles
            (State::ReturnTarget, Slot::S2) => self.sensors.bump_front || self.sensors.bump_rear,
            // ReturnTarget.HeadHome
            (State::ReturnTarget, Slot::S3) => true,
        }
    }

    /// D-8: a starting behavior's locals are reset to their zero values.
    fn reset_locals(&mut self, s: State, b: Slot) {
        match (s, b) {
            (State::FindTarget, Slot::S2) => {
                self.find_target_orient_to_target = FindTargetOrientToTargetLocals {
                    p: Pose::ZERO,
                };
            }
            (State::FindTarget, Slot::S3) => {
                self.find_target_search_for_targets = FindTargetSearchForTargetsLocals {
                    b: Opt::ZERO,
                    a: 0.0,
                    p: Pose::ZERO,
                    w: Pos::ZERO,
                };
            }
            (State::ReturnTarget, Slot::S1) => {
                self.return_target_detect_target = ReturnTargetDetectTargetLocals {
                    p: Pose::ZERO,
                };
            }
            (State::ReturnTarget, Slot::S3) => {
                self.return_target_head_home = ReturnTargetHeadHomeLocals {
                    p: Pose::ZERO,
                    g: Opt::ZERO,
                    size: 0.0,
                    a: 0.0,
                    h: Opt::ZERO,
                    a_2: 0.0,
                };
            }
            _ => {}
        }
    }

    /// D-8: run behavior `b` of state `s` to its next yield point.
    fn run(&mut self, hal: &mut impl Hal, now_ms: u32, s: State, b: Slot) {
        match (s, b) {
            (State::FindTarget, Slot::S0) => self.run_find_target_detect_target(hal, now_ms),
            (State::FindTarget, Slot::S1) => self.run_find_target_avoid_obstacles(hal, now_ms),
            (State::FindTarget, Slot::S2) => self.run_find_target_orient_to_target(hal, now_ms),
            (State::FindTarget, Slot::S3) => self.run_find_target_search_for_targets(hal, now_ms),
            (State::GrabTarget, Slot::S0) => self.run_grab_target_grab_target(hal, now_ms),
            (State::GrabTarget, Slot::S1) => self.run_grab_target_redo_approach(hal, now_ms),
            (State::GrabTarget, Slot::S2) => self.run_grab_target_avoid_obstacles(hal, now_ms),
            (State::GrabTarget, Slot::S3) => self.run_grab_target_approach_target(hal, now_ms),
            (State::ReturnTarget, Slot::S0) => self.run_return_target_drop_target(hal, now_ms),
            (State::ReturnTarget, Slot::S1) => self.run_return_target_detect_target(hal, now_ms),
            (State::ReturnTarget, Slot::S2) => self.run_return_target_avoid_obstacles(hal, now_ms),
            (State::ReturnTarget, Slot::S3) => self.run_return_target_head_home(hal, now_ms),
        }
    }

    /// D-7: save each device `b` preserves (not during its restore step).
    fn save_devices(&mut self, hal: &mut impl Hal, now_ms: u32, s: State, b: Slot) {
        for &d in preserves(s, b) {
            match d {
                Device::Turret => self.tasks[b.index()].saved[1] = hal.save_turret(),
                _ => {}
            }
            hal.event(now_ms, Event::Save { b: self.at(b), device: d });
        }
    }

    /// D-9: put each preserved device back; returns the restore step's length in ms.
    fn restore_devices(&mut self, hal: &mut impl Hal, now_ms: u32, s: State, b: Slot) -> u32 {
        let mut ms: u32 = 0;
        for &d in preserves(s, b) {
            match d {
                Device::Turret => hal.restore_turret(self.tasks[b.index()].saved[1]),
                _ => {}
            }
            hal.event(now_ms, Event::Restore { b: self.at(b), device: d });
            ms = ms.saturating_add(RESTORE_MS[d.index()]);
        }
        ms
    }

    /// D-9: a `for` whose time has not run out latches its command again.
    fn relatch(&mut self, hal: &mut impl Hal, now_ms: u32, b: Slot) {
        let t = self.tasks[b.index()];
        if let Some(command) = t.for_command {
            if t.flags.has(Flags::STEP) && now_ms < t.wake_ms {
                latch(hal, command);
                hal.event(now_ms, Event::Command { b: self.at(b), command });
            }
        }
    }
}

/// The resources of the `Lock` at `pc` of behavior `b` of state `s` (rule D-4).
fn lock_resources(s: State, b: Slot, pc: usize) -> &'static [Device] {
    match (s, b, pc) {
        (State::FindTarget, Slot::S2, 0) => &[Device::Camera, Device::Turret],
        (State::FindTarget, Slot::S3, 1) => &[Device::Camera, Device::Turret],
        (State::FindTarget, Slot::S3, 10) => &[Device::Camera, Device::Turret],
        (State::ReturnTarget, Slot::S1, 6) => &[Device::Camera, Device::Turret],
        (State::ReturnTarget, Slot::S3, 1) => &[Device::Camera, Device::Turret],
        (State::ReturnTarget, Slot::S3, 15) => &[Device::Camera, Device::Turret],
        (State::ReturnTarget, Slot::S3, 27) => &[Device::Camera, Device::Turret],
        _ => &[],
    }
}

/// D-7, D-19: give up op `op` in progress.
fn abort_op(hal: &mut impl Hal, op: Op) {
    match op {
        Op::Localize => hal.localize_abort(),
        Op::FindBeacon => hal.find_beacon_abort(),
        Op::SightLandmark => hal.sight_landmark_abort(),
        Op::LandmarkSize => hal.landmark_size_abort(),
        Op::HomeDirection => hal.home_direction_abort(),
        Op::AimTurret => hal.aim_turret_abort(),
        Op::Turn => hal.turn_abort(),
    }
}

/// D-9: latch a kept command again.
fn latch(hal: &mut impl Hal, command: Command) {
    match command {
        Command::Drive { left, right } => hal.drive(left, right),
        Command::Gripper { closed } => hal.gripper(closed),
        Command::Beacon { on } => hal.beacon(on),
    }
}

impl Program {
    /// `FindTarget.DetectTarget`, priority 4 (forager.mbl:60).
    fn run_find_target_detect_target(&mut self, hal: &mut impl Hal, now_ms: u32) {
        const I: usize = 0;
        const B: Slot = Slot::S0;
        #[allow(dead_code)]
        const ME: BehaviorRef = BehaviorRef { state: State::FindTarget, slot: Slot::S0 };
        // D-17: a turn that reaches no yield point in 10 000 instructions ends there.
        for _ in 0..10_000 {
            match self.tasks[I].pc {
                // forager.mbl:61: drive(0, 0)
                0 => {
                    let a0: f32 = 0.0f32;
                    let a1: f32 = 0.0f32;
                    let command = Command::Drive { left: a0, right: a1 };
                    hal.drive(a0, a1);
                    hal.event(now_ms, Event::Command { b: ME, command });
                    self.tasks[I].pc = 1;
                }
                // forager.mbl:62: attempts = 0
                1 => {
                    self.vars.attempts = 0i32;
                    self.tasks[I].pc = 2;
                }
                // forager.mbl:63: redos = 0
                2 => {
                    self.vars.redos = 0i32;
                    self.tasks[I].pc = 3;
                }
                // forager.mbl:64: steps = 0
                3 => {
                    self.vars.steps = 0i32;
                    self.tasks[I].pc = 4;
                }
                // forager.mbl:65: goto GrabTarget
                4 => {
                    self.finish(hal, now_ms, B);
                    self.goto = Some(State::GrabTarget);
                    return;
                }
                // forager.mbl:66
                5 => {
                    self.finish(hal, now_ms, B);
                    return;
                }
                _ => {
                    // past the end of the body: finish (lowering always ends a body with `End`)
                    self.finish(hal, now_ms, B);
                    return;
                }
            }
        }
    }
}

impl Program {
    /// `FindTarget.AvoidObstacles`, priority 3 (forager.mbl:67).
    fn run_find_target_avoid_obstacles(&mut self, hal: &mut impl Hal, now_ms: u32) {
        const I: usize = 1;
        const B: Slot = Slot::S1;
        #[allow(dead_code)]
        const ME: BehaviorRef = BehaviorRef { state: State::FindTarget, slot: Slot::S1 };
        // D-17: a turn that reaches no yield point in 10 000 instructions ends there.
        for _ in 0..10_000 {
            match self.tasks[I].pc {
                // forager.mbl:69: drive(-0.6, -0.2) for 1s
                0 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = sem::f_neg(0.6f32);
                        let a1: f32 = sem::f_neg(0.2f32);
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(1.0f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 1;
                }
                // forager.mbl:70: drive(0.2, 0.6) for 1s
                1 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = 0.2f32;
                        let a1: f32 = 0.6f32;
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(1.0f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 2;
                }
                // forager.mbl:71
                2 => {
                    self.finish(hal, now_ms, B);
                    return;
                }
                _ => {
                    // past the end of the body: finish (lowering always ends a body with `End`)
                    self.finish(hal, now_ms, B);
                    return;
                }
            }
        }
    }
}

impl Program {
    /// `FindTarget.OrientToTarget`, priority 2 (forager.mbl:72).
    fn run_find_target_orient_to_target(&mut self, hal: &mut impl Hal, now_ms: u32) {
        const I: usize = 2;
        const B: Slot = Slot::S2;
        #[allow(dead_code)]
        const ME: BehaviorRef = BehaviorRef { state: State::FindTarget, slot: Slot::S2 };
        // D-17: a turn that reaches no yield point in 10 000 instructions ends there.
        for _ in 0..10_000 {
            match self.tasks[I].pc {
                // forager.mbl:73: lock camera, turret {
                0 => {
                    if !self.lock(hal, now_ms, B, &[Device::Camera, Device::Turret]) {
                        return; // blocked (rule D-13)
                    }
                    self.tasks[I].pc = 1;
                }
                // forager.mbl:74: localize()
                1 => {
                    if self.tasks[I].op.is_none() {
                        hal.localize_start(now_ms, 5000);
                        self.op_started(hal, now_ms, B, Op::Localize, 5000);
                        return; // first polled in the next turn
                    }
                    let v = match hal.localize_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.localize_abort();
                            self.op_faulted(hal, now_ms, B, Op::Localize);
                            None
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Localize);
                            None
                        }
                        Poll::Ready(Ok(v)) => {
                            self.op_ended(hal, now_ms, B, Op::Localize);
                            v
                        }
                    };
                    self.vars.fix = Opt::from(v);
                    self.tasks[I].pc = 2;
                }
                // forager.mbl:73: lock camera, turret {
                2 => {
                    self.unlock(hal, now_ms, B, &[Device::Camera, Device::Turret]);
                    self.tasks[I].pc = 3;
                }
                // forager.mbl:76: if let p = fix {
                3 => {
                    match self.vars.fix.get() {
                        Some(v) => {
                            self.find_target_orient_to_target.p = v;
                            self.tasks[I].pc = 4;
                        }
                        None => self.tasks[I].pc = 7,
                    }
                }
                // forager.mbl:77: turn(bearing(p, seen.top()))
                4 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = bearing(self.find_target_orient_to_target.p, self.vars.seen.top());
                        hal.turn_start(a0, now_ms, 3000);
                        self.op_started(hal, now_ms, B, Op::Turn, 3000);
                        return; // first polled in the next turn
                    }
                    match hal.turn_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.turn_abort();
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::Turn);
                        }
                    }
                    self.tasks[I].pc = 5;
                }
                // forager.mbl:78: drive(0.8, 0.8) for distance(p, seen.top()) / 1m * secs_per_m
                5 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = 0.8f32;
                        let a1: f32 = 0.8f32;
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(sem::f_mul(sem::f_div(distance(self.find_target_orient_to_target.p, self.vars.seen.top()), 1.0f32), self.params.secs_per_m));
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 6;
                }
                // forager.mbl:81: seen.pop()
                6 => {
                    self.vars.seen.pop();
                    self.tasks[I].pc = 7;
                }
                // forager.mbl:83
                7 => {
                    self.finish(hal, now_ms, B);
                    return;
                }
                _ => {
                    // past the end of the body: finish (lowering always ends a body with `End`)
                    self.finish(hal, now_ms, B);
                    return;
                }
            }
        }
    }
}

impl Program {
    /// `FindTarget.SearchForTargets`, priority 1 (forager.mbl:84).
    fn run_find_target_search_for_targets(&mut self, hal: &mut impl Hal, now_ms: u32) {
        const I: usize = 3;
        const B: Slot = Slot::S3;
        #[allow(dead_code)]
        const ME: BehaviorRef = BehaviorRef { state: State::FindTarget, slot: Slot::S3 };
        // D-17: a turn that reaches no yield point in 10 000 instructions ends there.
        for _ in 0..10_000 {
            match self.tasks[I].pc {
                // forager.mbl:85: let b: option<angle> = none
                0 => {
                    self.find_target_search_for_targets.b = Opt::from(None);
                    self.tasks[I].pc = 1;
                }
                // forager.mbl:86: lock camera, turret {
                1 => {
                    if !self.lock(hal, now_ms, B, &[Device::Camera, Device::Turret]) {
                        return; // blocked (rule D-13)
                    }
                    self.tasks[I].pc = 2;
                }
                // forager.mbl:87: aim_turret(0deg)
                2 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = 0.0f32;
                        hal.aim_turret_start(a0, now_ms, 300);
                        self.op_started(hal, now_ms, B, Op::AimTurret, 300);
                        return; // first polled in the next turn
                    }
                    match hal.aim_turret_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.aim_turret_abort();
                            self.op_faulted(hal, now_ms, B, Op::AimTurret);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::AimTurret);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::AimTurret);
                        }
                    }
                    self.tasks[I].pc = 3;
                }
                // forager.mbl:88: find_beacon()
                3 => {
                    if self.tasks[I].op.is_none() {
                        hal.find_beacon_start(now_ms, 400);
                        self.op_started(hal, now_ms, B, Op::FindBeacon, 400);
                        return; // first polled in the next turn
                    }
                    let v = match hal.find_beacon_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.find_beacon_abort();
                            self.op_faulted(hal, now_ms, B, Op::FindBeacon);
                            None
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::FindBeacon);
                            None
                        }
                        Poll::Ready(Ok(v)) => {
                            self.op_ended(hal, now_ms, B, Op::FindBeacon);
                            v
                        }
                    };
                    self.find_target_search_for_targets.b = Opt::from(v);
                    self.tasks[I].pc = 4;
                }
                // forager.mbl:86: lock camera, turret {
                4 => {
                    self.unlock(hal, now_ms, B, &[Device::Camera, Device::Turret]);
                    self.tasks[I].pc = 5;
                }
                // forager.mbl:90: if let a = b {
                5 => {
                    match self.find_target_search_for_targets.b.get() {
                        Some(v) => {
                            self.find_target_search_for_targets.a = v;
                            self.tasks[I].pc = 6;
                        }
                        None => self.tasks[I].pc = 9,
                    }
                }
                // forager.mbl:92: turn(a)
                6 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = self.find_target_search_for_targets.a;
                        hal.turn_start(a0, now_ms, 3000);
                        self.op_started(hal, now_ms, B, Op::Turn, 3000);
                        return; // first polled in the next turn
                    }
                    match hal.turn_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.turn_abort();
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::Turn);
                        }
                    }
                    self.tasks[I].pc = 7;
                }
                // forager.mbl:93: drive(0.8, 0.8) for 1s
                7 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = 0.8f32;
                        let a1: f32 = 0.8f32;
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(1.0f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 8;
                }
                // forager.mbl:90: if let a = b {
                8 => {
                    self.tasks[I].pc = 35;
                }
                // forager.mbl:94: if use_waypoints and not no_localize {
                9 => {
                    self.tasks[I].pc = if self.params.use_waypoints && !self.params.no_localize { 10 } else { 31 };
                }
                // forager.mbl:95: lock camera, turret {
                10 => {
                    if !self.lock(hal, now_ms, B, &[Device::Camera, Device::Turret]) {
                        return; // blocked (rule D-13)
                    }
                    self.tasks[I].pc = 11;
                }
                // forager.mbl:96: localize()
                11 => {
                    if self.tasks[I].op.is_none() {
                        hal.localize_start(now_ms, 5000);
                        self.op_started(hal, now_ms, B, Op::Localize, 5000);
                        return; // first polled in the next turn
                    }
                    let v = match hal.localize_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.localize_abort();
                            self.op_faulted(hal, now_ms, B, Op::Localize);
                            None
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Localize);
                            None
                        }
                        Poll::Ready(Ok(v)) => {
                            self.op_ended(hal, now_ms, B, Op::Localize);
                            v
                        }
                    };
                    self.vars.fix = Opt::from(v);
                    self.tasks[I].pc = 12;
                }
                // forager.mbl:95: lock camera, turret {
                12 => {
                    self.unlock(hal, now_ms, B, &[Device::Camera, Device::Turret]);
                    self.tasks[I].pc = 13;
                }
                // forager.mbl:98: if let p = fix {
                13 => {
                    match self.vars.fix.get() {
                        Some(v) => {
                            self.find_target_search_for_targets.p = v;
                            self.tasks[I].pc = 14;
                        }
                        None => self.tasks[I].pc = 29,
                    }
                }
                // forager.mbl:99: let w: pos = wp_a
                14 => {
                    self.find_target_search_for_targets.w = self.params.wp_a;
                    self.tasks[I].pc = 15;
                }
                // forager.mbl:100: if leg == 1 {
                15 => {
                    self.tasks[I].pc = if sem::i_eq(self.vars.leg, 1i32) { 16 } else { 18 };
                }
                // forager.mbl:101: w = wp_b
                16 => {
                    self.find_target_search_for_targets.w = self.params.wp_b;
                    self.tasks[I].pc = 17;
                }
                // forager.mbl:100: if leg == 1 {
                17 => {
                    self.tasks[I].pc = 23;
                }
                // forager.mbl:102: if leg == 2 {
                18 => {
                    self.tasks[I].pc = if sem::i_eq(self.vars.leg, 2i32) { 19 } else { 21 };
                }
                // forager.mbl:103: w = wp_c
                19 => {
                    self.find_target_search_for_targets.w = self.params.wp_c;
                    self.tasks[I].pc = 20;
                }
                // forager.mbl:102: if leg == 2 {
                20 => {
                    self.tasks[I].pc = 23;
                }
                // forager.mbl:104: if leg == 3 {
                21 => {
                    self.tasks[I].pc = if sem::i_eq(self.vars.leg, 3i32) { 22 } else { 23 };
                }
                // forager.mbl:105: w = wp_d
                22 => {
                    self.find_target_search_for_targets.w = self.params.wp_d;
                    self.tasks[I].pc = 23;
                }
                // forager.mbl:107: if distance(p, w) < 1m {
                23 => {
                    self.tasks[I].pc = if sem::f_lt(distance(self.find_target_search_for_targets.p, self.find_target_search_for_targets.w), 1.0f32) { 24 } else { 28 };
                }
                // forager.mbl:108: leg = leg + 1
                24 => {
                    self.vars.leg = sem::i_add(self.vars.leg, 1i32);
                    self.tasks[I].pc = 25;
                }
                // forager.mbl:109: if leg > 3 {
                25 => {
                    self.tasks[I].pc = if sem::i_gt(self.vars.leg, 3i32) { 26 } else { 27 };
                }
                // forager.mbl:110: leg = 0
                26 => {
                    self.vars.leg = 0i32;
                    self.tasks[I].pc = 27;
                }
                // forager.mbl:107: if distance(p, w) < 1m {
                27 => {
                    self.tasks[I].pc = 29;
                }
                // forager.mbl:113: turn(bearing(p, w))
                28 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = bearing(self.find_target_search_for_targets.p, self.find_target_search_for_targets.w);
                        hal.turn_start(a0, now_ms, 3000);
                        self.op_started(hal, now_ms, B, Op::Turn, 3000);
                        return; // first polled in the next turn
                    }
                    match hal.turn_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.turn_abort();
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::Turn);
                        }
                    }
                    self.tasks[I].pc = 29;
                }
                // forager.mbl:116: drive(0.8, 0.8) for 5s
                29 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = 0.8f32;
                        let a1: f32 = 0.8f32;
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(5.0f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 30;
                }
                // forager.mbl:94: if use_waypoints and not no_localize {
                30 => {
                    self.tasks[I].pc = 35;
                }
                // forager.mbl:117: if random_turns and random(0, turn_one_in) == 0 {
                31 => {
                    self.tasks[I].pc = if self.params.random_turns && sem::i_eq(sem::i_random(0i32, self.params.turn_one_in, hal.random_unit()), 0i32) { 32 } else { 34 };
                }
                // forager.mbl:118: turn(random(-90deg, 90deg))
                32 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = sem::f_random(sem::f_neg(1.5707964f32), 1.5707964f32, hal.random_unit());
                        hal.turn_start(a0, now_ms, 3000);
                        self.op_started(hal, now_ms, B, Op::Turn, 3000);
                        return; // first polled in the next turn
                    }
                    match hal.turn_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.turn_abort();
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::Turn);
                        }
                    }
                    self.tasks[I].pc = 33;
                }
                // forager.mbl:117: if random_turns and random(0, turn_one_in) == 0 {
                33 => {
                    self.tasks[I].pc = 35;
                }
                // forager.mbl:120: drive(0.8, 0.8) for 2s
                34 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = 0.8f32;
                        let a1: f32 = 0.8f32;
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(2.0f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 35;
                }
                // forager.mbl:122
                35 => {
                    self.finish(hal, now_ms, B);
                    return;
                }
                _ => {
                    // past the end of the body: finish (lowering always ends a body with `End`)
                    self.finish(hal, now_ms, B);
                    return;
                }
            }
        }
    }
}

impl Program {
    /// `GrabTarget.GrabTarget`, priority 4 (forager.mbl:127).
    fn run_grab_target_grab_target(&mut self, hal: &mut impl Hal, now_ms: u32) {
        const I: usize = 0;
        const B: Slot = Slot::S0;
        #[allow(dead_code)]
        const ME: BehaviorRef = BehaviorRef { state: State::GrabTarget, slot: Slot::S0 };
        // D-17: a turn that reaches no yield point in 10 000 instructions ends there.
        for _ in 0..10_000 {
            match self.tasks[I].pc {
                // forager.mbl:128: drive(0, 0)
                0 => {
                    let a0: f32 = 0.0f32;
                    let a1: f32 = 0.0f32;
                    let command = Command::Drive { left: a0, right: a1 };
                    hal.drive(a0, a1);
                    hal.event(now_ms, Event::Command { b: ME, command });
                    self.tasks[I].pc = 1;
                }
                // forager.mbl:129: gripper(true)
                1 => {
                    let a0: bool = true;
                    let command = Command::Gripper { closed: a0 };
                    hal.gripper(a0);
                    hal.event(now_ms, Event::Command { b: ME, command });
                    self.tasks[I].pc = 2;
                }
                // forager.mbl:130: wait 500ms
                2 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let ms = secs_to_ms(0.5f32);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 3;
                }
                // forager.mbl:131: if holding {
                3 => {
                    self.tasks[I].pc = if self.sensors.holding { 4 } else { 5 };
                }
                // forager.mbl:132: goto ReturnTarget
                4 => {
                    self.finish(hal, now_ms, B);
                    self.goto = Some(State::ReturnTarget);
                    return;
                }
                // forager.mbl:134: gripper(false)
                5 => {
                    let a0: bool = false;
                    let command = Command::Gripper { closed: a0 };
                    hal.gripper(a0);
                    hal.event(now_ms, Event::Command { b: ME, command });
                    self.tasks[I].pc = 6;
                }
                // forager.mbl:135
                6 => {
                    self.finish(hal, now_ms, B);
                    return;
                }
                _ => {
                    // past the end of the body: finish (lowering always ends a body with `End`)
                    self.finish(hal, now_ms, B);
                    return;
                }
            }
        }
    }
}

impl Program {
    /// `GrabTarget.RedoApproach`, priority 3 (forager.mbl:136).
    fn run_grab_target_redo_approach(&mut self, hal: &mut impl Hal, now_ms: u32) {
        const I: usize = 1;
        const B: Slot = Slot::S1;
        #[allow(dead_code)]
        const ME: BehaviorRef = BehaviorRef { state: State::GrabTarget, slot: Slot::S1 };
        // D-17: a turn that reaches no yield point in 10 000 instructions ends there.
        for _ in 0..10_000 {
            match self.tasks[I].pc {
                // forager.mbl:137: attempts = 0
                0 => {
                    self.vars.attempts = 0i32;
                    self.tasks[I].pc = 1;
                }
                // forager.mbl:138: redos = redos + 1
                1 => {
                    self.vars.redos = sem::i_add(self.vars.redos, 1i32);
                    self.tasks[I].pc = 2;
                }
                // forager.mbl:139: if redos > max_redos {
                2 => {
                    self.tasks[I].pc = if sem::i_gt(self.vars.redos, self.params.max_redos) { 3 } else { 4 };
                }
                // forager.mbl:141: goto FindTarget
                3 => {
                    self.finish(hal, now_ms, B);
                    self.goto = Some(State::FindTarget);
                    return;
                }
                // forager.mbl:144: drive(-0.5, -0.5) for 1s
                4 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = sem::f_neg(0.5f32);
                        let a1: f32 = sem::f_neg(0.5f32);
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(1.0f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 5;
                }
                // forager.mbl:145: turn(60deg)
                5 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = 1.0471976f32;
                        hal.turn_start(a0, now_ms, 3000);
                        self.op_started(hal, now_ms, B, Op::Turn, 3000);
                        return; // first polled in the next turn
                    }
                    match hal.turn_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.turn_abort();
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::Turn);
                        }
                    }
                    self.tasks[I].pc = 6;
                }
                // forager.mbl:146: drive(0.5, 0.5) for 1s
                6 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = 0.5f32;
                        let a1: f32 = 0.5f32;
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(1.0f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 7;
                }
                // forager.mbl:147: turn(-120deg)
                7 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = sem::f_neg(2.0943952f32);
                        hal.turn_start(a0, now_ms, 3000);
                        self.op_started(hal, now_ms, B, Op::Turn, 3000);
                        return; // first polled in the next turn
                    }
                    match hal.turn_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.turn_abort();
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::Turn);
                        }
                    }
                    self.tasks[I].pc = 8;
                }
                // forager.mbl:148
                8 => {
                    self.finish(hal, now_ms, B);
                    return;
                }
                _ => {
                    // past the end of the body: finish (lowering always ends a body with `End`)
                    self.finish(hal, now_ms, B);
                    return;
                }
            }
        }
    }
}

impl Program {
    /// `GrabTarget.AvoidObstacles`, priority 2 (forager.mbl:149).
    fn run_grab_target_avoid_obstacles(&mut self, hal: &mut impl Hal, now_ms: u32) {
        const I: usize = 2;
        const B: Slot = Slot::S2;
        #[allow(dead_code)]
        const ME: BehaviorRef = BehaviorRef { state: State::GrabTarget, slot: Slot::S2 };
        // D-17: a turn that reaches no yield point in 10 000 instructions ends there.
        for _ in 0..10_000 {
            match self.tasks[I].pc {
                // forager.mbl:151: attempts = attempts + 1
                0 => {
                    self.vars.attempts = sem::i_add(self.vars.attempts, 1i32);
                    self.tasks[I].pc = 1;
                }
                // forager.mbl:152: drive(-0.4, -0.4) for 500ms
                1 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = sem::f_neg(0.4f32);
                        let a1: f32 = sem::f_neg(0.4f32);
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(0.5f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 2;
                }
                // forager.mbl:153: if ir_left {
                2 => {
                    self.tasks[I].pc = if self.sensors.ir_left { 3 } else { 5 };
                }
                // forager.mbl:154: turn(15deg)
                3 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = 0.2617994f32;
                        hal.turn_start(a0, now_ms, 3000);
                        self.op_started(hal, now_ms, B, Op::Turn, 3000);
                        return; // first polled in the next turn
                    }
                    match hal.turn_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.turn_abort();
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::Turn);
                        }
                    }
                    self.tasks[I].pc = 4;
                }
                // forager.mbl:153: if ir_left {
                4 => {
                    self.tasks[I].pc = 7;
                }
                // forager.mbl:155: if ir_right {
                5 => {
                    self.tasks[I].pc = if self.sensors.ir_right { 6 } else { 7 };
                }
                // forager.mbl:156: turn(-15deg)
                6 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = sem::f_neg(0.2617994f32);
                        hal.turn_start(a0, now_ms, 3000);
                        self.op_started(hal, now_ms, B, Op::Turn, 3000);
                        return; // first polled in the next turn
                    }
                    match hal.turn_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.turn_abort();
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::Turn);
                        }
                    }
                    self.tasks[I].pc = 7;
                }
                // forager.mbl:158
                7 => {
                    self.finish(hal, now_ms, B);
                    return;
                }
                _ => {
                    // past the end of the body: finish (lowering always ends a body with `End`)
                    self.finish(hal, now_ms, B);
                    return;
                }
            }
        }
    }
}

impl Program {
    /// `GrabTarget.ApproachTarget`, priority 1 (forager.mbl:159).
    fn run_grab_target_approach_target(&mut self, hal: &mut impl Hal, now_ms: u32) {
        const I: usize = 3;
        const B: Slot = Slot::S3;
        #[allow(dead_code)]
        const ME: BehaviorRef = BehaviorRef { state: State::GrabTarget, slot: Slot::S3 };
        // D-17: a turn that reaches no yield point in 10 000 instructions ends there.
        for _ in 0..10_000 {
            match self.tasks[I].pc {
                // forager.mbl:160: steps = steps + 1
                0 => {
                    self.vars.steps = sem::i_add(self.vars.steps, 1i32);
                    self.tasks[I].pc = 1;
                }
                // forager.mbl:161: if steps >= approach_steps {
                1 => {
                    self.tasks[I].pc = if sem::i_ge(self.vars.steps, self.params.approach_steps) { 2 } else { 4 };
                }
                // forager.mbl:162: steps = 0
                2 => {
                    self.vars.steps = 0i32;
                    self.tasks[I].pc = 3;
                }
                // forager.mbl:163: attempts = attempts + 1
                3 => {
                    self.vars.attempts = sem::i_add(self.vars.attempts, 1i32);
                    self.tasks[I].pc = 4;
                }
                // forager.mbl:165: if ir_front {
                4 => {
                    self.tasks[I].pc = if self.sensors.ir_front { 5 } else { 7 };
                }
                // forager.mbl:166: drive(0.4, 0.4) for 500ms
                5 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = 0.4f32;
                        let a1: f32 = 0.4f32;
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(0.5f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 6;
                }
                // forager.mbl:165: if ir_front {
                6 => {
                    self.tasks[I].pc = 14;
                }
                // forager.mbl:167: if ir_left {
                7 => {
                    self.tasks[I].pc = if self.sensors.ir_left { 8 } else { 10 };
                }
                // forager.mbl:168: drive(-0.3, 0.3) for 200ms
                8 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = sem::f_neg(0.3f32);
                        let a1: f32 = 0.3f32;
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(0.2f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 9;
                }
                // forager.mbl:167: if ir_left {
                9 => {
                    self.tasks[I].pc = 14;
                }
                // forager.mbl:169: if ir_right {
                10 => {
                    self.tasks[I].pc = if self.sensors.ir_right { 11 } else { 13 };
                }
                // forager.mbl:170: drive(0.3, -0.3) for 200ms
                11 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = 0.3f32;
                        let a1: f32 = sem::f_neg(0.3f32);
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(0.2f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 12;
                }
                // forager.mbl:169: if ir_right {
                12 => {
                    self.tasks[I].pc = 14;
                }
                // forager.mbl:173: goto FindTarget
                13 => {
                    self.finish(hal, now_ms, B);
                    self.goto = Some(State::FindTarget);
                    return;
                }
                // forager.mbl:175
                14 => {
                    self.finish(hal, now_ms, B);
                    return;
                }
                _ => {
                    // past the end of the body: finish (lowering always ends a body with `End`)
                    self.finish(hal, now_ms, B);
                    return;
                }
            }
        }
    }
}

impl Program {
    /// `ReturnTarget.DropTarget`, priority 4 (forager.mbl:180).
    fn run_return_target_drop_target(&mut self, hal: &mut impl Hal, now_ms: u32) {
        const I: usize = 0;
        const B: Slot = Slot::S0;
        #[allow(dead_code)]
        const ME: BehaviorRef = BehaviorRef { state: State::ReturnTarget, slot: Slot::S0 };
        // D-17: a turn that reaches no yield point in 10 000 instructions ends there.
        for _ in 0..10_000 {
            match self.tasks[I].pc {
                // forager.mbl:181: drive(0, 0)
                0 => {
                    let a0: f32 = 0.0f32;
                    let a1: f32 = 0.0f32;
                    let command = Command::Drive { left: a0, right: a1 };
                    hal.drive(a0, a1);
                    hal.event(now_ms, Event::Command { b: ME, command });
                    self.tasks[I].pc = 1;
                }
                // forager.mbl:182: gripper(false)
                1 => {
                    let a0: bool = false;
                    let command = Command::Gripper { closed: a0 };
                    hal.gripper(a0);
                    hal.event(now_ms, Event::Command { b: ME, command });
                    self.tasks[I].pc = 2;
                }
                // forager.mbl:183: wait 500ms
                2 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let ms = secs_to_ms(0.5f32);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 3;
                }
                // forager.mbl:184: beacon(false)
                3 => {
                    let a0: bool = false;
                    let command = Command::Beacon { on: a0 };
                    hal.beacon(a0);
                    hal.event(now_ms, Event::Command { b: ME, command });
                    self.tasks[I].pc = 4;
                }
                // forager.mbl:185: drive(-0.6, -0.6) for 1500ms
                4 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = sem::f_neg(0.6f32);
                        let a1: f32 = sem::f_neg(0.6f32);
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(1.5f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 5;
                }
                // forager.mbl:186: turn(180deg)
                5 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = 3.1415927f32;
                        hal.turn_start(a0, now_ms, 3000);
                        self.op_started(hal, now_ms, B, Op::Turn, 3000);
                        return; // first polled in the next turn
                    }
                    match hal.turn_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.turn_abort();
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::Turn);
                        }
                    }
                    self.tasks[I].pc = 6;
                }
                // forager.mbl:187: at_home = false
                6 => {
                    self.vars.at_home = false;
                    self.tasks[I].pc = 7;
                }
                // forager.mbl:188: noted = false
                7 => {
                    self.vars.noted = false;
                    self.tasks[I].pc = 8;
                }
                // forager.mbl:189: goto FindTarget
                8 => {
                    self.finish(hal, now_ms, B);
                    self.goto = Some(State::FindTarget);
                    return;
                }
                // forager.mbl:190
                9 => {
                    self.finish(hal, now_ms, B);
                    return;
                }
                _ => {
                    // past the end of the body: finish (lowering always ends a body with `End`)
                    self.finish(hal, now_ms, B);
                    return;
                }
            }
        }
    }
}

impl Program {
    /// `ReturnTarget.DetectTarget`, priority 3 (forager.mbl:191).
    fn run_return_target_detect_target(&mut self, hal: &mut impl Hal, now_ms: u32) {
        const I: usize = 1;
        const B: Slot = Slot::S1;
        #[allow(dead_code)]
        const ME: BehaviorRef = BehaviorRef { state: State::ReturnTarget, slot: Slot::S1 };
        // D-17: a turn that reaches no yield point in 10 000 instructions ends there.
        for _ in 0..10_000 {
            match self.tasks[I].pc {
                // forager.mbl:192: drive(0, 0)
                0 => {
                    let a0: f32 = 0.0f32;
                    let a1: f32 = 0.0f32;
                    let command = Command::Drive { left: a0, right: a1 };
                    hal.drive(a0, a1);
                    hal.event(now_ms, Event::Command { b: ME, command });
                    self.tasks[I].pc = 1;
                }
                // forager.mbl:193: noted = true
                1 => {
                    self.vars.noted = true;
                    self.tasks[I].pc = 2;
                }
                // forager.mbl:194: if seen.full() {
                2 => {
                    self.tasks[I].pc = if self.vars.seen.full() { 3 } else { 6 };
                }
                // forager.mbl:195: if recruit {
                3 => {
                    self.tasks[I].pc = if self.params.recruit { 4 } else { 5 };
                }
                // forager.mbl:196: beacon(true)
                4 => {
                    let a0: bool = true;
                    let command = Command::Beacon { on: a0 };
                    hal.beacon(a0);
                    hal.event(now_ms, Event::Command { b: ME, command });
                    self.tasks[I].pc = 5;
                }
                // forager.mbl:194: if seen.full() {
                5 => {
                    self.tasks[I].pc = 12;
                }
                // forager.mbl:199: lock camera, turret {
                6 => {
                    if !self.lock(hal, now_ms, B, &[Device::Camera, Device::Turret]) {
                        return; // blocked (rule D-13)
                    }
                    self.tasks[I].pc = 7;
                }
                // forager.mbl:200: localize()
                7 => {
                    if self.tasks[I].op.is_none() {
                        hal.localize_start(now_ms, 5000);
                        self.op_started(hal, now_ms, B, Op::Localize, 5000);
                        return; // first polled in the next turn
                    }
                    let v = match hal.localize_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.localize_abort();
                            self.op_faulted(hal, now_ms, B, Op::Localize);
                            None
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Localize);
                            None
                        }
                        Poll::Ready(Ok(v)) => {
                            self.op_ended(hal, now_ms, B, Op::Localize);
                            v
                        }
                    };
                    self.vars.fix = Opt::from(v);
                    self.tasks[I].pc = 8;
                }
                // forager.mbl:199: lock camera, turret {
                8 => {
                    self.unlock(hal, now_ms, B, &[Device::Camera, Device::Turret]);
                    self.tasks[I].pc = 9;
                }
                // forager.mbl:202: if let p = fix {
                9 => {
                    match self.vars.fix.get() {
                        Some(v) => {
                            self.return_target_detect_target.p = v;
                            self.tasks[I].pc = 10;
                        }
                        None => self.tasks[I].pc = 12,
                    }
                }
                // forager.mbl:203: if seen.empty() or distance(p, seen.top()) > 1m {
                10 => {
                    self.tasks[I].pc = if self.vars.seen.empty() || sem::f_gt(distance(self.return_target_detect_target.p, self.vars.seen.top()), 1.0f32) { 11 } else { 12 };
                }
                // forager.mbl:204: seen.push((p.x, p.y))
                11 => {
                    let v = Pos { x: self.return_target_detect_target.p.x, y: self.return_target_detect_target.p.y };
                    self.vars.seen.push(v);
                    self.tasks[I].pc = 12;
                }
                // forager.mbl:208
                12 => {
                    self.finish(hal, now_ms, B);
                    return;
                }
                _ => {
                    // past the end of the body: finish (lowering always ends a body with `End`)
                    self.finish(hal, now_ms, B);
                    return;
                }
            }
        }
    }
}

impl Program {
    /// `ReturnTarget.AvoidObstacles`, priority 2 (forager.mbl:209).
    fn run_return_target_avoid_obstacles(&mut self, hal: &mut impl Hal, now_ms: u32) {
        const I: usize = 2;
        const B: Slot = Slot::S2;
        #[allow(dead_code)]
        const ME: BehaviorRef = BehaviorRef { state: State::ReturnTarget, slot: Slot::S2 };
        // D-17: a turn that reaches no yield point in 10 000 instructions ends there.
        for _ in 0..10_000 {
            match self.tasks[I].pc {
                // forager.mbl:210: drive(-0.6, -0.2) for 1s
                0 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = sem::f_neg(0.6f32);
                        let a1: f32 = sem::f_neg(0.2f32);
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(1.0f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 1;
                }
                // forager.mbl:211: drive(0.2, 0.6) for 1s
                1 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = 0.2f32;
                        let a1: f32 = 0.6f32;
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(1.0f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 2;
                }
                // forager.mbl:212
                2 => {
                    self.finish(hal, now_ms, B);
                    return;
                }
                _ => {
                    // past the end of the body: finish (lowering always ends a body with `End`)
                    self.finish(hal, now_ms, B);
                    return;
                }
            }
        }
    }
}

impl Program {
    /// `ReturnTarget.HeadHome`, priority 1 (forager.mbl:213).
    fn run_return_target_head_home(&mut self, hal: &mut impl Hal, now_ms: u32) {
        const I: usize = 3;
        const B: Slot = Slot::S3;
        #[allow(dead_code)]
        const ME: BehaviorRef = BehaviorRef { state: State::ReturnTarget, slot: Slot::S3 };
        // D-17: a turn that reaches no yield point in 10 000 instructions ends there.
        for _ in 0..10_000 {
            match self.tasks[I].pc {
                // forager.mbl:214: if home_by_position and not no_localize {
                0 => {
                    self.tasks[I].pc = if self.params.home_by_position && !self.params.no_localize { 1 } else { 13 };
                }
                // forager.mbl:215: lock camera, turret {
                1 => {
                    if !self.lock(hal, now_ms, B, &[Device::Camera, Device::Turret]) {
                        return; // blocked (rule D-13)
                    }
                    self.tasks[I].pc = 2;
                }
                // forager.mbl:216: localize()
                2 => {
                    if self.tasks[I].op.is_none() {
                        hal.localize_start(now_ms, 5000);
                        self.op_started(hal, now_ms, B, Op::Localize, 5000);
                        return; // first polled in the next turn
                    }
                    let v = match hal.localize_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.localize_abort();
                            self.op_faulted(hal, now_ms, B, Op::Localize);
                            None
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Localize);
                            None
                        }
                        Poll::Ready(Ok(v)) => {
                            self.op_ended(hal, now_ms, B, Op::Localize);
                            v
                        }
                    };
                    self.vars.fix = Opt::from(v);
                    self.tasks[I].pc = 3;
                }
                // forager.mbl:215: lock camera, turret {
                3 => {
                    self.unlock(hal, now_ms, B, &[Device::Camera, Device::Turret]);
                    self.tasks[I].pc = 4;
                }
                // forager.mbl:218: if let p = fix {
                4 => {
                    match self.vars.fix.get() {
                        Some(v) => {
                            self.return_target_head_home.p = v;
                            self.tasks[I].pc = 5;
                        }
                        None => self.tasks[I].pc = 10,
                    }
                }
                // forager.mbl:219: at_home = distance(p, home) < 1m
                5 => {
                    self.vars.at_home = sem::f_lt(distance(self.return_target_head_home.p, self.params.home), 1.0f32);
                    self.tasks[I].pc = 6;
                }
                // forager.mbl:220: if not at_home {
                6 => {
                    self.tasks[I].pc = if !self.vars.at_home { 7 } else { 9 };
                }
                // forager.mbl:221: turn(bearing(p, home))
                7 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = bearing(self.return_target_head_home.p, self.params.home);
                        hal.turn_start(a0, now_ms, 3000);
                        self.op_started(hal, now_ms, B, Op::Turn, 3000);
                        return; // first polled in the next turn
                    }
                    match hal.turn_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.turn_abort();
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::Turn);
                        }
                    }
                    self.tasks[I].pc = 8;
                }
                // forager.mbl:222: drive(0.8, 0.8) for min(revisit_every, distance(p, home) / 1m * secs_per_m)
                8 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = 0.8f32;
                        let a1: f32 = 0.8f32;
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(sem::f_min(self.params.revisit_every, sem::f_mul(sem::f_div(distance(self.return_target_head_home.p, self.params.home), 1.0f32), self.params.secs_per_m)));
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 9;
                }
                // forager.mbl:218: if let p = fix {
                9 => {
                    self.tasks[I].pc = 12;
                }
                // forager.mbl:225: turn(random(-90deg, 90deg))
                10 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = sem::f_random(sem::f_neg(1.5707964f32), 1.5707964f32, hal.random_unit());
                        hal.turn_start(a0, now_ms, 3000);
                        self.op_started(hal, now_ms, B, Op::Turn, 3000);
                        return; // first polled in the next turn
                    }
                    match hal.turn_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.turn_abort();
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::Turn);
                        }
                    }
                    self.tasks[I].pc = 11;
                }
                // forager.mbl:226: drive(0.8, 0.8) for 3s
                11 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = 0.8f32;
                        let a1: f32 = 0.8f32;
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(3.0f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 12;
                }
                // forager.mbl:214: if home_by_position and not no_localize {
                12 => {
                    self.tasks[I].pc = 35;
                }
                // forager.mbl:229: let g: option<angle> = none
                13 => {
                    self.return_target_head_home.g = Opt::from(None);
                    self.tasks[I].pc = 14;
                }
                // forager.mbl:230: let size: real = 0.0
                14 => {
                    self.return_target_head_home.size = 0.0f32;
                    self.tasks[I].pc = 15;
                }
                // forager.mbl:231: lock camera, turret {
                15 => {
                    if !self.lock(hal, now_ms, B, &[Device::Camera, Device::Turret]) {
                        return; // blocked (rule D-13)
                    }
                    self.tasks[I].pc = 16;
                }
                // forager.mbl:232: aim_turret(0deg)
                16 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = 0.0f32;
                        hal.aim_turret_start(a0, now_ms, 300);
                        self.op_started(hal, now_ms, B, Op::AimTurret, 300);
                        return; // first polled in the next turn
                    }
                    match hal.aim_turret_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.aim_turret_abort();
                            self.op_faulted(hal, now_ms, B, Op::AimTurret);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::AimTurret);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::AimTurret);
                        }
                    }
                    self.tasks[I].pc = 17;
                }
                // forager.mbl:233: sight_landmark(#green)
                17 => {
                    if self.tasks[I].op.is_none() {
                        let a0: u8 = 1u8;
                        hal.sight_landmark_start(a0, now_ms, 400);
                        self.op_started(hal, now_ms, B, Op::SightLandmark, 400);
                        return; // first polled in the next turn
                    }
                    let v = match hal.sight_landmark_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.sight_landmark_abort();
                            self.op_faulted(hal, now_ms, B, Op::SightLandmark);
                            None
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::SightLandmark);
                            None
                        }
                        Poll::Ready(Ok(v)) => {
                            self.op_ended(hal, now_ms, B, Op::SightLandmark);
                            v
                        }
                    };
                    self.return_target_head_home.g = Opt::from(v);
                    self.tasks[I].pc = 18;
                }
                // forager.mbl:234: landmark_size(#green)
                18 => {
                    if self.tasks[I].op.is_none() {
                        let a0: u8 = 1u8;
                        hal.landmark_size_start(a0, now_ms, 400);
                        self.op_started(hal, now_ms, B, Op::LandmarkSize, 400);
                        return; // first polled in the next turn
                    }
                    let v = match hal.landmark_size_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.landmark_size_abort();
                            self.op_faulted(hal, now_ms, B, Op::LandmarkSize);
                            0.0f32
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::LandmarkSize);
                            0.0f32
                        }
                        Poll::Ready(Ok(v)) => {
                            self.op_ended(hal, now_ms, B, Op::LandmarkSize);
                            v
                        }
                    };
                    self.return_target_head_home.size = v;
                    self.tasks[I].pc = 19;
                }
                // forager.mbl:231: lock camera, turret {
                19 => {
                    self.unlock(hal, now_ms, B, &[Device::Camera, Device::Turret]);
                    self.tasks[I].pc = 20;
                }
                // forager.mbl:236: if let a = g {
                20 => {
                    match self.return_target_head_home.g.get() {
                        Some(v) => {
                            self.return_target_head_home.a = v;
                            self.tasks[I].pc = 21;
                        }
                        None => self.tasks[I].pc = 26,
                    }
                }
                // forager.mbl:237: at_home = size >= home_size
                21 => {
                    self.vars.at_home = sem::f_ge(self.return_target_head_home.size, self.params.home_size);
                    self.tasks[I].pc = 22;
                }
                // forager.mbl:238: if not at_home {
                22 => {
                    self.tasks[I].pc = if !self.vars.at_home { 23 } else { 25 };
                }
                // forager.mbl:239: turn(a)
                23 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = self.return_target_head_home.a;
                        hal.turn_start(a0, now_ms, 3000);
                        self.op_started(hal, now_ms, B, Op::Turn, 3000);
                        return; // first polled in the next turn
                    }
                    match hal.turn_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.turn_abort();
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::Turn);
                        }
                    }
                    self.tasks[I].pc = 24;
                }
                // forager.mbl:240: drive(0.8, 0.8) for 2s
                24 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = 0.8f32;
                        let a1: f32 = 0.8f32;
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(2.0f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 25;
                }
                // forager.mbl:236: if let a = g {
                25 => {
                    self.tasks[I].pc = 35;
                }
                // forager.mbl:244: let h: option<angle> = none
                26 => {
                    self.return_target_head_home.h = Opt::from(None);
                    self.tasks[I].pc = 27;
                }
                // forager.mbl:245: lock camera, turret {
                27 => {
                    if !self.lock(hal, now_ms, B, &[Device::Camera, Device::Turret]) {
                        return; // blocked (rule D-13)
                    }
                    self.tasks[I].pc = 28;
                }
                // forager.mbl:246: home_direction()
                28 => {
                    if self.tasks[I].op.is_none() {
                        hal.home_direction_start(now_ms, 1200);
                        self.op_started(hal, now_ms, B, Op::HomeDirection, 1200);
                        return; // first polled in the next turn
                    }
                    let v = match hal.home_direction_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.home_direction_abort();
                            self.op_faulted(hal, now_ms, B, Op::HomeDirection);
                            None
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::HomeDirection);
                            None
                        }
                        Poll::Ready(Ok(v)) => {
                            self.op_ended(hal, now_ms, B, Op::HomeDirection);
                            v
                        }
                    };
                    self.return_target_head_home.h = Opt::from(v);
                    self.tasks[I].pc = 29;
                }
                // forager.mbl:245: lock camera, turret {
                29 => {
                    self.unlock(hal, now_ms, B, &[Device::Camera, Device::Turret]);
                    self.tasks[I].pc = 30;
                }
                // forager.mbl:248: if let a = h {
                30 => {
                    match self.return_target_head_home.h.get() {
                        Some(v) => {
                            self.return_target_head_home.a_2 = v;
                            self.tasks[I].pc = 31;
                        }
                        None => self.tasks[I].pc = 33,
                    }
                }
                // forager.mbl:249: turn(a)
                31 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = self.return_target_head_home.a_2;
                        hal.turn_start(a0, now_ms, 3000);
                        self.op_started(hal, now_ms, B, Op::Turn, 3000);
                        return; // first polled in the next turn
                    }
                    match hal.turn_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.turn_abort();
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::Turn);
                        }
                    }
                    self.tasks[I].pc = 32;
                }
                // forager.mbl:248: if let a = h {
                32 => {
                    self.tasks[I].pc = 34;
                }
                // forager.mbl:251: turn(random(-120deg, 120deg))
                33 => {
                    if self.tasks[I].op.is_none() {
                        let a0: f32 = sem::f_random(sem::f_neg(2.0943952f32), 2.0943952f32, hal.random_unit());
                        hal.turn_start(a0, now_ms, 3000);
                        self.op_started(hal, now_ms, B, Op::Turn, 3000);
                        return; // first polled in the next turn
                    }
                    match hal.turn_poll(now_ms) {
                        Poll::Pending if !self.op_overdue(B, now_ms) => return,
                        Poll::Pending => {
                            hal.turn_abort();
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Err(_)) => {
                            self.op_faulted(hal, now_ms, B, Op::Turn);
                        }
                        Poll::Ready(Ok(_)) => {
                            self.op_ended(hal, now_ms, B, Op::Turn);
                        }
                    }
                    self.tasks[I].pc = 34;
                }
                // forager.mbl:253: drive(0.8, 0.8) for 2s
                34 => {
                    if !self.tasks[I].flags.has(Flags::STEP) {
                        let a0: f32 = 0.8f32;
                        let a1: f32 = 0.8f32;
                        let command = Command::Drive { left: a0, right: a1 };
                        let ms = secs_to_ms(2.0f32);
                        hal.drive(a0, a1);
                        hal.event(now_ms, Event::Command { b: ME, command });
                        self.tasks[I].for_command = Some(command);
                        self.begin_step(B, now_ms, ms);
                    }
                    if !self.step_done(B, now_ms) {
                        return;
                    }
                    self.tasks[I].pc = 35;
                }
                // forager.mbl:256
                35 => {
                    self.finish(hal, now_ms, B);
                    return;
                }
                _ => {
                    // past the end of the body: finish (lowering always ends a body with `End`)
                    self.finish(hal, now_ms, B);
                    return;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    /// Rule F-3: the reported static RAM is the size of the compiled state.
    #[test]
    fn state_bytes_is_the_size_of_the_program() {
        assert_eq!(core::mem::size_of::<super::Program>(), super::STATE_BYTES);
    }
}
