//! Conversions between wall segments and occupancy grids.

use crate::error::SimError;
use crate::geometry::Segment;
use footsteps_core::{OccupancyGrid, Point2, Pose2};

/// Largest grid [`rasterise`] will build, in cells, so a typo in the resolution cannot
/// exhaust memory.
const MAX_CELLS: usize = 50_000_000;

/// Rasterises wall segments into an axis-aligned occupancy grid at `resolution_m`: cells a
/// wall passes through are occupied (100), all others free (0). The grid covers the walls'
/// bounding box plus `margin_m` on every side.
pub fn rasterise(
    segments: &[Segment],
    resolution_m: f64,
    margin_m: f64,
) -> Result<OccupancyGrid, SimError> {
    let file = std::path::Path::new("<rasterise>");
    if !(resolution_m.is_finite() && resolution_m > 0.0) {
        return Err(SimError::invalid(
            file,
            "resolution_m",
            resolution_m,
            "must be finite and positive",
        ));
    }
    if !(margin_m.is_finite() && margin_m >= 0.0) {
        return Err(SimError::invalid(
            file,
            "margin_m",
            margin_m,
            "must be finite and non-negative",
        ));
    }
    if segments.is_empty() {
        return Err(SimError::invalid(
            file,
            "segments",
            "[]",
            "nothing to rasterise",
        ));
    }
    let mut lo = Point2::new(f64::INFINITY, f64::INFINITY);
    let mut hi = Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
    for s in segments {
        for p in [s.a, s.b] {
            lo = Point2::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = Point2::new(hi.x.max(p.x), hi.y.max(p.y));
        }
    }
    let origin = Point2::new(lo.x - margin_m, lo.y - margin_m);
    let width = ((hi.x + margin_m - origin.x) / resolution_m).ceil() as usize + 1;
    let height = ((hi.y + margin_m - origin.y) / resolution_m).ceil() as usize + 1;
    if width.saturating_mul(height) > MAX_CELLS {
        return Err(SimError::invalid(
            file,
            "resolution_m",
            resolution_m,
            "the grid would exceed 50 million cells",
        ));
    }
    let mut cells = vec![0i8; width * height];
    for s in segments {
        // Sampling at a quarter cell marks every cell the segment crosses.
        let steps = (s.length() / (0.25 * resolution_m)).ceil().max(1.0) as usize;
        for k in 0..=steps {
            let p = s.a + (s.b - s.a) * (k as f64 / steps as f64);
            let ix = ((p.x - origin.x) / resolution_m).floor() as usize;
            let iy = ((p.y - origin.y) / resolution_m).floor() as usize;
            if ix < width && iy < height {
                cells[iy * width + ix] = 100;
            }
        }
    }
    OccupancyGrid::new(
        resolution_m,
        Pose2::new(origin.x, origin.y, 0.0),
        width as u32,
        height as u32,
        cells,
    )
    .map_err(|e| SimError::invalid(file, "grid", e, "inconsistent grid"))
}

/// Marks every free cell that cannot be reached from `inside` without crossing an occupied
/// cell as unknown (−1), as a map built by SLAM would leave the space behind the walls.
/// Does nothing when `inside` is off the grid or on an occupied cell.
pub fn mark_unreachable_unknown(grid: &mut OccupancyGrid, inside: Point2) {
    let Some((sx, sy)) = grid.cell_of(inside) else {
        return;
    };
    if grid.is_occupied(sx, sy) {
        return;
    }
    let (w, h) = (grid.width as usize, grid.height as usize);
    let mut reached = vec![false; w * h];
    let mut stack = vec![(sx as usize, sy as usize)];
    reached[sy as usize * w + sx as usize] = true;
    while let Some((x, y)) = stack.pop() {
        let neighbours = [
            (x.wrapping_sub(1), y),
            (x + 1, y),
            (x, y.wrapping_sub(1)),
            (x, y + 1),
        ];
        for (nx, ny) in neighbours {
            if nx < w && ny < h && !reached[ny * w + nx] && !grid.is_occupied(nx as u32, ny as u32)
            {
                reached[ny * w + nx] = true;
                stack.push((nx, ny));
            }
        }
    }
    for (cell, &r) in grid.cells.iter_mut().zip(&reached) {
        if !r && *cell < footsteps_core::OCCUPIED_THRESHOLD {
            *cell = -1;
        }
    }
}

/// The outline of a grid's occupied cells as wall segments in ⟨W⟩: every edge between an
/// occupied cell and a non-occupied one (or the grid border), merged into maximal runs.
pub fn grid_outline(grid: &OccupancyGrid) -> Vec<Segment> {
    let (w, h) = (grid.width as i64, grid.height as i64);
    let occ = |ix: i64, iy: i64| {
        ix >= 0 && iy >= 0 && ix < w && iy < h && grid.is_occupied(ix as u32, iy as u32)
    };
    let r = grid.resolution_m;
    let to_world = |x: f64, y: f64| grid.world_from_grid * Point2::new(x * r, y * r);
    let mut segments = Vec::new();
    // Horizontal edges lie on the line y = iy between rows iy-1 and iy; a run continues
    // while the edge exists with the same side occupied.
    for iy in 0..=h {
        let mut run: Option<(i64, bool)> = None;
        for ix in 0..=w {
            let edge = if ix < w {
                let (below, above) = (occ(ix, iy - 1), occ(ix, iy));
                (below != above).then_some(above)
            } else {
                None
            };
            match (run, edge) {
                (Some((_, side)), Some(s)) if side == s => {}
                _ => {
                    if let Some((start, _)) = run {
                        segments.push(Segment::new(
                            to_world(start as f64, iy as f64),
                            to_world(ix as f64, iy as f64),
                        ));
                    }
                    run = edge.map(|s| (ix, s));
                }
            }
        }
    }
    for ix in 0..=w {
        let mut run: Option<(i64, bool)> = None;
        for iy in 0..=h {
            let edge = if iy < h {
                let (left, right) = (occ(ix - 1, iy), occ(ix, iy));
                (left != right).then_some(right)
            } else {
                None
            };
            match (run, edge) {
                (Some((_, side)), Some(s)) if side == s => {}
                _ => {
                    if let Some((start, _)) = run {
                        segments.push(Segment::new(
                            to_world(ix as f64, start as f64),
                            to_world(ix as f64, iy as f64),
                        ));
                    }
                    run = edge.map(|s| (iy, s));
                }
            }
        }
    }
    segments
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rasterised_wall_outlines_back_to_a_thin_box_around_it() {
        let wall = [Segment::new(Point2::new(0.0, 0.0), Point2::new(2.0, 0.0))];
        let grid = rasterise(&wall, 0.1, 0.5).unwrap();
        let occupied = grid.cells.iter().filter(|&&c| c == 100).count();
        assert!((20..=23).contains(&occupied), "{occupied}");
        assert!(grid.is_occupied(
            grid.cell_of(Point2::new(1.0, 0.0)).unwrap().0,
            grid.cell_of(Point2::new(1.0, 0.0)).unwrap().1
        ));
        let outline = grid_outline(&grid);
        // One row of occupied cells has a rectangular outline: four merged edges.
        assert_eq!(outline.len(), 4, "{outline:?}");
        let total: f64 = outline.iter().map(|s| s.length()).sum();
        assert!(
            (total - 2.0 * (occupied as f64 * 0.1 + 0.1)).abs() < 1e-9,
            "{total}"
        );
        assert!(
            rasterise(&wall, f64::NAN, 0.0)
                .unwrap_err()
                .to_string()
                .contains("resolution_m")
        );
    }
}
