//! The paper's fusion states (§III-B) and the leader's evidence per scan, as the tracker
//! of every person derives them from the leader track ([`crate::people`]):
//!
//! | state | meaning |
//! | --- | --- |
//! | `Confirming` | the bootstrap: waiting for the camera's leader box and a confirmed track in front of the robot to agree (`PeopleTrackerParams::bootstrap_*`) |
//! | `Fused` | the leader track took a LIDAR candidate and a camera point this scan |
//! | `LidarOnly` | a LIDAR candidate only |
//! | `CameraOnly` | a camera point only |
//! | `Coasting` | neither: the leader track is predicted on, while it is precise enough to be followed |
//! | `Lost` | no track holds the leader belief, or the leader track is too vague to follow |
//!
//! Time spent in each state is accumulated for reports ([`FusionStats::seconds_in`]): the
//! interval between two scans counts for the state held during it.

use footsteps_core::{Point2, Timestamp};

/// The paper's fusion states; see the module docs' table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FusionState {
    /// Confirming the leader at the paper's bootstrap: waiting for the camera and a track
    /// in front of the robot to agree (the `bootstrap_*` parameters). Named apart from the
    /// bootstrap itself, the seconds the leader stands before walking.
    Confirming,
    /// Camera and LIDAR agree on the leader.
    Fused,
    /// Only a LIDAR cluster supports the track.
    LidarOnly,
    /// Only the camera point supports the track.
    CameraOnly,
    /// No sensor supports the track; it is predicted on.
    Coasting,
    /// No track holds the leader belief, or the leader track is too vague to follow.
    Lost,
}

impl FusionState {
    /// All states, in the order of [`FusionStats`]' counters.
    pub const ALL: [FusionState; 6] = [
        FusionState::Confirming,
        FusionState::Fused,
        FusionState::LidarOnly,
        FusionState::CameraOnly,
        FusionState::Coasting,
        FusionState::Lost,
    ];

    /// Whether a leader track is followed in this state.
    pub fn is_tracking(self) -> bool {
        matches!(
            self,
            FusionState::Fused
                | FusionState::LidarOnly
                | FusionState::CameraOnly
                | FusionState::Coasting
        )
    }

    /// A short lower-case name for reports.
    pub fn name(self) -> &'static str {
        match self {
            FusionState::Confirming => "confirming",
            FusionState::Fused => "fused",
            FusionState::LidarOnly => "lidar_only",
            FusionState::CameraOnly => "camera_only",
            FusionState::Coasting => "coasting",
            FusionState::Lost => "lost",
        }
    }

    pub(crate) fn index(self) -> usize {
        self as usize
    }
}

/// The leader's evidence of one scan, in that scan's LIDAR frame ⟨L_k⟩.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusionOutput {
    /// The step's stamp.
    pub stamp: Timestamp,
    /// The state after this step.
    pub state: FusionState,
    /// The leader track's measurement this scan (a LIDAR candidate, or the camera point
    /// in CameraOnly), to feed the world filter; `None` when it took none.
    pub measurement_in_lidar: Option<Point2>,
    /// The leader track's position after this scan (updated or predicted); `None` when
    /// not tracking.
    pub leader_in_lidar: Option<Point2>,
    /// The leader velocity estimate (m/s), a world velocity expressed in ⟨L_k⟩.
    pub velocity_in_lidar: Option<Point2>,
    /// The leader track's prediction before this scan's update, if tracking.
    pub predicted_in_lidar: Option<Point2>,
    /// Radius (m) of the leader track's gate along its widest axis; 0 when not tracking.
    pub gate_radius_m: f64,
    /// Index of the LIDAR person candidate the leader track took.
    pub cluster_index: Option<usize>,
    /// Whether the camera's leader box went to a track that is not the leader.
    pub camera_rejected: bool,
    /// Non-finite candidates or camera points that were skipped.
    pub skipped_non_finite: usize,
}

/// Counters over a run, for reports.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FusionStats {
    /// Seconds spent in each state, indexed like [`FusionState::ALL`].
    pub seconds: [f64; 6],
    /// Steps that ended in each state, indexed like [`FusionState::ALL`].
    pub steps: [u64; 6],
    /// State changes.
    pub transitions: u64,
    /// Camera leader boxes that went to a track that is not the leader.
    pub camera_rejections: u64,
    /// Times the leader was lost.
    pub losses: u64,
    /// Non-finite points skipped.
    pub skipped_non_finite: u64,
}

impl FusionStats {
    /// Seconds spent in `state`.
    pub fn seconds_in(&self, state: FusionState) -> f64 {
        self.seconds[state.index()]
    }

    /// Steps that ended in `state`.
    pub fn steps_in(&self, state: FusionState) -> u64 {
        self.steps[state.index()]
    }

    /// Total seconds accounted.
    pub fn total_seconds(&self) -> f64 {
        self.seconds.iter().sum()
    }
}
