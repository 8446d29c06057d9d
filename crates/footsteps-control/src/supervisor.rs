//! The safety supervisor: the one entry point of the controller. Each step it takes the
//! robot's pose, the path, the leader and estimator status and (when a scan arrived) the
//! LIDAR points, and returns the wheel command and the events of the step.
//!
//! Priorities, highest first:
//! 1. **Estimator fault** → emergency stop (`v = ω = 0` in the same step) and
//!    [`MotionState::Fault`] until the estimator is healthy again.
//! 2. **No valid path ahead** (none, unusable, pose not finite, robot off the path) →
//!    emergency stop and [`MotionState::Idle`]. The robot never moves without a path.
//! 3. **Obstacle** in the swept corridor → speed capped at `slow_speed_m_s` and a stop
//!    point `front_extent_m + stop_clearance_m` before it ([`MotionState::Slowing`]); once
//!    at rest there, [`MotionState::Blocked`]. Clear for `obstacle_clear_s` → resume.
//!    No scan for `scan_timeout_s` → a planned stop ([`MotionState::Blocked`]); before
//!    the first scan the robot waits in [`MotionState::Idle`].
//! 4. **Following distance** (follow mode; `hidden_follow_distance_m` while the leader is
//!    hidden or lost; from a standing leader rather than from the path's end, which lags
//!    them, when [`ControlInput::leader_standing_at`] is given) or **end of path** (repeat
//!    mode) → a planned stop ([`MotionState::Holding`] / [`MotionState::Arrived`]).
//!
//! The alarm is independent of the motion: in follow mode it is on while the leader is
//! lost, out of sight for `alarm_hidden_s` or longer (the paper's leader is to wait when
//! it sounds, so that the robot need not guess much of a walk it did not see), or
//! farther along the path than `alarm_distance_m` (off again below
//! `alarm_distance_m − alarm_hysteresis_m`), and it is decided every step, so it sounds
//! within one control period of the leader crossing the threshold.
//!
//! Emergency stops (1, 2) deliberately command `v = 0` at once, beyond
//! `MotionLimits::decel_max`: they are for faults where driving on is worse than braking
//! hard. Every other command respects all of [`MotionLimits`] given the actual time since
//! the previous command.

use crate::corridor::{CorridorParams, find_obstacle};
use crate::error::ControlError;
use crate::events::{Event, EventKind, MotionState, Reason};
use crate::follower::{FollowerParams, PathFollower};
use crate::frenet::{FrenetPath, FrenetState};
use crate::limits::MotionLimits;
use crate::speed::{SpeedParams, SpeedPlan, SpeedPlanner};
use footsteps_core::{Point2, Pose2, Timestamp, Twist, wrap_angle};

/// What the end of the path is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum DriveMode {
    /// Following a leader: the path's end is the leader's latest footstep; keep the
    /// following distance behind it and raise the alarm when it gets too far.
    #[default]
    Follow,
    /// Repeating a stored path: drive to its end and stop there; no leader, no alarm.
    Repeat,
}

/// Whether the estimator tracks the leader.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LeaderStatus {
    /// The leader is tracked.
    #[default]
    Tracked,
    /// The leader is out of sight but the estimator still holds the track (it coasts
    /// on a prediction).
    Hidden,
    /// The leader is lost (out of sight for longer than the estimator tolerates).
    Lost,
    /// The leader is in sight again after a hidden stretch, but the path does not reach
    /// them yet (it waits for the heading they walk on with): the robot drives as for a
    /// hidden leader, and an alarm that asked them to wait may go off so that they do.
    Reacquired,
}

/// The estimator's health.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum EstimatorStatus {
    /// Estimates are valid.
    #[default]
    Ok,
    /// The estimate's uncertainty exceeds its bound (the paper's fault): stop.
    Fault,
}

