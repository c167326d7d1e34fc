//! The thesis' workspace grid (§5.1): square cells (0.5 cm by default) over the square around the
//! base that holds the reach circle (361 × 361 for the `sim` arm's 90 cm reach), each
//! unreachable (centre beyond `a1 + a2`, thesis value −99), obstacle (0) or free (1). Cells are
//! points: a cell is obstacle when its centre lies in an obstacle grown by the margin; an
//! unreachable cell stays unreachable even under an obstacle, as in the thesis.
//!
//! Row index ↔ x, column index ↔ y (the thesis' `bitmap(x_row, y_col)`); cell `(r, c)` is centred
//! at `((r − h)·s, (c − h)·s)` with `h = (n − 1)/2`.

use twolink_kin::{Arm, Point2};

use crate::{Error, Obstacles, Result};

/// The thesis' workspace cell, metres.
pub const THESIS_CELL_M: f64 = 0.005;

/// The largest workspace grid accepted, cells.
const MAX_WORKSPACE_CELLS: usize = 50_000_000;

/// The state of one workspace cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CellState {
    /// Beyond the arm's reach `a1 + a2` (thesis −99).
    Unreachable,
    /// Inside an obstacle grown by the margin (thesis 0).
    Obstacle,
    /// Reachable and clear (thesis 1).
    Free,
}

impl CellState {
    /// The thesis' number: −99, 0 or 1.
    pub fn thesis_value(self) -> i8 {
        match self {
            CellState::Unreachable => -99,
            CellState::Obstacle => 0,
            CellState::Free => 1,
        }
    }
}

/// The workspace grid.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkspaceGrid {
    cell_m: f64,
    half: usize,
    states: Vec<CellState>,
}

impl WorkspaceGrid {
    /// Rasterises the workspace obstacles (grown by `margin_m`) at cell size `cell_m`.
    ///
    /// # Errors
    /// [`Error::Param`] for a non-positive or non-finite cell size or margin, or a grid of more
    /// than 5·10⁷ cells.
    ///
    /// # Examples
    /// ```
    /// use twolink_cspace::{CellState, ObstacleSpec, Obstacles, WorkspaceGrid};
    /// use twolink_kin::{Arm, Point2};
    /// let arm = Arm::sim();
    /// let specs = [ObstacleSpec::Circle { name: None, center_m: [0.45, 0.10], radius_m: 0.04 }];
    /// let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
    /// let g = WorkspaceGrid::build(&arm, &obstacles, 0.0, 0.005).unwrap();
    /// assert_eq!(g.shape(), [361, 361]);
    /// assert_eq!(g.state_at(Point2::new(0.45, 0.10)), Some(CellState::Obstacle));
    /// assert_eq!(g.state_at(Point2::new(0.0, 0.5)), Some(CellState::Free));
    /// assert_eq!(g.state_at(Point2::new(0.89, 0.89)), Some(CellState::Unreachable));
    /// ```
    pub fn build(arm: &Arm, obstacles: &Obstacles, margin_m: f64, cell_m: f64) -> Result<WorkspaceGrid> {
        if !cell_m.is_finite() || cell_m <= 0.0 {
            return Err(Error::Param {
                field: "workspace_cell_m",
                value: Some(cell_m),
                problem: "must be a positive finite number".into(),
            });
        }
        if !margin_m.is_finite() || margin_m < 0.0 {
            return Err(Error::Param {
                field: "margin_m",
                value: Some(margin_m),
                problem: "must be a finite number, zero or positive".into(),
            });
        }
        let reach = arm.reach_max_m();
        let half_f = (reach / cell_m - 1e-9).ceil();
        let n_f = 2.0 * half_f + 1.0;
        if n_f * n_f > MAX_WORKSPACE_CELLS as f64 {
            return Err(Error::Param {
                field: "workspace_cell_m",
                value: Some(cell_m),
                problem: format!("needs {n_f}² cells, more than {MAX_WORKSPACE_CELLS}"),
            });
        }
        let half = half_f as usize;
        let n = 2 * half + 1;
        let mut g = WorkspaceGrid { cell_m, half, states: vec![CellState::Free; n * n] };
        for r in 0..n {
            for c in 0..n {
                if g.center(r, c).coords.norm() > reach {
                    g.states[r * n + c] = CellState::Unreachable;
                }
            }
        }
        for o in obstacles.iter() {
            let Some((bc, br)) = o.bounding_circle() else { continue };
            let ext = br + margin_m;
            let range = |x: f64| {
                let lo = (((x - ext) / cell_m).floor() + half_f).clamp(0.0, (n - 1) as f64) as usize;
                let hi = (((x + ext) / cell_m).ceil() + half_f).clamp(0.0, (n - 1) as f64) as usize;
                lo..=hi
            };
            for r in range(bc.x) {
                for c in range(bc.y) {
                    let s = &mut g.states[r * n + c];
                    if *s == CellState::Free {
                        let p = Point2::new((r as f64 - half_f) * cell_m, (c as f64 - half_f) * cell_m);
                        if o.distance_to_point(p).is_some_and(|d| d <= margin_m) {
                            *s = CellState::Obstacle;
                        }
                    }
                }
            }
        }
        Ok(g)
    }

    /// `[rows, columns]` (square).
    pub fn shape(&self) -> [usize; 2] {
        let n = 2 * self.half + 1;
        [n, n]
    }

    /// Cell size, metres.
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// Centre of cell `(r, c)`: row ↔ x, column ↔ y, metres.
    pub fn center(&self, r: usize, c: usize) -> Point2 {
        let h = self.half as f64;
        Point2::new((r as f64 - h) * self.cell_m, (c as f64 - h) * self.cell_m)
    }

    /// State of cell `(r, c)`.
    ///
    /// # Panics
    /// If the cell is outside the grid.
    pub fn state(&self, r: usize, c: usize) -> CellState {
        self.states[r * self.shape()[0] + c]
    }

    /// The cell containing `p` (nearest centre), if inside the grid.
    pub fn cell_of(&self, p: Point2) -> Option<[usize; 2]> {
        let h = self.half as f64;
        let (r, c) = ((p.x / self.cell_m + h).round(), (p.y / self.cell_m + h).round());
        let n = self.shape()[0] as f64;
        ((0.0..n).contains(&r) && (0.0..n).contains(&c)).then_some([r as usize, c as usize])
    }

    /// State of the cell containing `p`, if inside the grid.
    pub fn state_at(&self, p: Point2) -> Option<CellState> {
        self.cell_of(p).map(|[r, c]| self.state(r, c))
    }

    /// How many cells have state `s`.
    pub fn count(&self, s: CellState) -> usize {
        self.states.iter().filter(|&&x| x == s).count()
    }

    /// Row-major thesis values (−99, 0, 1), for saving or drawing.
    pub fn thesis_values(&self) -> Vec<i8> {
        self.states.iter().map(|s| s.thesis_value()).collect()
    }

    /// Every obstacle cell: `(row, column, centre)`, row-major order.
    pub fn obstacle_cells(&self) -> impl Iterator<Item = (usize, usize, Point2)> + '_ {
        let n = self.shape()[0];
        self.states
            .iter()
            .enumerate()
            .filter(|(_, s)| **s == CellState::Obstacle)
            .map(move |(k, _)| (k / n, k % n, self.center(k / n, k % n)))
    }
}
