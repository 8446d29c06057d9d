//! The single pass over the beams that groups valid returns into segments.

use super::{Cluster, ClusterParams, ClusterWarnings};
use footsteps_core::{LaserScan, Point2};
use std::f64::consts::TAU;

/// Whether the beam after the last one is the first one again (a 360° scanner).
pub(super) fn covers_full_circle(scan: &LaserScan) -> bool {
    let step = scan.angle_increment.abs();
    scan.len() >= 3 && scan.len() as f64 * step >= TAU - 0.5 * step
}

/// A segment being grown.
#[derive(Debug, Clone, Copy)]
struct Segment {
    first_beam: usize,
    last_beam: usize,
    first_point: Point2,
    last_point: Point2,
    last_range: f64,
    first_range: f64,
    sum: Point2,
    min: Point2,
    max: Point2,
    count: usize,
}

impl Segment {
    fn start(beam: usize, point: Point2, range: f64) -> Self {
        Self {
            first_beam: beam,
            last_beam: beam,
            first_point: point,
            last_point: point,
            last_range: range,
            first_range: range,
            sum: point,
            min: point,
            max: point,
            count: 1,
        }
    }

    fn push(&mut self, beam: usize, point: Point2, range: f64) {
        self.last_beam = beam;
        self.last_point = point;
        self.last_range = range;
        self.absorb_stats(point, 1);
        self.widen(point, point);
    }

    fn absorb_stats(&mut self, sum: Point2, count: usize) {
        self.sum = self.sum + sum;
        self.count += count;
    }

    fn widen(&mut self, min: Point2, max: Point2) {
        self.min = Point2::new(self.min.x.min(min.x), self.min.y.min(min.y));
        self.max = Point2::new(self.max.x.max(max.x), self.max.y.max(max.y));
    }

    /// Appends `next`, which follows `self` in scan order (across the seam for wrap).
    fn append(&mut self, next: &Segment) {
        self.last_beam = next.last_beam;
        self.last_point = next.last_point;
        self.last_range = next.last_range;
        self.absorb_stats(next.sum, next.count);
        self.widen(next.min, next.max);
    }

    fn into_cluster(self) -> Cluster {
        let n = self.count as f64;
        Cluster {
            centroid_in_lidar: self.sum * (1.0 / n),
            width_m: self.first_point.distance(self.last_point),
            bounds_min_in_lidar: self.min,
            bounds_max_in_lidar: self.max,
            point_count: self.count,
            first_beam: self.first_beam,
            last_beam: self.last_beam,
        }
    }
}

/// Whether a return at `point` (range `range`), `skipped` dropped beams after the
/// segment's last return, belongs to the segment.
fn joins(
    params: &ClusterParams,
    step: f64,
    last: Point2,
    last_range: f64,
    point: Point2,
    range: f64,
    skipped: usize,
) -> bool {
    if skipped > params.max_skipped_beams {
        return false;
    }
    let arc = last_range.min(range) * step * (skipped as f64 + 1.0);
    let limit = params.join_distance_m + params.join_range_factor * arc;
    (point - last).norm_squared() <= limit * limit
}

/// Groups the valid returns of `scan` into clusters rich enough to keep, counting what
/// was dropped into `warnings`.
pub(super) fn segment_scan(
    scan: &LaserScan,
    directions: &[Point2],
    params: &ClusterParams,
    warnings: &mut ClusterWarnings,
) -> Vec<Cluster> {
    let lo = scan.range_min.max(params.min_range_m);
    let hi = scan.range_max.min(params.max_range_m);
    let step = scan.angle_increment.abs();
    let mut segments: Vec<Segment> = Vec::new();
    let mut current: Option<Segment> = None;
    for (beam, (&r, &dir)) in scan.ranges.iter().zip(directions).enumerate() {
        if r.is_nan() {
            warnings.nan_returns += 1;
            continue;
        }
        if r.is_infinite() {
            warnings.infinite_returns += 1;
            continue;
        }
        let range = f64::from(r);
        if range < lo || range > hi {
            warnings.out_of_range_returns += 1;
            continue;
        }
        let point = dir * range;
        match current.as_mut() {
            Some(seg)
                if joins(
                    params,
                    step,
                    seg.last_point,
                    seg.last_range,
                    point,
                    range,
                    beam - seg.last_beam - 1,
                ) =>
            {
                seg.push(beam, point, range);
            }
            _ => {
                if let Some(done) = current.take() {
                    segments.push(done);
                }
                current = Some(Segment::start(beam, point, range));
            }
        }
    }
    segments.extend(current);

    // Across the seam of a full-circle scan the last segment continues into the first.
    if covers_full_circle(scan) && segments.len() >= 2 {
        let first = segments[0];
        let last = segments[segments.len() - 1];
        let skipped = (scan.len() - 1 - last.last_beam) + first.first_beam;
        if joins(
            params,
            step,
            last.last_point,
            last.last_range,
            first.first_point,
            first.first_range,
            skipped,
        ) {
            let mut merged = last;
            merged.append(&first);
            segments[0] = merged;
            segments.pop();
            warnings.merged_across_seam = true;
        }
    }

    let mut clusters = Vec::with_capacity(segments.len());
    for seg in segments {
        let range = 0.5 * (seg.first_range + seg.last_range);
        let needed = if range >= params.far_range_m {
            params.far_min_points.min(params.min_points)
        } else {
            params.min_points
        };
        if seg.count >= needed {
            clusters.push(seg.into_cluster());
        } else {
            warnings.poor_segments += 1;
        }
    }
    clusters
}
