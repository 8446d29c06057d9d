//! The little 3D geometry the bags need: unit quaternions and rigid transforms, with the
//! interpolation `tf` uses (linear in translation, spherical in rotation).

use footsteps_core::{Pose2, wrap_angle};
use serde::{Deserialize, Serialize};

/// A rotation as a quaternion `(x, y, z, w)`, as `geometry_msgs/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
    /// z component.
    pub z: f64,
    /// w (scalar) component.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Quaternion {
    /// No rotation.
    pub const IDENTITY: Self = Self {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };

    /// A quaternion from its components (not normalised).
    pub const fn new(x: f64, y: f64, z: f64, w: f64) -> Self {
        Self { x, y, z, w }
    }

    /// A rotation by `yaw` radians about z.
    pub fn from_yaw(yaw: f64) -> Self {
        let (s, c) = (0.5 * yaw).sin_cos();
        Self {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }

    /// Euclidean norm.
    pub fn norm(&self) -> f64 {
        (self.x * self.x + self.y * self.y + self.z * self.z + self.w * self.w).sqrt()
    }

    /// The unit quaternion, or `None` when the norm is zero or not finite (such a
    /// quaternion encodes no rotation at all, so guessing one would be silently wrong).
    pub fn normalized(&self) -> Option<Self> {
        let n = self.norm();
        (n.is_finite() && n > 1e-12).then(|| Self {
            x: self.x / n,
            y: self.y / n,
            z: self.z / n,
            w: self.w / n,
        })
    }

    /// The heading of the rotated x axis in the xy plane, in (−π, π]: the yaw of a
    /// ZYX Euler decomposition. Meaningful for any rotation whose x axis is not vertical.
    pub fn yaw(&self) -> f64 {
        let siny = 2.0 * (self.w * self.z + self.x * self.y);
        let cosy = 1.0 - 2.0 * (self.y * self.y + self.z * self.z);
        wrap_angle(siny.atan2(cosy))
    }

    /// The Hamilton product `self · other` (apply `other` first).
    pub fn mul(&self, o: &Self) -> Self {
        Self {
            w: self.w * o.w - self.x * o.x - self.y * o.y - self.z * o.z,
            x: self.w * o.x + self.x * o.w + self.y * o.z - self.z * o.y,
            y: self.w * o.y - self.x * o.z + self.y * o.w + self.z * o.x,
            z: self.w * o.z + self.x * o.y - self.y * o.x + self.z * o.w,
        }
    }

    /// The conjugate, which is the inverse of a unit quaternion.
    pub fn conjugate(&self) -> Self {
        Self {
            x: -self.x,
            y: -self.y,
            z: -self.z,
            w: self.w,
        }
    }

    /// Rotates a vector by this (unit) quaternion.
    pub fn rotate(&self, v: [f64; 3]) -> [f64; 3] {
        let p = Self {
            x: v[0],
            y: v[1],
            z: v[2],
            w: 0.0,
        };
        let r = self.mul(&p).mul(&self.conjugate());
        [r.x, r.y, r.z]
    }

    /// Spherical interpolation from `self` (s = 0) to `other` (s = 1) along the
    /// shorter arc; both must be unit quaternions.
    pub fn slerp(&self, other: &Self, s: f64) -> Self {
        let mut dot = self.x * other.x + self.y * other.y + self.z * other.z + self.w * other.w;
        // q and −q are the same rotation: flip one to take the short way round.
        let o = if dot < 0.0 {
            dot = -dot;
            Self {
                x: -other.x,
                y: -other.y,
                z: -other.z,
                w: -other.w,
            }
        } else {
            *other
        };
        let (a, b) = if dot > 0.9995 {
            // Nearly parallel: linear interpolation is exact to rounding and avoids 0/0.
            (1.0 - s, s)
        } else {
            let theta = dot.clamp(-1.0, 1.0).acos();
            let sin = theta.sin();
            (((1.0 - s) * theta).sin() / sin, (s * theta).sin() / sin)
        };
        let q = Self {
            x: a * self.x + b * o.x,
            y: a * self.y + b * o.y,
            z: a * self.z + b * o.z,
            w: a * self.w + b * o.w,
        };
        q.normalized().unwrap_or(q)
    }
}

/// A rigid transform `a_from_b` in 3D: `p_a = rotation · p_b + translation`, as
/// `geometry_msgs/Transform`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Transform3 {
    /// Translation (m).
    pub translation: [f64; 3],
    /// Rotation (unit quaternion).
    pub rotation: Quaternion,
}