/// All parameters of the supervisor and of the parts it drives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupervisorParams {
    /// The robot's limits (see [`MotionLimits`]).
    pub limits: MotionLimits,
    /// Path-following gains (see [`FollowerParams`]).
    pub follower: FollowerParams,
    /// Speed planning (see [`SpeedParams`]).
    pub speed: SpeedParams,
    /// Obstacle corridor (see [`CorridorParams`]).
    pub corridor: CorridorParams,
    /// Distance (m) from the robot's reference point (the axle centre, whose pose is
    /// given) to the front of its footprint, default 0.3.
    pub front_extent_m: f64,
    /// Gap (m) kept between the footprint's front and an obstacle when stopped, default
    /// 0.45 (the requirement is 0.3; the rest absorbs the corridor's sampling and noise).
    pub stop_clearance_m: f64,
    /// Speed cap (m/s) while an obstacle is in the corridor, default 0.3.
    pub slow_speed_m_s: f64,
    /// Time (s) the corridor must stay clear before an obstacle counts as gone, default 0.5.
    pub obstacle_clear_s: f64,
    /// Without a scan for this long (s) the robot stops, default 0.5; `f64::INFINITY`
    /// disables the check (only for tests without a LIDAR).
    pub scan_timeout_s: f64,
    /// In follow mode, points within this arc length (m) of the path's end are the
    /// leader's own legs and not obstacles, default 0.8. Only while the leader is seen:
    /// a hidden or lost leader's legs are not in the scan, so whatever is there is an
    /// obstacle.
    pub leader_exclusion_m: f64,
    /// In follow mode, while the leader is hidden or lost, the robot closes up to this
    /// arc length (m) behind the path's end, default 0.6 (the front of the footprint
    /// plus the 0.3 m clearance): the footsteps are known free, and from where the
    /// leader was last seen the sensors see round the thing that hid them.
    pub hidden_follow_distance_m: f64,
    /// Alarm when the leader is farther along the path than this (m), default 4.0.
    pub alarm_distance_m: f64,
    /// Alarm when the leader has been out of sight this long (s), default 0.5: asked
    /// early, a leader who waits stands about a metre past where they were last seen.
    pub alarm_hidden_s: f64,
    /// The alarm goes off only below `alarm_distance_m − alarm_hysteresis_m`, default 0.5.
    pub alarm_hysteresis_m: f64,
    /// Largest heading offset (rad) from the path's heading that the robot turns to, on
    /// the spot, to face where a lost leader was last seen, default 1.0 (57°: with the
    /// camera's ±35° the robot then sees ±92° off its path); 0 disables the turn.
    pub search_turn_max_rad: f64,
    /// Turn rate (rad/s) of a turn on the spot, default 0.6.
    pub spot_turn_rate_rad_s: f64,
    /// A turn on the spot needs every LIDAR point of the latest scan farther than this
    /// (m) from the axle centre, default 0.4 (the round footprint's 0.3 m and a margin):
    /// the footprint sweeps that disc.
    pub spot_turn_clearance_m: f64,
    /// Largest lateral error (m) at which the robot still drives, default 0.75.
    pub max_lateral_m: f64,
    /// Largest heading error (rad) at which the robot still drives, default 1.3 (75°).
    pub max_heading_error_rad: f64,
    /// Within this gap (m) of the stop point at (near) rest the robot holds, default 0.05.
    pub hold_tolerance_m: f64,
    /// A holding robot drives on once the stop point is this far (m) ahead, default 0.2.
    pub resume_gap_m: f64,
    /// Period (s) assumed for the very first step, default 0.05.
    pub nominal_period_s: f64,
}

impl Default for SupervisorParams {
    fn default() -> Self {
        Self {
            limits: MotionLimits::default(),
            follower: FollowerParams::default(),
            speed: SpeedParams::default(),
            corridor: CorridorParams::default(),
            front_extent_m: 0.3,
            stop_clearance_m: 0.45,
            slow_speed_m_s: 0.3,
            obstacle_clear_s: 0.5,
            scan_timeout_s: 0.5,
            leader_exclusion_m: 0.8,
            hidden_follow_distance_m: 0.6,
            alarm_distance_m: 4.0,
            alarm_hidden_s: 0.5,
            alarm_hysteresis_m: 0.5,
            search_turn_max_rad: 1.0,
            spot_turn_rate_rad_s: 0.6,
            spot_turn_clearance_m: 0.4,
            max_lateral_m: 0.75,
            max_heading_error_rad: 1.3,
            hold_tolerance_m: 0.05,
            resume_gap_m: 0.2,
            nominal_period_s: 0.05,
        }
    }
}

/// A turn on the spot is done within this heading error (rad).
const SPOT_TURN_DONE_RAD: f64 = 0.02;

