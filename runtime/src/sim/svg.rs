//! An SVG picture of a run: arena, obstacles, home, landmarks, targets (returned or not) and
//! each robot's path, drawn with plotters' SVG backend and written atomically (a temporary file
//! beside the destination, then a rename).
//!
//! Knows the world's read-only views; must not know metrics or the program.

use super::world::World;
use plotters::prelude::*;
use std::io::Write;
use std::path::Path;

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

fn landmark_rgb(color: u8) -> RGBColor {
    match mindart_lang::types::COLORS.get(color as usize).copied() {
        Some("red") => RGBColor(220, 30, 30),
        Some("green") => RGBColor(30, 160, 30),
        Some("blue") => RGBColor(30, 60, 220),
        Some("yellow") => RGBColor(230, 200, 0),
        Some("orange") => RGBColor(240, 140, 0),
        Some("purple") => RGBColor(130, 40, 160),
        _ => RGBColor(120, 120, 120),
    }
}

/// Render the world and `paths` (one polyline per robot, world coordinates) to an SVG string.
pub fn render_svg(world: &World, paths: &[Vec<(f64, f64)>]) -> Result<String, String> {
    let sc = world.scenario();
    let b = sc.arena.bounds();
    let margin = 20.0;
    let span = sc.arena.width.max(sc.arena.height).max(1e-6);
    let scale = 760.0 / span;
    let w = (sc.arena.width * scale + 2.0 * margin).ceil() as u32;
    let h = (sc.arena.height * scale + 2.0 * margin).ceil() as u32;
    let px = |p: (f64, f64)| -> (i32, i32) {
        (
            (margin + (p.0 - b.min.0) * scale).round() as i32,
            (margin + (b.max.1 - p.1) * scale).round() as i32,
        )
    };
    let mut out = String::new();
    {
        let area = SVGBackend::with_string(&mut out, (w, h)).into_drawing_area();
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        area.fill(&WHITE).map_err(e)?;
        area.draw(&Rectangle::new(
            [px(b.min), px(b.max)],
            BLACK.stroke_width(2),
        ))
        .map_err(e)?;
        for o in &sc.arena.obstacles {
            area.draw(&Rectangle::new(
                [px(o.min), px(o.max)],
                RGBColor(110, 110, 110).filled(),
            ))
            .map_err(e)?;
        }
        let home = px(sc.home.position);
        let hr = (sc.home.radius * scale).round() as i32;
        area.draw(&Circle::new(home, hr, RGBColor(200, 200, 255).filled()))
            .map_err(e)?;
        for (k, l) in world.landmark_positions().iter().enumerate() {
            let c = landmark_rgb(sc.landmarks.colors[k]);
            let (x, y) = px(*l);
            area.draw(&Rectangle::new(
                [(x - 6, y - 6), (x + 6, y + 6)],
                c.filled(),
            ))
            .map_err(e)?;
        }
        for (i, path) in paths.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            if path.len() >= 2 {
                area.draw(&PathElement::new(
                    path.iter().map(|p| px(*p)).collect::<Vec<_>>(),
                    color.stroke_width(1),
                ))
                .map_err(e)?;
            }
        }
        let rr = ((sc.robots.radius * scale).round() as i32).max(2);
        for i in 0..world.robots() {
            let (x, y, t) = world.robot_pose(i);
            let color = PALETTE[i % PALETTE.len()];
            let c = px((x, y));
            area.draw(&Circle::new(c, rr, color.stroke_width(2)))
                .map_err(e)?;
            let tip = px((
                x + sc.robots.radius * t.cos(),
                y + sc.robots.radius * t.sin(),
            ));
            area.draw(&PathElement::new(vec![c, tip], color.stroke_width(2)))
                .map_err(e)?;
        }
        for (pos, returned) in world.targets() {
            let c = px(pos);
            if returned {
                area.draw(&Circle::new(c, 4, RGBColor(0, 150, 0).stroke_width(2)))
                    .map_err(e)?;
            } else {
                area.draw(&Circle::new(c, 4, RGBColor(230, 90, 0).filled()))
                    .map_err(e)?;
            }
        }
        area.present().map_err(e)?;
    }
    Ok(out)
}

/// SVG of the arena, landmarks, home, targets (returned or not) and each robot's path.
pub fn write_svg(world: &World, paths: &[Vec<(f64, f64)>], path: &Path) -> std::io::Result<()> {
    let svg = render_svg(world, paths).map_err(std::io::Error::other)?;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map_or_else(|| "world.svg".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(svg.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
