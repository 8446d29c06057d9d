//! Every parameter of the [`super::Follower`], one block per stage.

use footsteps_control::SupervisorParams;
use footsteps_core::{Isometry3, Pose2};
use footsteps_estimation::leader::LeaderTrackerParams;
use footsteps_path::{IncrementalLoessParams, ReconstructorParams};
use footsteps_vision::identify::IdentifierParams;
use footsteps_vision::reid::KnnParams;

/// Where the sensors sit on the robot (the calibration of the paper's §II).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorMounting {
    /// The LIDAR in the robot frame. Default: 0.15 m ahead of the wheel axle.
    pub robot_from_lidar: Pose2,
    /// The camera's optical frame in the LIDAR frame, ^L T_C. Default: 5 cm ahead of
    /// and 0.7 m above the scan plane, looking forward.
    pub lidar_from_camera: Isometry3,
    /// Height of a person's body centre above the LIDAR scan plane (m), used to place the
    /// filter's leader prior in the image. Default 0.575 m (a 1.75 m person, LIDAR at 0.3 m).
    pub body_centre_above_lidar_m: f64,
}

impl Default for SensorMounting {
    fn default() -> Self {
        Self {
            robot_from_lidar: Pose2::new(0.15, 0.0, 0.0),
            lidar_from_camera: Isometry3::forward_camera([0.05, 0.0, 0.7], 0.0),
            body_centre_above_lidar_m: 0.575,
        }
    }
}

/// How the camera's people are told apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Recognition {
    /// The paper's method: CNN embeddings and the online KNN, with the drift gate.
    #[default]
    Cnn,
    /// Geometry only: the box whose LIDAR-frame position is nearest the filter's
    /// prediction (the box in front during bootstrap). Cheap; for CPU-starved robots and
    /// fast evaluations.
    Geometric,
}

