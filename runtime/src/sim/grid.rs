//! A uniform spatial grid over the arena (cells of about 1 m): items are bucketed by a
//! counting sort, so rebuilding is O(items + cells) and a neighborhood query touches only the
//! cells it overlaps. Used for robot-robot contacts, IR detection of targets, beacons and
//! occlusion of the camera by robots, so no per-tick loop is all-pairs.
//!
//! Knows points and cells only; must not know what the items are.

/// A bucket grid of item indices.
#[derive(Clone, Debug)]
pub struct Grid {
    origin: (f64, f64),
    cell: f64,
    nx: usize,
    ny: usize,
    /// `start[c]..start[c + 1]` indexes `items` for cell `c`.
    start: Vec<u32>,
    items: Vec<u32>,
    cell_of_item: Vec<u32>,
    /// How far items may have moved since the last rebuild; queries widen by it, so a grid
    /// need not be rebuilt after small displacements (contact pushes).
    slack: f64,
    next: Vec<u32>,
}

impl Grid {
    /// A grid over `[origin, origin + size]` with cells of at least `min_cell`, and at most
    /// about `max_cells` cells (cells grow to respect it).
    pub fn new(origin: (f64, f64), size: (f64, f64), min_cell: f64, max_cells: usize) -> Grid {
        // A size that is not a finite positive number (only hostile input gets here: the
        // scenario bounds the arena) is one cell wide.
        let side = |v: f64| if v.is_finite() && v > 0.0 { v } else { 1e-3 };
        let size = (side(size.0), side(size.1));
        let area = (size.0 * size.1).max(1e-9);
        let mut cell = if min_cell.is_finite() {
            min_cell.max(1e-3)
        } else {
            1e-3
        };
        let max_cells = max_cells.max(1) as f64;
        if area / (cell * cell) > max_cells {
            cell = (area / max_cells).sqrt();
        }
        // Neither side may have more than `max_cells` cells either (a 8 m x 1e20 m arena), so
        // the bucket array is at most about 3 x `max_cells` long.
        cell = cell.max(size.0 / max_cells).max(size.1 / max_cells);
        let cells = |v: f64| ((v / cell).ceil().min(max_cells) as usize).max(1);
        let (nx, ny) = (cells(size.0), cells(size.1));
        Grid {
            origin,
            cell,
            nx,
            ny,
            start: vec![0; nx * ny + 1],
            items: Vec::new(),
            cell_of_item: Vec::new(),
            slack: 0.0,
            next: Vec::new(),
        }
    }

    /// Every bucketed item, cell by cell (row-major), ascending within a cell.
    pub fn items_by_cell(&self) -> &[u32] {
        &self.items
    }

    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    fn coords(&self, p: (f64, f64)) -> (usize, usize) {
        // A saturating cast instead of `floor`: below the origin it truncates toward 0, which
        // is cell 0 anyway, and NaN becomes 0.
        let fx = ((p.0 - self.origin.0) / self.cell).max(0.0) as usize;
        let fy = ((p.1 - self.origin.1) / self.cell).max(0.0) as usize;
        (fx.min(self.nx - 1), fy.min(self.ny - 1))
    }

    /// The cell an item at `p` belongs to; `None` items get the one-past-the-end cell.
    fn cell_index(&self, p: Option<(f64, f64)>) -> usize {
        match p {
            Some(p) => {
                let (x, y) = self.coords(p);
                y * self.nx + x
            }
            None => self.nx * self.ny,
        }
    }

