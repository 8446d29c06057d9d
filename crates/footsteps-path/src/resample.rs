//! Uniform arc-length resampling of a growing polyline (§IV-A, step 3).
//!
//! Waypoints lie at arc lengths `0, Δ, 2Δ, …` along the polyline through the smoothed
//! points. The incremental [`Resampler`] only ever appends: a waypoint depends on the
//! polyline up to its own arc length, and polyline vertices are final once pushed (the
//! pipeline pushes only emitted LOESS values), so emitted waypoints never move.

use crate::error::PathError;
use footsteps_core::Point2;
use serde::{Deserialize, Serialize};

/// Settings of the [`Resampler`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ResamplerParams {
    /// Arc-length spacing of the waypoints, m. Default 0.3 (the 0.25–0.5 m):
    /// shorter follows tight turns better but makes the spline react to residual noise.
    pub spacing: f64,
}

impl Default for ResamplerParams {
    fn default() -> Self {
        Self { spacing: 0.3 }
    }
}

/// Appends waypoints at a fixed arc-length spacing as polyline vertices arrive.
#[derive(Debug, Clone)]
pub struct Resampler {
    spacing: f64,
    last_vertex: Option<Point2>,
    /// Arc length of the polyline so far, m.
    length: f64,
    /// Arc length of the next waypoint to emit, m.
    next_s: f64,
    emitted: usize,
}

impl Resampler {
    /// A resampler; `spacing` must be positive and finite.
    pub fn new(params: ResamplerParams) -> Result<Self, PathError> {
        if !(params.spacing > 0.0 && params.spacing.is_finite()) {
            return Err(PathError::InvalidParameter {
                name: "spacing",
                value: params.spacing,
                reason: "must be positive and finite",
            });
        }
        Ok(Self {
            spacing: params.spacing,
            last_vertex: None,
            length: 0.0,
            next_s: 0.0,
            emitted: 0,
        })
    }

    /// Appends a polyline vertex and returns the waypoints it completes (possibly none).
    pub fn push(&mut self, vertex: Point2) -> Result<Vec<Point2>, PathError> {
        if !vertex.is_finite() {
            return Err(PathError::NonFinite {
                what: "vertex",
                index: self.emitted,
                value: f64::NAN,
            });
        }
        let mut out = Vec::new();
        let Some(prev) = self.last_vertex else {
            self.last_vertex = Some(vertex);
            out.push(vertex);
            self.emitted += 1;
            self.next_s = self.spacing;
            return Ok(out);
        };
        let seg = vertex - prev;
        let seg_len = seg.norm();
        let start_s = self.length;
        let end_s = start_s + seg_len;
        // Waypoint k sits at k·Δ exactly (not accumulated), so rounding never drifts.
        while self.next_s <= end_s && seg_len > 0.0 {
            let u = (self.next_s - start_s) / seg_len;
            out.push(prev + seg * u);
            self.emitted += 1;
            self.next_s = self.emitted as f64 * self.spacing;
        }
        self.length = end_s;
        self.last_vertex = Some(vertex);
        Ok(out)
    }

    /// Arc length of the polyline so far, m.
    pub fn polyline_length(&self) -> f64 {
        self.length
    }

    /// Waypoints emitted so far.
    pub fn emitted(&self) -> usize {
        self.emitted
    }

    /// The last vertex pushed.
    pub fn last_vertex(&self) -> Option<Point2> {
        self.last_vertex
    }
}

/// Batch resampling: the waypoints the incremental [`Resampler`] emits for `vertices`.
pub fn resample_polyline(
    vertices: &[Point2],
    params: ResamplerParams,
) -> Result<Vec<Point2>, PathError> {
    let mut r = Resampler::new(params)?;
    let mut out = Vec::new();
    for &v in vertices {
        out.extend(r.push(v)?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn waypoints_are_uniform_along_the_polyline() {
        let pts = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(1.0, 1.0),
            Point2::new(0.0, 1.0),
        ];
        let w = resample_polyline(&pts, ResamplerParams { spacing: 0.25 }).expect("resample");
        assert_eq!(w.len(), 13);
        assert_eq!(w[4], Point2::new(1.0, 0.0));
        assert!((w[6].y - 0.5).abs() < 1e-15 && w[6].x == 1.0);
        assert!((w[12].x - 0.0).abs() < 1e-15);
    }

    #[test]
    fn emitted_waypoints_never_move_as_the_polyline_grows() {
        let pts: Vec<Point2> = (0..200)
            .map(|i| Point2::new((i as f64 * 0.07).sin() * 3.0, i as f64 * 0.04))
            .collect();
        let params = ResamplerParams { spacing: 0.3 };
        let full = resample_polyline(&pts, params).expect("full");
        for n in [2, 17, 100, 199] {
            let prefix = resample_polyline(&pts[..n], params).expect("prefix");
            assert_eq!(&full[..prefix.len()], &prefix[..]);
        }
        // Consecutive waypoints are at most `spacing` apart (chords of the polyline).
        assert!(full.windows(2).all(|w| w[0].distance(w[1]) <= 0.3 + 1e-12));
        assert!(Resampler::new(ResamplerParams { spacing: 0.0 }).is_err());
    }
}
