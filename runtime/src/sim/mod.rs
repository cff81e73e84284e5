//! The simulated MinDART world: arena, targets, landmarks, robots, sensors, physics, localization and homing.
