//! SVG plots of the tables: for each table and target layout, the metric against team size,
//! one line per localization strategy with ±1 sd error bars, and the paper's figures as
//! hollow markers of the same colour.
//!
//! Renders to strings; writing them (atomically) is [`super::output`]'s business.

use plotters::prelude::*;

use super::tables::Table;
use super::{Layout, Localization};

const SIZE: (u32, u32) = (720, 480);

fn colour(l: Localization) -> RGBColor {
    match l {
        Localization::None => RGBColor(80, 80, 80),
        Localization::Secs18 => RGBColor(200, 60, 40),
        Localization::Secs5 => RGBColor(40, 110, 200),
        Localization::Instant => RGBColor(40, 160, 70),
    }
}

/// File name of the plot of `table` for `layout`, e.g. `table1_clumped.svg`.
pub fn file_name(table: &Table, layout: Layout) -> String {
    format!("table{}_{}.svg", table.number, layout)
}

/// The SVG of `table`'s columns for `layout`. Errors are plotters' drawing errors, as text.
pub fn render(table: &Table, layout: Layout) -> Result<String, String> {
    let mut svg = String::new();
    draw(table, layout, &mut svg).map_err(|e| e.to_string())?;
    Ok(svg)
}

fn draw(table: &Table, layout: Layout, svg: &mut String) -> Result<(), Box<dyn std::error::Error>> {
    let cells: Vec<_> = table.cells.iter().filter(|c| c.layout == layout).collect();
    let x_min = table.robots.iter().copied().min().unwrap_or(1) as f64;
    let x_max = table.robots.iter().copied().max().unwrap_or(1) as f64;
    let y_max = cells
        .iter()
        .flat_map(|c| [c.mean.map(|m| m + c.sd.unwrap_or(0.0)), c.paper])
        .flatten()
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    let y_max = if y_max > 0.0 { y_max * 1.1 } else { 1.0 };

    let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let caption = format!("{} — {} targets", table.title, layout);
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d((x_min - 0.5)..(x_max + 0.5), 0.0..y_max)?;
    let robots = table.robots.clone();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_desc("team size (robots)")
        .y_desc("seconds")
        .x_labels(robots.len().max(2) * 4)
        .x_label_formatter(&|x| {
            let r = x.round();
            if (x - r).abs() < 1e-9 && robots.iter().any(|&n| f64::from(n) == r) {
                format!("{r:.0}")
            } else {
                String::new()
            }
        })
        .draw()?;

    for &l in &table.localization {
        let c = colour(l);
        let mut points: Vec<(f64, f64, Option<f64>)> = cells
            .iter()
            .filter(|cell| cell.localization == l)
            .filter_map(|cell| {
                cell.mean
                    .filter(|m| m.is_finite())
                    .map(|m| (f64::from(cell.robots), m, cell.sd))
            })
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|&(x, y, _)| (x, y)),
                c.stroke_width(2),
            ))?
            .label(l.paper_label())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart.draw_series(
            points
                .iter()
                .map(|&(x, y, _)| Circle::new((x, y), 4, c.filled())),
        )?;
        // Error bars, nudged sideways per strategy so they do not hide each other.
        let nudge = 0.04 * (l as u8 as f64 - 1.5);
        for &(x, y, sd) in &points {
            if let Some(sd) = sd.filter(|s| s.is_finite()) {
                let xe = x + nudge;
                chart.draw_series([
                    PathElement::new(vec![(xe, y - sd), (xe, y + sd)], c.stroke_width(1)),
                    PathElement::new(
                        vec![(xe - 0.03, y - sd), (xe + 0.03, y - sd)],
                        c.stroke_width(1),
                    ),
                    PathElement::new(
                        vec![(xe - 0.03, y + sd), (xe + 0.03, y + sd)],
                        c.stroke_width(1),
                    ),
                ])?;
            }
        }
        let paper: Vec<(f64, f64)> = cells
            .iter()
            .filter(|cell| cell.localization == l)
            .filter_map(|cell| cell.paper.map(|p| (f64::from(cell.robots), p)))
            .collect();
        chart.draw_series(
            paper
                .iter()
                .map(|&(x, y)| Cross::new((x, y), 5, c.stroke_width(2))),
        )?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()?;
    Ok(())
}
