//! Merging two legs of one person into one object, with a local search among the next
//! few clusters in scan order only.

use super::{Cluster, ClusterParams, Object, ObjectKind};
use footsteps_core::Point2;

/// Where a cluster's object centre lies (m, ⟨L⟩): a leg-sized cluster's centroid moved
/// away from the LIDAR by π/4 of the leg radius (see [`ClusterParams::leg_radius_m`]),
/// anything wider its centroid.
fn object_centre(cluster: &Cluster, is_leg: bool, params: &ClusterParams) -> Point2 {
    let centroid = cluster.centroid_in_lidar;
    let range = centroid.norm();
    if !is_leg || range <= 0.0 {
        return centroid;
    }
    centroid * (1.0 + std::f64::consts::FRAC_PI_4 * params.leg_radius_m / range)
}

/// How many clusters seen far behind a leg the partner search passes over at most.
const SKIPPED_BEHIND_MAX: usize = 4;

/// The nearest unused leg among the `window` clusters after `i` (wrapping around when
/// `wrap`), within the pair distance: `(index, squared distance)`.
fn nearest_partner(
    clusters: &[Cluster],
    is_leg: &[bool],
    used: &[bool],
    i: usize,
    params: &ClusterParams,
    wrap: bool,
) -> Option<(usize, f64)> {
    let n = clusters.len();
    let limit2 = params.max_leg_pair_distance_m * params.max_leg_pair_distance_m;
    let mut best: Option<(usize, f64)> = None;
    let range_i = clusters[i].centroid_in_lidar.norm();
    let mut looked_at = 0;
    // Clusters seen far behind, through the gap between two legs (someone walking
    // towards the robot behind the leader), cannot be a partner and do not use up the
    // window; a bound on all clusters passed keeps the search O(1) per leg.
    for offset in 1..=SKIPPED_BEHIND_MAX + params.leg_search_window {
        if looked_at == params.leg_search_window {
            break;
        }
        let j = if wrap { (i + offset) % n } else { i + offset };
        if j >= n || j == i {
            break;
        }
        let behind = clusters[j].point_count < params.min_points
            && clusters[j].centroid_in_lidar.norm() - range_i > params.max_leg_pair_distance_m;
        if !behind {
            looked_at += 1;
        }
        if behind || used[j] || !is_leg[j] {
            continue;
        }
        let d2 = (clusters[j].centroid_in_lidar - clusters[i].centroid_in_lidar).norm_squared();
        if d2 <= limit2 && best.is_none_or(|(_, b)| d2 < b) {
            best = Some((j, d2));
        }
    }
    best
}

/// Builds the objects of one scan: leg pairs where two leg-sized clusters lie within a
/// body width of each other, single clusters otherwise. A leg pairs with its nearest
/// partner ahead unless that partner has an even nearer partner of its own further ahead
/// (then the partner is left to pair with it).
pub(super) fn merge_legs(clusters: &[Cluster], params: &ClusterParams, wrap: bool) -> Vec<Object> {
    let n = clusters.len();
    let is_leg: Vec<bool> = clusters
        .iter()
        .map(|c| c.width_m <= params.max_leg_width_m)
        .collect();
    let mut used = vec![false; n];
    let mut partner: Vec<Option<usize>> = vec![None; n];
    // A second pass pairs the legs whose preferred partner paired up with someone else:
    // a companion's leg 0.36 m from the leader's rear leg, with the leader's front leg
    // 0.40 m away, would otherwise leave the leader as two single legs, and the track
    // steps from leg to leg towards the companion.
    for _pass in 0..2 {
        for i in 0..n {
            if used[i] || !is_leg[i] {
                continue;
            }
            used[i] = true;
            let Some((j, d2)) = nearest_partner(clusters, &is_leg, &used, i, params, wrap) else {
                used[i] = false;
                continue;
            };
            used[j] = true;
            let better_elsewhere = nearest_partner(clusters, &is_leg, &used, j, params, wrap)
                .is_some_and(|(_, dk)| dk < d2);
            used[j] = false;
            if better_elsewhere {
                used[i] = false;
                continue;
            }
            used[j] = true;
            partner[i] = Some(j);
        }
    }

    let mut absorbed = vec![false; n];
    for j in partner.iter().flatten() {
        absorbed[*j] = true;
    }
    let mut objects = Vec::with_capacity(n);
    for (i, c) in clusters.iter().enumerate() {
        if absorbed[i] {
            continue;
        }
        let object = match partner[i] {
            Some(j) => {
                let d = &clusters[j];
                let across = pair_width(c, d);
                let legs = [
                    object_centre(c, true, params),
                    object_centre(d, true, params),
                ];
                Object {
                    centroid_in_lidar: (legs[0] + legs[1]) * 0.5,
                    width_m: across,
                    point_count: c.point_count + d.point_count,
                    kind: ObjectKind::LegPair,
                    first_cluster: i,
                    second_cluster: Some(j),
                    leg_centres_in_lidar: Some(legs),
                    is_person_candidate: true,
                    partly_hidden: false,
                }
            }
            None => Object {
                centroid_in_lidar: object_centre(c, is_leg[i], params),
                width_m: c.width_m,
                point_count: c.point_count,
                kind: ObjectKind::Single,
                first_cluster: i,
                second_cluster: None,
                leg_centres_in_lidar: None,
                is_person_candidate: c.width_m <= params.max_person_width_m,
                partly_hidden: false,
            },
        };
        objects.push(object);
    }
    objects
}

/// The width across both legs: the diagonal of the union of their bounding boxes.
fn pair_width(a: &Cluster, b: &Cluster) -> f64 {
    let min_x = a.bounds_min_in_lidar.x.min(b.bounds_min_in_lidar.x);
    let min_y = a.bounds_min_in_lidar.y.min(b.bounds_min_in_lidar.y);
    let max_x = a.bounds_max_in_lidar.x.max(b.bounds_max_in_lidar.x);
    let max_y = a.bounds_max_in_lidar.y.max(b.bounds_max_in_lidar.y);
    (max_x - min_x).hypot(max_y - min_y)
}
