//! Obstacles on the path ahead: LIDAR points inside the corridor that the robot's
//! footprint sweeps along the next metres of path.
//!
//! The corridor is the set of points within `half_width_m` of the path between the robot's
//! arc length and `length_m` ahead of it (or an earlier end, e.g. short of the leader,
//! whose own legs stand on the path's end). The path is sampled every `sample_step_m` and
//! each point is tested against the polyline of samples, after a bounding-box rejection
//! that discards most of a scan at the cost of four comparisons per point.

use crate::error::ControlError;
use crate::frenet::{FrenetPath, extended_pose_at};
use footsteps_core::{Point2, Pose2};

/// Most samples of the corridor's centre line (bounds the work per scan).
const MAX_SAMPLES: usize = 128;

/// Geometry of the swept corridor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorridorParams {
    /// Half-width (m) of the corridor, default 0.33: half the robot's width (0.25 m for
    /// the simulated robot) plus a margin. Must stay below the clearance the leader leaves
    /// to walls, or walls beside the footsteps read as obstacles.
    pub half_width_m: f64,
    /// How far ahead (m) of the robot the corridor reaches, default 3.0; must exceed the
    /// braking distance plus `front_extent_m + stop_clearance_m` of the supervisor.
    pub length_m: f64,
    /// Spacing (m) of the centre-line samples, default 0.1.
    pub sample_step_m: f64,
    /// Fewest points inside the corridor that make an obstacle, default 2 (one stray
    /// return is noise).
    pub min_points: usize,
}

impl Default for CorridorParams {
    fn default() -> Self {
        Self {
            half_width_m: 0.33,
            length_m: 3.0,
            sample_step_m: 0.1,
            min_points: 2,
        }
    }
}

impl CorridorParams {
    /// Checks the fields (lengths finite and positive, `min_points ≥ 1`).
    pub fn validate(&self) -> Result<(), ControlError> {
        for (field, value) in [
            ("CorridorParams.half_width_m", self.half_width_m),
            ("CorridorParams.length_m", self.length_m),
            ("CorridorParams.sample_step_m", self.sample_step_m),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ControlError::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite and positive",
                });
            }
        }
        if self.min_points == 0 {
            return Err(ControlError::InvalidParameter {
                field: "CorridorParams.min_points",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(())
    }
}

/// The nearest obstacle found in the corridor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleHit {
    /// Arc length (m) along the path of the nearest point inside the corridor.
    pub s: f64,
    /// `s` minus the robot's arc length (m).
    pub distance_ahead_m: f64,
    /// Number of scan points inside the corridor.
    pub points: usize,
}

