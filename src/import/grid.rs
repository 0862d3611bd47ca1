//! An occupancy grid in world units, the common form of every grid map the importers read
//! (MovingAI `.map`, ROS map_server PGM + YAML): which cells are blocked, how large a cell
//! is and where the grid lies, and its blocked cells merged into few rectangles.
//!
//! Rows are stored top first, as both file formats and images store them; the world frame
//! has y up (docs/method.md §0), so row 0 is the top of the world: cell `(col, row)` spans
//! `x ∈ origin.x + [col, col + 1]·cell`, `y ∈ origin.y + [height - 1 - row, height - row]·cell`.

use std::collections::BinaryHeap;

use crate::scenario::{StaticObstacle, WorldBounds, MAX_OBSTACLE_VERTICES};

/// The most cells a grid map may have (`width × height`, 2048 × 2048): the grid route's
/// search keeps 17 bytes a cell and visits each, so this bounds a problem at about 70 MB
/// and a second or two. Checked from the header, before any cell is stored.
pub const MAX_GRID_CELLS: usize = 1 << 22;

/// The most cells a side of a grid map may have.
pub const MAX_GRID_SIDE: usize = 1 << 14;

/// The most rectangles a grid's blocked cells may become: four vertices each, within the
/// scenario's cap on static obstacle vertices ([`MAX_OBSTACLE_VERTICES`]). Counted while
/// they are merged, before any polygon is built.
pub const MAX_GRID_RECTANGLES: usize = MAX_OBSTACLE_VERTICES / 4;

/// How many cell sides apart the coordinates of a grid's corners may be at most, relative
/// to their size: a cell smaller than `2^-32` of the largest coordinate has corners that
/// floating point cannot tell apart well enough to measure its area.
const CELL_RESOLUTION: f64 = 4_294_967_296.0;

/// The size of a grid map's header, checked before its cells are read: each side in
/// `1..=`[`MAX_GRID_SIDE`] and `width × height` at most [`MAX_GRID_CELLS`]. `Err` says
/// what is wrong, with the values.
pub fn check_size(width: usize, height: usize) -> Result<(), String> {
    if !(1..=MAX_GRID_SIDE).contains(&width) || !(1..=MAX_GRID_SIDE).contains(&height) {
        return Err(format!(
            "width and height must be in 1..={MAX_GRID_SIDE}, got {width} x {height}"
        ));
    }
    if width * height > MAX_GRID_CELLS {
        return Err(format!(
            "a {width} x {height} map has {} cells, over the cap of {MAX_GRID_CELLS}",
            width * height
        ));
    }
    Ok(())
}

/// Whether cells of side `cell` make a grid of `width × height` cells at `origin` that
/// floating point can hold: the map's extent finite with room to square it (areas and
/// cross products of its coordinates stay finite), and a cell at least `2^-32` of the
/// largest coordinate (its corners distinct, its area not zero). `Err` states the rule
/// with the value.
pub fn check_cell(cell: f64, origin: [f64; 2], width: usize, height: usize) -> Result<(), String> {
    if !(cell.is_finite() && cell > 0.0) {
        return Err(format!("must be a number > 0, got {cell}"));
    }
    let side = width.max(height) as f64;
    let scale = origin[0].abs().max(origin[1].abs()) + side * cell;
    // a square of the coordinates' size must stay finite, with a factor of 16 to spare
    let largest = (f64::MAX / 16.0).sqrt();
    if scale > largest {
        return Err(format!(
            "must keep the map's coordinates within {largest:e}: a {width} x {height} map of \
             cells of {cell} at ({}, {}) reaches {scale:e}",
            origin[0], origin[1]
        ));
    }
    let least = (scale / CELL_RESOLUTION).max(f64::MIN_POSITIVE.sqrt() * 16.0);
    if cell < least {
        return Err(format!(
            "must be at least {least:e} for a {width} x {height} map at ({}, {}) (2^-32 of its \
             largest coordinate, so that a cell's corners and area are told apart), got {cell:e}",
            origin[0], origin[1]
        ));
    }
    Ok(())
}

