//! Tables 1 and 2 of the paper, recomputed from simulated runs and set beside the paper's
//! figures: Table 1, the time the last target was returned home; Table 2, the time from a
//! robot's drop at home to its next grab. Each cell carries mean, sd, n, the censored count,
//! the paper's figure and star, and a one-tailed Welch test against the "no localize" row of
//! its column.
//!
//! Reads [`Results`]; knows nothing of how the runs were made or where the tables are written.

use serde::Serialize;

use super::stats::{summarize, welch_one_tailed_less, Welch, ALPHA};
use super::{Condition, Layout, Localization, Results, RunOutcome};

/// The paper's Tables 1 and 2 as data (`table,metric,localization,layout,robots,seconds,
/// significant_vs_no_localize`).
pub const PAPER_TABLES_CSV: &str = include_str!("../../data/paper-tables.csv");

/// One figure of the paper's tables.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PaperFigure {
    pub table: u8,
    pub localization: Localization,
    pub layout: Layout,
    pub robots: u32,
    pub seconds: f64,
    /// The paper's star; `None` for the "no localize" row, which is the baseline.
    pub significant: Option<bool>,
}

/// Every figure of the paper's two tables. Rows that do not parse are skipped (the embedded
/// file is fixed; a test checks all 48 figures are read).
pub fn paper_figures() -> Vec<PaperFigure> {
    PAPER_TABLES_CSV
        .lines()
        .skip(1)
        .filter_map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            if f.len() != 7 {
                return None;
            }
            Some(PaperFigure {
                table: f[0].parse().ok()?,
                localization: f[2].parse().ok()?,
                layout: f[3].parse().ok()?,
                robots: f[4].parse().ok()?,
                seconds: f[5].parse().ok()?,
                significant: match f[6] {
                    "yes" => Some(true),
                    "no" => Some(false),
                    _ => None,
                },
            })
        })
        .collect()
}

/// One cell: a condition's statistics beside the paper's figure.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cell {
    pub localization: Localization,
    pub layout: Layout,
    pub robots: u32,
    /// Runs of this condition in the results.
    pub runs: usize,
    /// Values the statistics are over (Table 1: completed runs; Table 2: runs with at least
    /// one drop-to-grab interval).
    pub n: usize,
    /// Runs that hit the cap before every target was home.
    pub censored: usize,
    pub mean: Option<f64>,
    pub sd: Option<f64>,
    pub paper: Option<f64>,
    pub paper_significant: Option<bool>,
    /// Welch test against "no localize" in the same column; `None` for that row itself, when
    /// the plan has no "no localize" row, or when the test is undefined.
    pub test: Option<Welch>,
    /// p < 0.05.
    pub significant: bool,
}

/// A table: rows are localization strategies, columns are (layout, team size).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table {
    pub number: u8,
    pub metric: &'static str,
    pub title: String,
    pub localization: Vec<Localization>,
    pub layouts: Vec<Layout>,
    pub robots: Vec<u32>,
    /// Row-major: for each localization, for each layout, for each team size.
    pub cells: Vec<Cell>,
    pub footer: Vec<String>,
}

impl Table {
    pub fn cell(&self, localization: Localization, layout: Layout, robots: u32) -> Option<&Cell> {
        self.cells
            .iter()
            .find(|c| c.localization == localization && c.layout == layout && c.robots == robots)
    }
}

/// Table 1's per-run value: the time the last target was returned; censored runs have none.
fn last_return(o: &RunOutcome) -> Option<f64> {
    o.last_return_s
}

/// Table 2's per-run value: the run's mean drop-to-grab interval.
fn drop_to_grab(o: &RunOutcome) -> Option<f64> {
    o.mean_drop_to_grab_s()
}

