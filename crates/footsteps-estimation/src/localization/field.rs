//! The map as a signed distance field: how far a world point is from the nearest wall.

use super::LocalizationError;
use footsteps_core::{OccupancyGrid, Point2, Pose2, PoseTransform};

/// A stand-in for "infinitely far" in the squared-distance transform. Finite so that the
/// lower-envelope arithmetic never meets `inf − inf`; large against any map's
/// (cells)² yet small enough that adding a cell index squared stays exact in f64.
const FAR_SQ: f64 = 1.0e12;

/// Signed distance (m) from every cell centre to the boundary between occupied and free
/// space of an [`OccupancyGrid`]: positive in free (and unknown) space, negative inside
/// obstacles, zero on the walls' surfaces, clamped to ±`max_distance_m`.
///
/// The sign matters for scan matching: a LIDAR return lies on an obstacle's *surface*,
/// between an occupied and a free cell centre. An unsigned distance to occupied cell
/// centres would pull every return half a cell into the wall, and a one-sided
/// "distance to the boundary" would be flat inside walls and let the scan sink into
/// them; the signed field is linear across the surface with its zero exactly on it.
#[derive(Debug, Clone)]
pub struct SignedDistanceField {
    resolution_m: f64,
    grid_from_world: PoseTransform,
    world_from_grid: Pose2,
    world_from_grid_rotation: PoseTransform,
    width: usize,
    height: usize,
    max_distance_m: f64,
    /// Row-major signed distances at cell centres (m), bottom row first.
    distance_m: Vec<f32>,
}

impl SignedDistanceField {
    /// Builds the field with an exact Euclidean distance transform (two passes of the
    /// lower-envelope algorithm, O(cells)). Cells at or above
    /// [`footsteps_core::OCCUPIED_THRESHOLD`] are obstacles; unknown cells count as free.
    pub fn from_grid(grid: &OccupancyGrid, max_distance_m: f64) -> Result<Self, LocalizationError> {
        if !(max_distance_m.is_finite() && max_distance_m > 0.0) {
            return Err(LocalizationError::InvalidParameter {
                name: "max_distance_m",
                value: max_distance_m,
            });
        }
        let (width, height) = (grid.width as usize, grid.height as usize);
        if width == 0 || height == 0 || grid.cells.len() != width * height {
            return Err(LocalizationError::InvalidMap {
                reason: format!(
                    "{}x{} cells with {} values",
                    grid.width,
                    grid.height,
                    grid.cells.len()
                ),
            });
        }
        if !grid.world_from_grid.is_finite() {
            return Err(LocalizationError::InvalidMap {
                reason: format!("non-finite origin {:?}", grid.world_from_grid),
            });
        }
        let occupied: Vec<bool> = grid
            .cells
            .iter()
            .map(|&c| c >= footsteps_core::OCCUPIED_THRESHOLD)
            .collect();
        if !occupied.iter().any(|&o| o) {
            return Err(LocalizationError::InvalidMap {
                reason: "no occupied cell to match against".into(),
            });
        }
        let to_wall = squared_distance_transform(width, height, |i| occupied[i]);
        let to_free = squared_distance_transform(width, height, |i| !occupied[i]);
        let half_cell = 0.5;
        let distance_m = (0..width * height)
            .map(|i| {
                // Distances between centres are in cells; the surface lies half a cell
                // from the centre on either side of it.
                let cells = if occupied[i] {
                    -(to_free[i].sqrt() - half_cell)
                } else {
                    to_wall[i].sqrt() - half_cell
                };
                (cells * grid.resolution_m).clamp(-max_distance_m, max_distance_m) as f32
            })
            .collect();
        Ok(Self {
            resolution_m: grid.resolution_m,
            grid_from_world: grid.world_from_grid.inverse().to_transform(),
            world_from_grid: grid.world_from_grid,
            world_from_grid_rotation: grid.world_from_grid.to_transform(),
            width,
            height,
            max_distance_m,
            distance_m,
        })
    }

    /// The clamp of the field (m): points farther than this from any wall read this value.
    pub fn max_distance_m(&self) -> f64 {
        self.max_distance_m
    }

    /// Pose of the grid's corner in ⟨W⟩.
    pub fn world_from_grid(&self) -> Pose2 {
        self.world_from_grid
    }

    /// The signed distance at a world point, bilinear between cell centres; outside the
    /// grid it is `max_distance_m` (nothing to match there).
    pub fn distance(&self, point_in_world: Point2) -> f64 {
        self.distance_and_gradient(point_in_world).0
    }

    /// The signed distance and its gradient (a world-frame vector, 1/m·m) at a world
    /// point. The gradient is zero outside the grid and where the field is clamped.
    pub fn distance_and_gradient(&self, point_in_world: Point2) -> (f64, Point2) {
        let p = self.grid_from_world.transform_point(point_in_world);
        // Continuous cell coordinates with integer values at cell centres.
        let u = p.x / self.resolution_m - 0.5;
        let v = p.y / self.resolution_m - 0.5;
        if !(u >= 0.0 && v >= 0.0 && u < (self.width - 1) as f64 && v < (self.height - 1) as f64) {
            return (self.max_distance_m, Point2::ORIGIN);
        }
        // u, v ≥ 0 here, so truncation is the floor (and no libm call).
        let (iu, iv) = (u as usize, v as usize);
        let (fu, fv) = (u - iu as f64, v - iv as f64);
        let at = |x: usize, y: usize| self.distance_m[y * self.width + x] as f64;
        let (d00, d10, d01, d11) = (
            at(iu, iv),
            at(iu + 1, iv),
            at(iu, iv + 1),
            at(iu + 1, iv + 1),
        );
        let d = d00 * (1.0 - fu) * (1.0 - fv)
            + d10 * fu * (1.0 - fv)
            + d01 * (1.0 - fu) * fv
            + d11 * fu * fv;
        let du = ((d10 - d00) * (1.0 - fv) + (d11 - d01) * fv) / self.resolution_m;
        let dv = ((d01 - d00) * (1.0 - fu) + (d11 - d10) * fu) / self.resolution_m;
        (
            d,
            self.world_from_grid_rotation
                .transform_vector(Point2::new(du, dv)),
        )
    }
}

