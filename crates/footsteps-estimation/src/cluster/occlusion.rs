//! Which objects something nearer partly hides. A person stepping out from behind a
//! table is seen in part at first: the returns of the hidden side are missing, so the
//! centroid sits off the body and slides as more of it comes into view. Such a centroid
//! is a poor position and a worse velocity, and the fusion must know it.

use super::{Cluster, ClusterParams, Object};
use footsteps_core::LaserScan;

/// Sets [`Object::partly_hidden`] on every object one of whose outer edges borders a
/// valid return (within [`ClusterParams::occluder_beams`] beams) nearer by more than
/// [`ClusterParams::occluder_margin_m`].
pub(super) fn mark_partly_hidden(
    scan: &LaserScan,
    clusters: &[Cluster],
    objects: &mut [Object],
    params: &ClusterParams,
    full_circle: bool,
) {
    if params.occluder_beams == 0 {
        return;
    }
    for object in objects.iter_mut() {
        let first = &clusters[object.first_cluster];
        // The merger pairs a cluster with one ahead of it in scan order, so the pair
        // spans from the first cluster's first return to the second's last.
        let last = object.second_cluster.map_or(first, |j| &clusters[j]);
        object.partly_hidden = nearer_beside(scan, first.first_beam, -1, params, full_circle)
            || nearer_beside(scan, last.last_beam, 1, params, full_circle);
    }
}

/// Whether a return within `occluder_beams` beams past `edge` (stepping by `direction`)
/// is nearer than the edge's return by more than the margin.
fn nearer_beside(
    scan: &LaserScan,
    edge: usize,
    direction: isize,
    params: &ClusterParams,
    full_circle: bool,
) -> bool {
    let n = scan.len() as isize;
    let Some(&edge_range) = scan.ranges.get(edge) else {
        return false;
    };
    let limit = f64::from(edge_range) - params.occluder_margin_m;
    let lo = scan.range_min.max(params.min_range_m);
    (1..=params.occluder_beams as isize).any(|k| {
        let mut beam = edge as isize + direction * k;
        if full_circle {
            beam = beam.rem_euclid(n);
        } else if !(0..n).contains(&beam) {
            return false;
        }
        let range = f64::from(scan.ranges[beam as usize]);
        // NaN and inf compare false: no return is nothing in front.
        range.is_finite() && range >= lo && range < limit
    })
}