/// All parameters of the pipeline.
#[derive(Debug, Clone, PartialEq)]
pub struct FollowerParams {
    /// Sensor mounting.
    pub mounting: SensorMounting,
    /// Clustering, the tracker of every person, world filter.
    pub tracker: LeaderTrackerParams,
    /// Recorder, LOESS, resampling, spline.
    pub path: ReconstructorParams,
    /// Path follower, speed planner, safety supervisor.
    pub control: SupervisorParams,
    /// Leader identification in the image.
    pub identifier: IdentifierParams,
    /// The KNN recogniser.
    pub knn: KnnParams,
    /// The embedder's network input (width, height) in pixels. Default 224×224, as the
    /// network was trained; 96×160 halves the time per crop and keeps the re-id accuracy on
    /// ccf_test (docs/benchmarks/vision.md). Multiples of 32.
    pub embedder_input_px: (u32, u32),
    /// The engine the detector and the embedder run on. Default ONNX Runtime, which falls
    /// back to tract when its library is not there.
    pub inference_engine: footsteps_vision::engine::InferenceEngine,
    /// The image tracker run between detection steps on camera frames. Default CSRT,
    /// the paper's choice (§V).
    pub image_tracker: footsteps_vision::track::TrackerKind,
    /// The folder of other people's crops whose embeddings are the KNN's negatives, when
    /// the robot config names one (resolved against the config file's folder). `None`:
    /// the shipped `testdata/vision/gallery`.
    pub gallery_dir: Option<std::path::PathBuf>,
    /// CNN or geometric recognition.
    pub recognition: Recognition,
    /// Added to the camera's depth at a leader box to reach the body's centre (m): a
    /// depth camera sees the front of the torso. Default 0.2 m, about half a torso's depth.
    pub depth_to_body_centre_m: f64,
    /// Radius (px) of the vision gate around the filter's projected leader. Default 80.
    pub prior_radius_px: f64,
    /// Largest gap (m) between the camera's leader point and the filter's prediction for
    /// the geometric recogniser to accept a box. Default 0.7 m.
    pub geometric_gate_m: f64,
    /// After the leader is lost, the geometric recogniser offers the box nearest the
    /// leader's last known position within this distance (m), default 4.0: a leader
    /// hidden for a few seconds (a closing door) walks on about that far.
    pub geometric_reacquire_radius_m: f64,
    /// Longest time (s) the lost leader's last velocity is carried on to guess where the
    /// geometric recogniser should look for them, default 3.0: walkers stop or turn
    /// within a few seconds.
    pub geometric_reacquire_horizon_s: f64,
    /// Speed (m/s) of the path clock. Default 1.0 m/s, a walking pace. The path's LOESS
    /// smooths x(t), y(t) over neighbouring samples in its time axis; the follower stamps
    /// each position it gives the path with a clock that advances by the distance from
    /// the previous recorded position divided by this speed, i.e. by arc length, instead
    /// of by real time. With real time a leader who slows down and stops leaves samples
    /// ever further apart in t and a 30 s hole at the stop, and a local linear fit then
    /// carries the walking trend past the standing point: the smoothed polyline runs
    /// ahead of the leader and comes back, and the waypoints fold the spline into a loop.
    /// By arc length the samples stay evenly spaced whatever the pace.
    pub path_clock_speed_m_s: f64,
    /// Largest step (s) of the path clock between two recorded positions, default 0.5 s:
    /// a track re-acquired a few metres away is not one long straight run.
    pub path_max_time_step_s: f64,
    /// Below this filtered leader speed (m/s) the leader counts as standing. Default 0.2.
    /// A standing leader's estimate still jitters by a few centimetres (the legs shift,
    /// the body sways); each jitter step past the recorder's 5 cm gate would add a
    /// sample, the smoothed polyline would zig-zag on the spot and the resampler would
    /// lay waypoints back and forth there, which folds the spline into a loop.
    pub path_standing_speed_m_s: f64,
    /// While standing, positions within this distance (m) of the last position given to
    /// the path are not offered to it. Default 0.25 m: above a standing person's estimate
    /// jitter, below a stride, so the first step away is recorded again.
    pub path_standing_radius_m: f64,
    /// While the fusion coasts (no sensor sees the leader) the filter's predictions are
    /// held back from the path; when a measurement comes back within this distance (m)
    /// of where they pointed, they were right and join the path, else they are dropped
    /// and the hole is bridged from the last seen position to the new one (see
    /// `path_bridge_heading_run_m`). Default 0.3 m: a
    /// leader hidden behind a table while turning leaves the straight prediction by more.
    /// A leader lost while coasting keeps those no more uncertain than
    /// `path_coast_max_sigma_m`: they are the best guess of where the leader walked (a
    /// door closing behind them).
    pub path_coast_agreement_m: f64,
    /// Largest position uncertainty (m, the filter's worst-direction sigma) of a coasted
    /// prediction kept when the leader is lost, default 0.3: about a second of walking
    /// unseen; later predictions drift sideways by tens of centimetres.
    pub path_coast_max_sigma_m: f64,
    /// Of a leader lost while coasting, only the predictions of the coast's first this
    /// many seconds join the path, default 0.25 s: a leader who heeds the alarm (it
    /// sounds after [`footsteps_control::SupervisorParams::alarm_hidden_s`] out of sight)
    /// stands soon after, and predictions carried on through a hidden turn overshoot it.
    /// (docs/EVALUATION.md has the lab runs with 0, 0.25 and 0.5 s.)
    pub path_coast_commit_s: f64,
    /// A leader who walked on for this long (s) with the alarm sounding before they were
    /// hidden does not heed it: their predictions are kept as far as
    /// `path_coast_max_sigma_m` allows, default 1.5 s (a reaction and a stop).
    pub path_alarm_ignored_s: f64,
    /// Spacing (m) of the bridge laid from the path's end to a leader seen again after a
    /// hidden stretch, default 0.1: enough samples for the LOESS to reach the leader even
    /// if they now stand still.
    pub path_bridge_step_m: f64,
    /// The bridge waits until the leader, seen again, has walked this far (m), so that it
    /// can arrive with their heading. Default 0.4 m: half a second of walking, over which
    /// the filtered positions give the heading within a few degrees.
    pub path_bridge_heading_run_m: f64,
    /// ... or until this long (s) has passed since they were seen again; default 1.0 s.
    /// A leader who walked less than half of `path_bridge_heading_run_m` by then gets the
    /// straight bridge.
    pub path_bridge_heading_wait_s: f64,
}

impl Default for FollowerParams {
    fn default() -> Self {
        Self {
            mounting: SensorMounting::default(),
            tracker: LeaderTrackerParams::default(),
            // A narrower LOESS span than the path crate's general default: at 20 scans/s
            // and a 5 cm recorder gate, 12 neighbours span ≈ 0.6 m, which keeps a sharp
            // corner's apex within a few cm (20 neighbours cut it by up to 13 cm).
            path: ReconstructorParams {
                loess: IncrementalLoessParams {
                    neighbours: 12,
                    ..IncrementalLoessParams::default()
                },
                ..ReconstructorParams::default()
            },
            control: SupervisorParams::default(),
            identifier: IdentifierParams::default(),
            knn: KnnParams::default(),
            embedder_input_px: (224, 224),
            inference_engine: footsteps_vision::engine::InferenceEngine::default(),
            image_tracker: footsteps_vision::track::TrackerKind::Csrt,
            gallery_dir: None,
            recognition: Recognition::default(),
            depth_to_body_centre_m: 0.2,
            prior_radius_px: 80.0,
            geometric_gate_m: 0.7,
            geometric_reacquire_radius_m: 4.0,
            geometric_reacquire_horizon_s: 3.0,
            path_clock_speed_m_s: 1.0,
            path_max_time_step_s: 0.5,
            path_standing_speed_m_s: 0.2,
            path_standing_radius_m: 0.25,
            path_coast_agreement_m: 0.3,
            path_coast_max_sigma_m: 0.3,
            path_coast_commit_s: 0.25,
            path_alarm_ignored_s: 1.5,
            path_bridge_step_m: 0.1,
            path_bridge_heading_run_m: 0.4,
            path_bridge_heading_wait_s: 1.0,
        }
    }
}
