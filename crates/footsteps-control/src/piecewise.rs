//! Exact analytic paths made of straight lines and circle arcs, for tests, benchmarks and
//! simple scripted routes. Their poses, curvatures and projections are closed-form, so a
//! test of the controller measures the controller and not a path approximation.

use crate::error::ControlError;
use crate::frenet::FrenetPath;
use footsteps_core::{Point2, Pose2, angle_diff};
use std::f64::consts::TAU;

/// Curvatures below this magnitude (1/m) are treated as straight lines.
const STRAIGHT_CURVATURE: f64 = 1e-12;

/// How far behind the hint (m) a hinted projection looks.
const HINT_BEHIND_M: f64 = 1.0;
/// How far ahead of the hint (m) a hinted projection looks.
const HINT_AHEAD_M: f64 = 3.0;

/// One constant-curvature piece of a [`PiecewisePath`].
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    /// Pose at the start of the piece.
    start: Pose2,
    /// Arc length of the start of the piece along the whole path (m).
    s0: f64,
    /// Signed curvature (1/m); zero for a line.
    curvature: f64,
    /// Length (m), positive.
    length: f64,
}

impl Piece {
    fn pose_at(&self, u: f64) -> Pose2 {
        let u = u.clamp(0.0, self.length);
        let Pose2 { x, y, theta } = self.start;
        if self.curvature.abs() < STRAIGHT_CURVATURE {
            return Pose2::new(x + u * theta.cos(), y + u * theta.sin(), theta);
        }
        let theta1 = theta + self.curvature * u;
        let r = 1.0 / self.curvature;
        Pose2::new(
            x + r * (theta1.sin() - theta.sin()),
            y - r * (theta1.cos() - theta.cos()),
            theta1,
        )
    }

    /// Local arc length in `[lo, hi]` (within `[0, length]`) of the point of this piece
    /// closest to `p`.
    fn project(&self, p: Point2, lo: f64, hi: f64) -> f64 {
        let p0 = self.start.position();
        if self.curvature.abs() < STRAIGHT_CURVATURE {
            return (p - p0).dot(self.start.heading()).clamp(lo, hi);
        }
        let r = 1.0 / self.curvature;
        let centre = p0 + Point2::new(-self.start.theta.sin(), self.start.theta.cos()) * r;
        let radial = p - centre;
        // On the circle, pose(θ) − centre = r·(sin θ, −cos θ); solve for θ along `radial`.
        let sign = self.curvature.signum();
        let theta = (sign * radial.x).atan2(-sign * radial.y);
        let u_free = (sign * angle_diff(theta, self.start.theta)).rem_euclid(TAU) * r.abs();
        let circumference = TAU * r.abs();
        let mut best = (f64::INFINITY, lo);
        let mut consider = |u: f64| {
            let d = self.pose_at(u).position().distance(p);
            if d < best.0 {
                best = (d, u);
            }
        };
        // The distance along a circle is not monotonic in u: try the range's ends and every
        // turn of the free minimum inside the range (an arc may wind more than once).
        consider(lo);
        consider(hi);
        let mut u = u_free + ((lo - u_free) / circumference).ceil().max(0.0) * circumference;
        while u <= hi {
            consider(u);
            u += circumference;
        }
        best.1
    }
}

/// A path of straight lines and circle arcs joined with continuous position and heading
/// (curvature may jump between pieces).
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewisePath {
    pieces: Vec<Piece>,
    length: f64,
}

