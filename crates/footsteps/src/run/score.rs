//! Scoring a pipeline run against the simulator's ground truth.

use super::{alarm_on, entered, pipeline_entered, progress};
use crate::follower::{FollowerError, FollowerEvent, FollowerState};
use crate::report::error_stats::{ErrorStats, ROBOT_MOVED_M, distance_to_polyline};
use footsteps_control::MotionState;
use footsteps_core::{Message, Point2, Timestamp, Twist};
use footsteps_sim::{ExpectedEvent, ExpectedKind, GroundTruth, SimMap};
use serde::Serialize;
use std::collections::BTreeMap;

/// How well the leader estimate stayed on the leader.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IdentityScore {
    /// Times the estimate moved from the leader onto a pedestrian (within 0.6 m of a
    /// pedestrian, more than 0.4 m from the leader and over twice as far from the leader
    /// as from the pedestrian), counted on scans where the fusion tracks someone.
    pub switches: usize,
    /// Scans with a leader estimate while the fusion tracks someone (not lost).
    pub scans_with_estimate: usize,
    /// Scans whose estimate sat on a pedestrian.
    pub scans_on_pedestrian: usize,
    /// RMS distance between the estimate and the true leader (m).
    pub leader_error_rms_m: f64,
}

/// One contact between the robot and something, with who was moving.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CollisionRecord {
    /// When (s).
    pub t_s: f64,
    /// What the robot touched (`wall`, an obstacle's name, or a person by scenario name).
    pub target: String,
    /// The robot's speed at contact (m/s).
    pub robot_speed_m_s: f64,
    /// How fast the two closed on each other at contact (m/s).
    pub closing_speed_m_s: f64,
    /// Whether the robot was moving (faster than [`ROBOT_MOVING_M_S`]): its fault; else it
    /// stood and was walked into.
    pub robot_moving: bool,
}

/// Below this speed (m/s) the robot counts as standing at a contact.
pub const ROBOT_MOVING_M_S: f64 = 0.02;

/// Beyond this distance (m) from the leader the estimate is on someone or something else.
pub const WRONG_TARGET_M: f64 = 1.0;

/// One scripted expectation of the scenario and whether the run met it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExpectedCheck {
    /// What the scenario expects.
    pub kind: String,
    /// Window start (s).
    pub from_s: f64,
    /// Window end (s).
    pub to_s: f64,
    /// Whether the run did what was expected.
    pub met: bool,
    /// What was observed.
    pub observed: String,
}

/// Mean and 99th percentile of the pipeline's time per message (ms).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimingStats {
    /// Messages timed.
    pub count: usize,
    /// Mean (ms).
    pub mean_ms: f64,
    /// 99th percentile (ms).
    pub p99_ms: f64,
    /// Mean of the thread's CPU time (ms): leaves out the time the pipeline waited for a
    /// core on a shared machine. `None` where the platform has no thread CPU clock.
    pub cpu_mean_ms: Option<f64>,
    /// 99th percentile of the thread's CPU time (ms).
    pub cpu_p99_ms: Option<f64>,
}

impl TimingStats {
    /// The statistics of `wall_ms`, with those of `cpu_ms` when it times the same
    /// messages (as many samples); `None` without samples.
    pub fn of(wall_ms: &[f64], cpu_ms: &[f64]) -> Option<Self> {
        if wall_ms.is_empty() {
            return None;
        }
        let (mean_ms, p99_ms) = mean_and_p99(wall_ms);
        let cpu = (cpu_ms.len() == wall_ms.len()).then(|| mean_and_p99(cpu_ms));
        Some(Self {
            count: wall_ms.len(),
            mean_ms,
            p99_ms,
            cpu_mean_ms: cpu.map(|c| c.0),
            cpu_p99_ms: cpu.map(|c| c.1),
        })
    }
}

