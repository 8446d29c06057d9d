use super::FusionError;

/// Thresholds of the fusion state machine ([`super::LeaderFusion`]). Distances are in the
/// LIDAR frame ⟨L⟩ (m), times in seconds. The defaults suit a walking leader (≤ 2 m/s)
/// seen at 5–20 Hz by a 2D LIDAR and a camera whose depth is good to ~10 cm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusionParams {
    /// Consecutive box–cluster agreements needed to elect the leader in Confirming (and to
    /// re-acquire after Lost), default 5. Raise it in crowded starts.
    pub bootstrap_min_matches: usize,
    /// Shortest time (s) the agreements must span, default 0.5. The paper's leader stands
    /// in front for ≈5 s, so even 2 s is safe; shorter starts tracking sooner.
    pub bootstrap_min_duration_s: f64,
    /// Longest time (s) without an agreement before the Confirming count restarts,
    /// default 0.3: long enough to bridge a scan without a camera frame (camera and LIDAR
    /// run at different rates), short enough that a different person is not counted on.
    pub bootstrap_max_gap_s: f64,
    /// Farthest range (m) at which the leader may be elected, default 4.0.
    pub bootstrap_max_range_m: f64,
    /// Farthest range (m) at which a lost leader may be re-acquired, default 8.0: the
    /// leader who walked on while hidden (behind a door, round a corner) waits farther
    /// away than the bootstrap's arm's length; the camera–cluster agreement over
    /// `bootstrap_min_matches` scans still decides.
    pub reacquire_max_range_m: f64,
    /// Half-angle (rad) of the cone in front of the LIDAR where the leader must stand to
    /// be elected, default 0.6 (≈34°, about the camera's half field of view).
    pub bootstrap_half_angle_rad: f64,
    /// Largest distance (m) between the camera's leader point and a cluster for the two
    /// to be the same person, default 0.5: camera depth error plus a body radius.
    pub match_distance_m: f64,
    /// Radius (m) of the association gate around the predicted leader position right
    /// after a match, default 0.45. Lower it in crowds; it must exceed the distance the
    /// leader moves between scans plus the cluster noise.
    pub gate_base_m: f64,
    /// Growth of the gate (m per second without a match), default 0.8: how far the
    /// leader may have strayed from the prediction while unseen.
    pub gate_growth_m_per_s: f64,
    /// Largest gate radius (m), default 1.2. A cluster farther from the prediction is
    /// never taken for the leader, however long it was unseen.
    pub gate_max_m: f64,
    /// A cluster within this distance (m) of the prediction is on the track, default
    /// 0.15: the camera's agreement with another cluster does not override it when that
    /// one is `camera_veto_margin_m` farther from the prediction.
    pub camera_veto_on_track_m: f64,
    /// How much farther (m) from the prediction a camera-agreeing cluster must be than an
    /// on-track one for the on-track cluster to win, default 0.25.
    pub camera_veto_margin_m: f64,
    /// Smallest gate (m) for a camera point alone to count as the leader (CameraOnly),
    /// default 0.8: camera depth is noisier than LIDAR.
    pub camera_gate_m: f64,
    /// Time (s) without any accepted measurement after which the leader is Lost,
    /// default 2.0.
    pub lost_timeout_s: f64,
    /// Fastest plausible leader speed (m/s), default 2.5: caps the velocity estimate.
    pub max_speed_m_s: f64,
    /// Gain of the velocity estimate on the innovation (0–1), default 0.3; higher reacts
    /// faster to turns, lower smooths cluster noise.
    pub velocity_gain: f64,
    /// Weight (0–1) of a camera-only measurement against the prediction, default 0.7
    /// (a LIDAR cluster is taken as is).
    pub camera_only_gain: f64,
    /// Largest distance (m) between the global filter's prior and the FSM's own
    /// prediction for the prior to centre the gate, default 0.8.
    pub prior_agreement_m: f64,
    /// After this long (s) without an accepted measurement, a cluster that enters the
    /// gate is not taken at once but confirmed first, default 0.4. A leader hidden that
    /// long (behind furniture or another person) may reappear anywhere in the grown
    /// gate, and so may the person who hid them: the first cluster to show up is not
    /// necessarily the leader.
    pub reassociation_after_s: f64,
    /// A re-appearing cluster this close (m) to the prediction is taken at once, without
    /// confirmation, default 0.25: the leader came back on course.
    pub reassociation_free_radius_m: f64,
    /// Scans a re-appearing cluster must be seen on, each within `gate_base_m` of the
    /// previous sighting, before its velocity is judged, default 3 (0.15 s at 20 Hz).
    pub reassociation_min_scans: u32,
    /// Shortest time (s) between the first and the latest sighting of a re-appearing
    /// cluster before its velocity is judged, default 0.3. A person stepping out from
    /// behind furniture is seen in part at first, so their centroid slides along the
    /// body by 0.1–0.2 m over the first scans: over 0.1 s that alone reads as 2 m/s,
    /// over 0.3 s as well under the velocity gap.
    pub reassociation_min_span_s: f64,
    /// Largest difference (m/s) between a re-appearing cluster's own velocity and the
    /// track's for it to be taken as the leader, default 1.2. A person crossing or
    /// passing the other way moves at ≈2 m/s relative to the leader; the leader turning
    /// at a corner changes velocity by < 1 m/s within the hidden spell.
    pub reassociation_max_velocity_gap_m_s: f64,
    /// How long (s) a rejected person (an impostor) is remembered, tracked and kept out
    /// of the association after last being seen, default 1.5.
    pub impostor_memory_s: f64,
    /// How long (s) another person in view (a cluster not taken for the leader) is
    /// tracked after last being seen, default 0.3: about one leg swing, so that the
    /// leader's own second leg, were it ever tracked as someone else, is forgotten when
    /// the leader is hidden.
    pub others_memory_s: f64,
    /// Distance (m) from the leader's measurement beyond which a person seen in the same
    /// scan is someone else for sure, default 0.7 (more than a stride, so never the
    /// leader's other leg). Such a person, tracked on without a break, is never taken for
    /// the leader when the leader re-appears after a hidden spell or is re-acquired after
    /// a loss: the leader cannot have been in two places at once.
    pub others_separation_m: f64,
}

