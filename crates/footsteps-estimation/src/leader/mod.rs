//! The leader in the world (§III-B + §III-D): one [`LeaderTracker`] that a pipeline feeds
//! odometry, scans and the camera's people, and that answers where the leader and everyone
//! else is, in ⟨L⟩ and in ⟨W⟩.
//!
//! ```text
//!  Odometry ──▶ on_odometry ─┐ (pose at the scan's time, extrapolated by the twist)
//!  camera people in ⟨L⟩ ──▶ on_camera_point / on_camera_detections (to the tracker,
//!                            in the odometry frame, kept for the next scan)
//!  LaserScan ──▶ on_scan:
//!      cluster (cluster.rs) ─▶ person candidates in ⟨L_k⟩
//!      localise (MapLocalizer, or dead reckoning) ─▶ world_from_robot
//!      with a map: candidates whose returns lie on its walls (a pillar) are dropped
//!      people tracker (people/) in the odometry frame: every person a track with
//!      velocity and covariance, the leader a belief over them ─▶ the leader track's
//!      measurement and the paper's state
//!      world_from_robot · robot_from_lidar · measurement ─▶ GPB1 update in ⟨W⟩
//!  ◀── LeaderUpdate { state, leader in ⟨L⟩ and ⟨W⟩, velocity, fault, robot pose, people }
//! ```
//!
//! The tracker works in the *odometry* frame (smooth, as the paper's eq. 1); the world
//! filter uses the *localised* pose (drift-free). The filtered world position comes back,
//! predicted to the next stamp, as [`LeaderTracker::prior_in_lidar`] for the vision gate.
//!
//! Before the first odometry message the robot is taken to stand still. While the leader
//! is unseen the world filter only predicts. As long as the tracker still holds a usable
//! prediction of the leader (`Coasting`: its walking/standing model, which knows a leader
//! asked to wait stands, within `leader_usable_sigma_m`), that prediction judges the
//! leader's uncertainty and the world filter's constant-velocity growth raises no fault;
//! once the tracker has lost them, the world filter's fault monitor can stop the robot.
//! When the leader is found again, or measured again after the filter faulted, the filter
//! restarts.

mod people;
#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests;

use crate::cluster::{ClusterError, ClusterOutput, ClusterParams, LaserClusterer, Object};
use crate::filter::{FilterError, LeaderEstimate, LeaderFilter, LeaderFilterParams};
use crate::fusion::{FusionOutput, FusionState, FusionStats};
use crate::localization::{
    LocalizationError, LocalizationStats, LocalizationUpdate, MapLocalizer, SignedDistanceField,
};
use crate::people::{
    CameraDetection, LidarDetection, PeopleInput, PeopleTracker, PeopleTrackerParams, TrackerError,
};
use footsteps_core::{
    LaserScan, MessageError, Odometry, Point2, Pose2, Timestamp, TrackedPerson, unicycle_step,
};
use nalgebra::Matrix2;
use thiserror::Error;

