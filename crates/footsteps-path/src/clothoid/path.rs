//! A curvature-continuous path made of clothoid segments, and its queries.

use super::segment::ClothoidSegment;
use crate::error::PathError;
use footsteps_core::{Point2, Pose2};
use serde::{Deserialize, Serialize};

/// A chain of clothoid segments, parametrised by arc length `s ∈ [0, length()]`.
///
/// Queries at `s` use a binary search over the segment starts (O(log n)); queries outside
/// `[0, length]` are clamped to the ends. The path is immutable except for
/// [`ClothoidPath::replace_tail`], which the incremental spline uses to re-fit its end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<ClothoidSegment>", into = "Vec<ClothoidSegment>")]
pub struct ClothoidPath {
    segments: Vec<ClothoidSegment>,
    /// `s_nodes[i]` is the arc length at the start of segment `i`; one more than segments.
    s_nodes: Vec<f64>,
    /// Per segment: the point at mid-length. Every point of the segment lies within
    /// `length / 2` of it, which bounds the distance in closest-point searches.
    mid_points: Vec<Point2>,
}

/// A sample of a path: arc length, pose and curvature.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathSample {
    /// Arc length from the path start, m.
    pub s: f64,
    /// Position x, m.
    pub x: f64,
    /// Position y, m.
    pub y: f64,
    /// Heading, rad (unwrapped, continuous along the path).
    pub theta: f64,
    /// Curvature, 1/m.
    pub kappa: f64,
}

impl TryFrom<Vec<ClothoidSegment>> for ClothoidPath {
    type Error = PathError;
    fn try_from(segments: Vec<ClothoidSegment>) -> Result<Self, PathError> {
        Self::new(segments)
    }
}

impl From<ClothoidPath> for Vec<ClothoidSegment> {
    fn from(path: ClothoidPath) -> Self {
        path.segments
    }
}

impl ClothoidPath {
    /// Builds a path from segments (at least one, each finite with positive length).
    ///
    /// Segments are not required to join: a caller that builds them by a spline fit gets
    /// joined segments by construction, and [`ClothoidPath::max_gap`] measures it.
    pub fn new(segments: Vec<ClothoidSegment>) -> Result<Self, PathError> {
        if segments.is_empty() {
            return Err(PathError::EmptyPath);
        }
        for (i, seg) in segments.iter().enumerate() {
            seg.validate(i)?;
        }
        let mut path = Self {
            segments,
            s_nodes: Vec::new(),
            mid_points: Vec::new(),
        };
        path.rebuild_index(0);
        Ok(path)
    }

    /// Recomputes the cumulative arc lengths and bounds from segment `from` on.
    fn rebuild_index(&mut self, from: usize) {
        self.s_nodes.truncate(from + 1);
        self.mid_points.truncate(from);
        if self.s_nodes.is_empty() {
            self.s_nodes.push(0.0);
        }
        for seg in &self.segments[from..] {
            let last = self.s_nodes[self.s_nodes.len() - 1];
            self.s_nodes.push(last + seg.length);
            self.mid_points.push(seg.point_at(0.5 * seg.length));
        }
    }

    /// Replaces segments `from..` by `tail` (the incremental spline's re-fitted end).
    ///
    /// Cost is O(len(tail)); the earlier segments and their arc lengths are kept as they are.
    pub fn replace_tail(
        &mut self,
        from: usize,
        tail: Vec<ClothoidSegment>,
    ) -> Result<(), PathError> {
        let from = from.min(self.segments.len());
        if from == 0 && tail.is_empty() {
            return Err(PathError::EmptyPath);
        }
        for (i, seg) in tail.iter().enumerate() {
            seg.validate(from + i)?;
        }
        self.segments.truncate(from);
        self.segments.extend(tail);
        self.rebuild_index(from);
        Ok(())
    }

    /// The segments in order.
    pub fn segments(&self) -> &[ClothoidSegment] {
        &self.segments
    }

    /// Arc length at the start of every segment, plus the total length at the end.
    pub fn s_nodes(&self) -> &[f64] {
        &self.s_nodes
    }

    /// Total arc length, m.
    pub fn length(&self) -> f64 {
        self.s_nodes[self.s_nodes.len() - 1]
    }