/// A grid of square cells, each free or blocked.
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    /// Cells per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Side of a cell (world units).
    pub cell: f64,
    /// The world position of the grid's lower-left corner (world units).
    pub origin: [f64; 2],
    /// Row-major, top row first: `blocked[row * width + col]`.
    blocked: Vec<bool>,
}

/// A block of blocked cells: columns `col..col + cols`, rows `row..row + rows`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellRect {
    /// Left column.
    pub col: usize,
    /// Top row.
    pub row: usize,
    /// Columns it spans (>= 1).
    pub cols: usize,
    /// Rows it spans (>= 1).
    pub rows: usize,
}

impl OccupancyGrid {
    /// A grid from its cells (`blocked[row * width + col]`, top row first).
    ///
    /// # Panics
    /// When `blocked.len() != width * height`: the parsers build it from rows they counted.
    pub fn new(
        width: usize,
        height: usize,
        cell: f64,
        origin: [f64; 2],
        blocked: Vec<bool>,
    ) -> Self {
        assert_eq!(blocked.len(), width * height, "one flag a cell");
        OccupancyGrid {
            width,
            height,
            cell,
            origin,
            blocked,
        }
    }

    /// Whether cell `(col, row)` is blocked; cells outside the grid are.
    pub fn is_blocked(&self, col: i64, row: i64) -> bool {
        if col < 0 || row < 0 || col as usize >= self.width || row as usize >= self.height {
            return true;
        }
        self.blocked[row as usize * self.width + col as usize]
    }

    /// Number of blocked cells.
    pub fn blocked_count(&self) -> usize {
        self.blocked.iter().filter(|&&b| b).count()
    }

    /// The world position of the centre of cell `(col, row)`.
    pub fn cell_center(&self, col: usize, row: usize) -> [f64; 2] {
        [
            self.origin[0] + (col as f64 + 0.5) * self.cell,
            self.origin[1] + ((self.height - 1 - row) as f64 + 0.5) * self.cell,
        ]
    }

    /// The world rectangle the grid covers.
    pub fn bounds(&self) -> WorldBounds {
        WorldBounds {
            xmin: self.origin[0],
            ymin: self.origin[1],
            xmax: self.origin[0] + self.width as f64 * self.cell,
            ymax: self.origin[1] + self.height as f64 * self.cell,
        }
    }

    /// The blocked cells as disjoint rectangles that together cover exactly them: scanned
    /// top row first, each rectangle starts at the first uncovered blocked cell, grows
    /// right as far as the row is blocked and uncovered, then down as long as the whole
    /// span is. Greedy, not the fewest possible, but a street block of any size becomes
    /// one or a handful of rectangles rather than one polygon per cell.
    pub fn rectangles(&self) -> Vec<CellRect> {
        self.rectangles_at_most(usize::MAX)
            .unwrap_or_else(|_| unreachable!("no grid has usize::MAX rectangles"))
    }

    /// [`OccupancyGrid::rectangles`], or `Err(limit)` as soon as there would be more than
    /// `limit`: the count is known before the rest are merged or any polygon is built.
    pub fn rectangles_at_most(&self, limit: usize) -> Result<Vec<CellRect>, usize> {
        let (w, h) = (self.width, self.height);
        let mut covered = vec![false; w * h];
        let free_at =
            |covered: &[bool], c: usize, r: usize| self.blocked[r * w + c] && !covered[r * w + c];
        let mut out = Vec::new();
        for row in 0..h {
            for col in 0..w {
                if !free_at(&covered, col, row) {
                    continue;
                }
                let mut cols = 1;
                while col + cols < w && free_at(&covered, col + cols, row) {
                    cols += 1;
                }
                let mut rows = 1;
                while row + rows < h && (col..col + cols).all(|c| free_at(&covered, c, row + rows))
                {
                    rows += 1;
                }
                for r in row..row + rows {
                    for c in col..col + cols {
                        covered[r * w + c] = true;
                    }
                }
                if out.len() == limit {
                    return Err(limit);
                }
                out.push(CellRect {
                    col,
                    row,
                    cols,
                    rows,
                });
            }
        }
        Ok(out)
    }