impl Default for FusionParams {
    fn default() -> Self {
        Self {
            bootstrap_min_matches: 5,
            bootstrap_min_duration_s: 0.5,
            bootstrap_max_gap_s: 0.3,
            bootstrap_max_range_m: 4.0,
            reacquire_max_range_m: 8.0,
            bootstrap_half_angle_rad: 0.6,
            match_distance_m: 0.5,
            gate_base_m: 0.45,
            gate_growth_m_per_s: 0.8,
            gate_max_m: 1.2,
            camera_veto_on_track_m: 0.15,
            camera_veto_margin_m: 0.25,
            camera_gate_m: 0.8,
            lost_timeout_s: 2.0,
            max_speed_m_s: 2.5,
            velocity_gain: 0.3,
            camera_only_gain: 0.7,
            prior_agreement_m: 0.8,
            reassociation_after_s: 0.4,
            reassociation_free_radius_m: 0.25,
            reassociation_min_scans: 3,
            reassociation_min_span_s: 0.3,
            reassociation_max_velocity_gap_m_s: 1.2,
            impostor_memory_s: 1.5,
            others_memory_s: 0.3,
            others_separation_m: 0.7,
        }
    }
}

impl FusionParams {
    /// Checks every field's domain, naming the first offending one.
    pub fn validate(&self) -> Result<(), FusionError> {
        let positive = [
            ("bootstrap_max_range_m", self.bootstrap_max_range_m),
            ("reacquire_max_range_m", self.reacquire_max_range_m),
            ("bootstrap_half_angle_rad", self.bootstrap_half_angle_rad),
            ("match_distance_m", self.match_distance_m),
            ("gate_base_m", self.gate_base_m),
            ("gate_max_m", self.gate_max_m),
            ("camera_gate_m", self.camera_gate_m),
            ("lost_timeout_s", self.lost_timeout_s),
            ("max_speed_m_s", self.max_speed_m_s),
            ("prior_agreement_m", self.prior_agreement_m),
            (
                "reassociation_max_velocity_gap_m_s",
                self.reassociation_max_velocity_gap_m_s,
            ),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(FusionError::InvalidParameter { name, value });
            }
        }
        for (name, value) in [
            ("bootstrap_min_duration_s", self.bootstrap_min_duration_s),
            ("bootstrap_max_gap_s", self.bootstrap_max_gap_s),
            ("gate_growth_m_per_s", self.gate_growth_m_per_s),
            ("reassociation_after_s", self.reassociation_after_s),
            ("reassociation_min_span_s", self.reassociation_min_span_s),
            (
                "reassociation_free_radius_m",
                self.reassociation_free_radius_m,
            ),
            ("impostor_memory_s", self.impostor_memory_s),
            ("others_memory_s", self.others_memory_s),
            ("others_separation_m", self.others_separation_m),
            ("camera_veto_on_track_m", self.camera_veto_on_track_m),
            ("camera_veto_margin_m", self.camera_veto_margin_m),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(FusionError::InvalidParameter { name, value });
            }
        }
        for (name, value) in [
            ("velocity_gain", self.velocity_gain),
            ("camera_only_gain", self.camera_only_gain),
        ] {
            if !(0.0..=1.0).contains(&value) {
                return Err(FusionError::InvalidParameter { name, value });
            }
        }
        if self.gate_max_m < self.gate_base_m {
            return Err(FusionError::InvalidParameter {
                name: "gate_max_m",
                value: self.gate_max_m,
            });
        }
        if self.bootstrap_min_matches == 0 {
            return Err(FusionError::InvalidParameter {
                name: "bootstrap_min_matches",
                value: 0.0,
            });
        }
        Ok(())
    }
}
