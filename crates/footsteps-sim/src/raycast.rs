//! Ray casting a whole fan of beams at once by *sweeping primitives*: each segment or
//! circle is moved into the sensor frame once, its angular extent is computed, and only
//! the beams inside that extent are intersected with it (a z-buffer over angle).
//!
//! A scan therefore costs O(primitives + beams × depth complexity) instead of
//! O(beams × primitives), which is what makes a 1200-beam, 20 Hz LIDAR cheap.

use crate::geometry::{Circle, Segment, ray_circle};
use footsteps_core::{Point2, Pose2, angle_diff};
use std::f64::consts::TAU;

/// The beam directions of a scanner: beam `k` points at `angle_min + k·increment` in the
/// sensor frame.
#[derive(Debug, Clone)]
pub struct BeamFan {
    angle_min: f64,
    increment: f64,
    dirs: Vec<Point2>,
}

impl BeamFan {
    /// A fan of `count` beams from `angle_min` (rad) in steps of `increment` (rad, > 0).
    pub fn new(angle_min: f64, increment: f64, count: usize) -> Self {
        let dirs = (0..count)
            .map(|k| Point2::from_angle(angle_min + k as f64 * increment))
            .collect();
        Self {
            angle_min,
            increment,
            dirs,
        }
    }

    /// Number of beams.
    pub fn len(&self) -> usize {
        self.dirs.len()
    }

    /// Whether the fan has no beams.
    pub fn is_empty(&self) -> bool {
        self.dirs.is_empty()
    }

    /// Angle of the first beam (rad).
    pub fn angle_min(&self) -> f64 {
        self.angle_min
    }

    /// Angle between beams (rad).
    pub fn increment(&self) -> f64 {
        self.increment
    }

    /// Calls `f(k, dir_k)` for every beam whose angle lies in `[start, start + span]`
    /// (angles modulo 2π, `span` in [0, 2π)).
    #[inline]
    fn for_each_beam_in(&self, start: f64, span: f64, mut f: impl FnMut(usize)) {
        let n = self.dirs.len() as i64;
        if n == 0 || self.increment <= 0.0 {
            return;
        }
        // The margins let a beam through a corner shared by two segments test both.
        let rel = (start - self.angle_min - 1e-9).rem_euclid(TAU);
        let end = rel + span + 2e-9;
        let k0 = (rel / self.increment).ceil() as i64;
        let k1 = ((end / self.increment).floor() as i64).min(n - 1);
        for k in k0..=k1 {
            f(k as usize);
        }
        if end >= TAU {
            let k1 = (((end - TAU) / self.increment).floor() as i64).min(n - 1);
            // Beams already visited in the first pass have angles ≥ rel; skip them.
            let k1 = k1.min(k0 - 1);
            for k in 0..=k1 {
                f(k as usize);
            }
        }
    }

    /// Casts every beam from `world_from_sensor` and writes, per beam, the distance to the
    /// nearest segment (of any of the lists) or circle (infinity when nothing is within `max_range`).
    pub fn cast(
        &self,
        world_from_sensor: Pose2,
        segments: &[&[Segment]],
        circles: &[Circle],
        max_range: f64,
        out: &mut Vec<f64>,
    ) {
        out.clear();
        out.resize(self.dirs.len(), f64::INFINITY);
        let sensor_from_world = world_from_sensor.inverse();
        let origin = world_from_sensor.position();
        for s in segments.iter().flat_map(|list| list.iter()) {
            if s.distance_to_point(origin) > max_range {
                continue;
            }
            self.add_segment(sensor_from_world * s.a, sensor_from_world * s.b, out);
        }
        for c in circles {
            self.add_circle(sensor_from_world * c.centre, c.radius_m, out);
        }
        for r in out.iter_mut() {
            if *r > max_range {
                *r = f64::INFINITY;
            }
        }
    }

    /// Adds one segment, given in the sensor frame, to the range buffer.
    #[inline]
    pub(crate) fn add_segment(&self, pa: Point2, pb: Point2, out: &mut [f64]) {
        let a0 = pa.angle();
        let d = angle_diff(pb.angle(), a0);
        let (start, span) = if d >= 0.0 { (a0, d) } else { (a0 + d, -d) };
        let dirs = &self.dirs;
        let e = pb - pa;
        let numerator = pa.cross(e);
        // Every beam inside the segment's angular extent meets it, so only the distance
        // along the beam is needed: t = (pa × e) / (u × e), one division per beam.
        self.for_each_beam_in(start, span, |k| {
            let denom = dirs[k].cross(e);
            if denom.abs() > 1e-15 {
                let t = numerator / denom;
                if t > 0.0 && t < out[k] {
                    out[k] = t;
                }
            }
        });
    }

    /// Adds one circle, centred at `c` in the sensor frame, to the range buffer.
    #[inline]
    pub(crate) fn add_circle(&self, c: Point2, radius: f64, out: &mut [f64]) {
        let d = c.norm();
        if d <= radius {
            return;
        }
        let half = (radius / d).asin();
        let dirs = &self.dirs;
        self.for_each_beam_in(c.angle() - half, 2.0 * half, |k| {
            if let Some(t) = ray_circle(c, radius, dirs[k])
                && t < out[k]
            {
                out[k] = t;
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn sweep_agrees_with_per_beam_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let fan = BeamFan::new(-std::f64::consts::PI, TAU / 720.0, 720);
        let partial = BeamFan::new(-1.0, 0.01, 150);
        for trial in 0..40 {
            let segments: Vec<Segment> = (0..25)
                .map(|_| {
                    let a = Point2::new(rng.random_range(-8.0..8.0), rng.random_range(-8.0..8.0));
                    Segment::new(
                        a,
                        a + Point2::new(rng.random_range(-4.0..4.0), rng.random_range(-4.0..4.0)),
                    )
                })
                .collect();
            let circles: Vec<Circle> = (0..6)
                .map(|_| {
                    Circle::new(
                        Point2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0)),
                        0.06,
                    )
                })
                .collect();
            let pose = Pose2::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-3.0..3.0),
            );
            for f in [&fan, &partial] {
                let mut out = Vec::new();
                f.cast(pose, &[&segments], &circles, 30.0, &mut out);
                for (k, &r) in out.iter().enumerate() {
                    let dir = pose.transform_vector(f.dirs[k]);
                    let o = pose.position();
                    let brute = segments
                        .iter()
                        .filter_map(|s| s.ray_hit(o, dir))
                        .chain(circles.iter().filter_map(|c| c.ray_hit(o, dir)))
                        .fold(f64::INFINITY, f64::min);
                    let brute = if brute > 30.0 { f64::INFINITY } else { brute };
                    assert!(
                        (r == brute) || (r - brute).abs() < 1e-9,
                        "trial {trial} beam {k}: sweep {r} brute {brute}"
                    );
                }
            }
        }
    }
}
