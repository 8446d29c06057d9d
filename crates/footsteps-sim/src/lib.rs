//! A deterministic 2D simulator of the paper's experiments (§V): a hallway with a leader,
//! pedestrians and obstacles, a unicycle robot, and the sensors the real robot carries.
//!
//! ```text
//!  Scenario (TOML) ──▶ Simulator::new(&scenario, seed)
//!                         │  step(Twist) every physics tick (10 ms)
//!                         ▼
//!  StepOutput { messages: [Odometry 50 Hz, LaserScan 20 Hz, PersonObservations 15 Hz],
//!               truth: GroundTruth, camera_truth: [CameraTruth], events: [SimEvent] }
//! ```
//!
//! - **World**: walls as segments ([`SimMap`], from polygon TOML or ROS map_server
//!   PGM+YAML), obstacles that appear and vanish, people as a body cylinder plus two leg
//!   circles at LIDAR height.
//! - **People**: the leader walks a scripted route with human-like unicycle dynamics;
//!   pedestrians walk theirs by the social force model ([`social_force`]), stepping round
//!   each other, the robot (unless they do not look) and the walls; everyone has a gait
//!   phase that swings their legs and a lateral sway ([`person`]).
//! - **Robot**: a unicycle with speed and acceleration limits and a footprint; it stops at
//!   walls like a bumper and reports every new contact as a [`SimEvent::Collision`].
//! - **Sensors** ([`sensors`]): an RPLidar-A3-like scanner (ray cast by sweeping primitives
//!   over the beam fan), a D435-like camera with a person detector (boxes from the
//!   pinhole projection of each body, shrunk by occlusion, with misses, false positives
//!   and real appearance crops), and drifting wheel odometry.
//! - **Ground truth** of every body at every step, and the truth behind every camera
//!   observation in a separate [`CameraTruth`], never inside the observation.
//!
//! The library is synchronous and pure: no I/O in `step`, no threads, no clocks. All
//! randomness comes from ChaCha8 streams derived from the seed (one per sensor), so the
//! same scenario and seed give the same run, bit for bit.

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod appearance;
mod error;
mod geometry;
mod index;
mod map;
pub mod person;
pub mod random_world;
mod raycast;
mod robot;
mod scenario;
pub mod sensors;
mod simulator;
pub mod social_force;

pub use appearance::{AppearanceBank, identity_of};
pub use error::SimError;
pub use geometry::{Circle, Segment, point_in_polygon, polyline_segments};
pub use map::{
    SimMap, grid_outline, load_ros_map, mark_unreachable_unknown, rasterise, write_ros_map,
};
pub use person::{Behaviour, Footstep, PersonId, PersonTruth, WalkerParams, Waypoint};
pub use raycast::BeamFan;
pub use robot::{Footprint, RobotParams};
pub use scenario::{
    ExpectedEvent, ExpectedKind, MAX_DURATION_S, ObstacleShape, ObstacleSpec, PersonSpec,
    RobotSpec, Scenario, ScenarioKind,
};
pub use sensors::{
    CameraOutput, CameraParams, CameraTruth, LidarParams, ObservationLabel, ObservationSource,
    OdometryParams, RenderParams, SensorMounts, SensorParams,
};
pub use simulator::{CollisionTarget, GroundTruth, SimEvent, Simulator, StepOutput, TimedPose};
pub use social_force::SocialForceParams;
