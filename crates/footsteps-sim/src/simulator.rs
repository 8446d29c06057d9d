//! The simulator: one synchronous `step` per physics tick that moves every body, detects
//! collisions and samples the sensors that became due.

use crate::appearance::{Jitter, clutter_crops, jittered};
use crate::error::SimError;
use crate::geometry::{Circle, Segment, point_in_polygon};
use crate::map::SimMap;
use crate::person::{Behaviour, Footstep, Motion, PersonId, PersonTruth, Walker, WalkerEvent};
use crate::robot::{Footprint, Robot};
use crate::scenario::{ExpectedEvent, ObstacleShape, Scenario};
use crate::sensors::SensorMounts;
use crate::sensors::camera::{CameraModel, CameraScene, CameraTruth};
use crate::sensors::lidar::LidarModel;
use crate::sensors::odometry::OdometryModel;
use crate::sensors::render::{CameraOutput, Textures};
use crate::social_force::{Neighbour, Pedestrian};
use footsteps_core::{CameraFrame, CameraIntrinsics, Message, Point2, Pose2, Timestamp, Twist};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// A pose at a time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimedPose {
    /// When.
    pub stamp: Timestamp,
    /// The pose in ⟨W⟩.
    pub pose: Pose2,
}

/// The true state of the world after a step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// Time of this state.
    pub stamp: Timestamp,
    /// `world_from_robot`.
    pub robot: Pose2,
    /// The robot's realised body twist.
    pub robot_twist: Twist,
    /// `world_from_odom`: how far the odometry frame has drifted from ⟨W⟩.
    pub world_from_odom: Pose2,
    /// The leader.
    pub leader: PersonTruth,
    /// The pedestrians present in the world, in scenario order.
    pub pedestrians: Vec<PersonTruth>,
    /// Whether the leader stood during the last step only because the robot's alarm asked
    /// them to (not for a scripted stop, the bootstrap or the route's end).
    pub leader_waiting: bool,
}

/// What the robot ran into.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CollisionTarget {
    /// A wall of the map.
    Wall,
    /// An obstacle, by name.
    Obstacle(String),
    /// A person.
    Person(PersonId),
}

/// Something that happened during a step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SimEvent {
    /// The robot's footprint began touching something. For walls and obstacles (with
    /// `stop_on_collision`) the motion was refused and the robot stopped.
    Collision {
        /// When.
        stamp: Timestamp,
        /// What.
        target: CollisionTarget,
        /// The robot's pose at contact.
        robot: Pose2,
        /// The robot's speed at contact (m/s, signed along its heading).
        robot_speed_m_s: f64,
        /// How fast the two were approaching each other at contact (m/s, along the line
        /// between them; for walls and obstacles the robot's own speed toward them).
        closing_speed_m_s: f64,
    },
    /// An obstacle appeared.
    ObstacleAppeared {
        /// When.
        stamp: Timestamp,
        /// Which.
        name: String,
    },
    /// An obstacle went away.
    ObstacleVanished {
        /// When.
        stamp: Timestamp,
        /// Which.
        name: String,
    },
    /// A pedestrian entered the world.
    PersonAppeared {
        /// When.
        stamp: Timestamp,
        /// Who.
        id: PersonId,
    },
    /// A pedestrian left the world.
    PersonVanished {
        /// When.
        stamp: Timestamp,
        /// Who.
        id: PersonId,
    },
    /// The leader reached the end of the route.
    LeaderRouteFinished {
        /// When.
        stamp: Timestamp,
    },
    /// The command was not finite and was replaced by a stop.
    InvalidCommand {
        /// When.
        stamp: Timestamp,
    },
}

/// Everything one step produced.
#[derive(Debug, Clone)]
pub struct StepOutput {
    /// The time at the end of the step.
    pub stamp: Timestamp,
    /// Sensor messages that became due during the step, ordered by stamp (odometry, then
    /// scan, then camera at equal stamps).
    pub messages: Vec<Message>,
    /// The true state at `stamp`.
    pub truth: GroundTruth,
    /// The truth behind each camera message (`Message::People` or `Message::Camera`) in
    /// `messages`, in the same order.
    pub camera_truth: Vec<CameraTruth>,
    /// Collisions and other happenings.
    pub events: Vec<SimEvent>,
}