/// The nearest obstacle among `points_in_robot` (LIDAR points in the robot frame) inside
/// the corridor along `path` from `s_robot` to `min(s_robot + length_m, s_end)`, or `None`
/// when fewer than `min_points` are inside.
pub fn find_obstacle<P: FrenetPath + ?Sized>(
    params: &CorridorParams,
    path: &P,
    world_from_robot: Pose2,
    s_robot: f64,
    s_end: f64,
    points_in_robot: &[Point2],
) -> Option<ObstacleHit> {
    let s_last = (s_robot + params.length_m).min(s_end);
    if s_last.partial_cmp(&s_robot) != Some(std::cmp::Ordering::Greater)
        || !params.sample_step_m.is_finite()
        || params.sample_step_m <= 0.0
    {
        return None;
    }
    let robot_from_world = world_from_robot.inverse();
    let n = (((s_last - s_robot) / params.sample_step_m).ceil() as usize + 1).clamp(2, MAX_SAMPLES);
    let step = (s_last - s_robot) / (n - 1) as f64;
    let mut samples = [Point2::ORIGIN; MAX_SAMPLES];
    let (mut lo, mut hi) = (
        Point2::new(f64::INFINITY, f64::INFINITY),
        Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for (i, sample) in samples.iter_mut().enumerate().take(n) {
        let p = robot_from_world * extended_pose_at(path, s_robot + i as f64 * step).position();
        lo = Point2::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Point2::new(hi.x.max(p.x), hi.y.max(p.y));
        *sample = p;
    }
    let w = params.half_width_m;
    let w2 = w * w;
    let (lo, hi) = (
        Point2::new(lo.x - w, lo.y - w),
        Point2::new(hi.x + w, hi.y + w),
    );
    let mut count = 0;
    let mut nearest = f64::INFINITY;
    for &p in points_in_robot {
        if !(p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y) {
            continue;
        }
        // The first segment within the half-width, then on along the path while the
        // distance keeps falling: the point's projection on this pass of the path.
        let mut found: Option<(f64, f64)> = None;
        for j in 0..n - 1 {
            let (a, b) = (samples[j], samples[j + 1]);
            let ab = b - a;
            let len2 = ab.norm_squared();
            let t = if len2 > 0.0 {
                ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d2 = (a + ab * t - p).norm_squared();
            match found {
                None if d2 <= w2 => found = Some((d2, j as f64 + t)),
                Some((best, _)) if d2 < best => found = Some((d2, j as f64 + t)),
                Some(_) => break,
                None => {}
            }
        }
        if let Some((_, at)) = found {
            count += 1;
            nearest = nearest.min(s_robot + at * step);
        }
    }
    (count >= params.min_points.max(1)).then_some(ObstacleHit {
        s: nearest,
        distance_ahead_m: nearest - s_robot,
        points: count,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::piecewise::PiecewisePath;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn points_on_the_path_ahead_are_found_and_walls_beside_it_are_not() {
        let path = PiecewisePath::line(Pose2::IDENTITY, 10.0).unwrap();
        let robot = Pose2::new(1.0, 0.0, 0.0);
        let p = CorridorParams::default();
        let wall: Vec<_> = (0..40).map(|i| Point2::new(i as f64 * 0.1, 0.5)).collect();
        assert_eq!(find_obstacle(&p, &path, robot, 1.0, 10.0, &wall), None);
        let mut scan = wall.clone();
        scan.extend([
            Point2::new(2.0, 0.1),
            Point2::new(2.05, -0.2),
            Point2::new(2.5, 0.0),
        ]);
        let hit = find_obstacle(&p, &path, robot, 1.0, 10.0, &scan).unwrap();
        assert!(
            (hit.s - 3.0).abs() < 1e-9 && (hit.distance_ahead_m - 2.0).abs() < 1e-9,
            "{hit:?}"
        );
        assert_eq!(hit.points, 3);
        // Beyond the corridor's end (e.g. the leader's legs), nothing is reported.
        assert_eq!(find_obstacle(&p, &path, robot, 1.0, 2.5, &scan), None);
        // A single stray point is not an obstacle.
        assert_eq!(
            find_obstacle(&p, &path, robot, 1.0, 10.0, &[Point2::new(1.0, 0.0)]),
            None
        );
    }

    #[test]
    fn the_corridor_bends_with_the_path() {
        // A right turn of radius 1 after 1 m; a box straight ahead of the robot but off the
        // turning path is not in the way, one on the arc is.
        let path = PiecewisePath::corner(Pose2::IDENTITY, 1.0, 1.0, -FRAC_PI_2, 3.0).unwrap();
        let p = CorridorParams::default();
        let straight_on = [Point2::new(2.6, 0.0), Point2::new(2.6, 0.1)];
        assert_eq!(
            find_obstacle(&p, &path, Pose2::IDENTITY, 0.0, 10.0, &straight_on),
            None
        );
        let a = FRAC_PI_2 * 0.5;
        let on_arc = [
            Point2::new(1.0 + a.sin(), -1.0 + a.cos()),
            Point2::new(1.0 + a.sin(), -1.1 + a.cos()),
        ];
        let hit = find_obstacle(&p, &path, Pose2::IDENTITY, 0.0, 10.0, &on_arc).unwrap();
        assert!((hit.s - (1.0 + a)).abs() < 0.1, "{hit:?}");
    }
}