/// Everything a run is judged by. Keys are documented in docs/CLI.md.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunReport {
    /// Scenario name.
    pub scenario: String,
    /// Seed.
    pub seed: u64,
    /// Simulated seconds.
    pub simulated_s: f64,
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// RMS distance from the robot to the leader's footsteps once it moves (m); `None`
    /// when it never moved, so followed nothing.
    pub error_rms_m: Option<f64>,
    /// 95th percentile of that distance (m); `None` when it never moved.
    pub error_p95_m: Option<f64>,
    /// Maximum of that distance (m); `None` when it never moved.
    pub error_max_m: Option<f64>,
    /// Samples behind the error statistics.
    pub error_samples: usize,
    /// Leader-estimate identity score.
    pub identity: IdentityScore,
    /// Estimate switches from the leader to a pedestrian (= `identity.switches`).
    pub identity_switches: usize,
    /// Collisions of the robot with anything.
    pub collisions: usize,
    /// What the robot hit, with the time (s).
    pub collision_targets: Vec<(f64, String)>,
    /// Collisions while the robot was moving (its fault).
    pub collisions_robot_moving: usize,
    /// Collisions while the robot stood (someone walked into it).
    pub collisions_robot_stationary: usize,
    /// Every collision with the other party, speeds and who moved.
    pub collision_details: Vec<CollisionRecord>,
    /// Time the leader stood only because the robot's alarm asked them to (s).
    pub leader_wait_s: f64,
    /// Mean distance (m) the robot was behind the leader along the leader's footsteps,
    /// once it moved; `None` when it never moved.
    pub lag_mean_m: Option<f64>,
    /// Largest such distance (m).
    pub lag_max_m: Option<f64>,
    /// Fraction of the leader's walk (less the following distance the robot keeps) the
    /// robot had covered along the footsteps by the end, in [0, 1]; `None` when the leader
    /// walked less than half a metre.
    pub completion: Option<f64>,
    /// Time (s) the leader estimate was more than 1 m from the leader while the fusion
    /// tracked someone: following someone or something else.
    pub wrong_target_s: f64,
    /// Time (s) the fusion tracked someone (the base of `wrong_target_s`).
    pub tracking_s: f64,
    /// Smallest gap between the robot's footprint and a wall or a person (m).
    pub min_clearance_m: f64,
    /// Seconds in each fusion state.
    pub fusion_seconds: BTreeMap<String, f64>,
    /// Seconds in each pipeline state.
    pub state_seconds: BTreeMap<String, f64>,
    /// Obstacle stops (entries into the blocked state).
    pub stops: usize,
    /// Alarms raised (the leader too far or lost).
    pub alarms: usize,
    /// Faults (entries into the fault state).
    pub faults: usize,
    /// Times the leader came back to camera+LIDAR fusion after a LIDAR-only stretch.
    pub recoveries_after_lidar_only: usize,
    /// Whether the leader was tracked (fused) again after every LIDAR-only stretch.
    pub leader_recovered: bool,
    /// Messages the follower refused, by kind.
    pub skipped_messages: BTreeMap<String, usize>,
    /// The scenario's expectations and the outcome.
    pub expected: Vec<ExpectedCheck>,
    /// Length of the reconstructed path (m).
    pub path_length_m: f64,
    /// Pipeline time per message kind.
    pub timing: BTreeMap<String, TimingStats>,
    /// The camera pipeline on rendered frames (`--camera images`); `None` otherwise.
    pub vision: Option<super::vision_score::VisionScore>,
}

/// Accumulates the scores during a run.
pub(super) struct Scorer {
    robot_start: Point2,
    expected: Vec<ExpectedEvent>,
    moving: bool,
    samples: Vec<(f64, Point2)>,
    /// The robot's true position at every step, for its progress along the footsteps.
    robot_every_step: Vec<Point2>,
    collisions: Vec<CollisionRecord>,
    leader_wait_s: f64,
    last_identity_t: Option<f64>,
    wrong_target_s: f64,
    tracking_s: f64,
    /// Steps before the robot first moved.
    still_steps: usize,
    lag_mean_m: Option<f64>,
    lag_max_m: Option<f64>,
    completion: Option<f64>,
    min_clearance: f64,
    footprint_radius: Option<f64>,
    identity_on_pedestrian: bool,
    identity: IdentityScore,
    leader_sq_sum: f64,
    stops: Vec<f64>,
    alarms: Vec<f64>,
    faults: Vec<f64>,
    lidar_only_open: bool,
    lidar_only_periods: usize,
    recoveries: usize,
    state: FollowerState,
    state_since: f64,
    state_seconds: BTreeMap<String, f64>,
    skipped: BTreeMap<String, usize>,
    timings: BTreeMap<String, Vec<f64>>,
    cpu_timings: BTreeMap<String, Vec<f64>>,
    last_t: f64,
    /// The fusion state after the last event.
    fusion: footsteps_estimation::fusion::FusionState,
    /// Length of the reconstructed path and of the leader's walk (m), set at the end.
    taught_m: f64,
    walked_m: f64,
}

fn kind_name(message: &Message) -> &'static str {
    match message {
        Message::Scan(_) => "scan",
        Message::Odometry(_) => "odometry",
        Message::Camera(_) => "camera",
        Message::People(_) => "people",
    }
}

