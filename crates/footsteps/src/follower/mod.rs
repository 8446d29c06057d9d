//! The [`Follower`]: every stage of the paper in one synchronous object.
//!
//! ```text
//!  PersonObservations / CameraFrame ─▶ leader identification ─▶ box + depth ─▶ point in ⟨L⟩ ─┐
//!  Odometry ─▶ LeaderTracker.on_odometry ─────────────────────────────────────────────────┤
//!  LaserScan ─▶ LeaderTracker.on_scan (cluster, localise, track, GPB1) ─▶ leader in ⟨W⟩ ───┤
//!                                     └─▶ scan points in ⟨R⟩ (safety corridor)            │
//!  leader in ⟨W⟩ ─▶ PathReconstructor (recorder, LOESS, resampling, G2 spline) ─▶ path     │
//!  every odometry message ─▶ Supervisor.step(path, robot pose, scan, status) ─▶ Twist      │
//!  filtered leader, predicted ─▶ back to the vision gate ◀────────────────────────────────┘
//! ```
//!
//! The robot pose used by the controller between scans is the pose localised at the last
//! scan, moved on by the odometry increment since then, so commands go out at the
//! odometry rate (50–100 Hz) while the map matcher runs at the scan rate.
//!
//! Messages may arrive in any interleaving; each input must not go back in time. A
//! message that a stage refuses is reported as an error and leaves the follower as it
//! was, so the caller can log it and carry on.

mod bridge;
mod camera_point;
mod config;
mod params;
mod state;

pub use bridge::{
    BridgeCounts, BridgeShape, HiddenStretch, MAX_END_TURN_RAD, MAX_LENGTH_OVER_CHORD, hidden_walk,
};
pub use camera_point::{box_to_lidar, judged_detections, lidar_to_pixel};
pub use config::{
    ConfigError, MAX_ACCEL_M_S2, MAX_DETECT_EVERY, MAX_LOESS_NEIGHBOURS, MAX_SPEED_M_S,
    MAX_TURN_RATE_RAD_S, RobotConfig, WAYPOINT_SPACING_RANGE_M,
};
pub use params::{FollowerParams, Recognition, SensorMounting};
pub use state::{FollowerEvent, FollowerState};

use footsteps_control::{
    ControlInput, DriveMode, EstimatorStatus, EventKind, LeaderStatus, Supervisor,
};
use footsteps_core::{
    BeamDirections, BoxPx, CameraFrame, CameraIntrinsics, LaserScan, Message, OccupancyGrid,
    Odometry, PersonObservations, Point2, Pose2, Timestamp, Twist,
};
use footsteps_estimation::camera::{CameraParams, box_depth};
use footsteps_estimation::filter::LeaderEstimate;
use footsteps_estimation::fusion::FusionState;
use footsteps_estimation::leader::{LeaderError, LeaderTracker, LeaderUpdate};
use footsteps_estimation::localization::MapLocalizer;
use footsteps_path::{ClothoidPath, PathError, PathReconstructor};
use footsteps_vision::identify::{
    IdentifierCounts, IdentifyError, LeaderEstimate as VisionEstimate, LeaderIdentifier,
    LeaderPrior, front_cost,
};
use thiserror::Error;