impl Transform3 {
    /// The identity.
    pub const IDENTITY: Self = Self {
        translation: [0.0; 3],
        rotation: Quaternion::IDENTITY,
    };

    /// The 3D transform of a planar pose (z = 0, rotation about z).
    pub fn from_pose2(pose: Pose2) -> Self {
        Self {
            translation: [pose.x, pose.y, 0.0],
            rotation: Quaternion::from_yaw(pose.theta),
        }
    }

    /// Composition: `a_from_b.compose(&b_from_c) == a_from_c`.
    pub fn compose(&self, other: &Self) -> Self {
        let t = self.rotation.rotate(other.translation);
        Self {
            translation: [
                t[0] + self.translation[0],
                t[1] + self.translation[1],
                t[2] + self.translation[2],
            ],
            rotation: self.rotation.mul(&other.rotation),
        }
    }

    /// The inverse: `a_from_b.inverse() == b_from_a`.
    pub fn inverse(&self) -> Self {
        let r = self.rotation.conjugate();
        let t = r.rotate(self.translation);
        Self {
            translation: [-t[0], -t[1], -t[2]],
            rotation: r,
        }
    }

    /// Applies the transform to a point.
    pub fn transform_point(&self, p: [f64; 3]) -> [f64; 3] {
        let r = self.rotation.rotate(p);
        [
            r[0] + self.translation[0],
            r[1] + self.translation[1],
            r[2] + self.translation[2],
        ]
    }

    /// The planar part: x, y of the translation and the yaw of the rotation.
    pub fn to_pose2(&self) -> Pose2 {
        Pose2::new(
            self.translation[0],
            self.translation[1],
            self.rotation.yaw(),
        )
    }

    /// Interpolates from `self` (s = 0) to `other` (s = 1): linear in translation,
    /// spherical in rotation, as `tf` does.
    pub fn interpolate(&self, other: &Self, s: f64) -> Self {
        let lerp = |a: f64, b: f64| a + s * (b - a);
        Self {
            translation: [
                lerp(self.translation[0], other.translation[0]),
                lerp(self.translation[1], other.translation[1]),
                lerp(self.translation[2], other.translation[2]),
            ],
            rotation: self.rotation.slerp(&other.rotation, s),
        }
    }

    /// All components are finite.
    pub fn is_finite(&self) -> bool {
        self.translation.iter().all(|v| v.is_finite())
            && [
                self.rotation.x,
                self.rotation.y,
                self.rotation.z,
                self.rotation.w,
            ]
            .iter()
            .all(|v| v.is_finite())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn yaw_quaternions_compose_like_planar_poses() {
        let a = Pose2::new(1.0, 2.0, 0.7);
        let b = Pose2::new(-0.5, 0.3, -2.0);
        let c = Transform3::from_pose2(a)
            .compose(&Transform3::from_pose2(b))
            .to_pose2();
        let expected = a * b;
        assert!((c.x - expected.x).abs() < 1e-12 && (c.y - expected.y).abs() < 1e-12);
        assert!((c.theta - expected.theta).abs() < 1e-12);
        let id = Transform3::from_pose2(a)
            .compose(&Transform3::from_pose2(a).inverse())
            .to_pose2();
        assert!(id.x.abs() < 1e-12 && id.y.abs() < 1e-12 && id.theta.abs() < 1e-12);
    }

    #[test]
    fn slerp_halfway_between_yaws_is_the_mean_yaw_even_across_pi() {
        let q = Quaternion::from_yaw(3.0).slerp(&Quaternion::from_yaw(-3.0), 0.5);
        assert!(
            (q.yaw().abs() - std::f64::consts::PI).abs() < 1e-9,
            "{}",
            q.yaw()
        );
        let q = Quaternion::from_yaw(0.0).slerp(&Quaternion::from_yaw(FRAC_PI_2), 0.5);
        assert!((q.yaw() - FRAC_PI_2 / 2.0).abs() < 1e-12);
    }

    #[test]
    fn zero_quaternion_has_no_normalisation() {
        assert!(Quaternion::new(0.0, 0.0, 0.0, 0.0).normalized().is_none());
        assert!(
            Quaternion::new(0.0, 0.0, f64::NAN, 1.0)
                .normalized()
                .is_none()
        );
    }
}