impl SupervisorParams {
    /// Checks every field, including those of the nested parameter structs.
    pub fn validate(&self) -> Result<(), ControlError> {
        self.limits.validate()?;
        self.follower.validate()?;
        self.speed.validate()?;
        self.corridor.validate()?;
        for (field, value) in [
            ("SupervisorParams.front_extent_m", self.front_extent_m),
            ("SupervisorParams.stop_clearance_m", self.stop_clearance_m),
            ("SupervisorParams.slow_speed_m_s", self.slow_speed_m_s),
            ("SupervisorParams.obstacle_clear_s", self.obstacle_clear_s),
            (
                "SupervisorParams.leader_exclusion_m",
                self.leader_exclusion_m,
            ),
            (
                "SupervisorParams.alarm_hysteresis_m",
                self.alarm_hysteresis_m,
            ),
            ("SupervisorParams.hold_tolerance_m", self.hold_tolerance_m),
            ("SupervisorParams.alarm_hidden_s", self.alarm_hidden_s),
            (
                "SupervisorParams.search_turn_max_rad",
                self.search_turn_max_rad,
            ),
            (
                "SupervisorParams.spot_turn_clearance_m",
                self.spot_turn_clearance_m,
            ),
            (
                "SupervisorParams.hidden_follow_distance_m",
                self.hidden_follow_distance_m,
            ),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ControlError::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite and non-negative",
                });
            }
        }
        for (field, value) in [
            ("SupervisorParams.alarm_distance_m", self.alarm_distance_m),
            ("SupervisorParams.max_lateral_m", self.max_lateral_m),
            (
                "SupervisorParams.max_heading_error_rad",
                self.max_heading_error_rad,
            ),
            ("SupervisorParams.nominal_period_s", self.nominal_period_s),
            (
                "SupervisorParams.spot_turn_rate_rad_s",
                self.spot_turn_rate_rad_s,
            ),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ControlError::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite and positive",
                });
            }
        }
        if self.scan_timeout_s.is_nan() || self.scan_timeout_s <= 0.0 {
            return Err(ControlError::InvalidParameter {
                field: "SupervisorParams.scan_timeout_s",
                value: self.scan_timeout_s,
                reason: "must be positive (infinity disables it)",
            });
        }
        if !(self.resume_gap_m.is_finite() && self.resume_gap_m >= self.hold_tolerance_m) {
            return Err(ControlError::InvalidParameter {
                field: "SupervisorParams.resume_gap_m",
                value: self.resume_gap_m,
                reason: "must be finite and at least hold_tolerance_m",
            });
        }
        Ok(())
    }
}

/// The inputs of one control step.
#[derive(Debug, Clone, Copy)]
pub struct ControlInput<'a, P: FrenetPath + ?Sized> {
    /// Time of the step; must increase from step to step.
    pub stamp: Timestamp,
    /// The robot's pose in the world (the frame of the path).
    pub world_from_robot: Pose2,
    /// The path to follow, `None` when there is none (yet).
    pub path: Option<&'a P>,
    /// Whether the leader is tracked (ignored in repeat mode).
    pub leader: LeaderStatus,
    /// The estimator's health.
    pub estimator: EstimatorStatus,
    /// LIDAR points in the robot frame of a scan that arrived since the previous step,
    /// `None` when no new scan arrived (an empty slice is a scan that saw nothing).
    pub scan_in_robot: Option<&'a [Point2]>,
    /// Where the leader was last seen, in the world frame: a robot at rest turns on the
    /// spot to face it while the leader is [`LeaderStatus::Lost`].
    pub look_at: Option<Point2>,
    /// Where the tracked leader stands still, in the world frame. The path ends short of
    /// a standing leader by its smoothing latency (up to ~0.7 m); the robot closes in by
    /// as much of that as lies along the path's end heading, so that it rests
    /// `follow_distance_m` from the leader rather than from the path's end.
    pub leader_standing_at: Option<Point2>,
}

impl<'a, P: FrenetPath + ?Sized> ControlInput<'a, P> {
    /// Inputs with a tracked leader, a healthy estimator and no new scan.
    pub fn new(stamp: Timestamp, world_from_robot: Pose2, path: Option<&'a P>) -> Self {
        Self {
            stamp,
            world_from_robot,
            path,
            leader: LeaderStatus::Tracked,
            estimator: EstimatorStatus::Ok,
            scan_in_robot: None,
            look_at: None,
            leader_standing_at: None,
        }
    }