impl Scorer {
    pub(super) fn new(robot_start: Point2, expected: Vec<ExpectedEvent>) -> Self {
        Self {
            robot_start,
            expected,
            moving: false,
            samples: Vec::new(),
            robot_every_step: Vec::new(),
            collisions: Vec::new(),
            leader_wait_s: 0.0,
            last_identity_t: None,
            wrong_target_s: 0.0,
            tracking_s: 0.0,
            still_steps: 0,
            lag_mean_m: None,
            lag_max_m: None,
            completion: None,
            min_clearance: f64::INFINITY,
            footprint_radius: None,
            identity_on_pedestrian: false,
            identity: IdentityScore {
                switches: 0,
                scans_with_estimate: 0,
                scans_on_pedestrian: 0,
                leader_error_rms_m: 0.0,
            },
            leader_sq_sum: 0.0,
            stops: Vec::new(),
            alarms: Vec::new(),
            faults: Vec::new(),
            lidar_only_open: false,
            lidar_only_periods: 0,
            recoveries: 0,
            state: FollowerState::Bootstrap,
            state_since: 0.0,
            state_seconds: BTreeMap::new(),
            skipped: BTreeMap::new(),
            timings: BTreeMap::new(),
            cpu_timings: BTreeMap::new(),
            last_t: 0.0,
            fusion: footsteps_estimation::fusion::FusionState::Confirming,
            taught_m: 0.0,
            walked_m: 0.0,
        }
    }

    pub(super) fn set_footprint_radius(&mut self, radius_m: f64) {
        self.footprint_radius = Some(radius_m);
    }

    pub(super) fn collision(
        &mut self,
        stamp: Timestamp,
        target: String,
        robot_speed_m_s: f64,
        closing_speed_m_s: f64,
    ) {
        self.collisions.push(CollisionRecord {
            t_s: stamp.as_secs_f64(),
            target,
            robot_speed_m_s,
            closing_speed_m_s,
            robot_moving: robot_speed_m_s.abs() >= ROBOT_MOVING_M_S,
        });
    }

    /// Records the pipeline's wall time and, where known, CPU time for one message.
    pub(super) fn timing(&mut self, message: &Message, wall_s: f64, cpu_s: Option<f64>) {
        let kind = kind_name(message);
        self.timings
            .entry(kind.to_string())
            .or_default()
            .push(wall_s * 1e3);
        if let Some(cpu_s) = cpu_s {
            self.cpu_timings
                .entry(kind.to_string())
                .or_default()
                .push(cpu_s * 1e3);
        }
    }

    pub(super) fn skipped(&mut self, message: &Message, error: &FollowerError) {
        tracing::debug!("skipped a {} message: {error}", kind_name(message));
        *self
            .skipped
            .entry(kind_name(message).to_string())
            .or_default() += 1;
    }

    pub(super) fn event(&mut self, event: &FollowerEvent) {
        let t = self.last_t;
        if entered(event, MotionState::Blocked) {
            self.stops.push(t);
        }
        if alarm_on(event) {
            self.alarms.push(t);
        }
        if pipeline_entered(event, FollowerState::Fault) {
            self.faults.push(t);
        }
        if let FollowerEvent::Fusion { from, to, .. } = event {
            use footsteps_estimation::fusion::FusionState::{Fused, LidarOnly};
            if *to == LidarOnly && !self.lidar_only_open {
                self.lidar_only_open = true;
                self.lidar_only_periods += 1;
            }
            if *to == Fused && self.lidar_only_open {
                self.lidar_only_open = false;
                self.recoveries += 1;
            }
            let _ = from;
            self.fusion = *to;
        }
        if let FollowerEvent::State { stamp, to, .. } = event {
            let now = stamp.as_secs_f64();
            *self
                .state_seconds
                .entry(self.state.name().to_string())
                .or_default() += now - self.state_since;
            self.state = *to;
            self.state_since = now;
        }
    }

