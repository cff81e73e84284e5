//! `[faults]`: sensor dropout, robot deaths and camera occluders (spectators), the last two
//! arrays of tables.

use super::super::units::Dim;
use super::layered::{pick, secs_to_ms, time, Layered};
use super::locate::{line_col, missing_in};
use super::{Death, Faults, Occluder, OccluderShape, ScenarioError};

/// Where each death was written (file, line, column), for errors about a death's robot.
pub(super) type DeathLocs = Vec<(String, u32, u32)>;

/// The faults and where each death was written.
pub(super) fn faults(l: &Layered) -> Result<(Faults, DeathLocs), ScenarioError> {
    let (p, psrc, pkey) = pick!(l, faults.sensor_dropout)?;
    let dropout = *p.get_ref();
    if !(0.0..=1.0).contains(&dropout) {
        return Err(psrc.error(
            p.span(),
            pkey,
            format!("a probability must be in [0, 1], got {dropout}"),
            Some("e.g. 0.05 for a 5% dropout".into()),
        ));
    }
    let (deaths_raw, dsrc) = match (&l.user.raw.faults.deaths, &l.base.raw.faults.deaths) {
        (Some(v), _) => (v.as_slice(), l.user),
        (None, Some(v)) => (v.as_slice(), l.base),
        (None, None) => (&[][..], l.base),
    };
    let mut deaths = Vec::new();
    let mut death_locs = Vec::new();
    for (i, sd) in deaths_raw.iter().enumerate() {
        let d = sd.get_ref();
        let k = |f: &str| format!("faults.deaths[{i}].{f}");
        let robot = match &d.robot {
            Some(r) if *r.get_ref() >= 0 => *r.get_ref() as usize,
            Some(r) => {
                return Err(dsrc.error(
                    r.span(),
                    &k("robot"),
                    "a robot index is at least 0".into(),
                    None,
                ))
            }
            None => return Err(missing_in(dsrc, "faults.deaths", i, "robot", sd.span())),
        };
        let at = match &d.at {
            Some(q) => time(dsrc, q, &k("at"))?,
            None => return Err(missing_in(dsrc, "faults.deaths", i, "at", sd.span())),
        };
        deaths.push(Death {
            robot,
            at_ms: secs_to_ms(at),
        });
        let (dl, dc) = line_col(
            dsrc.text,
            d.robot.as_ref().map_or(sd.span(), |r| r.span()).start,
        );
        death_locs.push((dsrc.name.to_string(), dl, dc));
    }
    let (occ_raw, osrc) = match (&l.user.raw.faults.occluders, &l.base.raw.faults.occluders) {
        (Some(v), _) => (v.as_slice(), l.user),
        (None, Some(v)) => (v.as_slice(), l.base),
        (None, None) => (&[][..], l.base),
    };
    let mut occluders = Vec::new();
    for (i, so) in occ_raw.iter().enumerate() {
        let o = so.get_ref();
        let k = |f: &str| format!("faults.occluders[{i}].{f}");
        let shape = match (&o.center, &o.radius, &o.a, &o.b) {
            (Some(c), Some(r), None, None) => {
                let radius = osrc.quantity(r, &k("radius"), Dim::Length)?;
                if radius <= 0.0 {
                    return Err(osrc.error(
                        r.span(),
                        &k("radius"),
                        format!("must be positive, got \"{}\"", r.get_ref()),
                        Some("e.g. radius = \"0.3m\"".into()),
                    ));
                }
                OccluderShape::Disc {
                    center: osrc.pair(c, &k("center"))?,
                    radius,
                }
            }
            (None, None, Some(a), Some(b)) => OccluderShape::Segment {
                a: osrc.pair(a, &k("a"))?,
                b: osrc.pair(b, &k("b"))?,
            },
            _ => {
                return Err(osrc.error(
                    so.span(),
                    &format!("faults.occluders[{i}]"),
                    "an occluder is a disc (center, radius) or a segment (a, b)".into(),
                    Some("e.g. { center = [\"1m\", \"0m\"], radius = \"0.3m\" }".into()),
                ))
            }
        };
        let from = match &o.from {
            Some(q) => secs_to_ms(time(osrc, q, &k("from"))?),
            None => 0,
        };
        let until = match &o.until {
            Some(q) => secs_to_ms(time(osrc, q, &k("until"))?),
            None => u32::MAX,
        };
        if from > until {
            return Err(osrc.error(
                o.from.as_ref().map_or(so.span(), |q| q.span()),
                &k("from"),
                format!("`from` ({} ms) is after `until` ({until} ms)", from),
                Some("an occluder is active from `from` until `until`".into()),
            ));
        }
        occluders.push(Occluder {
            shape,
            from_ms: from,
            until_ms: until,
        });
    }
    let faults = Faults {
        sensor_dropout: dropout,
        deaths,
        occluders,
    };
    Ok((faults, death_locs))
}
