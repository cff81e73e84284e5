//! The TOML shape of a scenario. Every field is optional: a user's file gives only what it
//! changes, the embedded default gives everything; `deny_unknown_fields` makes a misspelt key
//! an error that points at it.

use serde::Deserialize;
use toml::Spanned;

pub(super) type Q = Spanned<String>;
pub(super) type Pair = Spanned<Vec<Q>>;

macro_rules! section {
    ($name:ident { $($field:ident : $ty:ty),* $(,)? }) => {
        #[derive(Deserialize, Default, Debug)]
        #[serde(deny_unknown_fields)]
        pub(super) struct $name { $(pub(super) $field: Option<$ty>,)* }
    };
}

section!(RawArena { origin: Pair, width: Q, height: Q, obstacles: Vec<Spanned<RawObstacle>> });
section!(RawHome {
    position: Pair,
    radius: Q,
    zones: Spanned<String>
});
section!(RawLandmarks { position: Pair, facing: Q, l1: Q, l2: Q, colors: Spanned<Vec<Spanned<String>>>, height: Q });
section!(RawTargets { count: Spanned<i64>, layout: Spanned<String>, wall_clearance: Q, home_clearance: Q, separation: Q, cache_radius: Q });
section!(RawRobots { count: Spanned<i64>, radius: Q, speed: Q, turn_rate: Q, start: Spanned<String>, start_position: Pair, start_heading: Q, start_spacing: Q });
section!(RawIr {
    range: Q,
    front_half_angle: Q,
    side_min: Q,
    side_max: Q
});
section!(RawGripper {
    reach: Q,
    half_angle: Q
});
section!(RawBeacon { range: Q });
section!(RawSonar { range: Q });
section!(RawCamera {
    fov: Q,
    vertical_fov: Q,
    servo_rate: Q,
    turret_limit: Q,
    max_oblique: Q,
    min_view_distance: Q,
    max_view_distance: Q,
    bearing_sigma: Q
});
section!(RawFaults { sensor_dropout: Spanned<f64>, deaths: Vec<Spanned<RawDeath>>, occluders: Vec<Spanned<RawOccluder>> });
section!(RawObstacle {
    center: Pair,
    size: Pair
});
section!(RawDeath { robot: Spanned<i64>, at: Q });
section!(RawOccluder {
    center: Pair,
    radius: Q,
    a: Pair,
    b: Pair,
    from: Q,
    until: Q
});

#[derive(Deserialize, Default, Debug)]
#[serde(deny_unknown_fields)]
pub(super) struct RawScenario {
    #[serde(default)]
    pub(super) arena: RawArena,
    #[serde(default)]
    pub(super) home: RawHome,
    #[serde(default)]
    pub(super) landmarks: RawLandmarks,
    #[serde(default)]
    pub(super) targets: RawTargets,
    #[serde(default)]
    pub(super) robots: RawRobots,
    #[serde(default)]
    pub(super) ir: RawIr,
    #[serde(default)]
    pub(super) gripper: RawGripper,
    #[serde(default)]
    pub(super) beacon: RawBeacon,
    #[serde(default)]
    pub(super) sonar: RawSonar,
    #[serde(default)]
    pub(super) camera: RawCamera,
    #[serde(default)]
    pub(super) faults: RawFaults,
}