/// Why the follower refused a message or could not be built.
#[derive(Debug, Error)]
pub enum FollowerError {
    /// The estimation stage refused a scan, odometry or camera point.
    #[error("estimation: {0}")]
    Estimation(#[from] LeaderError),
    /// The path stage refused a leader position.
    #[error("path: {0}")]
    Path(#[from] PathError),
    /// The vision stage refused a frame or observations.
    #[error("vision: {0}")]
    Vision(#[from] IdentifyError),
    /// The controller's parameters are invalid.
    #[error("control: {0}")]
    Control(#[from] footsteps_control::ControlError),
    /// The localiser could not be built from the map.
    #[error("localisation: {0}")]
    Localization(#[from] footsteps_estimation::localization::LocalizationError),
    /// A message broke its own invariants.
    #[error("invalid message: {0}")]
    Message(#[from] footsteps_core::MessageError),
    /// A camera frame arrived but the follower has no detector to look at it.
    #[error("a raw CameraFrame needs the CNN recogniser with a detector; this follower has none")]
    NoDetector,
}

/// What the follower answers to one message.
#[derive(Debug, Clone, PartialEq)]
pub struct FollowerOutput {
    /// The wheel command, on messages that run the controller (odometry).
    pub command: Option<Twist>,
    /// The pipeline state after the message.
    pub state: FollowerState,
    /// The filtered leader in ⟨W⟩, after scans that updated it.
    pub leader: Option<LeaderEstimate>,
    /// Everything that changed.
    pub events: Vec<FollowerEvent>,
}

/// The whole pipeline: sensor messages in, wheel commands, leader, path and events out.
pub struct Follower {
    params: FollowerParams,
    tracker: LeaderTracker,
    identifier: Option<LeaderIdentifier>,
    reconstructor: PathReconstructor,
    supervisor: Supervisor,
    scan_in_robot: Vec<Point2>,
    beams: BeamDirections,
    have_scan: bool,
    /// Every person the tracker sees at the last scan, in ⟨W⟩, the leader marked.
    people: Vec<footsteps_core::TrackedPerson>,
    last_update: Option<LeaderUpdate>,
    odom_at_last_scan: Option<Pose2>,
    last_odom: Option<Pose2>,
    world_from_robot_at_scan: Pose2,
    state: FollowerState,
    fusion_state: FusionState,
    people_frames: usize,
    /// The identification's answer to the last camera frame.
    last_vision: Option<VisionEstimate>,
    /// The path-clock stamp of the last position the path recorded.
    path_clock: Option<Timestamp>,
    /// The last position the path recorded.
    path_last: Option<Point2>,
    /// The leader's heading (rad) at the last position the path recorded, if walking.
    path_last_heading: Option<f64>,
    /// The last filtered leader estimate in ⟨W⟩ while a sensor saw the leader: where
    /// (carried on by its velocity) the geometric recogniser looks for them after a loss.
    last_leader_in_world: Option<LeaderEstimate>,
    /// The filter's predictions while the fusion coasts, not yet given to the path.
    coasted: Vec<LeaderEstimate>,
    /// The leader was lost, or coasted somewhere else than predicted: the positions
    /// tracked next are bridged to the path's end.
    bridge_pending: bool,
    /// Positions tracked since the leader came back, held until they show the heading the
    /// bridge must arrive with.
    reacquired: Vec<LeaderEstimate>,
    /// The shapes of the bridges laid so far (clothoid, straight).
    bridges: BridgeCounts,
    /// When the alarm went on, while it sounds.
    alarm_since: Option<Timestamp>,
}

impl std::fmt::Debug for Follower {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Follower")
            .field("state", &self.state)
            .field("fusion_state", &self.fusion_state)
            .finish_non_exhaustive()
    }
}

impl Follower {
    /// A follower starting at `world_from_robot`. With a `map` the robot is localised
    /// against it; without, the pose is dead-reckoned from odometry. `identifier` is the
    /// CNN recogniser (required for [`Recognition::Cnn`]); without it the geometric
    /// recogniser is used whatever `params.recognition` says.
    pub fn new(
        params: FollowerParams,
        world_from_robot: Pose2,
        map: Option<&OccupancyGrid>,
        identifier: Option<LeaderIdentifier>,
    ) -> Result<Self, FollowerError> {
        let robot_from_lidar = params.mounting.robot_from_lidar;
        let tracker = match map {
            Some(grid) => {
                let localizer = MapLocalizer::new(
                    grid,
                    robot_from_lidar,
                    world_from_robot,
                    Default::default(),
                )?;
                LeaderTracker::with_localizer(params.tracker, robot_from_lidar, localizer)?
            }
            None => LeaderTracker::new(params.tracker, robot_from_lidar, world_from_robot)?,
        };
        let identifier = if params.recognition == Recognition::Cnn {
            identifier
        } else {
            None
        };
        Ok(Self {
            reconstructor: PathReconstructor::new(params.path)?,
            supervisor: Supervisor::new(params.control, DriveMode::Follow)?,
            params,
            tracker,
            identifier,
            scan_in_robot: Vec::new(),
            beams: BeamDirections::new(),
            have_scan: false,
            people: Vec::new(),
            last_update: None,
            odom_at_last_scan: None,
            last_odom: None,
            world_from_robot_at_scan: world_from_robot,
            state: FollowerState::Bootstrap,
            fusion_state: FusionState::Confirming,
            people_frames: 0,
            last_vision: None,
            path_clock: None,
            path_last: None,
            path_last_heading: None,
            last_leader_in_world: None,
            coasted: Vec::new(),
            bridge_pending: false,
            reacquired: Vec::new(),
            bridges: BridgeCounts::default(),
            alarm_since: None,
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &FollowerParams {
        &self.params
    }

    /// The bridges laid so far across stretches where the leader was hidden.
    pub fn bridges(&self) -> BridgeCounts {
        self.bridges
    }

    /// The reconstructed path so far (the leader's footsteps as a G2 clothoid spline).
    pub fn path(&self) -> Option<&ClothoidPath> {
        self.reconstructor.path()
    }

    /// The waypoints the spline passes through.
    pub fn waypoints(&self) -> &[Point2] {
        self.reconstructor.waypoints()
    }

    /// The pipeline state.
    pub fn state(&self) -> FollowerState {
        self.state
    }

    /// The safety supervisor (motion state, alarm, the last step's report).
    pub fn supervisor(&self) -> &Supervisor {
        &self.supervisor
    }

    /// The leader tracker (fusion state, statistics, robot pose).
    pub fn tracker(&self) -> &LeaderTracker {
        &self.tracker
    }

    /// The latest scan's estimation result.
    pub fn last_update(&self) -> Option<&LeaderUpdate> {
        self.last_update.as_ref()
    }

    /// What the leader identification made of the last camera frame (its detections on a
    /// detection step, the leader's box), if a CNN recogniser runs.
    pub fn last_vision(&self) -> Option<&VisionEstimate> {
        self.last_vision.as_ref()
    }

    /// What the leader identification has done so far, if a CNN recogniser runs.
    pub fn identifier_counts(&self) -> Option<IdentifierCounts> {
        self.identifier.as_ref().map(LeaderIdentifier::counts)
    }

    /// The best current robot pose in ⟨W⟩: localised at the last scan, moved on by odometry.
    pub fn world_from_robot(&self) -> Pose2 {
        match (self.odom_at_last_scan, self.last_odom) {
            (Some(at_scan), Some(now)) => self.world_from_robot_at_scan * at_scan.between(now),
            _ => self.world_from_robot_at_scan,
        }
    }

    /// Feeds one message.
    pub fn handle(&mut self, message: &Message) -> Result<FollowerOutput, FollowerError> {
        let mut events = Vec::new();
        let mut command = None;
        let mut leader = None;
        match message {
            Message::Odometry(odometry) => command = Some(self.on_odometry(odometry, &mut events)?),
            Message::Scan(scan) => leader = self.on_scan(scan, &mut events)?,
            Message::People(people) => self.on_people(people)?,
            Message::Camera(frame) => self.on_camera(frame)?,
        }
        self.update_state(message.stamp(), &mut events);
        Ok(FollowerOutput {
            command,
            state: self.state,
            leader,
            events,
        })
    }

    fn on_odometry(
        &mut self,
        odometry: &Odometry,
        events: &mut Vec<FollowerEvent>,
    ) -> Result<Twist, FollowerError> {
        self.tracker.on_odometry(odometry)?;
        self.last_odom = Some(odometry.pose);
        let world_from_robot = self.world_from_robot();
        let (leader_status, estimator_status) = self.statuses();
        let mut input =
            ControlInput::new(odometry.stamp, world_from_robot, self.reconstructor.path());
        input.leader = leader_status;
        input.estimator = estimator_status;
        input.look_at = self.last_leader_in_world.map(|e| e.position);
        input.leader_standing_at = self
            .last_leader_in_world
            .filter(|e| e.speed() < self.params.path_standing_speed_m_s)
            .map(|e| e.position);
        if self.have_scan {
            input = input.with_scan(&self.scan_in_robot);
            if self.params.control.people.use_tracked_people {
                input = input.with_people(&self.people);
            }
        }
        let (twist, control_events) = self.supervisor.step(&input);
        for event in &control_events {
            match event.kind {
                EventKind::AlarmOn => self.alarm_since = Some(event.stamp),
                EventKind::AlarmOff => self.alarm_since = None,
                _ => {}
            }
        }
        events.extend(control_events.into_iter().map(FollowerEvent::Control));
        Ok(twist)
    }

    fn statuses(&self) -> (LeaderStatus, EstimatorStatus) {
        let leader = match self.fusion_state {
            FusionState::Lost => LeaderStatus::Lost,
            FusionState::Coasting => LeaderStatus::Hidden,
            // Re-acquired, but the path does not reach the leader yet (the filter restarts
            // and the bridge comes with its first estimate): the path's end is no measure
            // of the leader's distance, so the alarm must not go off on it.
            _ if self.bridge_pending => LeaderStatus::Reacquired,
            _ => LeaderStatus::Tracked,
        };
        // The world filter's fault stops the robot while a leader track is still followed
        // whose uncertainty has grown too large. Once the track is dropped (Lost) the filter
        // only predicts a leader nobody sees, so its fault is certain and says nothing
        // new: the robot then holds at the end of the footsteps with the alarm on (a
        // planned stop that still respects obstacles) instead of braking at once.
        let fault = self.fusion_state != FusionState::Lost
            && self.last_update.as_ref().is_some_and(|u| u.fault);
        (
            leader,
            if fault {
                EstimatorStatus::Fault
            } else {
                EstimatorStatus::Ok
            },
        )
    }

    fn on_scan(
        &mut self,
        scan: &LaserScan,
        events: &mut Vec<FollowerEvent>,
    ) -> Result<Option<LeaderEstimate>, FollowerError> {
        self.tracker
            .set_leader_asked_to_wait(self.alarm_since.is_some());
        let update = self.tracker.on_scan(scan)?;
        let robot_from_lidar = self.params.mounting.robot_from_lidar.to_transform();
        self.scan_in_robot.clear();
        self.scan_in_robot.extend(
            self.beams
                .valid_points(scan)
                .map(|(_, p)| robot_from_lidar.transform_point(p)),
        );
        self.have_scan = true;
        self.people.clone_from(&update.people);
        self.world_from_robot_at_scan = update.world_from_robot;
        self.odom_at_last_scan = self.last_odom;
        let state = update.fusion.state;
        let previous = self.fusion_state;
        if state != previous {
            events.push(FollowerEvent::Fusion {
                stamp: scan.stamp,
                from: previous,
                to: state,
            });
            self.fusion_state = state;
        }
        let estimate = update.estimate;
        if state == FusionState::Lost {
            // Lost again before the heading showed: what was seen joins the path as is.
            self.flush_reacquired()?;
            // Lost while coasting: the predictions are the best guess of where the leader
            // walked out of sight.
            self.commit_coasted_on_loss()?;
            self.bridge_pending = true;
        }
        if let Some(estimate) = &estimate
            && state.is_tracking()
            && !estimate.fault
        {
            if state == FusionState::Coasting {
                self.flush_reacquired()?;
                self.coasted.push(*estimate);
            } else {
                self.commit_coasted(estimate)?;
                if self.bridge_pending {
                    self.reacquired.push(*estimate);
                    if self.reacquired_shows_heading() {
                        self.flush_reacquired()?;
                    }
                } else {
                    self.offer_to_path(scan.stamp, estimate)?;
                }
                self.last_leader_in_world = Some(*estimate);
            }
        }
        self.last_update = Some(update);
        Ok(estimate)
    }

    /// A measurement is back after a coasting spell: the held predictions join the path
    /// if they led to it, else they are dropped and the hole is bridged.
    fn commit_coasted(&mut self, measured: &LeaderEstimate) -> Result<(), FollowerError> {
        let held = std::mem::take(&mut self.coasted);
        let Some(last) = held.last() else {
            return Ok(());
        };
        let ahead_s = measured.stamp.secs_since(last.stamp).max(0.0);
        let pointed = last.position + last.velocity * ahead_s;
        if pointed.distance(measured.position) <= self.params.path_coast_agreement_m {
            for h in &held {
                self.offer_to_path(h.stamp, h)?;
            }
        } else {
            // The leader went elsewhere than predicted: the hole is bridged like a loss.
            self.bridge_pending = true;
        }
        Ok(())
    }

    /// The leader was lost while coasting: the held predictions join the path up to the
    /// first one too uncertain to count as a footstep, and, from a leader who heeds the
    /// alarm, only those of the coast's first [`FollowerParams::path_coast_commit_s`]:
    /// asked to wait, they stood soon after, and the bridge laid once they are seen again
    /// (arriving with the heading they walk on with) guesses the rest of the hidden walk
    /// better than a prediction carried on through a turn. A leader who walked on for
    /// [`FollowerParams::path_alarm_ignored_s`] of alarm before they were hidden does not
    /// heed it, and keeps all the predictions the uncertainty allows.
    fn commit_coasted_on_loss(&mut self) -> Result<(), FollowerError> {
        let max_sigma = self.params.path_coast_max_sigma_m;
        let held = std::mem::take(&mut self.coasted);
        let Some(hidden_from) = held.first().map(|h| h.stamp) else {
            return Ok(());
        };
        let alarm_ignored = self
            .alarm_since
            .is_some_and(|on| hidden_from.secs_since(on) >= self.params.path_alarm_ignored_s);
        let horizon_s = if alarm_ignored {
            f64::INFINITY
        } else {
            self.params.path_coast_commit_s
        };
        for held in held {
            if held.position_sigma_m > max_sigma || held.stamp.secs_since(hidden_from) > horizon_s {
                break;
            }
            self.offer_to_path(held.stamp, &held)?;
        }
        Ok(())
    }

    /// The positions held since the leader came back span enough walking, or enough time,
    /// for their heading to count.
    fn reacquired_shows_heading(&self) -> bool {
        let (Some(first), Some(last)) = (self.reacquired.first(), self.reacquired.last()) else {
            return false;
        };
        first.position.distance(last.position) >= self.params.path_bridge_heading_run_m
            || last.stamp.secs_since(first.stamp) >= self.params.path_bridge_heading_wait_s
    }

    /// Lays the bridge to the first position held since the leader came back, arriving
    /// with the heading the held positions show, then gives the path the held positions.
    fn flush_reacquired(&mut self) -> Result<(), FollowerError> {
        let held = std::mem::take(&mut self.reacquired);
        let (Some(first), Some(last)) = (held.first(), held.last()) else {
            return Ok(());
        };
        let run = last.position - first.position;
        let heading =
            (run.norm() >= 0.5 * self.params.path_bridge_heading_run_m).then(|| run.angle());
        self.bridge_to(first, heading)?;
        self.bridge_pending = false;
        for h in &held {
            self.offer_to_path(h.stamp, h)?;
        }
        Ok(())
    }

    /// A leader seen again after a hidden stretch: a run of positions from the path's last
    /// one to theirs along the guessed walk ([`hidden_walk`]: the clothoid tangent to the
    /// leader's heading on both sides, else the chord), so that the LOESS, which lags its
    /// newest samples, reaches them even if they now stand still and give the path
    /// nothing more. `heading` is the one they walk with now, if known.
    fn bridge_to(
        &mut self,
        estimate: &LeaderEstimate,
        heading: Option<f64>,
    ) -> Result<(), FollowerError> {
        let Some(from) = self.path_last else {
            return Ok(());
        };
        let stretch = HiddenStretch {
            from,
            from_heading: self.path_last_heading,
            to: estimate.position,
            to_heading: heading,
        };
        let field = self.tracker.map_field();
        let clearance = |p: Point2| field.map_or(f64::INFINITY, |f| f.distance(p));
        let (points, shape) = hidden_walk(
            &stretch,
            self.params.path_bridge_step_m,
            clearance,
            self.params.control.corridor.half_width_m,
        );
        if points.is_empty() {
            return Ok(());
        }
        self.bridges.count(shape);
        let mut previous = from;
        for point in points {
            let step = point - previous;
            let point_estimate = LeaderEstimate {
                position: point,
                // A walking speed, so that the standing filter lets the bridge through.
                velocity: step * (1.0 / step.norm().max(1e-9)),
                ..*estimate
            };
            self.offer_to_path(estimate.stamp, &point_estimate)?;
            previous = point;
        }
        Ok(())
    }

    /// Offers a leader position to the path, stamped on the path clock: it advances by
    /// the distance from the last recorded position over
    /// [`FollowerParams::path_clock_speed_m_s`] (at most
    /// [`FollowerParams::path_max_time_step_s`]), so the LOESS smooths along arc length
    /// and a stop leaves no hole in its time axis. A standing leader's jitter is not
    /// offered at all ([`FollowerParams::path_standing_radius_m`]).
    fn offer_to_path(
        &mut self,
        stamp: Timestamp,
        estimate: &LeaderEstimate,
    ) -> Result<(), FollowerError> {
        if self.path_clock.is_none() {
            // The footsteps the robot follows begin where it stands: it first drives to
            // where the leader stood for the bootstrap, whichever way they then walk off.
            // That stretch is the straight line of sight the robot saw the leader along,
            // so it is free; sampled as densely as a bridge, the footsteps' smoothing
            // keeps it where it is instead of pulling its start toward the line the
            // leader walks off along.
            let robot = self.world_from_robot().position();
            let gap_m = robot.distance(estimate.position);
            if gap_m > self.params.path_standing_radius_m {
                let update = self.reconstructor.offer(stamp, robot)?;
                if update.recorded {
                    self.path_clock = Some(stamp);
                    self.path_last = Some(robot);
                    let steps = (gap_m / self.params.path_bridge_step_m.max(1e-3)).ceil() as usize;
                    let towards = (estimate.position - robot) * (1.0 / gap_m);
                    for k in 1..steps {
                        let point = LeaderEstimate {
                            position: robot
                                + (estimate.position - robot) * (k as f64 / steps as f64),
                            // A walking speed, so that the standing filter lets it through.
                            velocity: towards,
                            ..*estimate
                        };
                        self.offer_to_path(stamp, &point)?;
                    }
                }
            }
        }
        let p = &self.params;
        let position = estimate.position;
        let path_stamp = match (self.path_clock, self.path_last) {
            (Some(clock), Some(last)) => {
                let step_m = last.distance(position);
                if estimate.speed() < p.path_standing_speed_m_s && step_m < p.path_standing_radius_m
                {
                    return Ok(());
                }
                let speed = p.path_clock_speed_m_s.max(1e-3);
                let max_step = p.path_max_time_step_s.max(1e-3);
                // Never a zero step: the recorder needs strictly increasing stamps.
                clock.add_secs((step_m / speed).clamp(1e-3, max_step))
            }
            _ => stamp,
        };
        let update = self.reconstructor.offer(path_stamp, position)?;
        if update.recorded {
            self.path_clock = Some(path_stamp);
            self.path_last = Some(position);
            self.path_last_heading = (estimate.speed() >= self.params.path_standing_speed_m_s)
                .then(|| estimate.velocity.angle());
        }
        Ok(())
    }

    fn on_people(&mut self, people: &PersonObservations) -> Result<(), FollowerError> {
        people.intrinsics.validate()?;
        let prior_in_lidar = self.tracker.prior_in_lidar(people.stamp);
        let prior = self.vision_prior(prior_in_lidar, &people.intrinsics);
        // The simulated camera gives boxes, not images, so there is no image tracker to
        // run between detection steps; the geometric gate around the filter's prior plays
        // its part, and the CNN runs every `detect_every` frames as in the paper.
        self.people_frames += 1;
        let detection_step = self.fusion_state == FusionState::Confirming
            || self.fusion_state == FusionState::Lost
            || prior_in_lidar.is_none()
            || (self.people_frames - 1).is_multiple_of(self.params.identifier.detect_every.max(1));
        let (chosen, judged) = match self.identifier.as_mut().filter(|_| detection_step) {
            Some(identifier) => {
                let estimate = identifier.step_observations(people, prior)?;
                let chosen = estimate.leader.and_then(|leader| {
                    // The identifier returns the box; its depth comes with the observation.
                    people
                        .observations
                        .iter()
                        .find(|o| o.bbox == leader.bbox)
                        .and_then(|o| o.depth_m.map(|d| (o.bbox, d)))
                });
                (chosen, Some(estimate))
            }
            None => (self.geometric_choice(people, prior_in_lidar), None),
        };
        if let Some(judged) = judged {
            // The leader belief weighs every box the recogniser judged, not only its choice.
            let boxes: Vec<(BoxPx, f64)> = people
                .observations
                .iter()
                .filter_map(|o| o.depth_m.map(|d| (o.bbox, d)))
                .collect();
            let detections = judged_detections(
                &boxes,
                &judged,
                chosen.map(|(b, _)| b),
                self.params.depth_to_body_centre_m,
                &people.intrinsics,
                &self.params.mounting.lidar_from_camera,
            );
            self.tracker
                .on_camera_detections(people.stamp, &detections)?;
            return Ok(());
        }
        if let Some((bbox, depth_m)) = chosen
            && let Some(point) = box_to_lidar(
                &bbox,
                depth_m + self.params.depth_to_body_centre_m,
                &people.intrinsics,
                &self.params.mounting.lidar_from_camera,
            )
        {
            self.tracker.on_camera_point(people.stamp, point)?;
        }
        Ok(())
    }

    fn on_camera(&mut self, frame: &CameraFrame) -> Result<(), FollowerError> {
        frame.validate()?;
        if self.identifier.is_none() {
            return Err(FollowerError::NoDetector);
        }
        let prior = self.vision_prior(self.tracker.prior_in_lidar(frame.stamp), &frame.intrinsics);
        let Some(identifier) = self.identifier.as_mut() else {
            return Err(FollowerError::NoDetector);
        };
        identifier.set_camera(frame.intrinsics);
        let estimate = identifier.step_frame(frame.stamp, &frame.rgb, prior)?;
        let leader = estimate.leader;
        if !estimate.candidates.is_empty() {
            // A detection step: the leader belief weighs every box the recogniser judged.
            let depth_params = CameraParams::default();
            let boxes: Vec<(BoxPx, f64)> = estimate
                .candidates
                .iter()
                .map(|c| c.bbox)
                .chain(
                    leader
                        .map(|l| l.bbox)
                        .filter(|b| estimate.candidates.iter().all(|c| c.bbox != *b)),
                )
                .filter_map(|bbox| {
                    box_depth(&frame.depth, &bbox, &depth_params)
                        .ok()
                        .map(|d| (bbox, d.depth_m))
                })
                .collect();
            let detections = judged_detections(
                &boxes,
                &estimate,
                leader.map(|l| l.bbox),
                self.params.depth_to_body_centre_m,
                &frame.intrinsics,
                &self.params.mounting.lidar_from_camera,
            );
            self.tracker
                .on_camera_detections(frame.stamp, &detections)?;
            self.last_vision = Some(estimate);
            return Ok(());
        }
        self.last_vision = Some(estimate);
        if let Some(leader) = leader
            && let Ok(depth) = box_depth(&frame.depth, &leader.bbox, &CameraParams::default())
            && let depth_m = depth.depth_m
            && let Some(point) = box_to_lidar(
                &leader.bbox,
                depth_m + self.params.depth_to_body_centre_m,
                &frame.intrinsics,
                &self.params.mounting.lidar_from_camera,
            )
        {
            self.tracker.on_camera_point(frame.stamp, point)?;
        }
        Ok(())
    }

    /// The vision gate's prior: the filter's prediction in the image while the fusion
    /// tracks the leader. Once it has lost them the prediction only drifts (it circled a
    /// room for 18 s in a lab run and kept the leader's box out of the gate), so the
    /// recogniser forgets the last box too and judges every box by appearance.
    fn vision_prior(
        &mut self,
        prior_in_lidar: Option<Point2>,
        intrinsics: &CameraIntrinsics,
    ) -> Option<LeaderPrior> {
        if self.fusion_state == FusionState::Lost {
            if let Some(identifier) = self.identifier.as_mut() {
                identifier.forget_position();
            }
            return None;
        }
        prior_in_lidar.and_then(|p| self.prior_pixel(p, intrinsics))
    }

    fn prior_pixel(
        &self,
        prior_in_lidar: Point2,
        intrinsics: &CameraIntrinsics,
    ) -> Option<LeaderPrior> {
        let m = &self.params.mounting;
        lidar_to_pixel(
            prior_in_lidar,
            m.body_centre_above_lidar_m,
            intrinsics,
            &m.lidar_from_camera,
        )
        .map(|centre_px| LeaderPrior {
            centre_px,
            radius_px: Some(self.params.prior_radius_px),
        })
    }

    /// The geometric recogniser: the box in front while bootstrapping, afterwards the box
    /// nearest the filter's prediction within the gate, and without a prediction (the
    /// leader lost) the box nearest the leader's last known position.
    fn geometric_choice(
        &self,
        people: &PersonObservations,
        prior_in_lidar: Option<Point2>,
    ) -> Option<(footsteps_core::BoxPx, f64)> {
        let lidar_from_camera = &self.params.mounting.lidar_from_camera;
        let usable = people
            .observations
            .iter()
            .filter_map(|o| o.depth_m.filter(|_| o.bbox.is_valid()).map(|d| (o.bbox, d)));
        match prior_in_lidar {
            // Bootstrapping: the person most likely to stand in front of the robot, as the
            // recogniser judges it (`front_cost`).
            None if self.fusion_state == FusionState::Confirming => usable
                .map(|(bbox, d)| {
                    let cost = front_cost(&bbox, &people.intrinsics, &self.params.identifier);
                    (bbox, d, cost)
                })
                .filter(|(_, _, cost)| cost.is_finite())
                .min_by(|a, b| a.2.total_cmp(&b.2))
                .map(|(bbox, d, _)| (bbox, d)),
            // Lost: the person nearest where the leader, last seen walking, has got to
            // (their velocity carried on for at most `geometric_reacquire_horizon_s`), so
            // that the fusion can re-acquire them (it still needs several box–cluster
            // agreements). Nearest the last sighting alone would take a bystander there
            // over the leader who walked on.
            None => {
                let seen = self.last_leader_in_world?;
                let ahead_s = people
                    .stamp
                    .secs_since(seen.stamp)
                    .clamp(0.0, self.params.geometric_reacquire_horizon_s);
                let last = seen.position + seen.velocity * ahead_s;
                let world_from_lidar =
                    self.tracker.world_from_robot() * self.params.mounting.robot_from_lidar;
                let last_in_lidar = world_from_lidar.inverse() * last;
                usable
                    .filter_map(|(bbox, d)| {
                        let p = box_to_lidar(
                            &bbox,
                            d + self.params.depth_to_body_centre_m,
                            &people.intrinsics,
                            lidar_from_camera,
                        )?;
                        let gap = p.distance(last_in_lidar);
                        (gap <= self.params.geometric_reacquire_radius_m).then_some((bbox, d, gap))
                    })
                    .min_by(|a, b| a.2.total_cmp(&b.2))
                    .map(|(bbox, d, _)| (bbox, d))
            }
            Some(prior) => usable
                .filter_map(|(bbox, d)| {
                    let p = box_to_lidar(
                        &bbox,
                        d + self.params.depth_to_body_centre_m,
                        &people.intrinsics,
                        lidar_from_camera,
                    )?;
                    let gap = p.distance(prior);
                    (gap <= self.params.geometric_gate_m).then_some((bbox, d, gap))
                })
                .min_by(|a, b| a.2.total_cmp(&b.2))
                .map(|(bbox, d, _)| (bbox, d)),
        }
    }

    fn update_state(&mut self, stamp: Timestamp, events: &mut Vec<FollowerEvent>) {
        let next = FollowerState::derive(
            self.fusion_state,
            self.supervisor.state(),
            self.supervisor.alarm(),
        );
        if next != self.state {
            events.push(FollowerEvent::State {
                stamp,
                from: self.state,
                to: next,
            });
            self.state = next;
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests;
