//! The parameters of the people tracker, in one struct with its checks.

use super::TrackerError;

/// Every knob of [`super::PeopleTracker`]. Distances in metres, times in seconds,
/// densities per square metre of floor. The defaults suit people walking (≤ 2 m/s) seen by
/// a 2D LIDAR at 10–20 Hz and an RGB-D camera whose depth is good to ~10 cm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeopleTrackerParams {
    /// Power spectral density of each track's white acceleration noise, per axis
    /// (m²/s³), default 1.0: a person changes speed by about √(q·t) m/s in t seconds, and
    /// people stop, start and turn within a second.
    pub acceleration_psd_m2_s3: f64,
    /// Standard deviation (m/s) of a new track's unknown velocity, default 1.0.
    pub initial_speed_sigma_m_s: f64,
    /// Standard deviation (m) of a leg pair's centre as a person's position, default 0.06.
    pub lidar_pair_sigma_m: f64,
    /// Standard deviation (m) of a single cluster's centroid as a person's position,
    /// default 0.12: it may be one leg, up to ±0.17 m from the centre mid-stride.
    pub lidar_single_sigma_m: f64,
    /// Growth of the LIDAR's position noise with range (m per m), default 0.005.
    pub lidar_sigma_per_m: f64,
    /// Standard deviation (m) of a partly hidden cluster's centroid, default 0.2: only part
    /// of the body shows and its centroid slides along it.
    pub partly_hidden_sigma_m: f64,
    /// Standard deviation (m) of a camera point along the ray, at zero depth, default 0.15
    /// (the body's depth and the depth camera's bias).
    pub camera_along_sigma_m: f64,
    /// Growth of the camera point's along-ray noise with the square of the depth (m per
    /// m²), default 0.01: stereo depth noise grows with z².
    pub camera_along_sigma_per_m2: f64,
    /// Standard deviation (m) of a camera point across the ray, default 0.1 (the box
    /// centre against the body's centre).
    pub camera_across_sigma_m: f64,
    /// Probability that a person in full view is among the LIDAR's candidates, default 0.8.
    pub detection_probability: f64,
    /// Probability that a person hidden behind something nearer is, default 0.05.
    pub occluded_detection_probability: f64,
    /// Probability that a person against something bigger (merged into it in the scan), or
    /// where the beams across them came back without an echo, is, default 0.2.
    pub merged_detection_probability: f64,
    /// Beyond this range (m) detection is poorer (legs span few beams), default 7.5.
    pub reliable_range_m: f64,
    /// Detection probability beyond `reliable_range_m`, default 0.5.
    pub far_detection_probability: f64,
    /// Something this much nearer (m) than a track in the beams its body spans hides it,
    /// default 0.3.
    pub occlusion_margin_m: f64,
    /// Body radius (m) used for the beams a person spans, default 0.25.
    pub body_radius_m: f64,
    /// Density of people newly coming into view, per m² and scan, default 0.003.
    pub new_person_density_per_m2: f64,
    /// Density of person-like clutter (furniture legs, noise), per m² and scan,
    /// default 0.01.
    pub clutter_density_per_m2: f64,
    /// Squared Mahalanobis distance beyond which a detection is not a track's, default
    /// 13.8 (99.9 % of a 2-D Gaussian).
    pub gate_mahalanobis_sq: f64,
    /// Two people's centres are never closer than this (m), default 0.4: a detection this
    /// near a track that was just updated is that person's (a leg, a half body), never a
    /// new person, and it is the layout two confirmed tracks are tested against when
    /// they may be one person.
    pub min_person_separation_m: f64,
    /// Evidence (nats, summed over scans) that two confirmed tracks are one person at
    /// which they merge, default 3.0 (ln 20: 95 % at even prior odds).
    pub merge_log_odds: f64,
    /// Track score (log-likelihood ratio of person against clutter) at which a tentative
    /// track is confirmed, default 6.9 (ln 1000); at least two scans are needed whatever
    /// the score.
    pub confirm_score: f64,
    /// A track whose score falls this far below its best is deleted, default 8.0.
    pub delete_score_drop: f64,
    /// Highest score kept (a long-lived track forgets old evidence), default 40.
    pub max_score: f64,
    /// A track whose position standard deviation grows past this (m) has lost its
    /// person and is deleted, default 1.2.
    pub max_position_sigma_m: f64,
    /// An unseen leader track is followed (`Coasting`) while its position standard
    /// deviation is at most this (m), default 0.5, the world filter's fault bound: beyond
    /// it the prediction is no longer usable as the leader's footsteps, and the leader
    /// is `Lost` to the follower while the track lives on.
    pub leader_usable_sigma_m: f64,
    /// Most tracks kept; the weakest tentative ones give way, default 64.
    pub max_tracks: usize,
    /// A track is the leader while its belief is at least this, default 0.5; below it on
    /// every track the leader is lost.
    pub leader_min_belief: f64,
    /// Weight (exponent) of one camera detection's appearance evidence, default 0.5: the
    /// recogniser's errors on consecutive frames of one person are correlated.
    pub appearance_weight: f64,
    /// The recogniser's leader probability is kept within [ε, 1 − ε], default ε = 0.05.
    pub appearance_clamp: f64,
    /// The leader's unseen position stops spreading at this standard deviation (m),
    /// default 4.0.
    pub unseen_leader_max_sigma_m: f64,
    /// Time constant (s) in which an unseen leader asked to wait comes to a stand,
    /// default 0.8: a reaction of 0.3 s and a stop from walking pace.
    pub waiting_stop_s: f64,
    /// Acceleration noise (m²/s³) of a leader waiting unseen, default 0.02: they shuffle
    /// on the spot.
    pub waiting_psd_m2_s3: f64,
    /// Rate (1/s) at which a person switches between walking and standing, default 0.5:
    /// people walk or stand for a few seconds at a time. Standing, a person has no velocity
    /// and shuffles by `waiting_psd_m2_s3`.
    pub mode_switch_rate_per_s: f64,
    /// Scans of camera–track agreement needed to elect the leader in the bootstrap,
    /// default 5.
    pub bootstrap_min_matches: usize,
    /// Shortest time (s) the agreements must span, default 0.5.
    pub bootstrap_min_duration_s: f64,
    /// Longest time (s) without an agreement before the count restarts, default 0.3
    /// (the camera and the LIDAR run at different rates).
    pub bootstrap_max_gap_s: f64,
    /// Farthest range (m) of a leader elected in the bootstrap, default 4.0.
    pub bootstrap_max_range_m: f64,
    /// Half-angle (rad) of the cone in front of the LIDAR where the leader stands to be
    /// elected, default 0.6 (about the camera's half field of view).
    pub bootstrap_half_angle_rad: f64,
    /// Largest distance (m) between the camera's leader point and a track for the two to
    /// agree in the bootstrap, default 0.5.
    pub match_distance_m: f64,
    /// Oldest camera detection (s before the scan) still associated with it, default 0.15.
    pub max_camera_age_s: f64,
}

