//! One builder per section that needs no other: `[home]`, `[landmarks]`, `[targets]`,
//! `[robots]` and the sensors `[ir]`, `[gripper]`, `[beacon]`, `[camera]` (the arena and the
//! faults, with their arrays of tables, have their own files).

use super::super::units::Dim;
use super::layered::{pick, Layered};
use super::{
    Beacon, Camera, Gripper, Home, HomeZones, Ir, Landmarks, Layout, Robots, ScenarioError, Sonar,
    StartPlacement, Targets, MAX_ROBOTS, MAX_SPEED_M_S, MAX_TARGETS, MAX_TURN_RATE_RAD_S,
};

/// `[home]`: where the targets are brought.
pub(super) fn home(l: &Layered) -> Result<Home, ScenarioError> {
    let (zones_v, zsrc, zkey) = pick!(l, home.zones)?;
    let zones =
        match zones_v.get_ref().as_str() {
            "one" => HomeZones::One,
            "landmarks" => HomeZones::Landmarks,
            other => return Err(zsrc.error(
                zones_v.span(),
                zkey,
                format!("unknown drop-off zones \"{other}\""),
                Some(
                    "use \"one\" (the home disc) or \"landmarks\" (one in front of each landmark)"
                        .into(),
                ),
            )),
        };
    Ok(Home {
        position: l.pos(pick!(l, home.position))?,
        radius: l.len(pick!(l, home.radius), true)?,
        zones,
    })
}

/// `[landmarks]`: the three colored landmarks (distinct colors) and their frame.
pub(super) fn landmarks(l: &Layered) -> Result<Landmarks, ScenarioError> {
    let (colors_v, csrc, ckey) = pick!(l, landmarks.colors)?;
    if colors_v.get_ref().len() != 3 {
        return Err(csrc.error(
            colors_v.span(),
            ckey,
            format!("expected 3 colors, got {}", colors_v.get_ref().len()),
            Some("give landmarks 1, 2, 3, e.g. [\"red\", \"green\", \"blue\"]".into()),
        ));
    }
    let mut colors = [0u8; 3];
    for (i, c) in colors_v.get_ref().iter().enumerate() {
        colors[i] = mindart_lang::types::color_index(c.get_ref()).ok_or_else(|| {
            csrc.error(
                c.span(),
                ckey,
                format!("unknown color \"{}\"", c.get_ref()),
                Some(format!(
                    "use one of {}",
                    mindart_lang::types::COLORS.join(", ")
                )),
            )
        })?;
    }
    if colors[0] == colors[1] || colors[1] == colors[2] || colors[0] == colors[2] {
        return Err(csrc.error(
            colors_v.span(),
            ckey,
            "the three landmarks must have distinct colors".into(),
            Some("localization tells the landmarks apart by color".into()),
        ));
    }
    Ok(Landmarks {
        position: l.pos(pick!(l, landmarks.position))?,
        facing: l.ang(pick!(l, landmarks.facing))?,
        l1: l.len(pick!(l, landmarks.l1), true)?,
        l2: l.len(pick!(l, landmarks.l2), true)?,
        colors,
        height: l.len(pick!(l, landmarks.height), true)?,
    })
}

/// `[targets]`: how many, their layout and clearances.
pub(super) fn targets(l: &Layered) -> Result<Targets, ScenarioError> {
    let (layout_v, lsrc, lkey) = pick!(l, targets.layout)?;
    let layout = Layout::parse(layout_v.get_ref()).ok_or_else(|| {
        lsrc.error(
            layout_v.span(),
            lkey,
            format!("unknown layout \"{}\"", layout_v.get_ref()),
            Some("use \"uniform\" or \"clumped\"".into()),
        )
    })?;
    Ok(Targets {
        count: l.count(pick!(l, targets.count), 0, MAX_TARGETS as i64)?,
        layout,
        wall_clearance: l.nonneg_len(pick!(l, targets.wall_clearance))?,
        home_clearance: l.nonneg_len(pick!(l, targets.home_clearance))?,
        separation: l.nonneg_len(pick!(l, targets.separation))?,
        cache_radius: l.len(pick!(l, targets.cache_radius), true)?,
    })
}