impl PiecewisePath {
    /// A path from `start` through pieces given as `(curvature 1/m, length m)`.
    ///
    /// Errors when there are no pieces, or a piece has a non-finite curvature or a length
    /// that is not finite and positive.
    pub fn new(start: Pose2, pieces: &[(f64, f64)]) -> Result<Self, ControlError> {
        if pieces.is_empty() {
            return Err(ControlError::EmptyPath);
        }
        if !start.is_finite() {
            return Err(ControlError::InvalidPathStart { start });
        }
        let mut out = Vec::with_capacity(pieces.len());
        let mut pose = start;
        let mut s0 = 0.0;
        for (index, &(curvature, length)) in pieces.iter().enumerate() {
            if !curvature.is_finite() || !length.is_finite() || length <= 0.0 {
                return Err(ControlError::InvalidPiece {
                    index,
                    curvature,
                    length,
                });
            }
            let piece = Piece {
                start: pose,
                s0,
                curvature,
                length,
            };
            pose = piece.pose_at(length);
            s0 += length;
            out.push(piece);
        }
        Ok(Self {
            pieces: out,
            length: s0,
        })
    }

    /// A straight line of `length` metres from `start`.
    pub fn line(start: Pose2, length: f64) -> Result<Self, ControlError> {
        Self::new(start, &[(0.0, length)])
    }

    /// A circle arc of signed `curvature` (1/m, positive to the left) and `length` metres.
    pub fn arc(start: Pose2, curvature: f64, length: f64) -> Result<Self, ControlError> {
        Self::new(start, &[(curvature, length)])
    }

    /// A corner: a line of `before_m`, an arc of `radius_m` turning by the signed
    /// `turn_rad` (negative turns right), and a line of `after_m`.
    pub fn corner(
        start: Pose2,
        before_m: f64,
        radius_m: f64,
        turn_rad: f64,
        after_m: f64,
    ) -> Result<Self, ControlError> {
        let curvature = turn_rad.signum() / radius_m;
        Self::new(
            start,
            &[
                (0.0, before_m),
                (curvature, radius_m * turn_rad.abs()),
                (0.0, after_m),
            ],
        )
    }

    /// Like [`PiecewisePath::new`], but every jump of curvature between pieces is spread
    /// over `transition_m` metres by `steps` short arcs of linearly interpolated curvature,
    /// a staircase approximation of a clothoid transition (curvature continuous to within
    /// `jump / steps`). Each transition takes at most a third of either adjacent piece.
    pub fn with_transitions(
        start: Pose2,
        pieces: &[(f64, f64)],
        transition_m: f64,
        steps: usize,
    ) -> Result<Self, ControlError> {
        if !(transition_m.is_finite() && transition_m > 0.0) || steps == 0 {
            return Err(ControlError::InvalidParameter {
                field: "PiecewisePath::with_transitions.transition_m",
                value: transition_m,
                reason: "must be finite and positive, with at least one step",
            });
        }
        let half = |len: f64| (0.5 * transition_m).min(len / 3.0);
        let mut out = Vec::with_capacity(pieces.len() * (steps + 1));
        for (i, &(curvature, length)) in pieces.iter().enumerate() {
            let before = if i > 0 { half(length) } else { 0.0 };
            let after = if i + 1 < pieces.len() {
                half(length)
            } else {
                0.0
            };
            out.push((curvature, length - before - after));
            if let Some(&(next_curvature, next_length)) = pieces.get(i + 1) {
                let ramp = after + half(next_length);
                for k in 0..steps {
                    let f = (k as f64 + 0.5) / steps as f64;
                    out.push((
                        curvature + (next_curvature - curvature) * f,
                        ramp / steps as f64,
                    ));
                }
            }
        }
        Self::new(start, &out)
    }

    /// The index of the piece that holds arc length `s` (clamped).
    fn piece_index(&self, s: f64) -> usize {
        let i = self.pieces.partition_point(|p| p.s0 <= s);
        i.saturating_sub(1).min(self.pieces.len() - 1)
    }
}

impl FrenetPath for PiecewisePath {
    fn length(&self) -> f64 {
        self.length
    }

    fn pose_at(&self, s: f64) -> Pose2 {
        let s = s.clamp(0.0, self.length);
        let piece = &self.pieces[self.piece_index(s)];
        piece.pose_at(s - piece.s0)
    }

    fn curvature_at(&self, s: f64) -> f64 {
        self.pieces[self.piece_index(s.clamp(0.0, self.length))].curvature
    }