    /// Re-bucket all items (`positions[i]` is item i; `None` items are left out).
    pub fn rebuild<I>(&mut self, positions: I)
    where
        I: Iterator<Item = Option<(f64, f64)>> + Clone,
    {
        let n_cells = self.nx * self.ny;
        // Most ticks no item changes cell (robots move centimetres, cells are a metre): then
        // the buckets are already what a rebuild would make, and only the slack resets.
        let mut k = 0;
        let unchanged = positions.clone().all(|p| {
            let same = self
                .cell_of_item
                .get(k)
                .is_some_and(|&c| c as usize == self.cell_index(p));
            k += 1;
            same
        }) && k == self.cell_of_item.len()
            && !self.cell_of_item.is_empty();
        if unchanged {
            self.slack = 0.0;
            return;
        }
        self.start.iter_mut().for_each(|s| *s = 0);
        self.slack = 0.0;
        self.cell_of_item.clear();
        for p in positions.clone() {
            let c = self.cell_index(p);
            self.cell_of_item.push(c as u32);
            if c < n_cells {
                self.start[c + 1] += 1;
            }
        }
        for c in 0..n_cells {
            self.start[c + 1] += self.start[c];
        }
        let total = self.start[n_cells] as usize;
        self.items.clear();
        self.items.resize(total, 0);
        // Fill in item order so each cell lists its items ascending (deterministic order).
        self.next.clear();
        self.next.extend_from_slice(&self.start[..n_cells]);
        for (i, &c) in self.cell_of_item.iter().enumerate() {
            let c = c as usize;
            if c < n_cells {
                self.items[self.next[c] as usize] = i as u32;
                self.next[c] += 1;
            }
        }
    }

    /// Record that items moved by up to `d` since the last rebuild.
    pub fn add_slack(&mut self, d: f64) {
        if d.is_finite() && d > 0.0 {
            self.slack += d;
        }
    }

    /// Call `f` with every item in the cells that the disc (`p`, `radius`) overlaps. Items may
    /// lie outside the disc: the caller tests exact distances.
    pub fn for_each_near(&self, p: (f64, f64), radius: f64, mut f: impl FnMut(usize)) {
        self.for_each_slot_near(p, radius, |k| f(self.items[k] as usize));
    }