/// Squared Euclidean distance (in cells²) from every cell centre to the nearest cell
/// where `is_site` holds, by Felzenszwalb & Huttenlocher's separable transform.
fn squared_distance_transform(
    width: usize,
    height: usize,
    is_site: impl Fn(usize) -> bool,
) -> Vec<f64> {
    let mut out: Vec<f64> = (0..width * height)
        .map(|i| if is_site(i) { 0.0 } else { FAR_SQ })
        .collect();
    let n = width.max(height);
    let mut f = vec![0.0; n];
    let mut d = vec![0.0; n];
    let mut hull = vec![0usize; n];
    let mut bounds = vec![0.0; n + 1];
    // Columns first, then rows over the column results.
    for x in 0..width {
        for y in 0..height {
            f[y] = out[y * width + x];
        }
        lower_envelope(&f[..height], &mut d[..height], &mut hull, &mut bounds);
        for y in 0..height {
            out[y * width + x] = d[y];
        }
    }
    for y in 0..height {
        let row = &mut out[y * width..(y + 1) * width];
        f[..width].copy_from_slice(row);
        lower_envelope(&f[..width], &mut d[..width], &mut hull, &mut bounds);
        row.copy_from_slice(&d[..width]);
    }
    out
}

/// One-dimensional squared distance transform: `d[q] = min_p (q − p)² + f[p]`, via the
/// lower envelope of the parabolas rooted at every `p`.
fn lower_envelope(f: &[f64], d: &mut [f64], hull: &mut [usize], bounds: &mut [f64]) {
    let n = f.len();
    if n == 0 {
        return;
    }
    let mut k = 0usize;
    hull[0] = 0;
    bounds[0] = f64::NEG_INFINITY;
    bounds[1] = f64::INFINITY;
    for q in 1..n {
        let qf = q as f64;
        loop {
            let p = hull[k] as f64;
            let s = ((f[q] + qf * qf) - (f[hull[k]] + p * p)) / (2.0 * (qf - p));
            // The first bound is −∞, so the loop always stops at k = 0 at the latest.
            if s <= bounds[k] && k > 0 {
                k -= 1;
                continue;
            }
            k += 1;
            hull[k] = q;
            bounds[k] = s;
            bounds[k + 1] = f64::INFINITY;
            break;
        }
    }
    let mut k = 0usize;
    for (q, dq) in d.iter_mut().enumerate() {
        let qf = q as f64;
        while bounds[k + 1] < qf {
            k += 1;
        }
        let p = hull[k] as f64;
        *dq = (qf - p) * (qf - p) + f[hull[k]];
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// A brute-force transform to check the separable one against.
    fn brute(width: usize, height: usize, sites: &[bool]) -> Vec<f64> {
        (0..width * height)
            .map(|i| {
                let (x, y) = ((i % width) as f64, (i / width) as f64);
                (0..width * height)
                    .filter(|&j| sites[j])
                    .map(|j| ((j % width) as f64 - x).powi(2) + ((j / width) as f64 - y).powi(2))
                    .fold(FAR_SQ, f64::min)
            })
            .collect()
    }

    #[test]
    fn separable_transform_equals_brute_force() {
        let (w, h) = (13, 9);
        let sites: Vec<bool> = (0..w * h)
            .map(|i| (i * 7919) % 23 == 0 || i == 40)
            .collect();
        let fast = squared_distance_transform(w, h, |i| sites[i]);
        assert_eq!(fast, brute(w, h, &sites));
    }

    #[test]
    fn zero_of_the_field_is_on_the_wall_surface() {
        // A wall filling columns x >= 10 of a 20x5 grid at 0.1 m: its surface is x = 1.0 m.
        let (w, h) = (20u32, 5u32);
        let cells = (0..w * h)
            .map(|i| if i % w >= 10 { 100 } else { 0 })
            .collect();
        let grid = OccupancyGrid::new(0.1, Pose2::IDENTITY, w, h, cells).unwrap();
        let field = SignedDistanceField::from_grid(&grid, 1.0).unwrap();
        for (x, expected) in [(1.0, 0.0), (0.8, 0.2), (1.1, -0.1), (0.62, 0.38)] {
            let (d, g) = field.distance_and_gradient(Point2::new(x, 0.25));
            assert!((d - expected).abs() < 1e-6, "x {x}: {d} vs {expected}");
            assert!(
                (g.x + 1.0).abs() < 1e-6 && g.y.abs() < 1e-6,
                "gradient {g:?}"
            );
        }
        assert_eq!(field.distance(Point2::new(-5.0, 0.0)), 1.0);
    }

    #[test]
    fn maps_without_walls_or_with_bad_sizes_are_rejected() {
        let empty = OccupancyGrid::new(0.1, Pose2::IDENTITY, 3, 3, vec![0; 9]).unwrap();
        assert!(matches!(
            SignedDistanceField::from_grid(&empty, 1.0),
            Err(LocalizationError::InvalidMap { .. })
        ));
        let mut broken = empty.clone();
        broken.cells.pop();
        assert!(SignedDistanceField::from_grid(&broken, 1.0).is_err());
        assert!(SignedDistanceField::from_grid(&empty, f64::NAN).is_err());
    }
}