impl Default for PeopleTrackerParams {
    fn default() -> Self {
        Self {
            acceleration_psd_m2_s3: 1.0,
            initial_speed_sigma_m_s: 1.0,
            lidar_pair_sigma_m: 0.06,
            lidar_single_sigma_m: 0.12,
            lidar_sigma_per_m: 0.005,
            partly_hidden_sigma_m: 0.2,
            camera_along_sigma_m: 0.15,
            camera_along_sigma_per_m2: 0.01,
            camera_across_sigma_m: 0.1,
            detection_probability: 0.8,
            occluded_detection_probability: 0.05,
            merged_detection_probability: 0.2,
            reliable_range_m: 7.5,
            far_detection_probability: 0.5,
            occlusion_margin_m: 0.3,
            body_radius_m: 0.25,
            new_person_density_per_m2: 0.003,
            clutter_density_per_m2: 0.01,
            gate_mahalanobis_sq: 13.8,
            min_person_separation_m: 0.4,
            merge_log_odds: 3.0,
            confirm_score: 6.9,
            delete_score_drop: 8.0,
            max_score: 40.0,
            max_position_sigma_m: 1.2,
            leader_usable_sigma_m: 0.5,
            max_tracks: 64,
            leader_min_belief: 0.5,
            appearance_weight: 0.5,
            appearance_clamp: 0.05,
            unseen_leader_max_sigma_m: 4.0,
            waiting_stop_s: 0.8,
            waiting_psd_m2_s3: 0.02,
            mode_switch_rate_per_s: 0.5,
            bootstrap_min_matches: 5,
            bootstrap_min_duration_s: 0.5,
            bootstrap_max_gap_s: 0.3,
            bootstrap_max_range_m: 4.0,
            bootstrap_half_angle_rad: 0.6,
            match_distance_m: 0.5,
            max_camera_age_s: 0.15,
        }
    }
}