    /// The same inputs with a new scan (points in the robot frame).
    pub fn with_scan(mut self, scan_in_robot: &'a [Point2]) -> Self {
        self.scan_in_robot = Some(scan_in_robot);
        self
    }
}

/// What the supervisor computed in its last step, for logs, plots and tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Time of the step.
    pub stamp: Timestamp,
    /// State after the step.
    pub state: MotionState,
    /// Whether the alarm is on.
    pub alarm: bool,
    /// The robot's Frenet state on the path, if it could be computed.
    pub frenet: Option<FrenetState>,
    /// The commanded curvature (1/m).
    pub kappa: f64,
    /// The speed plan before the acceleration limits, if the robot was allowed to drive.
    pub plan: Option<SpeedPlan>,
    /// Arc length of the point where the robot must be at rest (m).
    pub stop_s: Option<f64>,
    /// Arc length of the remembered obstacle (m).
    pub obstacle_s: Option<f64>,
    /// The command.
    pub twist: Twist,
}

/// A remembered obstacle: where along the path, and when it was last seen.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Obstacle {
    s: f64,
    last_seen: Timestamp,
}

/// The safety supervisor and controller (see the module docs).
#[derive(Debug, Clone)]
pub struct Supervisor {
    params: SupervisorParams,
    mode: DriveMode,
    follower: PathFollower,
    planner: SpeedPlanner,
    state: MotionState,
    reason: Reason,
    alarm: bool,
    last_stamp: Option<Timestamp>,
    first_stamp: Option<Timestamp>,
    last_command: Twist,
    last_scan: Option<Timestamp>,
    obstacle: Option<Obstacle>,
    blocked_by_scan: bool,
    s_hint: Option<f64>,
    /// Since when the leader is out of sight (hidden or lost), while they are.
    hidden_since: Option<Timestamp>,
    /// Whether the latest scan leaves room to turn on the spot.
    spot_turn_clear: bool,
    /// The robot turned off the path's heading to look for the leader and has not turned
    /// back yet.
    turned_off_path: bool,
    report: StepReport,
}

impl Supervisor {
    /// A supervisor at rest, in [`MotionState::Idle`]; errors when a parameter is invalid.
    pub fn new(params: SupervisorParams, mode: DriveMode) -> Result<Self, ControlError> {
        params.validate()?;
        Ok(Self {
            params,
            mode,
            follower: PathFollower::new(params.follower),
            planner: SpeedPlanner::new(params.speed),
            state: MotionState::Idle,
            reason: Reason::NoPath,
            alarm: false,
            last_stamp: None,
            first_stamp: None,
            last_command: Twist::ZERO,
            last_scan: None,
            obstacle: None,
            blocked_by_scan: false,
            s_hint: Some(0.0),
            hidden_since: None,
            spot_turn_clear: false,
            turned_off_path: false,
            report: StepReport {
                stamp: Timestamp::ZERO,
                state: MotionState::Idle,
                alarm: false,
                frenet: None,
                kappa: 0.0,
                plan: None,
                stop_s: None,
                obstacle_s: None,
                twist: Twist::ZERO,
            },
        })
    }

    /// The parameters.
    pub fn params(&self) -> &SupervisorParams {
        &self.params
    }

    /// The drive mode.
    pub fn mode(&self) -> DriveMode {
        self.mode
    }

    /// The current motion state.
    pub fn state(&self) -> MotionState {
        self.state
    }

    /// Why the supervisor is in its current state (as of the last step).
    pub fn reason(&self) -> Reason {
        self.reason
    }

    /// Whether the alarm is on.
    pub fn alarm(&self) -> bool {
        self.alarm
    }

    /// The last command.
    pub fn last_command(&self) -> Twist {
        self.last_command
    }

    /// What the last step computed.
    pub fn report(&self) -> &StepReport {
        &self.report
    }

    /// Forgets the path position and any obstacle (e.g. for a new path from a new
    /// follow), keeping the time, the last command and the alarm.
    pub fn reset_path(&mut self) {
        self.s_hint = Some(0.0);
        self.obstacle = None;
    }

