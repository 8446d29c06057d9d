//! Closest-point projection of a robot pose onto a clothoid path.

use super::path::ClothoidPath;
use super::segment::ClothoidSegment;
use footsteps_core::{Point2, Pose2, angle_diff};
use serde::{Deserialize, Serialize};

/// Where a pose lies relative to a path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Projection {
    /// Arc length of the closest point, m.
    pub s: f64,
    /// Index of the segment holding the closest point.
    pub segment: usize,
    /// The path's pose at `s` (heading wrapped).
    pub pose_on_path: Pose2,
    /// Signed lateral error, m: positive when the pose is to the LEFT of the path.
    pub lateral_error: f64,
    /// Heading error `wrap(pose.θ − path θ(s))`, rad: positive when turned left of the path.
    pub heading_error: f64,
    /// Euclidean distance from the pose to the closest point, m.
    pub distance: f64,
    /// Path curvature at `s`, 1/m.
    pub curvature: f64,
}

/// Arc-length radius of the local search around a hint: `HINT_RADIUS_FACTOR · d + HINT_RADIUS_MIN`,
/// with `d` the distance from the pose to the hinted point.
const HINT_RADIUS_FACTOR: f64 = 2.0;
/// Minimum arc-length radius of the local search, m.
const HINT_RADIUS_MIN: f64 = 1.0;

impl ClothoidPath {
    /// Projects `pose` onto the path: closest point, signed lateral error, heading error.
    ///
    /// - `hint = None`: the global closest point (O(n) with bounding-circle pruning).
    /// - `hint = Some(s_prev)`: the closest point whose arc length lies within
    ///   `2·d + 1 m` of `s_prev`, where `d` is the distance from the pose to the point at
    ///   `s_prev`. A follower passes its previous `s`: the cost is O(log n + window) and
    ///   the projection cannot jump to another branch of a self-crossing path.
    ///
    /// A non-finite pose gives NaN errors and distance (check `distance.is_finite()`).
    pub fn project(&self, pose: Pose2, hint: Option<f64>) -> Projection {
        let q = pose.position();
        let (lo, hi) = match hint {
            Some(h) if h.is_finite() => {
                let d = self.point_at(h).distance(q);
                let r = HINT_RADIUS_FACTOR * d + HINT_RADIUS_MIN;
                (h - r, h + r)
            }
            _ => (0.0, self.length()),
        };
        let (first, _) = self.locate(lo);
        let (last, _) = self.locate(hi);
        let nodes = self.s_nodes();
        let mut best = (f64::INFINITY, 0usize, 0.0f64);
        // Visit the segments nearest the hint first so pruning bites early.
        let centre = match hint {
            Some(h) if h.is_finite() => self.locate(h).0,
            _ => first,
        };
        let order = (centre..=last).chain((first..centre).rev());
        for i in order {
            let seg = &self.segments()[i];
            let bound = self.mid_points()[i].distance(q) - 0.5 * seg.length;
            if bound >= best.0 {
                continue;
            }
            let u_lo = (lo - nodes[i]).clamp(0.0, seg.length);
            let u_hi = (hi - nodes[i]).clamp(0.0, seg.length);
            let (u, d) = closest_on_segment(seg, q, u_lo, u_hi);
            if d < best.0 {
                best = (d, i, u);
            }
        }
        let (distance, segment, u) = best;
        let seg = &self.segments()[segment];
        let p = seg.point_at(u);
        let theta = seg.theta_at(u);
        let normal = Point2::from_angle(theta + std::f64::consts::FRAC_PI_2);
        Projection {
            s: nodes[segment] + u,
            segment,
            pose_on_path: Pose2::from_point(p, theta),
            lateral_error: (q - p).dot(normal),
            heading_error: angle_diff(pose.theta, theta),
            distance,
            curvature: seg.curvature_at(u),
        }
    }
}

/// Closest point of `seg` restricted to `u ∈ [u_lo, u_hi]`: returns `(u, distance)`.
///
/// Samples densely enough that each sample interval holds at most one local minimum for
/// points nearer than the radius of curvature, then refines the best sample by a
/// safeguarded Newton iteration on `g(u) = (p(u) − q)·t(u)`.
fn closest_on_segment(seg: &ClothoidSegment, q: Point2, u_lo: f64, u_hi: f64) -> (f64, f64) {
    let span = u_hi - u_lo;
    if span <= 0.0 {
        return (u_lo, seg.point_at(u_lo).distance(q));
    }
    let turn = seg
        .curvature_at(u_lo)
        .abs()
        .max(seg.curvature_at(u_hi).abs())
        * span;
    let n = (2.0 + span / 0.5 + turn / 0.25).ceil().min(64.0) as usize;
    let h = span / n as f64;
    let mut best_k = 0;
    let mut best_d = f64::INFINITY;
    for k in 0..=n {
        let d = seg.point_at(u_lo + k as f64 * h).distance(q);
        if d < best_d {
            best_d = d;
            best_k = k;
        }
    }
    let g = |u: f64| {
        let p = seg.point_at(u);
        let theta = seg.theta_at(u);
        let r = p - q;
        let t = Point2::from_angle(theta);
        let n = Point2::new(-t.y, t.x);
        (r.dot(t), 1.0 + seg.curvature_at(u) * r.dot(n))
    };
    let u_best = u_lo + best_k as f64 * h;
    let (g_best, _) = g(u_best);
    // The sign of g at the best sample says on which side the minimum lies.
    let (mut a, mut b) = if g_best < 0.0 {
        (u_best, (u_best + h).min(u_hi))
    } else {
        ((u_best - h).max(u_lo), u_best)
    };
    if g_best == 0.0 || b <= a {
        return (u_best, best_d);
    }
    let (ga, _) = g(a);
    let (gb, _) = g(b);
    if !(ga < 0.0 && gb > 0.0) {
        // No sign change: the minimum over the interval is at one of its ends.
        let da = seg.point_at(a).distance(q);
        let db = seg.point_at(b).distance(q);
        return if da <= db { (a, da) } else { (b, db) };
    }
    // g(a) < 0 < g(b): a root in between; Newton with bisection fallback.
    let mut u = u_best;
    for _ in 0..60 {
        let (gu, dg) = g(u);
        // Converged: stop before the update, which could otherwise bisect away from it.
        if gu.abs() < 1e-15 {
            break;
        }
        if gu < 0.0 {
            a = u;
        } else {
            b = u;
        }
        let newton = u - gu / dg;
        u = if dg > 0.0 && newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
        if b - a < 1e-14 * (1.0 + u.abs()) {
            break;
        }
    }
    let d = seg.point_at(u).distance(q);
    if d <= best_d {
        (u, d)
    } else {
        (u_best, best_d)
    }
}