/// A periodic sensor schedule: due times `first + k·period`, fired at the first physics
/// tick at or after each.
#[derive(Debug, Clone)]
struct Schedule {
    enabled: bool,
    first_ns: i64,
    period_ns: f64,
    k: u64,
}

impl Schedule {
    fn new(enabled: bool, rate_hz: f64, first_s: f64) -> Self {
        Self {
            enabled,
            first_ns: (first_s * 1e9).round() as i64,
            period_ns: 1e9 / rate_hz,
            k: 0,
        }
    }

    fn due(&self) -> i64 {
        self.first_ns + (self.k as f64 * self.period_ns).round() as i64
    }

    /// Whether the sensor fires at `now`; skips every due time already passed, so a rate
    /// above the physics rate is capped at one message per step.
    fn fire(&mut self, now_ns: i64) -> bool {
        if !self.enabled || self.due() > now_ns {
            return false;
        }
        while self.due() <= now_ns {
            self.k += 1;
        }
        true
    }
}

/// The simulated world: build it from a [`Scenario`] and a seed, then call
/// [`Simulator::step`] with the robot's command once per physics tick.
#[derive(Debug, Clone)]
pub struct Simulator {
    scenario: Scenario,
    seed: u64,
    dt: f64,
    dt_ns: i64,
    steps: i64,
    time: Timestamp,
    robot: Robot,
    leader: Walker,
    pedestrians: Vec<Walker>,
    present: Vec<bool>,
    lidar: LidarModel,
    camera: CameraModel,
    odometry: OdometryModel,
    lidar_schedule: Schedule,
    camera_schedule: Schedule,
    odometry_schedule: Schedule,
    obstacle_active: Vec<bool>,
    obstacle_segments: Vec<Segment>,
    obstacle_circles: Vec<Circle>,
    contacts: BTreeSet<CollisionTarget>,
    leader_trajectory: Vec<TimedPose>,
    robot_trajectory: Vec<TimedPose>,
    footsteps: Vec<Footstep>,
    scratch_circles: Vec<Circle>,
    scratch_ids: Vec<u32>,
}

/// The group of the leader and of whoever walks alongside them.
const LEADER_GROUP: u32 = 0;

/// How far (m) from a pedestrian walls are looked up for their push: the wall force has
/// fallen below 0.03 m/s² there.
const WALL_QUERY_M: f64 = 1.5;

/// How far (m) the robot must get from a wall or obstacle before touching it again counts
/// as a new collision.
const CONTACT_MARGIN_M: f64 = 0.02;

/// RNG stream numbers, fixed so that adding a sensor never changes another's noise.
const STREAM_LIDAR: u64 = 1;
const STREAM_CAMERA: u64 = 2;
const STREAM_ODOMETRY: u64 = 3;
const STREAM_APPEARANCE: u64 = 4;

fn stream(seed: u64, k: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(k);
    rng
}