    /// One control step: the wheel command and the events that happened.
    pub fn step<P: FrenetPath + ?Sized>(
        &mut self,
        input: &ControlInput<'_, P>,
    ) -> (Twist, Vec<Event>) {
        let mut events = Vec::new();
        let stamp = input.stamp;
        let dt = match self.last_stamp {
            None => self.params.nominal_period_s,
            Some(previous) if stamp <= previous => {
                events.push(Event {
                    stamp,
                    kind: EventKind::InputRejected,
                    reason: Reason::TimeNotIncreasing {
                        previous_nanos: previous.nanos(),
                        now_nanos: stamp.nanos(),
                    },
                });
                return (self.last_command, events);
            }
            Some(previous) => stamp.secs_since(previous),
        };
        self.last_stamp = Some(stamp);
        self.first_stamp.get_or_insert(stamp);
        self.report = StepReport {
            stamp,
            state: self.state,
            alarm: self.alarm,
            frenet: None,
            kappa: 0.0,
            plan: None,
            stop_s: None,
            obstacle_s: None,
            twist: Twist::ZERO,
        };
        let twist = self.decide(input, dt, &mut events);
        self.last_command = twist;
        self.report.state = self.state;
        self.report.alarm = self.alarm;
        self.report.obstacle_s = self.obstacle.map(|o| o.s);
        self.report.twist = twist;
        (twist, events)
    }

    fn set_state(
        &mut self,
        to: MotionState,
        reason: Reason,
        stamp: Timestamp,
        events: &mut Vec<Event>,
    ) {
        self.reason = reason;
        if to != self.state {
            events.push(Event {
                stamp,
                kind: EventKind::State {
                    from: self.state,
                    to,
                },
                reason,
            });
            self.state = to;
        }
    }

    /// The turn on the spot this step, if any: while the leader is lost and the robot
    /// rests, towards where they were last seen (at most `search_turn_max_rad` off the
    /// path's heading); after such a turn, back onto the path's heading before the robot
    /// drives on. Only with room around the footprint, by the latest scan.
    fn spot_turn(
        &mut self,
        input: &ControlInput<'_, impl FrenetPath + ?Sized>,
        frenet: &FrenetState,
        planned: Twist,
        dt: f64,
    ) -> Option<(Twist, Reason)> {
        let p = &self.params;
        let resting = self.last_command.v <= 1e-6;
        if !resting || !self.spot_turn_clear {
            return None;
        }
        let heading = input.world_from_robot.theta;
        let path_heading = heading - frenet.heading_error_rad;
        let (target, reason) = match input.look_at {
            Some(look)
                if input.leader == LeaderStatus::Lost
                    && p.search_turn_max_rad > 0.0
                    && planned.v <= 1e-6 =>
            {
                let bearing = (look - input.world_from_robot.position()).angle();
                let off = wrap_angle(bearing - path_heading)
                    .clamp(-p.search_turn_max_rad, p.search_turn_max_rad);
                (path_heading + off, Reason::LookingForLeader)
            }
            _ if self.turned_off_path => (path_heading, Reason::AligningWithPath),
            _ => return None,
        };
        let error = wrap_angle(target - heading);
        let previous = self.last_command.omega;
        let step = p.limits.alpha_max * dt;
        let on_target = error.abs() <= SPOT_TURN_DONE_RAD;
        if on_target && previous.abs() <= 1e-6 {
            // Facing the leader's last position the robot holds there, looking; on the
            // path's heading it may drive on.
            if reason == Reason::AligningWithPath {
                self.turned_off_path = false;
            }
            return None;
        }
        if reason == Reason::LookingForLeader {
            self.turned_off_path = true;
        }
        // Slow into the target heading at the turn-acceleration limit.
        let wanted = if on_target {
            0.0
        } else {
            let braking_rate = (2.0 * p.limits.alpha_max * error.abs()).sqrt();
            error.signum() * braking_rate.min(p.spot_turn_rate_rad_s)
        };
        let omega = wanted.clamp(previous - step, previous + step);
        Some((Twist::new(0.0, omega), reason))
    }

    fn set_alarm(&mut self, on: bool, reason: Reason, stamp: Timestamp, events: &mut Vec<Event>) {
        if on != self.alarm {
            let kind = if on {
                EventKind::AlarmOn
            } else {
                EventKind::AlarmOff
            };
            events.push(Event {
                stamp,
                kind,
                reason,
            });
            self.alarm = on;
        }
    }

