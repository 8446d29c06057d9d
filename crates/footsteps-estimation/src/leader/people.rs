//! The people tracker's output as the pipeline gives it on: confirmed tracks in ⟨W⟩ with
//! the leader's marked, and the leader track's evidence in the paper's fusion states.

use crate::fusion::FusionOutput;
use crate::people::PeopleOutput;
use footsteps_core::{Pose2, TrackedPerson};
use nalgebra::Matrix2;

/// The confirmed tracks of `out` (tracked in the odometry frame) in ⟨W⟩; the leader's is
/// `leader` (tentative or not: the leader is never left out), with belief 1.
pub(super) fn tracked_people(
    out: &PeopleOutput,
    world_from_odom: Pose2,
    leader: Option<u64>,
) -> Vec<TrackedPerson> {
    let (sin, cos) = world_from_odom.theta.sin_cos();
    let rotation = Matrix2::new(cos, -sin, sin, cos);
    let rotate = |c: Matrix2<f64>| {
        let r = rotation * c * rotation.transpose();
        [[r[(0, 0)], r[(0, 1)]], [r[(1, 0)], r[(1, 1)]]]
    };
    out.tracks
        .iter()
        .filter(|t| t.confirmed || leader == Some(t.id))
        .map(|t| {
            let is_leader = leader == Some(t.id);
            TrackedPerson {
                id: t.id,
                stamp: out.stamp,
                position: world_from_odom * t.position,
                velocity: t.velocity.rotated(world_from_odom.theta),
                position_covariance: rotate(t.covariance.fixed_view::<2, 2>(0, 0).into_owned()),
                velocity_covariance: rotate(t.covariance.fixed_view::<2, 2>(2, 2).into_owned()),
                confirmed: t.confirmed,
                leader_probability: if is_leader { 1.0 } else { 0.0 },
                is_leader,
            }
        })
        .collect()
}

/// The people tracker's leader as the fusion's step would report it, for a pipeline
/// whose leader is the tracker's belief: its state, the leader track's measurement,
/// estimate, velocity and gate in ⟨L⟩, and the candidate it took.
pub(super) fn as_fusion_output(out: &PeopleOutput) -> FusionOutput {
    let leader = out.leader.filter(|_| out.state.is_tracking());
    FusionOutput {
        stamp: out.stamp,
        state: out.state,
        measurement_in_lidar: leader.and_then(|l| l.measurement_in_lidar),
        leader_in_lidar: leader.map(|l| l.position_in_lidar),
        velocity_in_lidar: leader.map(|l| l.velocity_in_lidar),
        predicted_in_lidar: leader.map(|l| l.predicted_in_lidar),
        gate_radius_m: leader.map_or(0.0, |l| l.gate_radius_m),
        cluster_index: leader.and_then(|l| l.detection),
        camera_rejected: out.camera_rejected,
        skipped_non_finite: out.skipped_non_finite,
    }
}