impl Simulator {
    /// Builds the world of `scenario` with its noise drawn from `seed` (ChaCha8). The same
    /// scenario and seed always give the same run.
    pub fn new(scenario: &Scenario, seed: u64) -> Result<Self, SimError> {
        scenario.validate()?;
        let s = scenario.clone();
        let dt = s.physics_dt_s;
        let dt_ns = ((dt * 1e9).round() as i64).max(1);
        let walker = |id: PersonId, p: &crate::scenario::PersonSpec| {
            Walker::new(
                id,
                p.params.clone(),
                p.start,
                p.behaviour.clone(),
                p.start_time_s,
                p.hidden_before_start,
                p.vanish_at_end,
            )
        };
        let mut leader = walker(PersonId::LEADER, &s.leader);
        if let Some(reaction_s) = s.leader.alarm_reaction_s {
            leader.heed_alarm(reaction_s);
        }
        // Group 0 is the leader's: a pedestrian alongside the leader walks with them.
        let mut group_ids: BTreeMap<&str, u32> = BTreeMap::new();
        let pedestrians: Vec<Walker> = s
            .pedestrians
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let mut w = walker(PersonId(i as u32 + 1), p);
                w.motion = Motion::Social;
                w.avoids_robot = p.avoids_robot;
                w.group = match (&p.behaviour, p.group.as_deref()) {
                    (Behaviour::Alongside { .. }, _) => Some(LEADER_GROUP),
                    (_, Some(name)) => {
                        let next = group_ids.len() as u32 + 1;
                        Some(*group_ids.entry(name).or_insert(next))
                    }
                    (_, None) => None,
                };
                w
            })
            .collect();
        let present = pedestrians.iter().map(|w| w.present(0.0)).collect();
        let c = &s.sensors.camera;
        let jitter = Jitter {
            scale: c.crop_scale_jitter,
            brightness: c.crop_brightness_jitter,
            variants: c.crop_variants,
        };
        let mut appearance_rng = stream(seed, STREAM_APPEARANCE);
        let mut crops = BTreeMap::new();
        let people = std::iter::once(&s.leader).chain(s.pedestrians.iter());
        for (i, spec) in people.enumerate() {
            if let Some(source) = spec
                .appearance
                .as_deref()
                .and_then(|id| s.appearance.crops(id))
            {
                crops.insert(
                    PersonId(i as u32),
                    jittered(source, jitter, &mut appearance_rng),
                );
            }
        }
        let clutter = if s.appearance.is_empty() {
            Vec::new()
        } else {
            clutter_crops(4, &mut appearance_rng)
        };
        let lidar = LidarModel::new(s.sensors.lidar.clone(), stream(seed, STREAM_LIDAR));
        let mut camera = CameraModel::new(c.clone(), stream(seed, STREAM_CAMERA), crops, clutter);
        if c.output == CameraOutput::Images {
            camera = camera.render_with(Textures::builtin()?);
        }
        let odometry =
            OdometryModel::new(s.sensors.odometry.clone(), stream(seed, STREAM_ODOMETRY));
        let l = &s.sensors.lidar;
        let lidar_schedule = Schedule::new(l.enabled, l.rate_hz, l.first_scan_s);
        let camera_schedule = Schedule::new(
            c.enabled,
            c.rate_hz,
            c.first_frame_s.unwrap_or(1.0 / c.rate_hz),
        );
        let o = &s.sensors.odometry;
        let odometry_schedule = Schedule::new(o.enabled, o.rate_hz, 1.0 / o.rate_hz);
        let robot = Robot::new(s.robot.params.clone(), s.robot.start);
        let obstacle_active = vec![false; s.obstacles.len()];
        let mut sim = Self {
            seed,
            dt,
            dt_ns,
            steps: 0,
            time: Timestamp::ZERO,
            robot,
            leader,
            pedestrians,
            present,
            lidar,
            camera,
            odometry,
            lidar_schedule,
            camera_schedule,
            odometry_schedule,
            obstacle_active,
            obstacle_segments: Vec::new(),
            obstacle_circles: Vec::new(),
            contacts: BTreeSet::new(),
            leader_trajectory: Vec::new(),
            robot_trajectory: Vec::new(),
            footsteps: Vec::new(),
            scratch_circles: Vec::new(),
            scratch_ids: Vec::new(),
            scenario: s,
        };
        let _ = sim.update_obstacles(Timestamp::ZERO);
        sim.leader_trajectory.push(TimedPose {
            stamp: Timestamp::ZERO,
            pose: sim.leader.pose,
        });
        sim.robot_trajectory.push(TimedPose {
            stamp: Timestamp::ZERO,
            pose: sim.robot.pose,
        });
        Ok(sim)
    }

    /// The robot's audible alarm went on or off now. A leader who heeds it
    /// ([`PersonSpec::alarm_reaction_s`](crate::PersonSpec::alarm_reaction_s)) stands still
    /// while it sounds, as the paper's protocol asks: the alarm calls the leader's attention.
    pub fn set_alarm(&mut self, on: bool) {
        self.leader.hear_alarm(self.time.as_secs_f64(), on);
    }

    /// Advances the world by one physics step with the robot's `command` (clamped and
    /// slewed by the robot's limits) and returns what became due.
    pub fn step(&mut self, command: Twist) -> StepOutput {
        let t0_s = self.time.as_secs_f64();
        self.steps += 1;
        let now = Timestamp::from_nanos(self.steps * self.dt_ns);
        let mut events = Vec::new();
        if !command.is_finite() {
            events.push(SimEvent::InvalidCommand { stamp: now });
        }

        // People move first, from their state at the step start.
        let leader_before = self.leader.truth();
        for ev in self.leader.advance(t0_s, self.dt, None) {
            match ev {
                WalkerEvent::Footfall(left) => {
                    let legs = self.leader.truth().legs;
                    let position = if left { legs[0] } else { legs[1] };
                    self.footsteps.push(Footstep {
                        stamp: now,
                        position,
                        left,
                    });
                }
                WalkerEvent::Finished => events.push(SimEvent::LeaderRouteFinished { stamp: now }),
            }
        }
        let t1_s = now.as_secs_f64();
        self.move_pedestrians(t0_s, &leader_before);
        for (w, present) in self.pedestrians.iter_mut().zip(self.present.iter_mut()) {
            let is = w.present(t1_s);
            if is != *present {
                events.push(if is {
                    SimEvent::PersonAppeared {
                        stamp: now,
                        id: w.id,
                    }
                } else {
                    SimEvent::PersonVanished {
                        stamp: now,
                        id: w.id,
                    }
                });
                *present = is;
            }
        }
        events.extend(self.update_obstacles(now));

        // The robot moves unless a bumper stops it.
        let twist = self.robot.realised_twist(command, self.dt);
        // The speed it had when a bumper stopped it is the speed it hit with.
        let attempted_v = twist.v;
        let candidate = self.robot.predicted_pose(twist, self.dt);
        let fp = self.robot.params.footprint;
        let mut touching = self.static_contacts(candidate, fp);
        let blocked = !touching.is_empty()
            && self.robot.params.stop_on_collision
            && self.static_contacts(self.robot.pose, fp).is_empty();
        if blocked {
            self.robot.twist = Twist::ZERO;
        } else {
            self.robot.pose = candidate;
            self.robot.twist = twist;
        }
        // A contact lasts until the robot is clearly away from it, so that a robot pushing
        // against a wall reports one collision, not one per bounce.
        if self
            .contacts
            .iter()
            .any(|c| !matches!(c, CollisionTarget::Person(_)))
        {
            let lingering = self.static_contacts(self.robot.pose, fp.inflated(CONTACT_MARGIN_M));
            touching.extend(lingering.into_iter().filter(|c| self.contacts.contains(c)));
        }
        self.odometry.integrate(self.robot.twist, self.dt);
        self.time = now;

        let truth = self.truth();
        for p in std::iter::once(&truth.leader).chain(truth.pedestrians.iter()) {
            if fp.hits_circle(self.robot.pose, &Circle::new(p.body, p.body_radius_m)) {
                touching.insert(CollisionTarget::Person(p.id));
            }
        }
        let robot_velocity = self.robot.pose.heading() * self.robot.twist.v;
        for target in touching.difference(&self.contacts) {
            let closing_speed_m_s = match target {
                CollisionTarget::Person(id) => std::iter::once(&truth.leader)
                    .chain(truth.pedestrians.iter())
                    .find(|p| p.id == *id)
                    .map_or(0.0, |p| {
                        let towards = p.body - self.robot.pose.position();
                        let d = towards.norm().max(1e-9);
                        (robot_velocity - p.velocity).dot(towards) / d
                    }),
                _ => attempted_v.abs(),
            };
            let robot_speed_m_s = match target {
                CollisionTarget::Person(_) => self.robot.twist.v,
                _ => attempted_v,
            };
            events.push(SimEvent::Collision {
                stamp: now,
                target: target.clone(),
                robot: self.robot.pose,
                robot_speed_m_s,
                closing_speed_m_s,
            });
        }
        self.contacts = touching;
        self.leader_trajectory.push(TimedPose {
            stamp: now,
            pose: truth.leader.pose,
        });
        self.robot_trajectory.push(TimedPose {
            stamp: now,
            pose: truth.robot,
        });

        let mut messages = Vec::new();
        let mut camera_truth = Vec::new();
        let now_ns = now.nanos();
        if self.odometry_schedule.fire(now_ns) {
            messages.push(Message::Odometry(self.odometry.message(now)));
        }
        if self.lidar_schedule.fire(now_ns) {
            let world_from_lidar = self.robot.pose * self.scenario.sensors.mounts.robot_from_lidar;
            self.scratch_circles.clear();
            for p in std::iter::once(&truth.leader).chain(truth.pedestrians.iter()) {
                self.scratch_circles
                    .extend(p.legs.iter().map(|&c| Circle::new(c, p.leg_radius_m)));
            }
            self.scratch_circles
                .extend_from_slice(&self.obstacle_circles);
            let segments: [&[Segment]; 2] = [self.scenario.map.segments(), &self.obstacle_segments];
            messages.push(Message::Scan(self.lidar.scan(
                now,
                world_from_lidar,
                &segments,
                &self.scratch_circles,
            )));
        }
        if self.camera_schedule.fire(now_ns) {
            let mut people = Vec::with_capacity(1 + truth.pedestrians.len());
            people.push(truth.leader.clone());
            people.extend(truth.pedestrians.iter().cloned());
            let scene = CameraScene::new(
                self.robot.pose,
                &self.scenario.sensors.mounts,
                &people,
                &self.scenario.map,
                &self.obstacle_segments,
                &self.obstacle_circles,
            );
            let (message, labels) = match self.camera.params.output {
                CameraOutput::Boxes => {
                    let (obs, labels) = self.camera.observe(now, &scene);
                    (Message::People(obs), labels)
                }
                CameraOutput::Images => {
                    let (frame, labels) = self.camera.render(now, &scene);
                    (Message::Camera(frame), labels)
                }
            };
            messages.push(message);
            camera_truth.push(labels);
        }
        StepOutput {
            stamp: now,
            messages,
            truth,
            camera_truth,
            events,
        }
    }

    /// Static things (walls, active obstacles) the footprint `fp` at `pose` touches.
    fn static_contacts(&self, pose: Pose2, fp: Footprint) -> BTreeSet<CollisionTarget> {
        let mut out = BTreeSet::new();
        let map = &self.scenario.map;
        let hit_wall = match fp {
            Footprint::Circle { radius_m } => map
                .index()
                .any_within(map.segments(), pose.position(), radius_m)
                .is_some(),
            Footprint::Rectangle { .. } => {
                let r = fp.bounding_radius();
                let p = pose.position();
                let mut ids = Vec::new();
                map.index().candidates(
                    footsteps_core::Point2::new(p.x - r, p.y - r),
                    footsteps_core::Point2::new(p.x + r, p.y + r),
                    &mut ids,
                );
                ids.iter()
                    .any(|&id| fp.hits_segment(pose, &map.segments()[id as usize]))
            }
        };
        if hit_wall {
            out.insert(CollisionTarget::Wall);
        }
        for (o, _) in self
            .scenario
            .obstacles
            .iter()
            .zip(&self.obstacle_active)
            .filter(|(_, a)| **a)
        {
            let hit = match &o.shape {
                ObstacleShape::Polygon(points) => {
                    point_in_polygon(pose.position(), points)
                        || o.segments().iter().any(|s| fp.hits_segment(pose, s))
                }
                ObstacleShape::Circle(c) => fp.hits_circle(pose, c),
            };
            if hit {
                out.insert(CollisionTarget::Obstacle(o.name.clone()));
            }
        }
        out
    }

    /// Switches obstacles on and off for time `now`, rebuilding the caches on change.
    fn update_obstacles(&mut self, now: Timestamp) -> Vec<SimEvent> {
        let t = now.as_secs_f64();
        let mut events = Vec::new();
        let mut changed = false;
        for (o, active) in self
            .scenario
            .obstacles
            .iter()
            .zip(self.obstacle_active.iter_mut())
        {
            let is = o.active_at(t);
            if is != *active {
                changed = true;
                *active = is;
                events.push(if is {
                    SimEvent::ObstacleAppeared {
                        stamp: now,
                        name: o.name.clone(),
                    }
                } else {
                    SimEvent::ObstacleVanished {
                        stamp: now,
                        name: o.name.clone(),
                    }
                });
            }
        }
        if changed {
            self.obstacle_segments.clear();
            self.obstacle_circles.clear();
            for (o, _) in self
                .scenario
                .obstacles
                .iter()
                .zip(&self.obstacle_active)
                .filter(|(_, a)| **a)
            {
                match &o.shape {
                    ObstacleShape::Polygon(_) => self.obstacle_segments.extend(o.segments()),
                    ObstacleShape::Circle(c) => self.obstacle_circles.push(*c),
                }
            }
        }
        events
    }

    /// The true state now.
    pub fn truth(&self) -> GroundTruth {
        let t = self.time.as_secs_f64();
        GroundTruth {
            stamp: self.time,
            robot: self.robot.pose,
            robot_twist: self.robot.twist,
            world_from_odom: self.world_from_odom(),
            leader: self.leader.truth(),
            pedestrians: self
                .pedestrians
                .iter()
                .filter(|w| w.present(t))
                .map(Walker::truth)
                .collect(),
            leader_waiting: self.leader.waiting_for_robot(),
        }
    }

    /// Moves every pedestrian one step by the social force model, all from the state at
    /// the step's start (so the order of the pedestrians does not matter). The leader is
    /// scripted: the others step round them, but nothing pushes the leader.
    fn move_pedestrians(&mut self, t0_s: f64, leader_before: &PersonTruth) {
        let forces = &self.scenario.social_force;
        let dt = self.dt;
        let mut desired = Vec::with_capacity(self.pedestrians.len());
        for w in &mut self.pedestrians {
            let (velocity, _) = w.desired_velocity(
                t0_s,
                Some(leader_before),
                forces.standing_return_s,
                forces.route_lookahead_m,
            );
            desired.push(velocity);
        }
        let robot_velocity = self.robot.pose.heading() * self.robot.twist.v;
        let robot = Neighbour {
            position: self.robot.pose.position(),
            velocity: robot_velocity,
            radius_m: self.robot.params.footprint.bounding_radius(),
            anticipated: true,
        };
        // Every body present at the step's start: the leader first, then the pedestrians.
        let mut bodies: Vec<(Neighbour, Option<u32>)> =
            Vec::with_capacity(1 + self.pedestrians.len());
        bodies.push((
            Neighbour {
                position: leader_before.pose.position(),
                velocity: leader_before.velocity,
                radius_m: leader_before.body_radius_m,
                anticipated: true,
            },
            Some(LEADER_GROUP),
        ));
        let mut body_of = Vec::with_capacity(self.pedestrians.len());
        for (w, &present) in self.pedestrians.iter().zip(&self.present) {
            if present {
                body_of.push(Some(bodies.len()));
                bodies.push((
                    Neighbour {
                        position: w.pose.position(),
                        velocity: w.velocity,
                        radius_m: w.params.body_radius_m,
                        anticipated: true,
                    },
                    w.group,
                ));
            } else {
                body_of.push(None);
            }
        }
        let mut groups: BTreeMap<u32, (Point2, usize)> = BTreeMap::new();
        for (body, group) in &bodies {
            if let Some(g) = group {
                let entry = groups.entry(*g).or_insert((Point2::ORIGIN, 0));
                entry.0 = entry.0 + body.position;
                entry.1 += 1;
            }
        }
        let map = &self.scenario.map;
        let mut velocities = Vec::with_capacity(self.pedestrians.len());
        for (i, w) in self.pedestrians.iter().enumerate() {
            let Some(me) = body_of[i] else {
                velocities.push(Point2::ORIGIN);
                continue;
            };
            let p = Pedestrian {
                position: w.pose.position(),
                velocity: w.velocity,
                radius_m: w.params.body_radius_m,
                desired_velocity: desired[i],
            };
            let mut acceleration = forces.driving(&p);
            for (j, (body, group)) in bodies.iter().enumerate() {
                if j == me {
                    continue;
                }
                let stranger = w.group.is_none() || *group != w.group;
                let neighbour = Neighbour {
                    anticipated: stranger,
                    ..*body
                };
                acceleration = acceleration + forces.neighbour_force(&p, &neighbour);
            }
            let robot = Neighbour {
                anticipated: w.avoids_robot,
                ..robot
            };
            acceleration = acceleration + forces.neighbour_force(&p, &robot);
            let reach = Point2::new(WALL_QUERY_M, WALL_QUERY_M);
            map.index().candidates(
                p.position - reach,
                p.position + reach,
                &mut self.scratch_ids,
            );
            for &id in &self.scratch_ids {
                acceleration =
                    acceleration + forces.segment_force(&p, &map.segments()[id as usize]);
            }
            for segment in &self.obstacle_segments {
                acceleration = acceleration + forces.segment_force(&p, segment);
            }
            for circle in &self.obstacle_circles {
                acceleration = acceleration + forces.circle_force(&p, circle);
            }
            if let Some((sum, n)) = w.group.and_then(|g| groups.get(&g)) {
                let centre = *sum * (1.0 / *n as f64);
                acceleration = acceleration + forces.group_cohesion(&p, centre, *n);
            }
            velocities.push(forces.integrate(&p, acceleration, dt));
        }
        for (w, velocity) in self.pedestrians.iter_mut().zip(velocities) {
            w.move_social(velocity, dt);
        }
    }

    fn world_from_odom(&self) -> Pose2 {
        // At the start the odometry frame coincides with the robot's start pose.
        let odom_from_robot = self.odometry.pose();
        self.robot.pose * odom_from_robot.inverse()
    }

    /// Simulated time now.
    pub fn time(&self) -> Timestamp {
        self.time
    }

    /// The physics step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The seed the run was built with.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The scenario's duration (s).
    pub fn duration_s(&self) -> f64 {
        self.scenario.duration_s
    }

    /// Whether the scenario's duration has elapsed.
    pub fn is_finished(&self) -> bool {
        self.time.as_secs_f64() >= self.scenario.duration_s - 0.5 * self.dt
    }

    /// The scenario being run.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The static map.
    pub fn map(&self) -> &SimMap {
        &self.scenario.map
    }

    /// Where the sensors sit on the robot.
    pub fn mounts(&self) -> &SensorMounts {
        &self.scenario.sensors.mounts
    }

    /// Renders what the camera sees now, without advancing time, whatever the scenario's
    /// camera output (for figures, tests and benchmarks). It draws from the camera's own
    /// noise stream, so it changes the noise of the frames that follow.
    pub fn render_camera(&mut self) -> Result<(CameraFrame, CameraTruth), SimError> {
        if self.camera.renderer.is_none() {
            let camera = self.camera.clone().render_with(Textures::builtin()?);
            self.camera = camera;
        }
        let truth = self.truth();
        let mut people = Vec::with_capacity(1 + truth.pedestrians.len());
        people.push(truth.leader.clone());
        people.extend(truth.pedestrians.iter().cloned());
        let scene = CameraScene::new(
            self.robot.pose,
            &self.scenario.sensors.mounts,
            &people,
            &self.scenario.map,
            &self.obstacle_segments,
            &self.obstacle_circles,
        );
        Ok(self.camera.render(self.time, &scene))
    }

    /// The camera's intrinsics (the boxes of `Message::People` live in this image).
    pub fn intrinsics(&self) -> CameraIntrinsics {
        self.camera.intrinsics
    }

    /// What the scenario is built to provoke (cases d, e, f…).
    pub fn expected_events(&self) -> &[ExpectedEvent] {
        &self.scenario.expected
    }

    /// The leader's true walking poses so far, one per physics step from t = 0: the
    /// footsteps the robot should follow.
    pub fn leader_trajectory(&self) -> &[TimedPose] {
        &self.leader_trajectory
    }

    /// The robot's true poses so far, one per physics step from t = 0.
    pub fn robot_trajectory(&self) -> &[TimedPose] {
        &self.robot_trajectory
    }

    /// The leader's heel strikes so far.
    pub fn leader_footsteps(&self) -> &[Footstep] {
        &self.footsteps
    }

    /// Whether the leader has reached the end of the route.
    pub fn leader_finished(&self) -> bool {
        self.leader.finished()
    }

    /// The noise-free LIDAR ranges (m, +∞ for no return) the robot would measure now;
    /// for tests and visualisation.
    pub fn true_lidar_ranges(&mut self) -> Vec<f64> {
        let world_from_lidar = self.robot.pose * self.scenario.sensors.mounts.robot_from_lidar;
        let truth = self.truth();
        let mut circles: Vec<Circle> = Vec::new();
        for p in std::iter::once(&truth.leader).chain(truth.pedestrians.iter()) {
            circles.extend(p.legs.iter().map(|&c| Circle::new(c, p.leg_radius_m)));
        }
        circles.extend_from_slice(&self.obstacle_circles);
        let segments: [&[Segment]; 2] = [self.scenario.map.segments(), &self.obstacle_segments];
        self.lidar
            .true_ranges(world_from_lidar, &segments, &circles)
            .to_vec()
    }
}