fn build(
    results: &Results,
    number: u8,
    metric: &'static str,
    title: String,
    value: fn(&RunOutcome) -> Option<f64>,
    footer: Vec<String>,
) -> Table {
    let plan = &results.plan;
    let paper = paper_figures();
    let values_of = |condition: &Condition| -> (usize, usize, Vec<f64>) {
        let mut runs = 0;
        let mut censored = 0;
        let mut values = Vec::new();
        for o in results.outcomes_of(condition) {
            runs += 1;
            censored += usize::from(o.censored());
            values.extend(value(o));
        }
        (runs, censored, values)
    };
    let mut cells = Vec::new();
    for &localization in &plan.localization {
        for &layout in &plan.layouts {
            for &robots in &plan.robots {
                let condition = Condition {
                    robots,
                    layout,
                    localization,
                };
                let (runs, censored, values) = values_of(&condition);
                let summary = summarize(&values);
                let test = if localization == Localization::None
                    || !plan.localization.contains(&Localization::None)
                {
                    None
                } else {
                    let (_, _, baseline) = values_of(&Condition {
                        localization: Localization::None,
                        ..condition
                    });
                    welch_one_tailed_less(&values, &baseline)
                };
                let figure = paper.iter().find(|f| {
                    f.table == number
                        && f.localization == localization
                        && f.layout == layout
                        && f.robots == robots
                });
                cells.push(Cell {
                    localization,
                    layout,
                    robots,
                    runs,
                    n: summary.n,
                    censored,
                    mean: summary.mean,
                    sd: summary.sd,
                    paper: figure.map(|f| f.seconds),
                    paper_significant: figure.and_then(|f| f.significant),
                    significant: test.is_some_and(|w| w.p < ALPHA),
                    test,
                });
            }
        }
    }
    Table {
        number,
        metric,
        title,
        localization: plan.localization.clone(),
        layouts: plan.layouts.clone(),
        robots: plan.robots.clone(),
        cells,
        footer,
    }
}

fn common_footer(results: &Results) -> Vec<String> {
    vec![
        format!(
            "* one-tailed Welch t-test against \"none\" in the same column, H1: faster, p < {ALPHA}."
        ),
        "[ ] the paper's figure (mean of 5 real runs; * its star). The paper synthesized its 5s \
         and instant rows from the 18s runs; here every row is simulated."
            .to_string(),
        format!(
            "{} of {} runs censored (cap {} s reached before all {} targets were home).",
            results.censored_count(),
            results.runs.len(),
            results.plan.cap_s,
            results.plan.targets
        ),
    ]
}

/// Table 1: mean time (s) the last target was returned home. Censored runs are excluded from
/// mean, sd and test, and counted in their cell.
pub fn table1(results: &Results) -> Table {
    let mut footer = common_footer(results);
    footer.push(
        "mean ± sd (n) over completed runs; \"c\" = censored runs of the cell, excluded from \
         the mean (which is therefore optimistic where c > 0)."
            .to_string(),
    );
    build(
        results,
        1,
        "last_target_returned",
        "Table 1: time the last target was returned home (s)".to_string(),
        last_return,
        footer,
    )
}

/// Table 2: mean over runs of each run's mean drop-to-next-grab time (s).
pub fn table2(results: &Results) -> Table {
    let mut footer = common_footer(results);
    footer.push(
        "mean ± sd (n) of per-run means (each run: its drop-to-grab intervals summed over \
         their number); n = runs with at least one interval; censored runs contribute the \
         intervals they completed."
            .to_string(),
    );
    build(
        results,
        2,
        "drop_to_next_grab",
        "Table 2: time from a drop at home to the same robot's next grab (s)".to_string(),
        drop_to_grab,
        footer,
    )
}

fn fmt_num(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v:.0}"),
        Some(v) => format!("{v}"),
        None => "-".to_string(),
    }
}