impl PeopleTrackerParams {
    /// Checks every field's domain; the error names the first offending one.
    pub fn validate(&self) -> Result<(), TrackerError> {
        let bad = |name: &'static str, value: f64| TrackerError::InvalidParameter { name, value };
        for (name, v) in [
            ("acceleration_psd_m2_s3", self.acceleration_psd_m2_s3),
            ("initial_speed_sigma_m_s", self.initial_speed_sigma_m_s),
            ("lidar_pair_sigma_m", self.lidar_pair_sigma_m),
            ("lidar_single_sigma_m", self.lidar_single_sigma_m),
            ("partly_hidden_sigma_m", self.partly_hidden_sigma_m),
            ("camera_along_sigma_m", self.camera_along_sigma_m),
            ("camera_across_sigma_m", self.camera_across_sigma_m),
            ("reliable_range_m", self.reliable_range_m),
            ("body_radius_m", self.body_radius_m),
            ("new_person_density_per_m2", self.new_person_density_per_m2),
            ("clutter_density_per_m2", self.clutter_density_per_m2),
            ("gate_mahalanobis_sq", self.gate_mahalanobis_sq),
            ("merge_log_odds", self.merge_log_odds),
            ("delete_score_drop", self.delete_score_drop),
            ("max_score", self.max_score),
            ("max_position_sigma_m", self.max_position_sigma_m),
            ("leader_usable_sigma_m", self.leader_usable_sigma_m),
            ("unseen_leader_max_sigma_m", self.unseen_leader_max_sigma_m),
            ("waiting_stop_s", self.waiting_stop_s),
            ("waiting_psd_m2_s3", self.waiting_psd_m2_s3),
            ("mode_switch_rate_per_s", self.mode_switch_rate_per_s),
            ("bootstrap_min_duration_s", self.bootstrap_min_duration_s),
            ("bootstrap_max_gap_s", self.bootstrap_max_gap_s),
            ("bootstrap_max_range_m", self.bootstrap_max_range_m),
            ("bootstrap_half_angle_rad", self.bootstrap_half_angle_rad),
            ("match_distance_m", self.match_distance_m),
            ("max_camera_age_s", self.max_camera_age_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(name, v));
            }
        }
        for (name, v) in [
            ("lidar_sigma_per_m", self.lidar_sigma_per_m),
            ("camera_along_sigma_per_m2", self.camera_along_sigma_per_m2),
            ("occlusion_margin_m", self.occlusion_margin_m),
            ("min_person_separation_m", self.min_person_separation_m),
            ("confirm_score", self.confirm_score),
            ("appearance_weight", self.appearance_weight),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(name, v));
            }
        }
        for (name, v) in [
            ("detection_probability", self.detection_probability),
            (
                "occluded_detection_probability",
                self.occluded_detection_probability,
            ),
            (
                "merged_detection_probability",
                self.merged_detection_probability,
            ),
            ("far_detection_probability", self.far_detection_probability),
        ] {
            if !(v.is_finite() && v > 0.0 && v < 1.0) {
                return Err(bad(name, v));
            }
        }
        if !(self.leader_min_belief.is_finite()
            && self.leader_min_belief >= 0.5
            && self.leader_min_belief < 1.0)
        {
            // Below one half two tracks could both hold the leader.
            return Err(bad("leader_min_belief", self.leader_min_belief));
        }
        if !(self.appearance_clamp.is_finite()
            && self.appearance_clamp > 0.0
            && self.appearance_clamp < 0.5)
        {
            return Err(bad("appearance_clamp", self.appearance_clamp));
        }
        if self.confirm_score > self.max_score {
            return Err(bad("confirm_score", self.confirm_score));
        }
        if self.bootstrap_min_matches == 0 {
            return Err(bad("bootstrap_min_matches", 0.0));
        }
        if !(1..=4096).contains(&self.max_tracks) {
            return Err(bad("max_tracks", self.max_tracks as f64));
        }
        Ok(())
    }
}
