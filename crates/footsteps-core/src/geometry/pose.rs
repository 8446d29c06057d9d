use super::angle::wrap_angle;
use super::point::Point2;
use serde::{Deserialize, Serialize};
use std::ops::Mul;

/// A rigid motion of the plane, SE(2): a rotation by `theta` followed by a translation.
///
/// As a pose, `parent_from_child` places a child frame in its parent: `(x, y)` is the
/// child's origin and `theta` its heading, both in the parent frame. `theta` is kept
/// wrapped to (−π, π].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose2 {
    /// Translation x (m).
    pub x: f64,
    /// Translation y (m).
    pub y: f64,
    /// Rotation (rad), in (−π, π].
    pub theta: f64,
}

impl Pose2 {
    /// The identity transform.
    pub const IDENTITY: Self = Self {
        x: 0.0,
        y: 0.0,
        theta: 0.0,
    };

    /// A pose from position and heading; the heading is wrapped.
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Self {
            x,
            y,
            theta: wrap_angle(theta),
        }
    }

    /// A pose from a position and heading.
    pub fn from_point(position: Point2, theta: f64) -> Self {
        Self::new(position.x, position.y, theta)
    }

    /// The translation part.
    pub fn position(self) -> Point2 {
        Point2::new(self.x, self.y)
    }

    /// The unit vector along the heading.
    pub fn heading(self) -> Point2 {
        Point2::from_angle(self.theta)
    }

    /// The inverse transform: `(a_from_b).inverse() == b_from_a`.
    pub fn inverse(self) -> Self {
        let (s, c) = self.theta.sin_cos();
        Self {
            x: -(c * self.x + s * self.y),
            y: s * self.x - c * self.y,
            theta: wrap_angle(-self.theta),
        }
    }

    /// Applies the transform to a point: `a_from_b.transform_point(p_in_b) == p_in_a`.
    pub fn transform_point(self, point: Point2) -> Point2 {
        let (s, c) = self.theta.sin_cos();
        Point2 {
            x: c * point.x - s * point.y + self.x,
            y: s * point.x + c * point.y + self.y,
        }
    }

    /// Rotates a vector (no translation), e.g. a velocity.
    pub fn transform_vector(self, vector: Point2) -> Point2 {
        vector.rotated(self.theta)
    }

    /// Composition `self * other`: `a_from_b.compose(b_from_c) == a_from_c`.
    pub fn compose(self, other: Self) -> Self {
        let p = self.transform_point(other.position());
        Self {
            x: p.x,
            y: p.y,
            theta: wrap_angle(self.theta + other.theta),
        }
    }

    /// The motion that takes `self` to `other`, in `self`'s frame: `self⁻¹ · other`.
    pub fn between(self, other: Self) -> Self {
        self.inverse().compose(other)
    }

    /// All components are finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }

    /// The same transform with its rotation's sine and cosine computed once, for applying
    /// it to many points (a scan against a map): the results are bit for bit those of
    /// [`Self::transform_point`] and [`Self::transform_vector`].
    pub fn to_transform(self) -> PoseTransform {
        let (sin, cos) = self.theta.sin_cos();
        PoseTransform {
            cos,
            sin,
            x: self.x,
            y: self.y,
        }
    }
}

/// A [`Pose2`] ready to transform many points: rotation as cosine and sine, translation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseTransform {
    cos: f64,
    sin: f64,
    x: f64,
    y: f64,
}

impl PoseTransform {
    /// Applies the transform to a point, as [`Pose2::transform_point`].
    #[inline]
    pub fn transform_point(&self, point: Point2) -> Point2 {
        Point2 {
            x: self.cos * point.x - self.sin * point.y + self.x,
            y: self.sin * point.x + self.cos * point.y + self.y,
        }
    }

    /// Rotates a vector, as [`Pose2::transform_vector`].
    #[inline]
    pub fn transform_vector(&self, vector: Point2) -> Point2 {
        Point2 {
            x: self.cos * vector.x - self.sin * vector.y,
            y: self.sin * vector.x + self.cos * vector.y,
        }
    }
}

impl Mul for Pose2 {
    type Output = Pose2;
    fn mul(self, other: Pose2) -> Pose2 {
        self.compose(other)
    }
}

impl Mul<Point2> for Pose2 {
    type Output = Point2;
    fn mul(self, point: Point2) -> Point2 {
        self.transform_point(point)
    }
}