/// Why a tracker call failed; the tracker is unchanged after an error.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LeaderError {
    /// The scan could not be clustered (a broken header).
    #[error(transparent)]
    Cluster(#[from] ClusterError),
    /// A parameter is outside its domain.
    #[error("leader tracker parameter `{name}` has invalid value {value}")]
    InvalidParameter {
        /// The field of [`LeaderTrackerParams`].
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The localiser refused the scan.
    #[error(transparent)]
    Localization(#[from] LocalizationError),
    /// The world filter refused the step.
    #[error(transparent)]
    Filter(#[from] FilterError),
    /// The people tracker refused the step.
    #[error(transparent)]
    People(#[from] TrackerError),
    /// An odometry message breaks its invariants (non-finite pose or twist).
    #[error("invalid odometry: {0}")]
    InvalidOdometry(#[from] MessageError),
    /// A message is older than one already processed on the same input.
    #[error("{input} timestamp went backwards: {current} after {previous}")]
    TimeWentBackwards {
        /// `odometry`, `scan` or `camera`.
        input: &'static str,
        /// The newest stamp seen on that input.
        previous: Timestamp,
        /// The stamp offered now.
        current: Timestamp,
    },
    /// A camera point with a NaN or infinite coordinate.
    #[error("non-finite camera point ({x}, {y})")]
    NonFiniteCamera {
        /// x (m).
        x: f64,
        /// y (m).
        y: f64,
    },
}

/// Parameters of [`LeaderTracker`]: one block per stage plus the glue.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeaderTrackerParams {
    /// LIDAR clustering.
    pub cluster: ClusterParams,
    /// The world filter (GPB1 by default).
    pub filter: LeaderFilterParams,
    /// Standard deviation (m) of a LIDAR leader measurement in ⟨W⟩, default 0.08: leg
    /// pair centroid noise plus the localisation error.
    pub lidar_sigma_m: f64,
    /// Standard deviation (m) of a camera-only leader measurement, default 0.2 (depth).
    pub camera_sigma_m: f64,
    /// Longest extrapolation (s) of the last odometry to a scan's time by its twist,
    /// default 0.2; older odometry is used as it is.
    pub max_odometry_extrapolation_s: f64,
    /// With a map localiser, a person candidate whose returns lie on average within this
    /// distance (m) of the map's walls is the map's own structure (a pillar, a table leg)
    /// and not a person, default 0.06: a leg's surface is rarely this close to a wall,
    /// while returns off a mapped surface sit within the scan noise plus the localisation
    /// error of it. 0 keeps every candidate.
    pub map_structure_distance_m: f64,
    /// The tracker of every person around the robot and its leader belief.
    pub people: PeopleTrackerParams,
}

impl Default for LeaderTrackerParams {
    fn default() -> Self {
        Self {
            cluster: ClusterParams::default(),
            filter: LeaderFilterParams::default(),
            lidar_sigma_m: 0.08,
            camera_sigma_m: 0.2,
            max_odometry_extrapolation_s: 0.2,
            map_structure_distance_m: 0.06,
            people: PeopleTrackerParams::default(),
        }
    }
}

/// Everything one scan produced.
#[derive(Debug, Clone, PartialEq)]
pub struct LeaderUpdate {
    /// The scan's stamp.
    pub stamp: Timestamp,
    /// The leader track's evidence (state, measurement, gate) in ⟨L_k⟩.
    pub fusion: FusionOutput,
    /// Person candidates of this scan (centroids in ⟨L_k⟩).
    pub candidates_in_lidar: Vec<Point2>,
    /// The robot pose used for this scan.
    pub world_from_robot: Pose2,
    /// The localiser's report, when a map localiser is in use.
    pub localization: Option<LocalizationUpdate>,
    /// The accepted measurement mapped to ⟨W⟩.
    pub measurement_in_world: Option<Point2>,
    /// The world filter's estimate after this scan (`None` while it initialises).
    pub estimate: Option<LeaderEstimate>,
    /// Whether the world filter's fault is raised while the tracker has no usable
    /// prediction of the leader (the robot must stop).
    pub fault: bool,
    /// Every confirmed person track in ⟨W⟩ at this scan, the leader's marked.
    pub people: Vec<TrackedPerson>,
}

impl LeaderUpdate {
    /// The filtered leader position in ⟨W⟩, if the filter is running.
    pub fn leader_in_world(&self) -> Option<Point2> {
        self.estimate.as_ref().map(|e| e.position)
    }
}

/// Where the robot pose comes from.
#[derive(Debug, Clone)]
enum PoseSource {
    /// Dead reckoning: `world_from_robot = world_from_odom · odom_from_robot`.
    Odometry { world_from_odom: Pose2 },
    /// Scan-to-map localisation.
    Map(Box<MapLocalizer>),
}

/// Scans, odometry and camera points in; the leader in ⟨L⟩ and ⟨W⟩ out. See the module
/// docs.
#[derive(Debug, Clone)]
pub struct LeaderTracker {
    params: LeaderTrackerParams,
    clusterer: LaserClusterer,
    filter: LeaderFilter,
    pose_source: PoseSource,
    robot_from_lidar: Pose2,
    world_from_robot: Pose2,
    last_odometry: Option<Odometry>,
    /// The odometry pose at the previous scan, for the motion between scans.
    odom_at_last_scan: Option<Pose2>,
    last_scan_stamp: Option<Timestamp>,
    last_camera_stamp: Option<Timestamp>,
    people: PeopleTracker,
    /// The people track marked as the leader's.
    leader_track: Option<u64>,
    /// Whether the leader has been asked to wait (the alarm sounds).
    leader_asked_to_wait: bool,
}

impl LeaderTracker {
    /// A tracker that dead-reckons the robot pose from odometry, starting at
    /// `world_from_robot` when the first odometry message arrives.
    pub fn new(
        params: LeaderTrackerParams,
        robot_from_lidar: Pose2,
        world_from_robot: Pose2,
    ) -> Result<Self, LeaderError> {
        Self::build(
            params,
            robot_from_lidar,
            world_from_robot,
            PoseSource::Odometry {
                world_from_odom: Pose2::IDENTITY,
            },
        )
    }

    /// A tracker that localises the robot against a map with `localizer` (which knows
    /// the LIDAR mount and the start pose).
    pub fn with_localizer(
        params: LeaderTrackerParams,
        robot_from_lidar: Pose2,
        localizer: MapLocalizer,
    ) -> Result<Self, LeaderError> {
        let start = localizer.world_from_robot();
        Self::build(
            params,
            robot_from_lidar,
            start,
            PoseSource::Map(Box::new(localizer)),
        )
    }

    fn build(
        params: LeaderTrackerParams,
        robot_from_lidar: Pose2,
        world_from_robot: Pose2,
        pose_source: PoseSource,
    ) -> Result<Self, LeaderError> {
        for (what, pose) in [
            ("robot_from_lidar", robot_from_lidar),
            ("initial", world_from_robot),
        ] {
            if !pose.is_finite() {
                return Err(LocalizationError::NonFinitePose { what, pose }.into());
            }
        }
        for (name, value) in [
            ("lidar_sigma_m", params.lidar_sigma_m),
            ("camera_sigma_m", params.camera_sigma_m),
            (
                "max_odometry_extrapolation_s",
                params.max_odometry_extrapolation_s,
            ),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(LeaderError::InvalidParameter { name, value });
            }
        }
        let structure = params.map_structure_distance_m;
        if !(structure.is_finite() && structure >= 0.0) {
            return Err(LeaderError::InvalidParameter {
                name: "map_structure_distance_m",
                value: structure,
            });
        }
        Ok(Self {
            params,
            clusterer: LaserClusterer::new(params.cluster)?,
            filter: LeaderFilter::new(params.filter)?,
            pose_source,
            robot_from_lidar,
            world_from_robot,
            last_odometry: None,
            odom_at_last_scan: None,
            last_scan_stamp: None,
            last_camera_stamp: None,
            people: PeopleTracker::new(params.people)?,
            leader_track: None,
            leader_asked_to_wait: false,
        })
    }

    /// The map's distance field when the robot is localised against a map (free space
    /// positive, m; clamped at the localiser's `max_distance_m`).
    pub fn map_field(&self) -> Option<&crate::localization::SignedDistanceField> {
        match &self.pose_source {
            PoseSource::Map(localizer) => Some(localizer.field()),
            PoseSource::Odometry { .. } => None,
        }
    }

    /// The parameters in use.
    pub fn params(&self) -> &LeaderTrackerParams {
        &self.params
    }

    /// The robot pose after the last scan.
    pub fn world_from_robot(&self) -> Pose2 {
        self.world_from_robot
    }

    /// The paper's fusion state, derived from the leader track's evidence.
    pub fn state(&self) -> FusionState {
        self.people.state()
    }

    /// Tells the people tracker whether the leader has been asked to wait (the alarm
    /// sounds and they heed it): unseen, they stand rather than walk on.
    pub fn set_leader_asked_to_wait(&mut self, asked: bool) {
        self.leader_asked_to_wait = asked;
    }

    /// Time per state and other counters.
    pub fn fusion_stats(&self) -> &FusionStats {
        self.people.stats()
    }

    /// The localiser's counters, when a map localiser is in use.
    pub fn localization_stats(&self) -> Option<LocalizationStats> {
        match &self.pose_source {
            PoseSource::Map(l) => Some(l.stats()),
            PoseSource::Odometry { .. } => None,
        }
    }

    /// Elects the leader at a point of the last scan's frame directly (an operator's
    /// choice, or an annotated start; see [`PeopleTracker::start_at`]).
    pub fn start_at(&mut self, point_in_lidar: Point2) -> Result<(), LeaderError> {
        // Before the first scan the point is seen from where odometry puts the robot now,
        // and stamped then, so the track starts in the odometry frame at the right place
        // and time.
        let (stamp, odom) = match (self.last_scan_stamp, &self.last_odometry) {
            (Some(stamp), _) => (stamp, self.odom_at_last_scan.unwrap_or(Pose2::IDENTITY)),
            (None, Some(o)) => (o.stamp, o.pose),
            (None, None) => (Timestamp::ZERO, Pose2::IDENTITY),
        };
        self.people
            .start_at(stamp, odom * self.robot_from_lidar, point_in_lidar)?;
        self.filter.reset();
        Ok(())
    }

    /// Stores a wheel odometry message (it must not be older than the last one).
    pub fn on_odometry(&mut self, odometry: &Odometry) -> Result<(), LeaderError> {
        odometry.validate()?;
        if let Some(last) = self
            .last_odometry
            .as_ref()
            .filter(|l| odometry.stamp < l.stamp)
        {
            return Err(LeaderError::TimeWentBackwards {
                input: "odometry",
                previous: last.stamp,
                current: odometry.stamp,
            });
        }
        // Anchor dead reckoning so that the first odometry pose maps to the start.
        if self.last_odometry.is_none()
            && let PoseSource::Odometry { world_from_odom } = &mut self.pose_source
        {
            *world_from_odom = self.world_from_robot * odometry.pose.inverse();
        }
        self.last_odometry = Some(odometry.clone());
        Ok(())
    }

    /// Gives the people tracker the camera's leader point (box centre + depth, already in
    /// ⟨L⟩, from [`crate::camera`]), the vision stage's choice judged by geometry alone.
    pub fn on_camera_point(
        &mut self,
        stamp: Timestamp,
        point_in_lidar: Point2,
    ) -> Result<(), LeaderError> {
        if !point_in_lidar.is_finite() {
            return Err(LeaderError::NonFiniteCamera {
                x: point_in_lidar.x,
                y: point_in_lidar.y,
            });
        }
        if let Some(previous) = self.last_camera_stamp.filter(|&p| stamp < p) {
            return Err(LeaderError::TimeWentBackwards {
                input: "camera",
                previous,
                current: stamp,
            });
        }
        self.on_camera_detections(
            stamp,
            &[CameraDetection {
                position_in_lidar: point_in_lidar,
                leader_probability: None,
                claims_leader: true,
            }],
        )?;
        self.last_camera_stamp = Some(stamp);
        Ok(())
    }

    /// Gives the people tracker the people the camera saw at `stamp` (box centres at
    /// their depth in ⟨L⟩, with the recogniser's leader probability where it judged
    /// them), seen with the robot where odometry puts it then.
    pub fn on_camera_detections(
        &mut self,
        stamp: Timestamp,
        detections: &[CameraDetection],
    ) -> Result<(), LeaderError> {
        let odom = self.odometry_at(stamp).unwrap_or(Pose2::IDENTITY);
        self.people
            .on_camera(stamp, odom * self.robot_from_lidar, detections)?;
        Ok(())
    }

    /// The world filter's leader position predicted to `stamp`, mapped into the LIDAR
    /// frame at the latest robot pose: the prior for the vision gate. `None` before the
    /// filter runs or when it is faulted.
    pub fn prior_in_lidar(&self, stamp: Timestamp) -> Option<Point2> {
        let p = self.prior_in_world(stamp)?.position;
        Some((self.world_from_robot * self.robot_from_lidar).inverse() * p)
    }

    /// The world filter's estimate predicted to `stamp` (the latest estimate when
    /// `stamp` is not after it); `None` before it runs or when faulted.
    pub fn prior_in_world(&self, stamp: Timestamp) -> Option<LeaderEstimate> {
        if self.filter.is_faulted() {
            return None;
        }
        let last = self.filter.estimate()?;
        if stamp <= last.stamp {
            return Some(*last);
        }
        self.filter.peek(stamp).ok().flatten()
    }

    /// One scan through clustering, localisation, fusion and the world filter.
    pub fn on_scan(&mut self, scan: &LaserScan) -> Result<LeaderUpdate, LeaderError> {
        if let Some(previous) = self.last_scan_stamp.filter(|&p| scan.stamp < p) {
            return Err(LeaderError::TimeWentBackwards {
                input: "scan",
                previous,
                current: scan.stamp,
            });
        }
        let clusters: ClusterOutput = self.clusterer.cluster(scan)?;
        let odom_now = self.odometry_at(scan.stamp);

        // Localise on a copy so that a refused step leaves the tracker unchanged.
        let mut pose_source = self.pose_source.clone();
        let (world_from_robot, localization) = match (&mut pose_source, odom_now) {
            (PoseSource::Map(localizer), Some(odom)) => {
                let update = localizer.update(odom, scan)?;
                (update.world_from_robot, Some(update))
            }
            (PoseSource::Map(localizer), None) => {
                // No odometry yet: match the scan alone, and leave the odometry chain
                // unanchored so that the first real odometry pose is not taken for a
                // jump from the identity.
                let update = localizer.update(Pose2::IDENTITY, scan)?;
                localizer.reset(update.world_from_robot)?;
                (update.world_from_robot, Some(update))
            }
            (PoseSource::Odometry { world_from_odom }, Some(odom)) => {
                (*world_from_odom * odom, None)
            }
            (PoseSource::Odometry { .. }, None) => (self.world_from_robot, None),
        };
        let world_from_lidar = world_from_robot * self.robot_from_lidar;
        let structure = match &pose_source {
            PoseSource::Map(localizer) if self.params.map_structure_distance_m > 0.0 => {
                Some(localizer.field())
            }
            _ => None,
        };
        let candidate_objects: Vec<&Object> = clusters
            .person_candidates()
            .filter(|o| {
                structure.is_none_or(|field| {
                    !on_map_structure(
                        scan,
                        &clusters,
                        o,
                        field,
                        world_from_lidar,
                        self.params.map_structure_distance_m,
                    )
                })
            })
            .collect();
        let candidates: Vec<Point2> = candidate_objects
            .iter()
            .map(|o| o.centroid_in_lidar)
            .collect();
        let detections: Vec<LidarDetection> = candidate_objects
            .iter()
            .map(|o| LidarDetection {
                position_in_lidar: o.centroid_in_lidar,
                kind: o.kind,
                partly_hidden: o.partly_hidden,
                legs_in_lidar: o.leg_centres_in_lidar,
            })
            .collect();
        let was_tracking = self.state().is_tracking();

        // Everyone is tracked in the odometry frame (smooth); the supervisor takes them in
        // ⟨W⟩ through the localised pose of this scan.
        let odom_from_robot = odom_now.unwrap_or(Pose2::IDENTITY);
        let world_from_odom = world_from_robot * odom_from_robot.inverse();
        let merged_beams = clusters.non_person_beams(scan.len());
        let mut people_tracker = self.people.clone();
        let people_out = people_tracker.step(&PeopleInput {
            stamp: scan.stamp,
            odom_from_lidar: odom_from_robot * self.robot_from_lidar,
            detections: &detections,
            scan,
            leader_asked_to_wait: self.leader_asked_to_wait,
            merged_beams: &merged_beams,
        })?;
        let out = people::as_fusion_output(&people_out);
        let leader_track = people_out.leader.map(|l| l.track_id);
        let people = people::tracked_people(&people_out, world_from_odom, leader_track);

        let mut filter = self.filter.clone();
        let measurement_in_world = out.measurement_in_lidar.map(|m| world_from_lidar * m);
        if (!was_tracking && out.state.is_tracking())
            || (filter.is_faulted() && measurement_in_world.is_some())
        {
            // A new track (bootstrap or re-acquisition), or the leader measured again
            // after a coast so long that the world estimate faulted (the fault waits for
            // this re-initialisation): the old world estimate is stale.
            filter.reset();
        }
        let filter_is_behind = filter.estimate().is_none_or(|e| e.stamp < scan.stamp);
        let estimate = match measurement_in_world {
            Some(m) if filter_is_behind => {
                let sigma = if out.state == FusionState::CameraOnly {
                    self.params.camera_sigma_m
                } else {
                    self.params.lidar_sigma_m
                };
                filter.update_with_covariance(
                    scan.stamp,
                    m,
                    Matrix2::identity() * (sigma * sigma),
                )?
            }
            None if filter_is_behind && filter.is_initialised() => filter.predict(scan.stamp)?,
            _ => filter.estimate().copied(),
        };

        // Everything succeeded: commit.
        // A camera point stays usable until it ages out: the camera (15–30 Hz) and the
        // LIDAR (20 Hz) are not synchronised, and consuming a point with one scan would
        // leave every few scans without a box, breaking the bootstrap's run of agreements.
        self.pose_source = pose_source;
        self.people = people_tracker;
        self.leader_track = leader_track;
        self.filter = filter;
        self.world_from_robot = world_from_robot;
        self.odom_at_last_scan = odom_now;
        self.last_scan_stamp = Some(scan.stamp);
        Ok(LeaderUpdate {
            stamp: scan.stamp,
            fusion: out,
            candidates_in_lidar: candidates,
            world_from_robot,
            localization,
            measurement_in_world,
            fault: self.filter.is_faulted() && out.state != FusionState::Coasting,
            estimate,
            people,
        })
    }

    /// The odometry pose (`odom_from_robot`) at `stamp`: the last message extrapolated by
    /// its twist (eq. 1) over at most `max_odometry_extrapolation_s`.
    fn odometry_at(&self, stamp: Timestamp) -> Option<Pose2> {
        let odom = self.last_odometry.as_ref()?;
        let dt = stamp.secs_since(odom.stamp);
        if dt > 0.0 && dt <= self.params.max_odometry_extrapolation_s {
            Some(unicycle_step(odom.pose, odom.twist, dt))
        } else {
            Some(odom.pose)
        }
    }
}

/// Whether the returns of `object` lie on average within `max_mean_m` of the map's walls:
/// then it is mapped structure seen by the scan, not a person.
fn on_map_structure(
    scan: &LaserScan,
    clusters: &ClusterOutput,
    object: &Object,
    field: &SignedDistanceField,
    world_from_lidar: Pose2,
    max_mean_m: f64,
) -> bool {
    let beams = scan.len();
    let (mut sum, mut count) = (0.0, 0usize);
    for index in std::iter::once(object.first_cluster).chain(object.second_cluster) {
        let Some(cluster) = clusters.clusters.get(index) else {
            continue;
        };
        // A cluster across the seam of a full-circle scan wraps round the last beam.
        let span = if cluster.last_beam >= cluster.first_beam {
            cluster.last_beam - cluster.first_beam + 1
        } else {
            beams - cluster.first_beam + cluster.last_beam + 1
        };
        for k in 0..span {
            let beam = (cluster.first_beam + k) % beams.max(1);
            let Some(&range) = scan.ranges.get(beam) else {
                continue;
            };
            if !scan.is_valid_range(range) {
                continue;
            }
            let angle = scan.angle(beam);
            let r = f64::from(range);
            let point = world_from_lidar * Point2::new(r * angle.cos(), r * angle.sin());
            sum += field.distance(point).abs();
            count += 1;
        }
    }
    count > 0 && sum / count as f64 <= max_mean_m
}