    /// The blocked cells as static obstacles: one counter-clockwise rectangle each of
    /// [`OccupancyGrid::rectangles`], in world units; `Err` with the cap when they would
    /// be more than [`MAX_GRID_RECTANGLES`] (a scenario could not hold their vertices).
    pub fn obstacles(&self) -> Result<Vec<StaticObstacle>, String> {
        let rectangles = self
            .rectangles_at_most(MAX_GRID_RECTANGLES)
            .map_err(too_many)?;
        Ok(rectangles
            .into_iter()
            .map(|r| {
                let x0 = self.origin[0] + r.col as f64 * self.cell;
                let x1 = self.origin[0] + (r.col + r.cols) as f64 * self.cell;
                let y1 = self.origin[1] + (self.height - r.row) as f64 * self.cell;
                let y0 = self.origin[1] + (self.height - r.row - r.rows) as f64 * self.cell;
                StaticObstacle {
                    polygon: vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
                }
            })
            .collect())
    }

    /// The shortest 8-connected route of free cells from `from` to `to` (`(col, row)`), by
    /// A* with the octile distance: a straight move costs 1, a diagonal √2, and a diagonal
    /// may not cut a corner (both cells it passes between must be free), the MovingAI
    /// rules. `None` when either end is blocked or no route exists.
    pub fn route(&self, from: (usize, usize), to: (usize, usize)) -> Option<Vec<(usize, usize)>> {
        let blocked = |c: usize, r: usize| self.is_blocked(c as i64, r as i64);
        if blocked(from.0, from.1) || blocked(to.0, to.1) {
            return None;
        }
        let w = self.width;
        let index = |c: usize, r: usize| r * w + c;
        let octile = |c: usize, r: usize| {
            let dx = c.abs_diff(to.0) as f64;
            let dy = r.abs_diff(to.1) as f64;
            dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy)
        };
        let mut cost = vec![f64::INFINITY; w * self.height];
        let mut parent = vec![usize::MAX; w * self.height];
        let mut open = BinaryHeap::new();
        cost[index(from.0, from.1)] = 0.0;
        open.push(Open(octile(from.0, from.1), 0.0, index(from.0, from.1)));
        while let Some(Open(_, g, i)) = open.pop() {
            if g > cost[i] {
                continue;
            }
            let (c, r) = (i % w, i / w);
            if (c, r) == to {
                let mut route = vec![(c, r)];
                let mut j = i;
                while parent[j] != usize::MAX {
                    j = parent[j];
                    route.push((j % w, j / w));
                }
                route.reverse();
                return Some(route);
            }
            for (dc, dr) in NEIGHBOURS {
                let (nc, nr) = (c as i64 + dc, r as i64 + dr);
                if self.is_blocked(nc, nr) {
                    continue;
                }
                let diagonal = dc != 0 && dr != 0;
                if diagonal
                    && (self.is_blocked(c as i64 + dc, r as i64)
                        || self.is_blocked(c as i64, r as i64 + dr))
                {
                    continue;
                }
                let (nc, nr) = (nc as usize, nr as usize);
                let step = if diagonal {
                    std::f64::consts::SQRT_2
                } else {
                    1.0
                };
                let j = index(nc, nr);
                if g + step < cost[j] {
                    cost[j] = g + step;
                    parent[j] = i;
                    open.push(Open(g + step + octile(nc, nr), g + step, j));
                }
            }
        }
        None
    }

    /// The length of a route of cells in cell units (1 a straight move, √2 a diagonal).
    pub fn route_length(route: &[(usize, usize)]) -> f64 {
        route
            .windows(2)
            .map(|p| {
                if p[0].0 != p[1].0 && p[0].1 != p[1].1 {
                    std::f64::consts::SQRT_2
                } else {
                    1.0
                }
            })
            .sum()
    }

    /// The world heading (y up) of a move from cell `a` to cell `b`.
    pub fn heading(a: (usize, usize), b: (usize, usize)) -> f64 {
        let dx = b.0 as f64 - a.0 as f64;
        let dy = a.1 as f64 - b.1 as f64; // rows grow downwards
        dy.atan2(dx)
    }
}