/// `[robots]`: the team, its discs, speeds and start placement.
pub(super) fn robots(l: &Layered) -> Result<Robots, ScenarioError> {
    let (start_v, ssrc, skey) = pick!(l, robots.start)?;
    let start = match start_v.get_ref().as_str() {
        "home" => StartPlacement::Home,
        "scattered" => StartPlacement::Scattered,
        other => {
            return Err(ssrc.error(
                start_v.span(),
                skey,
                format!("unknown start placement \"{other}\""),
                Some("use \"home\" or \"scattered\"".into()),
            ))
        }
    };
    Ok(Robots {
        count: l.count(pick!(l, robots.count), 1, MAX_ROBOTS as i64)?,
        radius: l.len(pick!(l, robots.radius), true)?,
        speed: l.at_most(pick!(l, robots.speed), Dim::Speed, MAX_SPEED_M_S, "m/s")?,
        turn_rate: l.at_most(
            pick!(l, robots.turn_rate),
            Dim::AngularSpeed,
            MAX_TURN_RATE_RAD_S,
            "rad/s",
        )?,
        start,
        start_position: l.pos(pick!(l, robots.start_position))?,
        start_heading: l.ang(pick!(l, robots.start_heading))?,
        start_spacing: l.len(pick!(l, robots.start_spacing), true)?,
    })
}

/// `[ir]`: the IR target sensors' range and sectors.
pub(super) fn ir(l: &Layered) -> Result<Ir, ScenarioError> {
    Ok(Ir {
        range: l.len(pick!(l, ir.range), true)?,
        front_half_angle: l.pos_ang(pick!(l, ir.front_half_angle))?,
        side_min: l.ang(pick!(l, ir.side_min))?,
        side_max: l.ang(pick!(l, ir.side_max))?,
    })
}

/// `[gripper]`: the jaws' reach and opening.
pub(super) fn gripper(l: &Layered) -> Result<Gripper, ScenarioError> {
    Ok(Gripper {
        reach: l.len(pick!(l, gripper.reach), true)?,
        half_angle: l.pos_ang(pick!(l, gripper.half_angle))?,
    })
}

/// `[beacon]`: how far a lit beacon is seen.
pub(super) fn beacon(l: &Layered) -> Result<Beacon, ScenarioError> {
    Ok(Beacon {
        range: l.len(pick!(l, beacon.range), true)?,
    })
}

/// `[sonar]`: the range sensor's reach.
pub(super) fn sonar(l: &Layered) -> Result<Sonar, ScenarioError> {
    Ok(Sonar {
        range: l.len(pick!(l, sonar.range), true)?,
    })
}

/// `[camera]`: the turret camera's fields of view, servo and range of view.
pub(super) fn camera(l: &Layered) -> Result<Camera, ScenarioError> {
    Ok(Camera {
        fov: l.at_most(
            pick!(l, camera.fov),
            Dim::Angle,
            std::f64::consts::TAU + 1e-9,
            "rad (360deg)",
        )?,
        vertical_fov: l.at_most(
            pick!(l, camera.vertical_fov),
            Dim::Angle,
            std::f64::consts::PI + 1e-9,
            "rad (180deg)",
        )?,
        servo_rate: l.quantity_of(pick!(l, camera.servo_rate), Dim::AngularSpeed, 0.0, true)?,
        turret_limit: l.pos_ang(pick!(l, camera.turret_limit))?,
        max_oblique: l.pos_ang(pick!(l, camera.max_oblique))?,
        min_view_distance: l.nonneg_len(pick!(l, camera.min_view_distance))?,
        max_view_distance: l.len(pick!(l, camera.max_view_distance), true)?,
        bearing_sigma: l.quantity_of(pick!(l, camera.bearing_sigma), Dim::Angle, 0.0, false)?,
    })
}
