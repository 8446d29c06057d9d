//! Beam directions cached across scans: a fixed LIDAR sends the same angles every time, so
//! projecting its returns needs no trigonometry after the first scan.

use super::scan::LaserScan;
use crate::Point2;

/// The unit vector of every beam of the last scan geometry seen, rebuilt only when the
/// beam count or the angles change.
#[derive(Debug, Clone, Default)]
pub struct BeamDirections {
    key: Option<(usize, u64, u64)>,
    directions: Vec<Point2>,
}

impl BeamDirections {
    /// An empty cache (filled by the first scan).
    pub fn new() -> Self {
        Self::default()
    }

    /// The unit vector of each beam of `scan`, in beam order.
    pub fn get(&mut self, scan: &LaserScan) -> &[Point2] {
        let key = (
            scan.len(),
            scan.angle_min.to_bits(),
            scan.angle_increment.to_bits(),
        );
        if self.key != Some(key) {
            self.directions.clear();
            self.directions
                .extend((0..scan.len()).map(|i| Point2::from_angle(scan.angle(i))));
            self.key = Some(key);
        }
        &self.directions
    }

    /// The valid returns of `scan` as `(beam index, point in ⟨L⟩)`, in beam order:
    /// bit for bit what [`LaserScan::valid_points`] gives.
    pub fn valid_points<'a>(
        &'a mut self,
        scan: &'a LaserScan,
    ) -> impl Iterator<Item = (usize, Point2)> + 'a {
        self.get(scan);
        scan.ranges
            .iter()
            .zip(&self.directions)
            .enumerate()
            .filter(|(_, (r, _))| scan.is_valid_range(**r))
            .map(|(i, (&r, d))| (i, Point2::new(r as f64 * d.x, r as f64 * d.y)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Timestamp;

    fn scan(angle_min: f64, count: usize) -> LaserScan {
        LaserScan {
            stamp: Timestamp::ZERO,
            angle_min,
            angle_increment: 0.0052,
            range_min: 0.1,
            range_max: 12.0,
            ranges: (0..count)
                .map(|i| match i % 7 {
                    0 => f32::NAN,
                    1 => f32::INFINITY,
                    2 => 0.05,
                    _ => 0.3 + i as f32 * 0.01,
                })
                .collect(),
        }
    }

    #[test]
    fn cached_points_equal_the_scans_own_bit_for_bit_across_geometry_changes() {
        let mut cache = BeamDirections::new();
        for s in [
            scan(-3.1, 1200),
            scan(-3.1, 1200),
            scan(-2.0, 768),
            scan(-3.1, 1200),
        ] {
            let cached: Vec<(usize, Point2)> = cache.valid_points(&s).collect();
            let direct: Vec<(usize, Point2)> = s.valid_points().collect();
            assert_eq!(cached.len(), direct.len());
            for (a, b) in cached.iter().zip(&direct) {
                assert_eq!(a.0, b.0);
                assert_eq!(a.1.x.to_bits(), b.1.x.to_bits());
                assert_eq!(a.1.y.to_bits(), b.1.y.to_bits());
            }
        }
    }
}