    pub(super) fn identity(&mut self, estimate: Point2, truth: &GroundTruth) {
        let to_leader = estimate.distance(truth.leader.pose.position());
        let to_pedestrian = truth
            .pedestrians
            .iter()
            .map(|p| estimate.distance(p.pose.position()))
            .fold(f64::INFINITY, f64::min);
        self.identity.scans_with_estimate += 1;
        self.leader_sq_sum += to_leader * to_leader;
        // Each scored scan stands for the time since the previous one, up to 0.2 s (a
        // scan that did not come is no evidence).
        let t = truth.stamp.as_secs_f64();
        let interval = self
            .last_identity_t
            .map_or(0.05, |last| (t - last).clamp(0.0, 0.2));
        self.last_identity_t = Some(t);
        self.tracking_s += interval;
        if to_leader > WRONG_TARGET_M {
            self.wrong_target_s += interval;
        }
        // On a pedestrian: near them and clearly nearer them than the leader. A companion
        // walking half a metre beside the leader is never 1 m from them, so "far from the
        // leader" alone would miss the track riding on the companion.
        let on_pedestrian =
            to_pedestrian < 0.6 && to_leader > 0.4 && to_leader > 2.0 * to_pedestrian;
        if on_pedestrian {
            self.identity.scans_on_pedestrian += 1;
            if !self.identity_on_pedestrian {
                self.identity.switches += 1;
            }
        }
        self.identity_on_pedestrian = on_pedestrian;
    }

    pub(super) fn step(
        &mut self,
        t: f64,
        robot: Point2,
        _leader: Point2,
        twist: Twist,
        truth: &GroundTruth,
        map: &SimMap,
    ) {
        let dt = (t - self.last_t).max(0.0);
        self.last_t = t;
        if truth.leader_waiting {
            self.leader_wait_s += dt;
        }
        self.robot_every_step.push(robot);
        if !self.moving
            && (robot.distance(self.robot_start) > ROBOT_MOVED_M || twist.v.abs() > 0.05)
        {
            self.moving = true;
        }
        if self.moving {
            self.samples.push((t, robot));
        } else {
            self.still_steps += 1;
        }
        let radius = self.footprint_radius.unwrap_or(0.0);
        let walls = map.distance_to_walls(robot) - radius;
        let people = std::iter::once(&truth.leader)
            .chain(&truth.pedestrians)
            .map(|p| robot.distance(p.body) - p.body_radius_m - radius)
            .fold(f64::INFINITY, f64::min);
        self.min_clearance = self.min_clearance.min(walls).min(people);
    }

    /// Scores the robot's progress along `footsteps` (the robot's start, then the
    /// leader's pose at every physics step from t = 0): the lag behind the leader while
    /// the robot moves, and the part of the walk covered by the end, measured against the
    /// walk less `follow_distance_m` (where the robot is meant to stop).
    pub(super) fn progress(&mut self, footsteps: &[Point2], follow_distance_m: f64) {
        let arc = progress::arc_lengths(footsteps);
        // Robot sample i is at physics step i + 1, when the leader is at footsteps[i + 2].
        let s_robot = progress::progress_along(footsteps, &arc, &self.robot_every_step, 2);
        let lags: Vec<f64> = s_robot
            .iter()
            .enumerate()
            .skip(self.still_steps)
            .map(|(i, s)| arc[(i + 2).min(arc.len() - 1)] - s)
            .collect();
        if !lags.is_empty() {
            self.lag_mean_m = Some(lags.iter().sum::<f64>() / lags.len() as f64);
            self.lag_max_m = Some(lags.iter().copied().fold(0.0, f64::max));
        }
        let walk_m = arc.last().copied().unwrap_or(0.0) - arc.get(1).copied().unwrap_or(0.0);
        if walk_m >= 0.5 {
            let goal_m = (arc.last().copied().unwrap_or(0.0) - follow_distance_m).max(1e-9);
            let reached_m = s_robot.last().copied().unwrap_or(0.0);
            self.completion = Some((reached_m / goal_m).clamp(0.0, 1.0));
        }
    }