fn cell_text(c: &Cell) -> String {
    let mut s = match (c.mean, c.sd) {
        (Some(_), Some(_)) => format!("{} ± {} ({}", fmt_num(c.mean), fmt_num(c.sd), c.n),
        (Some(_), None) => format!("{} ({}", fmt_num(c.mean), c.n),
        _ => format!("- ({}", c.n),
    };
    if c.censored > 0 {
        s.push_str(&format!(", {}c", c.censored));
    }
    s.push(')');
    if c.significant {
        s.push('*');
    }
    if let Some(p) = c.paper {
        let star = if c.paper_significant == Some(true) {
            "*"
        } else {
            ""
        };
        s.push_str(&format!(" [{}{star}]", fmt_num(Some(p))));
    }
    s
}

fn p_text(c: &Cell) -> String {
    match (c.localization, c.test) {
        (Localization::None, _) => "baseline".to_string(),
        (_, Some(w)) => format!("{:.4}{}", w.p, if c.significant { "*" } else { "" }),
        (_, None) => "n/a".to_string(),
    }
}

fn grid(table: &Table, header: &str, text: fn(&Cell) -> String) -> Vec<String> {
    let label_w = table
        .localization
        .iter()
        .map(|l| l.as_str().len())
        .chain([header.len()])
        .max()
        .unwrap_or(0);
    let mut columns: Vec<(String, String, Vec<String>)> = Vec::new();
    for &layout in &table.layouts {
        for &robots in &table.robots {
            let head = format!("{robots} robot{}", if robots == 1 { "" } else { "s" });
            let body = table
                .localization
                .iter()
                .map(|&l| table.cell(l, layout, robots).map_or_else(String::new, text))
                .collect();
            columns.push((layout.as_str().to_string(), head, body));
        }
    }
    let widths: Vec<usize> = columns
        .iter()
        .map(|(layout, head, body)| {
            body.iter()
                .map(|s| s.chars().count())
                .chain([layout.len(), head.len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let pad = |s: &str, w: usize| format!("{s}{}", " ".repeat(w.saturating_sub(s.chars().count())));
    let mut lines = Vec::new();
    let mut layout_line = pad("", label_w);
    let mut head_line = pad(header, label_w);
    let mut rule = "-".repeat(label_w);
    for (i, (layout, head, _)) in columns.iter().enumerate() {
        let first_of_layout = i == 0 || columns[i - 1].0 != *layout;
        // A layout's label heads its group of columns; the bar marks where the group starts.
        layout_line.push_str(if first_of_layout { " | " } else { "   " });
        layout_line.push_str(&pad(if first_of_layout { layout } else { "" }, widths[i]));
        head_line.push_str(" | ");
        head_line.push_str(&pad(head, widths[i]));
        rule.push_str("-+-");
        rule.push_str(&"-".repeat(widths[i]));
    }
    lines.push(layout_line.trim_end().to_string());
    lines.push(head_line.trim_end().to_string());
    lines.push(rule);
    for (row, l) in table.localization.iter().enumerate() {
        let mut line = pad(l.as_str(), label_w);
        for (i, (_, _, body)) in columns.iter().enumerate() {
            line.push_str(" | ");
            line.push_str(&pad(body.get(row).map_or("", |s| s.as_str()), widths[i]));
        }
        lines.push(line.trim_end().to_string());
    }
    lines
}

/// One table in the paper's layout: rows = localization, columns = each layout's team sizes;
/// each cell "mean ± sd (n)" with the paper's figure in brackets beside it; then the p values
/// and the footer.
pub fn render_table(table: &Table) -> String {
    let mut out = vec![table.title.clone(), String::new()];
    out.extend(grid(table, "localization", cell_text));
    out.push(String::new());
    out.push("one-tailed Welch p against \"none\" (H1: faster):".to_string());
    out.extend(grid(table, "localization", p_text));
    out.push(String::new());
    out.extend(table.footer.iter().cloned());
    let mut s = out.join("\n");
    s.push('\n');
    s
}

/// Both tables, one after the other.
pub fn render_tables(t1: &Table, t2: &Table) -> String {
    format!("{}\n{}", render_table(t1), render_table(t2))
}
