use crate::{MessageError, Point2, Pose2};
use serde::{Deserialize, Serialize};

/// A 2D occupancy grid as ROS `nav_msgs/OccupancyGrid`: the prior map of the robot's world.
///
/// Cell `(ix, iy)` covers `[ix, ix+1)·resolution × [iy, iy+1)·resolution` in the grid frame,
/// whose origin is `world_from_grid`; row `iy = 0` is the bottom row (a PGM file's *last*
/// row). Values follow ROS: −1 unknown, 0 free … 100 occupied.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OccupancyGrid {
    /// Side of a square cell (m).
    pub resolution_m: f64,
    /// Pose of the grid's corner (cell (0, 0)'s lower-left corner) in ⟨W⟩.
    pub world_from_grid: Pose2,
    /// Cells along x.
    pub width: u32,
    /// Cells along y.
    pub height: u32,
    /// Row-major occupancy, `width × height` values from the bottom row up.
    pub cells: Vec<i8>,
}

/// Occupancy value at or above which a cell counts as an obstacle.
pub const OCCUPIED_THRESHOLD: i8 = 65;

impl OccupancyGrid {
    /// Builds a grid, checking that the sizes agree and the resolution is positive.
    pub fn new(
        resolution_m: f64,
        world_from_grid: Pose2,
        width: u32,
        height: u32,
        cells: Vec<i8>,
    ) -> Result<Self, MessageError> {
        if !(resolution_m.is_finite() && resolution_m > 0.0) {
            return Err(MessageError::InvalidField {
                message: "OccupancyGrid",
                field: "resolution_m",
                value: resolution_m.to_string(),
                reason: "must be finite and positive",
            });
        }
        if cells.len() != width as usize * height as usize {
            return Err(MessageError::SizeMismatch {
                message: "OccupancyGrid",
                field: "cells",
                expected: format!("{width}x{height}"),
                actual: cells.len().to_string(),
            });
        }
        Ok(Self {
            resolution_m,
            world_from_grid,
            width,
            height,
            cells,
        })
    }

    /// The cell containing a world point, if inside the grid.
    pub fn cell_of(&self, point_in_world: Point2) -> Option<(u32, u32)> {
        let p = self.world_from_grid.inverse() * point_in_world;
        let ix = (p.x / self.resolution_m).floor();
        let iy = (p.y / self.resolution_m).floor();
        (ix >= 0.0 && iy >= 0.0 && ix < self.width as f64 && iy < self.height as f64)
            .then_some((ix as u32, iy as u32))
    }

    /// The centre of a cell in ⟨W⟩.
    pub fn cell_centre(&self, ix: u32, iy: u32) -> Point2 {
        self.world_from_grid
            * Point2::new(
                (ix as f64 + 0.5) * self.resolution_m,
                (iy as f64 + 0.5) * self.resolution_m,
            )
    }

    /// The occupancy value of a cell (−1 when outside the grid).
    pub fn value(&self, ix: u32, iy: u32) -> i8 {
        if ix >= self.width || iy >= self.height {
            return -1;
        }
        self.cells[iy as usize * self.width as usize + ix as usize]
    }

    /// Whether a cell is an obstacle.
    pub fn is_occupied(&self, ix: u32, iy: u32) -> bool {
        self.value(ix, iy) >= OCCUPIED_THRESHOLD
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_found_from_world_points_through_the_origin_pose() {
        let mut cells = vec![0; 4 * 3];
        cells[2 * 4 + 1] = 100; // (ix 1, iy 2)
        let grid = OccupancyGrid::new(0.5, Pose2::new(-1.0, -1.0, 0.0), 4, 3, cells).unwrap();
        assert_eq!(grid.cell_of(Point2::new(-0.25, 0.1)), Some((1, 2)));
        assert!(grid.is_occupied(1, 2));
        assert!(!grid.is_occupied(0, 0));
        assert_eq!(grid.cell_of(Point2::new(5.0, 0.0)), None);
        let c = grid.cell_centre(1, 2);
        assert!(c.distance(Point2::new(-0.25, 0.25)) < 1e-12);
        assert!(OccupancyGrid::new(0.0, Pose2::IDENTITY, 1, 1, vec![0]).is_err());
        assert!(OccupancyGrid::new(0.1, Pose2::IDENTITY, 2, 2, vec![0]).is_err());
    }
}