/// The error of a grid whose blocked cells make more than `cap` rectangles.
fn too_many(cap: usize) -> String {
    format!(
        "its blocked cells make more than {cap} rectangles ({} vertices, over the cap of static \
         obstacle vertices)",
        4 * cap
    )
}

impl OccupancyGrid {
    /// Whether the blocked cells make at most [`MAX_GRID_RECTANGLES`] rectangles, counted
    /// without building them: checked when a map is read, before any of its problems.
    pub fn check_rectangles(&self) -> Result<(), String> {
        self.rectangles_at_most(MAX_GRID_RECTANGLES)
            .map(drop)
            .map_err(too_many)
    }
}

const NEIGHBOURS: [(i64, i64); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

/// An open node of the A*: estimated total, cost so far, index; the smallest total first
/// (ties: the larger cost so far, the deeper node), then the index, so the search is
/// deterministic.
#[derive(Debug, PartialEq)]
struct Open(f64, f64, usize);

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other
            .0
            .total_cmp(&self.0)
            .then(self.1.total_cmp(&other.1))
            .then(other.2.cmp(&self.2))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// The headings of a route's first and last legs: the direction of its first move and of
/// its last (a route of one cell: heading 0 at both ends).
pub fn end_headings(route: &[(usize, usize)]) -> (f64, f64) {
    match route {
        [first, second, ..] => {
            let n = route.len();
            (
                OccupancyGrid::heading(*first, *second),
                OccupancyGrid::heading(route[n - 2], route[n - 1]),
            )
        }
        _ => (0.0, 0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(rows: &[&str]) -> OccupancyGrid {
        let blocked = rows
            .iter()
            .flat_map(|r| r.chars().map(|c| c == '@'))
            .collect();
        OccupancyGrid::new(rows[0].len(), rows.len(), 1.0, [0.0, 0.0], blocked)
    }

    #[test]
    fn rectangles_cover_exactly_the_blocked_cells_once() {
        let g = grid(&["@@..@", "@@.@@", "...@@", "@@@@@"]);
        let rects = g.rectangles();
        let mut count = vec![0; g.width * g.height];
        for r in &rects {
            for row in r.row..r.row + r.rows {
                for col in r.col..r.col + r.cols {
                    count[row * g.width + col] += 1;
                }
            }
        }
        for row in 0..g.height {
            for col in 0..g.width {
                let want = usize::from(g.is_blocked(col as i64, row as i64));
                assert_eq!(count[row * g.width + col], want, "cell ({col}, {row})");
            }
        }
        assert!(rects.len() <= 5, "{rects:?}");
    }

    #[test]
    fn the_route_does_not_cut_corners_and_has_the_octile_length() {
        let g = grid(&["..@", ".@.", "..."]);
        let route = g.route((0, 0), (2, 1)).expect("a route");
        // every diagonal shortcut would cut a blocked corner: five straight moves round
        assert_eq!(OccupancyGrid::route_length(&route), 5.0);
        assert_eq!(route.len(), 6);
        assert_eq!(g.route((0, 0), (2, 0)), None, "blocked goal");
    }

    #[test]
    fn cells_map_to_the_world_with_y_up() {
        let g = OccupancyGrid::new(4, 2, 0.5, [1.0, 2.0], vec![false; 8]);
        assert_eq!(g.cell_center(0, 0), [1.25, 2.75]);
        assert_eq!(g.cell_center(3, 1), [2.75, 2.25]);
        assert_eq!(
            OccupancyGrid::heading((0, 1), (1, 0)),
            std::f64::consts::FRAC_PI_4
        );
    }
}
