use serde::{Deserialize, Serialize};

use super::ClusterError;

/// Tuning of [`super::LaserClusterer`]. The defaults suit both an RPLidar A3 (0.3° beams,
/// 25 m) and the real bag's LIDAR (768 beams over ±2.36 rad, 11 m), for people at 0.5–8 m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ClusterParams {
    /// Largest distance (m) between two consecutive returns of one object when no beam
    /// lies between them. Default 0.10 m. Raise it when objects break up into pieces;
    /// lower it when a leg fuses with the wall behind it.
    pub join_distance_m: f64,
    /// Extra join distance per unit of arc between the two returns, as a multiple of
    /// `range · |angle_increment| · (skipped + 1)`. Default 1.5. Far away the spacing of
    /// neighbouring returns grows with the range, so a fixed threshold alone would split
    /// distant objects; 0 disables the growth.
    pub join_range_factor: f64,
    /// How many invalid (dropped) beams may lie inside one object. Default 3. Raise it for
    /// sensors with many dropouts on dark clothing.
    pub max_skipped_beams: usize,
    /// Minimum richness: the fewest returns a cluster must have to be kept. Default 3.
    /// A 12 cm leg at 8 m spans about 2.5 beams of 0.3°, so higher values lose far legs.
    pub min_points: usize,
    /// Beyond this range (m) a cluster needs only `far_min_points` returns. Default 7.5 m:
    /// from there on a 12 cm leg spans fewer than 3 beams of 0.3°, and a walking leader's
    /// legs, dropped as too poor, leave only the scans where they happen to merge into one
    /// cluster, bodily ±0.1 m off to one side (the leader of `f_too_fast`, 9–12 m ahead,
    /// was lost on 40 % of its scans there).
    pub far_range_m: f64,
    /// The fewest returns kept from a cluster beyond `far_range_m`. Default 2.
    pub far_min_points: usize,
    /// Optional lower range limit (m) on top of the scan's own `range_min`. Default 0.0.
    pub min_range_m: f64,
    /// Optional upper range limit (m) on top of the scan's own `range_max`. Default
    /// infinity (use the scan's limit).
    pub max_range_m: f64,
    /// Widest cluster (m, first-to-last return) that may be a leg. Default 0.30 m.
    pub max_leg_width_m: f64,
    /// Radius (m) of a leg at the LIDAR's height, by which a leg's centre is put behind
    /// the mean of its returns. Default 0: the mean is taken as the centre. The LIDAR sees
    /// only the near half of a leg, with returns evenly spread across it, so their mean
    /// lies π/4 of the radius in front of the leg's centre (4.7 cm for a 0.06 m shin, at
    /// every range), towards the robot, which is the inside of every corner the robot
    /// follows the leader round. 0.06 halves the corner error of the simulated scenarios
    /// with geometric recognition, but with the CNN recogniser it left more lab runs
    /// outside the bars (docs/EVALUATION.md), so it is not on by default.
    pub leg_radius_m: f64,
    /// Largest distance (m) between two leg centroids that are merged into one person
    /// (the body width plus a stride). Default 0.55 m.
    pub max_leg_pair_distance_m: f64,
    /// Widest single cluster (m) still reported as a person candidate (a person whose legs
    /// fuse into one segment, or a person in a long coat). Default 0.80 m.
    pub max_person_width_m: f64,
    /// How many clusters ahead in scan order the leg merger looks for a partner. Default 2
    /// (one small clutter cluster may lie between two legs). Keeps merging O(n).
    pub leg_search_window: usize,
    /// How many beams beside an object's outer edges are looked at for something in
    /// front of it. Default 2; 0 never marks an object [`super::Object::partly_hidden`].
    pub occluder_beams: usize,
    /// A return beside an object's edge that is nearer than the edge's return by more
    /// than this (m) hides part of the object. Default 0.2 m: well above the depth of a
    /// leg or a body, so a person's own legs or a wall behind them never count.
    pub occluder_margin_m: f64,
}

impl Default for ClusterParams {
    fn default() -> Self {
        Self {
            join_distance_m: 0.10,
            join_range_factor: 1.5,
            max_skipped_beams: 3,
            min_points: 3,
            far_range_m: 7.5,
            far_min_points: 2,
            min_range_m: 0.0,
            max_range_m: f64::INFINITY,
            max_leg_width_m: 0.30,
            leg_radius_m: 0.0,
            max_leg_pair_distance_m: 0.55,
            max_person_width_m: 0.80,
            leg_search_window: 2,
            occluder_beams: 2,
            occluder_margin_m: 0.2,
        }
    }
}

impl ClusterParams {
    /// Checks every field's domain, naming the first offending field.
    pub fn validate(&self) -> Result<(), ClusterError> {
        let positive = [
            ("join_distance_m", self.join_distance_m),
            ("max_leg_width_m", self.max_leg_width_m),
            ("max_leg_pair_distance_m", self.max_leg_pair_distance_m),
            ("max_person_width_m", self.max_person_width_m),
            ("occluder_margin_m", self.occluder_margin_m),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(ClusterError::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite and positive",
                });
            }
        }
        if !(self.join_range_factor.is_finite() && self.join_range_factor >= 0.0) {
            return Err(ClusterError::InvalidParameter {
                field: "join_range_factor",
                value: self.join_range_factor,
                reason: "must be finite and non-negative",
            });
        }
        if !(self.leg_radius_m.is_finite()
            && self.leg_radius_m >= 0.0
            && 2.0 * self.leg_radius_m <= self.max_leg_width_m)
        {
            return Err(ClusterError::InvalidParameter {
                field: "leg_radius_m",
                value: self.leg_radius_m,
                reason: "must be finite, non-negative and at most half of max_leg_width_m",
            });
        }
        if self.far_min_points == 0 {
            return Err(ClusterError::InvalidParameter {
                field: "far_min_points",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        if self.far_range_m.is_nan() || self.far_range_m <= 0.0 {
            return Err(ClusterError::InvalidParameter {
                field: "far_range_m",
                value: self.far_range_m,
                reason: "must be positive (infinity: never)",
            });
        }
        if !(self.min_range_m.is_finite() && self.min_range_m >= 0.0) {
            return Err(ClusterError::InvalidParameter {
                field: "min_range_m",
                value: self.min_range_m,
                reason: "must be finite and non-negative",
            });
        }
        if self.max_range_m.is_nan() || self.max_range_m <= self.min_range_m {
            return Err(ClusterError::InvalidParameter {
                field: "max_range_m",
                value: self.max_range_m,
                reason: "must exceed min_range_m",
            });
        }
        if self.min_points == 0 {
            return Err(ClusterError::InvalidParameter {
                field: "min_points",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(())
    }
}
