use crate::{MessageError, Point2, Timestamp};
use serde::{Deserialize, Serialize};

/// One revolution of a 2D LIDAR, as `sensor_msgs/LaserScan`.
///
/// Beam `i` points at `angle_min + i·angle_increment` in the LIDAR frame ⟨L⟩. A range is
/// *valid* only when finite and within `[range_min, range_max]`: NaN means no return
/// (dropout), +inf means nothing within range, and values outside the limits are junk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LaserScan {
    /// Time of the scan (the first beam).
    pub stamp: Timestamp,
    /// Angle of the first beam (rad).
    pub angle_min: f64,
    /// Angle between beams (rad), positive for a counter-clockwise sweep.
    pub angle_increment: f64,
    /// Closest valid range (m).
    pub range_min: f64,
    /// Farthest valid range (m).
    pub range_max: f64,
    /// Ranges (m), one per beam.
    pub ranges: Vec<f32>,
}

impl LaserScan {
    /// Number of beams.
    pub fn len(&self) -> usize {
        self.ranges.len()
    }

    /// Whether the scan has no beams.
    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }

    /// Angle of beam `i` (rad).
    pub fn angle(&self, i: usize) -> f64 {
        self.angle_min + i as f64 * self.angle_increment
    }

    /// Whether a range value is a real return.
    pub fn is_valid_range(&self, range: f32) -> bool {
        range.is_finite() && (range as f64) >= self.range_min && (range as f64) <= self.range_max
    }

    /// Valid returns as `(beam index, point in ⟨L⟩)`, in beam order.
    pub fn valid_points(&self) -> impl Iterator<Item = (usize, Point2)> + '_ {
        self.ranges
            .iter()
            .enumerate()
            .filter(|(_, r)| self.is_valid_range(**r))
            .map(|(i, &r)| {
                let (sin, cos) = self.angle(i).sin_cos();
                (i, Point2::new(r as f64 * cos, r as f64 * sin))
            })
    }

    /// Checks the header fields (the ranges themselves may hold NaN/inf: they mean
    /// "no return" and are filtered by [`LaserScan::valid_points`]).
    pub fn validate(&self) -> Result<(), MessageError> {
        let m = "LaserScan";
        for (field, value) in [
            ("angle_min", self.angle_min),
            ("angle_increment", self.angle_increment),
            ("range_min", self.range_min),
            ("range_max", self.range_max),
        ] {
            if !value.is_finite() {
                return Err(MessageError::invalid(m, field, value, "must be finite"));
            }
        }
        if self.angle_increment == 0.0 && self.ranges.len() > 1 {
            return Err(MessageError::invalid(
                m,
                "angle_increment",
                0.0,
                "must be non-zero for more than one beam",
            ));
        }
        if self.range_min < 0.0 || self.range_max <= self.range_min {
            return Err(MessageError::invalid(
                m,
                "range_max",
                self.range_max,
                "must exceed range_min, which must be non-negative",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan(ranges: Vec<f32>) -> LaserScan {
        LaserScan {
            stamp: Timestamp::ZERO,
            angle_min: -std::f64::consts::FRAC_PI_2,
            angle_increment: std::f64::consts::FRAC_PI_2,
            range_min: 0.15,
            range_max: 40.0,
            ranges,
        }
    }

    #[test]
    fn invalid_ranges_are_skipped_and_valid_ones_placed_by_angle() {
        let s = scan(vec![1.0, f32::NAN, f32::INFINITY, 0.1, 2.0]);
        let points: Vec<_> = s.valid_points().collect();
        assert_eq!(points.len(), 2);
        assert_eq!(points[0].0, 0);
        assert!(points[0].1.distance(Point2::new(0.0, -1.0)) < 1e-9);
        assert_eq!(points[1].0, 4);
        assert!(points[1].1.distance(Point2::new(0.0, -2.0)) < 1e-6);
    }

    #[test]
    fn bad_headers_name_their_field() {
        let mut s = scan(vec![1.0, 1.0]);
        s.angle_increment = f64::NAN;
        let err = s.validate().unwrap_err().to_string();
        assert!(err.contains("angle_increment"), "{err}");
        let mut s = scan(vec![1.0]);
        s.range_max = 0.1;
        assert!(s.validate().unwrap_err().to_string().contains("range_max"));
    }
}
