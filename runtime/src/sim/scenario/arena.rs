//! `[arena]`: its bounds and its obstacles (an array of tables), and the check, once the
//! whole scenario is built, that no obstacle covers home, the start or the whole arena.

use super::super::units::Dim;
use super::layered::{pick, Layered};
use super::locate::{missing_in, Src};
use super::{Arena, Rect, Scenario, ScenarioError, MAX_ARENA_SIDE_M};

/// Where each obstacle was written, for [`check_obstacles`].
pub(super) type ObstacleSpans<'a> = Vec<(&'a Src<'a>, std::ops::Range<usize>)>;

/// The arena and where each obstacle was written.
pub(super) fn arena<'a>(l: &Layered<'a>) -> Result<(Arena, ObstacleSpans<'a>), ScenarioError> {
    let origin = l.pos(pick!(l, arena.origin))?;
    let width = l.at_most(pick!(l, arena.width), Dim::Length, MAX_ARENA_SIDE_M, "m")?;
    let height = l.at_most(pick!(l, arena.height), Dim::Length, MAX_ARENA_SIDE_M, "m")?;
    let (obstacles_raw, osrc) = match (&l.user.raw.arena.obstacles, &l.base.raw.arena.obstacles) {
        (Some(v), _) => (v.as_slice(), l.user),
        (None, Some(v)) => (v.as_slice(), l.base),
        (None, None) => (&[][..], l.base),
    };
    let mut obstacles = Vec::with_capacity(obstacles_raw.len());
    let mut obstacle_spans = Vec::with_capacity(obstacles_raw.len());
    for (i, so) in obstacles_raw.iter().enumerate() {
        let o = so.get_ref();
        let k = |f: &str| format!("arena.obstacles[{i}].{f}");
        let c = match &o.center {
            Some(p) => osrc.pair(p, &k("center"))?,
            None => return Err(missing_in(osrc, "arena.obstacles", i, "center", so.span())),
        };
        let s = match &o.size {
            Some(p) => osrc.pair(p, &k("size"))?,
            None => return Err(missing_in(osrc, "arena.obstacles", i, "size", so.span())),
        };
        if !(s.0 > 0.0 && s.1 > 0.0) {
            return Err(osrc.error(
                o.size.as_ref().map_or(so.span(), |p| p.span()),
                &k("size"),
                format!(
                    "an obstacle's size must be positive, got ({}, {}) m",
                    s.0, s.1
                ),
                Some("e.g. size = [\"0.5m\", \"0.5m\"]".into()),
            ));
        }
        obstacles.push(Rect {
            min: (c.0 - s.0 / 2.0, c.1 - s.1 / 2.0),
            max: (c.0 + s.0 / 2.0, c.1 + s.1 / 2.0),
        });
        obstacle_spans.push((osrc, so.span()));
    }
    let arena = Arena {
        origin,
        width,
        height,
        obstacles,
    };
    Ok((arena, obstacle_spans))
}

/// No obstacle may cover home, the robots' start or the whole arena.
pub(super) fn check_obstacles(
    s: &Scenario,
    obstacle_spans: &ObstacleSpans,
) -> Result<(), ScenarioError> {
    for (i, (o, (src, span))) in s.arena.obstacles.iter().zip(obstacle_spans).enumerate() {
        let b = s.arena.bounds();
        let what = if o.contains(s.home.position) {
            Some("covers home")
        } else if o.contains(s.robots.start_position) {
            Some("covers the robots' start")
        } else if o.min.0 <= b.min.0
            && o.min.1 <= b.min.1
            && o.max.0 >= b.max.0
            && o.max.1 >= b.max.1
        {
            Some("covers the whole arena")
        } else {
            None
        };
        if let Some(what) = what {
            return Err(src.error(
                span.clone(),
                &format!("arena.obstacles[{i}]"),
                format!("obstacle {i} {what}"),
                Some("move or shrink the obstacle".into()),
            ));
        }
    }
    Ok(())
}
