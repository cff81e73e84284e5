//! The simulated MinDART world: arena, targets, landmarks, robots, sensors, physics,
//! localization and homing (`docs/spec.md` Part 6, rules D-sim-n; every figure is a key of
//! the scenario TOML).
//!
//! The team runner builds a [`World`] from a [`Scenario`], binds the platform once
//! ([`World::bind`]), then each tick hands every live robot's program a [`SimPort`]
//! ([`World::port`]) and advances physics with [`World::step`].
//!
//! Owns the world and its figures; must not know the interpreter, the checker or the AST: a
//! program reaches the world only through [`crate::port::RobotPort`].

pub mod bind;
pub mod geometry;
pub mod grid;
pub mod homing;
pub mod localize;
pub mod registry;
pub mod scenario;
pub mod svg;
pub mod units;
pub mod world;

pub use bind::{BindError, Binding, SimActuator, SimDevice, SimOp, SimPort, SimSensor};
pub use geometry::Pose;
pub use homing::{homing_direction, homing_vector};
pub use localize::{localize_from_bearings, LandmarkFrame};
pub use scenario::{Layout, Scenario, ScenarioError};
pub use svg::write_svg;
pub use world::{Metrics, World, WorldEvent};

impl World {
    /// Bind platform names to simulator sensors/actuators/ops/devices; `Err` lists what is
    /// missing, with the known names.
    pub fn bind(platform: &mindart_lang::ir::PlatformIr) -> Result<Binding, BindError> {
        bind::bind(platform)
    }

    /// The `RobotPort` of one robot for this tick (sensors are sampled from the current world).
    pub fn port<'a>(&'a mut self, binding: &'a Binding, robot: usize, now_ms: u32) -> SimPort<'a> {
        SimPort {
            world: self,
            binding,
            robot,
            now_ms,
        }
    }
}
