//! LIDAR clustering (§III-B): one scan in, object centroids in ⟨L⟩ out.
//!
//! The scan is walked once in beam order. Invalid returns (NaN, ±inf, outside the range
//! limits) are dropped and counted. Each valid return either joins the segment that the
//! previous valid return belongs to or starts a new one; it joins when at most
//! [`ClusterParams::max_skipped_beams`] beams were dropped in between and the two points
//! are closer than a join distance that grows with the range (neighbouring beams spread
//! out far away). Segments poorer than [`ClusterParams::min_points`] are discarded. When
//! the scan covers the full circle, the last and the first segment are neighbours across
//! the seam and are merged if they touch. Finally two leg-sized clusters that are close in
//! scan order and closer than a body width are merged into one person candidate, and an
//! object with something nearer right beside an outer edge is marked partly hidden.
//!
//! ```text
//!  beams  ─────────────────────────────────────────────▶ (scan order)
//!  points ··· ····  ·····         ···    ··     ············
//!         └─┘ └──┘  └───┘         └─┘    └┘     └──────────┘
//!  clusters  0    1      2          3   (poor: dropped)  4
//!  objects   [0]  [1 + 2 legs]     [3]                   [4]
//! ```
//!
//! Everything is O(n) in the number of beams: one pass for the segments, one pass over the
//! (far fewer) clusters for the legs, where each cluster looks only at
//! [`ClusterParams::leg_search_window`] neighbours ahead. Clustering is stateless between
//! scans; [`LaserClusterer`] keeps only a cache of beam directions (rebuilt whenever the
//! beam count or angles change) and the last beam count, so that a change is reported as a
//! warning rather than silently accepted.
//!
//! ```
//! use footsteps_core::{LaserScan, Timestamp};
//! use footsteps_estimation::cluster::{ClusterParams, LaserClusterer};
//!
//! // Five beams 1° apart: a post 2 m ahead (three returns), a dropout, and nothing.
//! let scan = LaserScan {
//!     stamp: Timestamp::ZERO,
//!     angle_min: -0.0349,
//!     angle_increment: 0.01745,
//!     range_min: 0.1,
//!     range_max: 10.0,
//!     ranges: vec![2.0, 2.0, 2.0, f32::NAN, f32::INFINITY],
//! };
//! let mut clusterer = LaserClusterer::new(ClusterParams::default())?;
//! let out = clusterer.cluster(&scan)?;
//! assert_eq!(out.clusters.len(), 1);
//! assert_eq!(out.clusters[0].point_count, 3);
//! assert_eq!(out.warnings.dropped_returns(), 2);
//! assert!((out.clusters[0].centroid_in_lidar.x - 2.0).abs() < 0.01);
//! # Ok::<(), footsteps_estimation::cluster::ClusterError>(())
//! ```

mod legs;
mod occlusion;
mod params;
mod segment;
#[cfg(test)]
mod tests;

pub use params::ClusterParams;

use footsteps_core::{BeamDirections, LaserScan, MessageError, Point2, Timestamp};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a scan could not be clustered at all (bad returns inside a good scan are only
/// counted in [`ClusterWarnings`]).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ClusterError {
    /// The scan's header is inconsistent (non-finite angles, bad range limits…).
    #[error("invalid laser scan at {stamp}: {source}")]
    InvalidScan {
        /// The scan's time.
        stamp: Timestamp,
        /// What is wrong with it.
        source: MessageError,
    },
    /// A clustering parameter is outside its domain.
    #[error("invalid cluster parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// The field of [`ClusterParams`].
        field: &'static str,
        /// Its value.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
}

/// One group of consecutive returns, in ⟨L⟩.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cluster {
    /// Mean of the returns (m, ⟨L⟩).
    pub centroid_in_lidar: Point2,
    /// Distance from the first to the last return (m): the object's apparent width.
    pub width_m: f64,
    /// Lower-left corner of the axis-aligned bounding box of the returns (m, ⟨L⟩).
    pub bounds_min_in_lidar: Point2,
    /// Upper-right corner of the axis-aligned bounding box (m, ⟨L⟩).
    pub bounds_max_in_lidar: Point2,
    /// Number of returns (the cluster's richness).
    pub point_count: usize,
    /// Beam index of the first return. Larger than `last_beam` when the cluster
    /// crosses the seam of a full-circle scan.
    pub first_beam: usize,
    /// Beam index of the last return.
    pub last_beam: usize,
}

impl Cluster {
    /// The diagonal of the bounding box (m), an orientation-free size.
    pub fn extent_m(&self) -> f64 {
        self.bounds_max_in_lidar.distance(self.bounds_min_in_lidar)
    }

    /// Distance from the LIDAR to the centroid (m).
    pub fn range_m(&self) -> f64 {
        self.centroid_in_lidar.norm()
    }

    /// Bearing of the centroid (rad, ⟨L⟩).
    pub fn bearing(&self) -> f64 {
        self.centroid_in_lidar.angle()
    }
}

/// What an [`Object`] was made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectKind {
    /// Two leg-sized clusters within a body width: one person.
    LegPair,
    /// One cluster on its own (a person whose legs fused, a single visible leg, clutter).
    Single,
}

