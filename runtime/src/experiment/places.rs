//! Robot-robot contacts by place (EXP-16): per condition, the mean contacts per run at home,
//! at the cache and elsewhere, so the paper's "robots interfere around a cache" (F5 of
//! `docs/replication.md`) is a number rather than an impression.
//!
//! Reads the [`Results`]' per-run [`super::Places`]; the runner decides where a contact is.

use serde::Serialize;

use super::{conditions, Layout, Localization, Results};

/// One condition's contacts, mean per run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlaceRow {
    pub robots: u32,
    pub layout: Layout,
    pub localization: Localization,
    pub runs: usize,
    pub home: f64,
    pub cache: f64,
    pub elsewhere: f64,
    pub total: f64,
}

/// Every condition of the plan, in table order (conditions without runs are left out).
pub fn by_condition(results: &Results) -> Vec<PlaceRow> {
    conditions(&results.plan)
        .into_iter()
        .filter_map(|c| {
            let (mut runs, mut h, mut k, mut e) = (0usize, 0u64, 0u64, 0u64);
            for o in results.outcomes_of(&c) {
                runs += 1;
                h += o.collisions_at.home;
                k += o.collisions_at.cache;
                e += o.collisions_at.elsewhere;
            }
            (runs > 0).then(|| {
                let per = |v: u64| v as f64 / runs as f64;
                PlaceRow {
                    robots: c.robots,
                    layout: c.layout,
                    localization: c.localization,
                    runs,
                    home: per(h),
                    cache: per(k),
                    elsewhere: per(e),
                    total: per(h + k + e),
                }
            })
        })
        .collect()
}

/// The rows as a text table.
pub fn render(rows: &[PlaceRow]) -> String {
    // The margin is the runner's own constant, so the caption cannot drift from the rule.
    let m = super::PLACE_MARGIN_M;
    let mut s = format!(
        "Robot-robot contacts per run, by place (home: within the home radius + {m} m; cache: \
         clumped only, within the cache radius + {m} m of the targets' mean start)\n\n\
         layout  | robots | localization | runs |  home | cache | elsewhere | total\n\
         --------+--------+--------------+------+-------+-------+-----------+------\n",
    );
    for r in rows {
        s.push_str(&format!(
            "{:<7} | {:>6} | {:<12} | {:>4} | {:>5.1} | {:>5.1} | {:>9.1} | {:>5.1}\n",
            r.layout.as_str(),
            r.robots,
            r.localization.as_str(),
            r.runs,
            r.home,
            r.cache,
            r.elsewhere,
            r.total
        ));
    }
    s
}