    /// The segment containing arc length `s` (clamped to the path) and `s` local to it.
    pub fn locate(&self, s: f64) -> (usize, f64) {
        let n = self.segments.len();
        let s = if s.is_nan() {
            0.0
        } else {
            s.clamp(0.0, self.length())
        };
        // partition_point: the first node strictly greater than s, minus one.
        let i = self.s_nodes[1..n].partition_point(|&node| node <= s);
        (i, s - self.s_nodes[i])
    }

    /// Pose at arc length `s` (clamped), heading wrapped into (−π, π].
    pub fn pose_at(&self, s: f64) -> Pose2 {
        let (i, u) = self.locate(s);
        self.segments[i].pose_at(u)
    }

    /// Position at arc length `s` (clamped).
    pub fn point_at(&self, s: f64) -> Point2 {
        let (i, u) = self.locate(s);
        self.segments[i].point_at(u)
    }

    /// Unwrapped heading at arc length `s` (clamped), rad.
    pub fn heading_at(&self, s: f64) -> f64 {
        let (i, u) = self.locate(s);
        self.segments[i].theta_at(u)
    }

    /// Curvature at arc length `s` (clamped), 1/m.
    pub fn curvature_at(&self, s: f64) -> f64 {
        let (i, u) = self.locate(s);
        self.segments[i].curvature_at(u)
    }

    /// Arc length left from `s` to the end, m (0 past the end).
    pub fn remaining_length(&self, s: f64) -> f64 {
        (self.length() - s.max(0.0)).max(0.0)
    }

    /// Max |κ| over `[s, s + window]` (clamped to the path), 1/m.
    ///
    /// Curvature is piecewise linear, so this visits only the segment ends in the window:
    /// O(log n + segments in the window).
    pub fn max_abs_curvature_ahead(&self, s: f64, window: f64) -> f64 {
        let (start, u0) = self.locate(s);
        let s_end = s.max(0.0) + window.max(0.0);
        let (end, u1) = self.locate(s_end);
        let mut best: f64 = 0.0;
        for i in start..=end {
            let seg = &self.segments[i];
            let a = if i == start { u0 } else { 0.0 };
            let b = if i == end { u1 } else { seg.length };
            best = best.max(seg.max_abs_curvature(a, b));
        }
        best
    }

    /// Start pose of the path.
    pub fn start_pose(&self) -> Pose2 {
        self.pose_at(0.0)
    }

    /// End pose of the path.
    pub fn end_pose(&self) -> Pose2 {
        self.pose_at(self.length())
    }

    /// The largest distance between the end of a segment and the start of the next, m.
    pub fn max_gap(&self) -> f64 {
        self.segments
            .windows(2)
            .map(|w| w[0].end_point().distance(w[1].start_point()))
            .fold(0.0, f64::max)
    }

    /// The largest curvature jump between consecutive segments, 1/m.
    pub fn max_curvature_jump(&self) -> f64 {
        self.segments
            .windows(2)
            .map(|w| (w[0].kappa1() - w[1].kappa0).abs())
            .fold(0.0, f64::max)
    }

    /// Samples every `ds` metres from 0, plus the end point (`ds` must be positive).
    pub fn sample(&self, ds: f64) -> Result<Vec<PathSample>, PathError> {
        if !(ds > 0.0 && ds.is_finite()) {
            return Err(PathError::InvalidParameter {
                name: "ds",
                value: ds,
                reason: "must be positive and finite",
            });
        }
        let total = self.length();
        let count = (total / ds + 1e-9).floor() as usize;
        let mut out = Vec::with_capacity(count + 2);
        for k in 0..=count {
            out.push(self.sample_at((k as f64 * ds).min(total)));
        }
        if total - count as f64 * ds > 1e-9 {
            out.push(self.sample_at(total));
        }
        Ok(out)
    }

    /// The sample at arc length `s` (clamped).
    pub fn sample_at(&self, s: f64) -> PathSample {
        let (i, u) = self.locate(s);
        let seg = &self.segments[i];
        let p = seg.point_at(u);
        PathSample {
            s: self.s_nodes[i] + u,
            x: p.x,
            y: p.y,
            theta: seg.theta_at(u),
            kappa: seg.curvature_at(u),
        }
    }

    /// Per segment, the point at mid-length (a bounding circle of radius length/2).
    pub(crate) fn mid_points(&self) -> &[Point2] {
        &self.mid_points
    }
}