/// An object: a person candidate or any other thing, in ⟨L⟩. Each raw cluster belongs to
/// exactly one object.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Object {
    /// The object's centre (m, ⟨L⟩): the midpoint of the two leg centroids for a pair (not
    /// point-weighted: the nearer leg has more returns), the cluster centroid otherwise.
    pub centroid_in_lidar: Point2,
    /// Width (m): the first-to-last chord of a single cluster; for a pair the diagonal of
    /// the bounding box around both legs.
    pub width_m: f64,
    /// Returns in the object.
    pub point_count: usize,
    /// How the object was formed.
    pub kind: ObjectKind,
    /// Index of the (first) cluster in [`ClusterOutput::clusters`].
    pub first_cluster: usize,
    /// Index of the second leg for a [`ObjectKind::LegPair`].
    pub second_cluster: Option<usize>,
    /// The centres of a [`ObjectKind::LegPair`]'s two legs (m, ⟨L⟩), first and second
    /// cluster, each placed as `centroid_in_lidar` places a single leg.
    pub leg_centres_in_lidar: Option<[Point2; 2]>,
    /// Whether the object is person-sized: a leg pair, or a single cluster no wider than
    /// [`ClusterParams::max_person_width_m`].
    pub is_person_candidate: bool,
    /// Whether something nearer borders one of the object's outer edges in the scan
    /// ([`ClusterParams::occluder_margin_m`]), so part of it may be hidden and its
    /// centroid off its centre.
    pub partly_hidden: bool,
}

/// Partial failures and notable events of one clustering call.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ClusterWarnings {
    /// NaN ranges (no return).
    pub nan_returns: usize,
    /// ±inf ranges (nothing within range).
    pub infinite_returns: usize,
    /// Finite ranges outside the range limits.
    pub out_of_range_returns: usize,
    /// Segments dropped for having fewer than `min_points` returns.
    pub poor_segments: usize,
    /// Whether the first and last segments were merged across the seam of a 360° scan.
    pub merged_across_seam: bool,
    /// `Some(previous)` when this scan's beam count differs from the previous scan's.
    /// Clustering is stateless, so the scan is clustered normally; the beam-direction cache
    /// is rebuilt.
    pub beam_count_changed_from: Option<usize>,
}

impl ClusterWarnings {
    /// All dropped returns (NaN, inf and out of range).
    pub fn dropped_returns(&self) -> usize {
        self.nan_returns + self.infinite_returns + self.out_of_range_returns
    }
}

/// The clustering of one scan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClusterOutput {
    /// The scan's time.
    pub stamp: Timestamp,
    /// Raw clusters in scan order (a seam-crossing cluster comes first).
    pub clusters: Vec<Cluster>,
    /// Objects (leg pairs merged) in scan order of their first cluster.
    pub objects: Vec<Object>,
    /// Counts of what was dropped or noticed.
    pub warnings: ClusterWarnings,
}

impl ClusterOutput {
    /// The person-candidate objects only.
    pub fn person_candidates(&self) -> impl Iterator<Item = &Object> + '_ {
        self.objects.iter().filter(|o| o.is_person_candidate)
    }

    /// Per beam of a scan of `beams` beams, whether its return belongs to an object that is
    /// not a person candidate (wider than a person: a wall, a cupboard), which someone
    /// standing against it would merge into.
    pub fn non_person_beams(&self, beams: usize) -> Vec<bool> {
        let mut out = vec![false; beams];
        for object in self.objects.iter().filter(|o| !o.is_person_candidate) {
            for index in std::iter::once(object.first_cluster).chain(object.second_cluster) {
                let Some(cluster) = self.clusters.get(index) else {
                    continue;
                };
                let span = if cluster.last_beam >= cluster.first_beam {
                    cluster.last_beam - cluster.first_beam + 1
                } else {
                    beams + cluster.last_beam + 1 - cluster.first_beam
                };
                for k in 0..span {
                    if let Some(slot) = out.get_mut((cluster.first_beam + k) % beams.max(1)) {
                        *slot = true;
                    }
                }
            }
        }
        out
    }
}

/// Clusters scans; holds only caches, so results do not depend on earlier scans.
#[derive(Debug, Clone)]
pub struct LaserClusterer {
    params: ClusterParams,
    directions: BeamDirections,
    last_beam_count: Option<usize>,
}

impl LaserClusterer {
    /// A clusterer with checked parameters.
    pub fn new(params: ClusterParams) -> Result<Self, ClusterError> {
        params.validate()?;
        Ok(Self {
            params,
            directions: BeamDirections::new(),
            last_beam_count: None,
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &ClusterParams {
        &self.params
    }

    /// Clusters one scan. An empty or all-invalid scan gives empty lists (with the dropped
    /// returns counted), not an error; only a broken header is an error.
    pub fn cluster(&mut self, scan: &LaserScan) -> Result<ClusterOutput, ClusterError> {
        scan.validate()
            .map_err(|source| ClusterError::InvalidScan {
                stamp: scan.stamp,
                source,
            })?;
        let mut warnings = ClusterWarnings {
            beam_count_changed_from: self
                .last_beam_count
                .filter(|&previous| previous != scan.len()),
            ..ClusterWarnings::default()
        };
        self.last_beam_count = Some(scan.len());
        let directions = self.directions.get(scan);
        let clusters = segment::segment_scan(scan, directions, &self.params, &mut warnings);
        let full_circle = segment::covers_full_circle(scan);
        let mut objects = legs::merge_legs(&clusters, &self.params, full_circle);
        occlusion::mark_partly_hidden(scan, &clusters, &mut objects, &self.params, full_circle);
        Ok(ClusterOutput {
            stamp: scan.stamp,
            clusters,
            objects,
            warnings,
        })
    }
}

/// Clusters one scan with the given parameters (a convenience over [`LaserClusterer`]).
pub fn cluster_scan(
    scan: &LaserScan,
    params: &ClusterParams,
) -> Result<ClusterOutput, ClusterError> {
    LaserClusterer::new(*params)?.cluster(scan)
}