    /// Like [`Grid::for_each_near`], but gives each item's slot: its position in
    /// [`Grid::items_by_cell`]. A caller that keeps per-item data in slot order reads it
    /// cell by cell, contiguously, instead of at each item's own index.
    pub fn for_each_slot_near(&self, p: (f64, f64), radius: f64, mut f: impl FnMut(usize)) {
        let radius = radius + self.slack;
        let (x0, y0) = self.coords((p.0 - radius, p.1 - radius));
        let (x1, y1) = self.coords((p.0 + radius, p.1 + radius));
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                let c = cy * self.nx + cx;
                let (s, e) = (self.start[c] as usize, self.start[c + 1] as usize);
                (s..e).for_each(&mut f);
            }
        }
    }

    /// The slot of `item` in [`Grid::items_by_cell`], if it is bucketed.
    pub fn slot_of(&self, item: usize) -> Option<usize> {
        let c = *self.cell_of_item.get(item)? as usize;
        let (s, e) = (
            *self.start.get(c)? as usize,
            *self.start.get(c + 1)? as usize,
        );
        let run = self.items.get(s..e)?;
        run.iter().position(|&i| i as usize == item).map(|k| s + k)
    }

    /// Whether `pred` holds for some item in a cell within `pad` of the segment `a`-`b`. The
    /// segment is walked in half-cell steps; each step looks at the cells its padded box
    /// overlaps.
    pub fn any_along(
        &self,
        a: (f64, f64),
        b: (f64, f64),
        pad: f64,
        mut pred: impl FnMut(usize) -> bool,
    ) -> bool {
        let len = super::geometry::dist(a, b);
        let steps = ((len / (self.cell * 0.5)).ceil() as usize).clamp(1, 1_000_000);
        let mut last: Option<(usize, usize, usize, usize)> = None;
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            let p = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            let r = pad + self.slack + self.cell * 0.5;
            let (x0, y0) = self.coords((p.0 - r, p.1 - r));
            let (x1, y1) = self.coords((p.0 + r, p.1 + r));
            if last == Some((x0, y0, x1, y1)) {
                continue;
            }
            last = Some((x0, y0, x1, y1));
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    let c = cy * self.nx + cx;
                    let (s, e) = (self.start[c] as usize, self.start[c + 1] as usize);
                    if self.items[s..e].iter().any(|&i| pred(i as usize)) {
                        return true;
                    }
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 18: a 8 m x 1e20 m arena asked for 226 GB of buckets; a 1e100 m one indexed out of
    /// bounds.
    #[test]
    fn huge_or_degenerate_sizes_stay_within_the_cell_budget() {
        for size in [
            (8.0, 1e20),
            (1e100, 1e100),
            (f64::INFINITY, 3.0),
            (f64::NAN, -1.0),
        ] {
            let mut g = Grid::new((0.0, 0.0), size, 1.0, 256);
            assert!(g.nx * g.ny <= 3 * 256 + 1, "{size:?}: {} x {}", g.nx, g.ny);
            g.rebuild([Some((1e300, 5.0)), Some((-1.0, f64::NAN)), None].into_iter());
            assert_eq!(g.items_by_cell().len(), 2);
        }
    }

    #[test]
    fn near_query_finds_exactly_the_bucketed_neighbors() {
        let mut g = Grid::new((0.0, 0.0), (10.0, 10.0), 1.0, 1000);
        let pts = [
            Some((0.5, 0.5)),
            Some((5.2, 5.1)),
            None,
            Some((5.9, 4.2)),
            Some((9.9, 9.9)),
        ];
        g.rebuild(pts.iter().copied());
        let mut seen = Vec::new();
        g.for_each_near((5.5, 5.0), 0.6, |i| seen.push(i));
        seen.sort_unstable();
        assert_eq!(seen, vec![1, 3]);
        let mut all = Vec::new();
        g.for_each_near((5.0, 5.0), 20.0, |i| all.push(i));
        all.sort_unstable();
        assert_eq!(all, vec![0, 1, 3, 4]);
    }

    #[test]
    fn cells_grow_to_respect_the_cap() {
        let g = Grid::new((0.0, 0.0), (1000.0, 1000.0), 1.0, 10_000);
        assert!((g.cell_size() - 10.0).abs() < 1e-9);
    }

    #[test]
    fn along_a_segment() {
        let mut g = Grid::new((0.0, 0.0), (10.0, 10.0), 1.0, 1000);
        let pts = [Some((5.0, 5.05)), Some((1.0, 9.0))];
        g.rebuild(pts.iter().copied());
        assert!(g.any_along((0.0, 5.0), (10.0, 5.0), 0.2, |i| i == 0));
        assert!(!g.any_along((0.0, 0.0), (10.0, 0.0), 0.2, |i| i == 0));
    }

    fn listing(g: &Grid) -> Vec<usize> {
        let mut v = Vec::new();
        g.for_each_near((5.0, 5.0), 20.0, |i| v.push(i));
        v
    }

    /// Skipping a rebuild when no item changed cell leaves the buckets (and their order)
    /// exactly as a fresh rebuild makes them; a change of cell is re-bucketed.
    #[test]
    fn unchanged_cells_keep_the_fresh_buckets() {
        let a = [Some((0.5, 0.5)), Some((5.2, 5.1)), None, Some((5.9, 4.2))];
        let b = [Some((0.6, 0.4)), Some((5.3, 5.0)), None, Some((5.8, 4.3))];
        let c = [Some((0.6, 0.4)), Some((6.3, 5.0)), None, Some((5.8, 4.3))];
        let mut g = Grid::new((0.0, 0.0), (10.0, 10.0), 1.0, 1000);
        g.rebuild(a.iter().copied());
        g.add_slack(0.5);
        g.rebuild(b.iter().copied());
        let mut fresh = Grid::new((0.0, 0.0), (10.0, 10.0), 1.0, 1000);
        fresh.rebuild(b.iter().copied());
        assert_eq!(listing(&g), listing(&fresh));
        assert_eq!(g.slack, 0.0);
        g.rebuild(c.iter().copied());
        let mut seen = Vec::new();
        g.for_each_near((6.5, 5.5), 0.3, |i| seen.push(i));
        assert_eq!(seen, vec![1]);
        // Fewer items than before is a change too.
        g.rebuild(c[..2].iter().copied());
        assert_eq!(listing(&g).len(), 2);
    }
}