    pub(super) fn following_errors(
        &self,
        footsteps: &[Point2],
        mut over_time: Option<&mut Vec<(f64, f64)>>,
    ) -> Vec<f64> {
        let mut hint = 0;
        self.samples
            .iter()
            .map(|&(t, p)| {
                let e = distance_to_polyline(p, footsteps, &mut hint);
                if let Some(series) = over_time.as_deref_mut() {
                    series.push((t, e));
                }
                e
            })
            .collect()
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn finish(
        mut self,
        scenario: String,
        seed: u64,
        simulated_s: f64,
        wall_s: f64,
        error: ErrorStats,
        fusion_seconds: BTreeMap<String, f64>,
        path_length_m: f64,
        leader_walked_m: f64,
    ) -> RunReport {
        self.taught_m = path_length_m;
        self.walked_m = leader_walked_m;
        *self
            .state_seconds
            .entry(self.state.name().to_string())
            .or_default() += simulated_s - self.state_since;
        for state in FollowerState::ALL {
            self.state_seconds
                .entry(state.name().to_string())
                .or_insert(0.0);
        }
        if self.identity.scans_with_estimate > 0 {
            self.identity.leader_error_rms_m =
                (self.leader_sq_sum / self.identity.scans_with_estimate as f64).sqrt();
        }
        let expected = self.expected.iter().map(|e| self.check(e)).collect();
        let timing = self
            .timings
            .iter()
            .filter_map(|(kind, ms)| {
                let cpu = self.cpu_timings.get(kind).map_or(&[][..], Vec::as_slice);
                TimingStats::of(ms, cpu).map(|t| (kind.clone(), t))
            })
            .collect();
        RunReport {
            scenario,
            seed,
            simulated_s,
            wall_s,
            error_rms_m: error.rms_m,
            error_p95_m: error.p95_m,
            error_max_m: error.max_m,
            error_samples: error.samples,
            identity_switches: self.identity.switches,
            identity: self.identity,
            collisions: self.collisions.len(),
            collision_targets: self
                .collisions
                .iter()
                .map(|c| (c.t_s, c.target.clone()))
                .collect(),
            collisions_robot_moving: self.collisions.iter().filter(|c| c.robot_moving).count(),
            collisions_robot_stationary: self.collisions.iter().filter(|c| !c.robot_moving).count(),
            collision_details: self.collisions.clone(),
            leader_wait_s: self.leader_wait_s,
            lag_mean_m: self.lag_mean_m,
            lag_max_m: self.lag_max_m,
            completion: self.completion,
            wrong_target_s: self.wrong_target_s,
            tracking_s: self.tracking_s,
            min_clearance_m: self.min_clearance,
            fusion_seconds,
            state_seconds: self.state_seconds.clone(),
            stops: self.stops.len(),
            alarms: self.alarms.len(),
            faults: self.faults.len(),
            recoveries_after_lidar_only: self.recoveries,
            leader_recovered: !self.lidar_only_open,
            skipped_messages: self.skipped.clone(),
            expected,
            path_length_m,
            timing,
            vision: None,
        }
    }

    fn check(&self, e: &ExpectedEvent) -> ExpectedCheck {
        let within = |times: &[f64], slack: f64| {
            times
                .iter()
                .any(|&t| t >= e.from_s - slack && t <= e.to_s + slack)
        };
        let (met, observed) = match e.kind {
            ExpectedKind::ObstacleBlocksPath => (
                within(&self.stops, 1.0),
                format!("obstacle stops at {}", seconds_list(&self.stops)),
            ),
            ExpectedKind::LeaderTooFar => (
                within(&self.alarms, 1.0),
                format!("alarms at {}", seconds_list(&self.alarms)),
            ),
            ExpectedKind::LeaderLeavesCameraView => (
                self.lidar_only_periods > 0 && !self.lidar_only_open,
                format!(
                    "{} LIDAR-only stretches, {} recoveries",
                    self.lidar_only_periods, self.recoveries
                ),
            ),
            ExpectedKind::LeaderStopsLong => (
                self.collisions.is_empty() && self.faults.is_empty(),
                format!("{} faults while waiting", self.faults.len()),
            ),
            ExpectedKind::PartialOcclusion | ExpectedKind::Crossing => (
                self.identity.switches == 0,
                format!("{} identity switches", self.identity.switches),
            ),
            // The teach is good when the whole walk was followed: no collision, the
            // leader still tracked at the end, and the path covers the walk (less the
            // LOESS lag and the stretch before the robot's start).
            ExpectedKind::TeachAndRepeat => (
                self.collisions.is_empty()
                    && self.fusion.is_tracking()
                    && self.taught_m >= 0.8 * self.walked_m,
                format!(
                    "taught {:.1} m of the leader's {:.1} m walk, leader {} at the end",
                    self.taught_m,
                    self.walked_m,
                    self.fusion.name()
                ),
            ),
        };
        ExpectedCheck {
            kind: e.kind.name().to_string(),
            from_s: e.from_s,
            to_s: e.to_s,
            met,
            observed,
        }
    }
}

/// `4.2, 9.8 s` to a tenth of a second, or `none`.
fn seconds_list(times: &[f64]) -> String {
    if times.is_empty() {
        return "none".to_string();
    }
    let listed: Vec<String> = times.iter().map(|t| format!("{t:.1}")).collect();
    format!("{} s", listed.join(", "))
}

/// Mean and 99th percentile (nearest rank) of a non-empty sample.
fn mean_and_p99(sample: &[f64]) -> (f64, f64) {
    let mut sorted = sample.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = ((0.99 * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    let mean = sample.iter().sum::<f64>() / sample.len() as f64;
    (mean, sorted[rank - 1])
}