    fn decide<P: FrenetPath + ?Sized>(
        &mut self,
        input: &ControlInput<'_, P>,
        dt: f64,
        events: &mut Vec<Event>,
    ) -> Twist {
        let stamp = input.stamp;
        let p = self.params;
        let following = self.mode == DriveMode::Follow;
        if let Some(points) = input.scan_in_robot {
            let clearance_sq = p.spot_turn_clearance_m * p.spot_turn_clearance_m;
            self.spot_turn_clear = points.iter().all(|q| q.norm_squared() > clearance_sq);
            self.last_scan = Some(stamp);
        }

        // 1. Estimator fault: stop now and wait.
        if input.estimator == EstimatorStatus::Fault {
            self.set_state(MotionState::Fault, Reason::EstimatorFault, stamp, events);
            return Twist::ZERO;
        }
        if self.state == MotionState::Fault {
            self.set_state(MotionState::Idle, Reason::EstimatorRecovered, stamp, events);
        }
        if matches!(
            input.leader,
            LeaderStatus::Tracked | LeaderStatus::Reacquired
        ) {
            self.hidden_since = None;
        } else {
            let hidden_s = stamp.secs_since(*self.hidden_since.get_or_insert(stamp));
            if following && input.leader == LeaderStatus::Lost {
                self.set_alarm(true, Reason::LeaderLost, stamp, events);
            } else if following && hidden_s >= p.alarm_hidden_s {
                self.set_alarm(true, Reason::LeaderHidden { hidden_s }, stamp, events);
            }
        }

        // Until the first scan the way ahead is unknown: wait at rest (the robot has not
        // moved yet, so this is no emergency stop).
        if self.last_scan.is_none() && p.scan_timeout_s.is_finite() {
            let age_s = stamp.secs_since(self.first_stamp.unwrap_or(stamp));
            self.set_state(MotionState::Idle, Reason::NoScan { age_s }, stamp, events);
            return Twist::ZERO;
        }

        // 2. A valid path ahead, and the robot on it.
        let Some(path) = input
            .path
            .filter(|path| path.length().is_finite() && path.length() > 0.0)
        else {
            self.set_state(MotionState::Idle, Reason::NoPath, stamp, events);
            return Twist::ZERO;
        };
        if !input.world_from_robot.is_finite() {
            self.set_state(MotionState::Idle, Reason::InvalidPose, stamp, events);
            return Twist::ZERO;
        }
        let mut frenet = FrenetState::of(path, input.world_from_robot, self.s_hint);
        if frenet.is_none_or(|f| f.lateral_m.abs() > p.max_lateral_m) && self.s_hint.is_some() {
            // The hint may belong to an older path: try a global projection.
            frenet = FrenetState::of(path, input.world_from_robot, None);
        }
        let Some(frenet) = frenet else {
            self.set_state(MotionState::Idle, Reason::PathUnusable, stamp, events);
            return Twist::ZERO;
        };
        self.report.frenet = Some(frenet);
        if frenet.lateral_m.abs() > p.max_lateral_m
            || frenet.heading_error_rad.abs() > p.max_heading_error_rad
        {
            let reason = Reason::OffPath {
                lateral_m: frenet.lateral_m,
                heading_error_rad: frenet.heading_error_rad,
            };
            self.set_state(MotionState::Idle, reason, stamp, events);
            return Twist::ZERO;
        }
        self.s_hint = Some(frenet.s.clamp(0.0, path.length()));
        let length = path.length();
        let s = frenet.s;

        // The alarm: the leader is the path's end.
        if following {
            let distance_m = length - s;
            if distance_m > p.alarm_distance_m {
                self.set_alarm(true, Reason::LeaderTooFar { distance_m }, stamp, events);
            } else if matches!(
                input.leader,
                LeaderStatus::Tracked | LeaderStatus::Reacquired
            ) && distance_m < p.alarm_distance_m - p.alarm_hysteresis_m
            {
                self.set_alarm(false, Reason::LeaderBack { distance_m }, stamp, events);
            }
        }

        // 3. Obstacles in the corridor ahead.
        let seen = input.leader == LeaderStatus::Tracked;
        if let Some(points) = input.scan_in_robot {
            let s_end = if following && seen {
                length - p.leader_exclusion_m
            } else if following {
                length
            } else {
                length + p.front_extent_m
            };
            match find_obstacle(&p.corridor, path, input.world_from_robot, s, s_end, points) {
                Some(hit) => {
                    self.obstacle = Some(Obstacle {
                        s: hit.s,
                        last_seen: stamp,
                    })
                }
                None => {
                    if self
                        .obstacle
                        .is_some_and(|o| stamp.secs_since(o.last_seen) >= p.obstacle_clear_s)
                    {
                        self.obstacle = None;
                    }
                }
            }
        }
        // Before the first scan ever, the age counts from the first step.
        let scan_age_s = stamp.secs_since(self.last_scan.or(self.first_stamp).unwrap_or(stamp));
        let scan_stale = scan_age_s > p.scan_timeout_s;

        // 4. Where the robot must be at rest, and how fast it may go.
        let end_stop = if following && seen {
            let beyond_end_m = input.leader_standing_at.map_or(0.0, |leader| {
                let end = path.pose_at(length);
                (leader - end.position()).dot(Point2::from_angle(end.theta))
            });
            length - (p.speed.follow_distance_m - beyond_end_m.max(0.0)).max(0.0)
        } else if following {
            length - p.hidden_follow_distance_m.min(p.speed.follow_distance_m)
        } else {
            length
        };
        let mut stop_s = end_stop;
        let mut cap = p.limits.v_max;
        if let Some(obstacle) = self.obstacle {
            stop_s = stop_s.min(obstacle.s - p.front_extent_m - p.stop_clearance_m);
            cap = cap.min(p.slow_speed_m_s);
        }
        if scan_stale {
            stop_s = stop_s.min(s);
        }
        if self.state == MotionState::Blocked && self.obstacle.is_some() {
            // Stay at rest until the obstacle has cleared: no creeping on its noisy edge.
            stop_s = stop_s.min(s);
        }
        let holding = matches!(
            self.state,
            MotionState::Holding | MotionState::Arrived | MotionState::Turning
        );
        if holding && self.obstacle.is_none() && !scan_stale && end_stop - s <= p.resume_gap_m {
            // Stay put until the stop point has moved on by more than the resume gap.
            stop_s = stop_s.min(s);
        }
        let plan = self.planner.plan(path, s, stop_s, cap, &p.limits, dt);
        let step_m = self.last_command.v.max(0.0) * dt;
        let kappa = self.follower.curvature_over_step(&frenet, path, step_m);
        let mut twist = p.limits.shape(kappa, plan.v, self.last_command, dt);
        self.report.kappa = kappa;
        self.report.plan = Some(plan);
        self.report.stop_s = Some(stop_s);

        // 5. Turning on the spot, from rest.
        let spot_turn = if following && !scan_stale {
            self.spot_turn(input, &frenet, twist, dt)
        } else {
            None
        };
        if let Some((turn, _)) = spot_turn {
            twist = turn;
        }

        // The state that describes this command.
        let at_rest = twist.v <= 1e-6;
        let (to, reason) = if let Some((_, reason)) = spot_turn {
            (MotionState::Turning, reason)
        } else if let Some(obstacle) = self.obstacle {
            let distance_m = obstacle.s - s;
            if at_rest {
                (
                    MotionState::Blocked,
                    Reason::StoppedForObstacle { distance_m },
                )
            } else {
                (MotionState::Slowing, Reason::ObstacleAhead { distance_m })
            }
        } else if scan_stale {
            (MotionState::Blocked, Reason::NoScan { age_s: scan_age_s })
        } else if (end_stop - s <= p.hold_tolerance_m && twist.v <= 0.05)
            || (holding && end_stop - s <= p.resume_gap_m)
        {
            // At rest at the stop point, or holding until it has moved on by the gap.
            if following {
                (MotionState::Holding, Reason::ReachedFollowDistance)
            } else {
                (MotionState::Arrived, Reason::EndOfPath)
            }
        } else {
            let reason = match self.state {
                MotionState::Slowing => Reason::ObstacleCleared,
                MotionState::Blocked if self.blocked_by_scan => Reason::ScanResumed,
                MotionState::Blocked => Reason::ObstacleCleared,
                MotionState::Holding => Reason::LeaderMovedOn,
                MotionState::Arrived => Reason::PathExtended,
                _ => Reason::PathAvailable,
            };
            (MotionState::Following, reason)
        };
        if to == MotionState::Blocked {
            self.blocked_by_scan = matches!(reason, Reason::NoScan { .. });
        }
        self.set_state(to, reason, stamp, events);
        twist
    }
}
