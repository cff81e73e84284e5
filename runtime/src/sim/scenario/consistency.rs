//! The rules across keys, checked once the whole scenario is built: home, the start and the
//! landmarks inside the arena, and figures that must agree.

use super::locate::{find_key_line, Src};
use super::{Scenario, ScenarioError};

impl Scenario {
    /// Cross-key rules: home, start and landmarks inside the arena.
    pub(super) fn check_consistency(&self, user: &Src) -> Result<(), ScenarioError> {
        let b = self.arena.bounds();
        let eps = 1e-9;
        let inside = |p: (f64, f64)| {
            p.0 >= b.min.0 - eps
                && p.0 <= b.max.0 + eps
                && p.1 >= b.min.1 - eps
                && p.1 <= b.max.1 + eps
        };
        let err = |key: &str, message: String, hint: &str| {
            let (line, column) =
                find_key_line(user.text, key).map_or((None, None), |(l, c)| (Some(l), Some(c)));
            ScenarioError {
                file: user.name.to_string(),
                message,
                line,
                column,
                key: key.into(),
                hint: Some(hint.into()),
            }
        };
        // A point outside the arena: blame the key the user wrote. When they moved or resized
        // the arena but left the point at the default's value, it is the arena that is wrong.
        let outside = |key: &str, what: String, hint: &str| {
            let arena_keys = ["arena.origin", "arena.width", "arena.height"];
            let blame = if find_key_line(user.text, key).is_none() {
                arena_keys
                    .iter()
                    .find(|k| find_key_line(user.text, k).is_some())
                    .copied()
            } else {
                None
            };
            let spans = format!(
                "the arena spans x {} to {} m, y {} to {} m",
                b.min.0, b.max.0, b.min.1, b.max.1
            );
            match blame {
                Some(k) => err(
                    k,
                    format!("{what} (`{key}`, not set here) is outside the arena: {spans}"),
                    "an arena's origin is its lower-left corner; check arena.origin, width and height",
                ),
                None => err(key, format!("{what} is outside the arena: {spans}"), hint),
            }
        };
        if !inside(self.home.position) {
            return Err(outside(
                "home.position",
                "home".into(),
                "move home or enlarge the arena",
            ));
        }
        if !inside(self.robots.start_position) {
            return Err(outside(
                "robots.start_position",
                "the start".into(),
                "move the start or enlarge the arena",
            ));
        }
        for p in super::super::localize::landmark_positions(&self.landmarks) {
            if !inside(p) {
                return Err(outside(
                    "landmarks.position",
                    format!("a landmark at ({:.2}, {:.2})", p.0, p.1),
                    "put the landmarks on a wall, facing into the arena",
                ));
            }
        }
        if self.ir.side_min > self.ir.side_max {
            return Err(err(
                "ir.side_min",
                "side_min is above side_max".into(),
                "a side sensor's cone runs from side_min to side_max, e.g. 30deg and 150deg",
            ));
        }
        let short = self.arena.width.min(self.arena.height);
        if 2.0 * self.robots.radius >= short {
            return Err(err(
                "robots.radius",
                format!(
                    "a robot {} m across does not fit in an arena {short} m wide",
                    2.0 * self.robots.radius
                ),
                "a MinDART robot has a radius of about 0.15m",
            ));
        }
        if let Some(most) = self.most_targets() {
            if self.targets.count > most {
                return Err(err(
                    "targets.count",
                    format!(
                        "{} targets {} m apart do not fit: at most {most} do",
                        self.targets.count, self.targets.separation
                    ),
                    "lower targets.count or targets.separation, or enlarge the arena",
                ));
            }
        }
        if self.camera.min_view_distance >= self.camera.max_view_distance {
            return Err(err(
                "camera.min_view_distance",
                "min_view_distance must be below max_view_distance".into(),
                "e.g. 0.5m and 12m",
            ));
        }
        Ok(())
    }
}
