//! The whole of §IV-A as one streaming object: recorder → LOESS → resampling → G2 spline.

use crate::clothoid::path::ClothoidPath;
use crate::clothoid::spline::{IncrementalSpline, IncrementalSplineParams};
use crate::error::PathError;
use crate::loess::{IncrementalLoess, IncrementalLoessParams};
use crate::recorder::{Recorder, RecorderParams};
use crate::resample::{Resampler, ResamplerParams};
use footsteps_core::{Point2, Timestamp};
use serde::{Deserialize, Serialize};

/// Settings of every stage of the [`PathReconstructor`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ReconstructorParams {
    /// Distance gate on new leader positions.
    pub recorder: RecorderParams,
    /// Incremental LOESS of x(t), y(t).
    pub loess: IncrementalLoessParams,
    /// Waypoint spacing.
    pub resampler: ResamplerParams,
    /// Growing G2 spline.
    pub spline: IncrementalSplineParams,
}

/// What one leader position did to the path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ReconstructorUpdate {
    /// The position passed the distance gate.
    pub recorded: bool,
    /// Waypoints added to the spline by it (0, 1, occasionally more).
    pub waypoints_added: usize,
}

/// Streams leader positions into a growing, curvature-continuous [`ClothoidPath`].
///
/// Latency: a position reaches the path after `loess.lag` recorded samples (the LOESS
/// needs neighbours on both sides), and up to one waypoint spacing more. Everything
/// already in the path stays put except the last `spline.window` segments.
#[derive(Debug, Clone)]
pub struct PathReconstructor {
    recorder: Recorder,
    loess: IncrementalLoess,
    resampler: Resampler,
    spline: IncrementalSpline,
    origin: Option<Timestamp>,
}

impl PathReconstructor {
    /// A reconstructor with the given settings (each stage validates its own).
    pub fn new(params: ReconstructorParams) -> Result<Self, PathError> {
        Ok(Self {
            recorder: Recorder::new(params.recorder)?,
            loess: IncrementalLoess::new(params.loess)?,
            resampler: Resampler::new(params.resampler)?,
            spline: IncrementalSpline::new(params.spline)?,
            origin: None,
        })
    }

    /// Offers a leader position (in the path's frame) at `stamp`.
    pub fn offer(
        &mut self,
        stamp: Timestamp,
        position: Point2,
    ) -> Result<ReconstructorUpdate, PathError> {
        let mut update = ReconstructorUpdate::default();
        let Some(sample) = self.recorder.offer(stamp, position)? else {
            return Ok(update);
        };
        update.recorded = true;
        // LOESS time in seconds from the first sample keeps full precision in t.
        let origin = *self.origin.get_or_insert(stamp);
        let t = sample.stamp.secs_since(origin);
        let Some(smoothed) = self.loess.push(t, sample.point.x, sample.point.y)? else {
            return Ok(update);
        };
        for waypoint in self.resampler.push(Point2::new(smoothed.x, smoothed.y))? {
            self.spline.push(waypoint)?;
            update.waypoints_added += 1;
        }
        Ok(update)
    }

    /// The path so far (`None` until two waypoints exist).
    pub fn path(&self) -> Option<&ClothoidPath> {
        self.spline.path()
    }

    /// The waypoints so far.
    pub fn waypoints(&self) -> &[Point2] {
        self.spline.points()
    }

    /// The recorder (counts of offered and recorded positions).
    pub fn recorder(&self) -> &Recorder {
        &self.recorder
    }

    /// The LOESS stage (its provisional tail is the freshest smoothed estimate).
    pub fn loess(&self) -> &IncrementalLoess {
        &self.loess
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_walked_quarter_turn_becomes_a_smooth_path_near_the_truth() {
        let mut rec = PathReconstructor::new(ReconstructorParams::default()).expect("params");
        // 5 m straight, a 90° left turn of radius 1.5 m, 5 m straight, at 1.2 m/s and 20 Hz,
        // with ±2 cm deterministic wobble, plus 3 s standing still at the end.
        let truth = |s: f64| -> Point2 {
            let r = 1.5;
            let arc = r * std::f64::consts::FRAC_PI_2;
            if s < 5.0 {
                Point2::new(s, 0.0)
            } else if s < 5.0 + arc {
                let a = (s - 5.0) / r;
                Point2::new(5.0 + r * a.sin(), r * (1.0 - a.cos()))
            } else {
                Point2::new(6.5, 1.5 + (s - 5.0 - arc))
            }
        };
        let total = 10.0 + 1.5 * std::f64::consts::FRAC_PI_2;
        let mut i = 0;
        loop {
            let t = i as f64 * 0.05;
            let s = (1.2 * t).min(total);
            let wobble = Point2::new(0.02 * (i as f64 * 2.1).sin(), 0.02 * (i as f64 * 1.3).cos());
            rec.offer(Timestamp::from_secs_f64(t), truth(s) + wobble)
                .expect("offer");
            if t > total / 1.2 + 3.0 {
                break;
            }
            i += 1;
        }
        assert!(rec.recorder().recorded() < rec.recorder().offered());
        let path = rec.path().expect("path");
        assert!(path.max_gap() < 1e-9);
        assert!(
            path.max_curvature_jump() < 1e-4,
            "jump {}",
            path.max_curvature_jump()
        );
        // Every point of the path is near the walked path (LOESS smooths the corner a bit).
        let mut worst: f64 = 0.0;
        for sample in path.sample(0.05).expect("samples") {
            let p = Point2::new(sample.x, sample.y);
            let d = (0..=2000)
                .map(|k| truth(total * k as f64 / 2000.0).distance(p))
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(d);
        }
        assert!(worst < 0.08, "worst distance from the walked path {worst}");
        assert!(path.length() > total - 1.5, "length {}", path.length());
    }
}