    fn project(&self, point: Point2, s_hint: Option<f64>) -> Option<f64> {
        if !point.is_finite() {
            return None;
        }
        let window = s_hint
            .filter(|h| h.is_finite())
            .map(|h| (h - HINT_BEHIND_M, h + HINT_AHEAD_M));
        let mut best: Option<(f64, f64)> = None;
        for pass in 0..2 {
            for piece in &self.pieces {
                let (lo, hi) = match (pass, window) {
                    (0, Some((lo, hi))) => (lo - piece.s0, hi - piece.s0),
                    _ => (0.0, piece.length),
                };
                let (lo, hi) = (lo.max(0.0), hi.min(piece.length));
                if lo > hi {
                    continue;
                }
                let u = piece.project(point, lo, hi);
                let d = piece.pose_at(u).position().distance(point);
                if best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, piece.s0 + u));
                }
            }
            if best.is_some() {
                break;
            }
        }
        best.map(|(_, s)| s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn arc_ends_where_the_circle_says() {
        let path =
            PiecewisePath::arc(Pose2::new(1.0, 2.0, 0.0), 0.5, std::f64::consts::PI * 2.0).unwrap();
        // Half a circle of radius 2 turning left ends 4 m to the left, heading back.
        let end = path.pose_at(path.length());
        assert!(
            (end.x - 1.0).abs() < 1e-12 && (end.y - 6.0).abs() < 1e-12,
            "{end:?}"
        );
        assert!((end.theta.abs() - std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn projection_of_points_off_an_arc_and_a_line() {
        let path = PiecewisePath::corner(Pose2::IDENTITY, 2.0, 1.0, -FRAC_PI_2, 3.0).unwrap();
        assert!((path.length() - (5.0 + FRAC_PI_2)).abs() < 1e-12);
        // On the first line, 0.2 m to the left.
        let s = path.project(Point2::new(1.5, 0.2), None).unwrap();
        assert!((s - 1.5).abs() < 1e-12);
        // The right-turn arc has its centre at (2, −1); a point inside the arc at 45°.
        let a = std::f64::consts::FRAC_PI_4;
        let p = Point2::new(2.0 + 0.5 * a.sin(), -1.0 + 0.5 * a.cos());
        let s = path.project(p, None).unwrap();
        assert!((s - (2.0 + a)).abs() < 1e-12, "{s}");
        // The final line heads down (−y) from (3, −1).
        let s = path.project(Point2::new(3.1, -2.5), None).unwrap();
        assert!((s - (2.0 + FRAC_PI_2 + 1.5)).abs() < 1e-12, "{s}");
        let end = path.pose_at(path.length());
        assert!((end.x - 3.0).abs() < 1e-12 && (end.y + 4.0).abs() < 1e-12);
        assert!((path.curvature_at(2.5) + 1.0).abs() < 1e-12 && path.curvature_at(1.0) == 0.0);
    }

    #[test]
    fn hint_keeps_the_projection_on_the_current_pass_of_a_loop() {
        // A circle of radius 1 driven twice: both passes go through every point.
        let path = PiecewisePath::new(Pose2::IDENTITY, &[(1.0, TAU), (1.0, TAU)]).unwrap();
        let p = Point2::new(0.0, 0.05);
        let near_second = path.project(p, Some(TAU - 0.1)).unwrap();
        assert!((near_second - TAU).abs() < 0.2, "{near_second}");
        assert!(path.project(p, None).unwrap() < 0.1);
    }

    #[test]
    fn bad_pieces_are_rejected_with_their_index() {
        let err = PiecewisePath::new(Pose2::IDENTITY, &[(0.0, 1.0), (f64::NAN, 1.0)]).unwrap_err();
        assert!(err.to_string().contains("piece 1"), "{err}");
        assert!(PiecewisePath::new(Pose2::IDENTITY, &[]).is_err());
        assert!(PiecewisePath::line(Pose2::IDENTITY, -1.0).is_err());
    }
}
