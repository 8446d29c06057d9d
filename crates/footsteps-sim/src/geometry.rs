//! Plane primitives the world is made of (wall segments and circles) and their exact
//! ray intersections, shared by the LIDAR, the camera's occlusion test and collisions.

use footsteps_core::Point2;
use serde::{Deserialize, Serialize};

/// A wall segment between two points in ⟨W⟩.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// First end point (m).
    pub a: Point2,
    /// Second end point (m).
    pub b: Point2,
}

impl Segment {
    /// A segment from its end points.
    pub const fn new(a: Point2, b: Point2) -> Self {
        Self { a, b }
    }

    /// Length (m).
    pub fn length(&self) -> f64 {
        self.a.distance(self.b)
    }

    /// The point of the segment closest to `p`.
    pub fn closest_point(&self, p: Point2) -> Point2 {
        let e = self.b - self.a;
        let len2 = e.norm_squared();
        if len2 <= 0.0 {
            return self.a;
        }
        let s = ((p - self.a).dot(e) / len2).clamp(0.0, 1.0);
        self.a + e * s
    }

    /// Euclidean distance from `p` to the segment (m).
    pub fn distance_to_point(&self, p: Point2) -> f64 {
        self.closest_point(p).distance(p)
    }

    /// Distance along a ray (`origin + t·dir`, `dir` a unit vector) to the segment, if the
    /// ray meets it at `t > 0`.
    pub fn ray_hit(&self, origin: Point2, dir: Point2) -> Option<f64> {
        ray_segment(self.a - origin, self.b - origin, dir)
    }

    /// Whether two segments cross or touch.
    pub fn intersects(&self, other: &Segment) -> bool {
        let d1 = (other.b - other.a).cross(self.a - other.a);
        let d2 = (other.b - other.a).cross(self.b - other.a);
        let d3 = (self.b - self.a).cross(other.a - self.a);
        let d4 = (self.b - self.a).cross(other.b - self.a);
        if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
            && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
        {
            return true;
        }
        // Touching or collinear cases: an end point lies on the other segment.
        const EPS: f64 = 1e-12;
        other.distance_to_point(self.a) < EPS
            || other.distance_to_point(self.b) < EPS
            || self.distance_to_point(other.a) < EPS
            || self.distance_to_point(other.b) < EPS
    }
}

/// A circle in the plane: a leg, a pole, a person's body seen from above.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Circle {
    /// Centre (m).
    pub centre: Point2,
    /// Radius (m).
    pub radius_m: f64,
}

impl Circle {
    /// A circle from its centre and radius.
    pub const fn new(centre: Point2, radius_m: f64) -> Self {
        Self { centre, radius_m }
    }

    /// Distance along a ray (`origin + t·dir`, `dir` a unit vector) to the circle's
    /// boundary, if the ray meets it at `t > 0` from outside.
    pub fn ray_hit(&self, origin: Point2, dir: Point2) -> Option<f64> {
        ray_circle(self.centre - origin, self.radius_m, dir)
    }
}

/// Ray from the origin along the unit vector `dir` against the segment `pa`–`pb` (both
/// relative to the ray origin). Returns the hit distance.
#[inline]
pub(crate) fn ray_segment(pa: Point2, pb: Point2, dir: Point2) -> Option<f64> {
    let e = pb - pa;
    let denom = dir.cross(e);
    if denom.abs() < 1e-15 {
        return None;
    }
    let t = pa.cross(e) / denom;
    let s = pa.cross(dir) / denom;
    // A tiny tolerance keeps beams through a shared corner of two walls from slipping
    // between them.
    (t > 0.0 && (-1e-9..=1.0 + 1e-9).contains(&s)).then_some(t)
}

/// Ray from the origin along the unit vector `dir` against a circle centred at `c`
/// (relative to the ray origin). Returns the entry distance; `None` when the origin is
/// inside the circle or the ray misses.
#[inline]
pub(crate) fn ray_circle(c: Point2, radius: f64, dir: Point2) -> Option<f64> {
    let along = dir.dot(c);
    if along <= 0.0 {
        return None;
    }
    let perp = dir.cross(c);
    let h2 = radius * radius - perp * perp;
    if h2 < 0.0 {
        return None;
    }
    let t = along - h2.sqrt();
    (t > 0.0).then_some(t)
}

/// The segments of a polyline, closing it back to the first point when `closed`.
pub fn polyline_segments(points: &[Point2], closed: bool) -> Vec<Segment> {
    let mut segments: Vec<Segment> = points
        .windows(2)
        .map(|w| Segment::new(w[0], w[1]))
        .collect();
    if closed && points.len() > 2 {
        segments.push(Segment::new(points[points.len() - 1], points[0]));
    }
    segments
}

/// Whether `p` lies inside the closed polygon `polygon` (even-odd rule).
pub fn point_in_polygon(p: Point2, polygon: &[Point2]) -> bool {
    let mut inside = false;
    let n = polygon.len();
    for i in 0..n {
        let a = polygon[i];
        let b = polygon[(i + 1) % n];
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_meets_a_wall_and_a_circle_at_the_analytic_distance() {
        let wall = Segment::new(Point2::new(3.0, -1.0), Point2::new(3.0, 1.0));
        let t = wall
            .ray_hit(Point2::ORIGIN, Point2::from_angle(0.3))
            .unwrap();
        assert!((t - 3.0 / 0.3f64.cos()).abs() < 1e-12);
        assert!(
            wall.ray_hit(Point2::ORIGIN, Point2::from_angle(std::f64::consts::PI))
                .is_none()
        );
        let c = Circle::new(Point2::new(2.0, 0.0), 0.5);
        assert!((c.ray_hit(Point2::ORIGIN, Point2::new(1.0, 0.0)).unwrap() - 1.5).abs() < 1e-12);
        assert!(c.ray_hit(Point2::ORIGIN, Point2::new(0.0, 1.0)).is_none());
    }

    #[test]
    fn segments_cross_and_polygons_contain() {
        let a = Segment::new(Point2::new(0.0, 0.0), Point2::new(1.0, 1.0));
        let b = Segment::new(Point2::new(0.0, 1.0), Point2::new(1.0, 0.0));
        let c = Segment::new(Point2::new(2.0, 0.0), Point2::new(3.0, 0.0));
        assert!(a.intersects(&b));
        assert!(!a.intersects(&c));
        let square = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(0.0, 1.0),
        ];
        assert!(point_in_polygon(Point2::new(0.5, 0.5), &square));
        assert!(!point_in_polygon(Point2::new(1.5, 0.5), &square));
        assert_eq!(polyline_segments(&square, true).len(), 4);
        assert!((a.distance_to_point(Point2::new(1.0, 0.0)) - 0.5f64.sqrt()).abs() < 1e-12);
    }
}
