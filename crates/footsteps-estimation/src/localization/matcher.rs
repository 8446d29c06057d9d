//! Gauss–Newton alignment of one scan to the signed distance field.

use super::field::SignedDistanceField;
use footsteps_core::{Point2, Pose2};
use nalgebra::{Matrix3, Vector3};

/// Settings of one scan-to-map alignment (a subset of [`super::LocalizerParams`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct MatchSettings {
    pub max_iterations: usize,
    pub hit_sigma_m: f64,
    pub outlier_distance_m: f64,
    pub inlier_distance_m: f64,
    pub converged_step_m: f64,
    /// Standard deviations (x, y, θ) of the prediction, in the robot frame.
    pub prior_sigma: [f64; 3],
}

/// What one alignment found.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MatchResult {
    pub world_from_robot: Pose2,
    pub iterations: usize,
    pub inlier_fraction: f64,
    pub rms_residual_m: f64,
}

/// Minimises Σ ρ(sdf(world_from_robot · pᵢ))² / σ² + ‖prediction⁻¹ · pose‖²_prior over
/// the pose, starting at the prediction. `points_in_robot` must be finite.
///
/// The prior term keeps directions the map cannot see (the length of a featureless
/// corridor) at the odometry prediction instead of letting them wander; the residuals
/// use a Huber weight within `outlier_distance_m` and ignore returns beyond it (people,
/// furniture missing from the map).
pub(crate) fn align(
    field: &SignedDistanceField,
    points_in_robot: &[Point2],
    prediction: Pose2,
    s: &MatchSettings,
) -> MatchResult {
    let info_prior = Matrix3::from_diagonal(&Vector3::new(
        1.0 / (s.prior_sigma[0] * s.prior_sigma[0]),
        1.0 / (s.prior_sigma[1] * s.prior_sigma[1]),
        1.0 / (s.prior_sigma[2] * s.prior_sigma[2]),
    ));
    let w_hit = 1.0 / (s.hit_sigma_m * s.hit_sigma_m);
    let huber_m = s.hit_sigma_m;
    // The prior's residual is the pose offset from the prediction in the prediction's
    // own frame, e = [R(−θₚ)(t − tₚ); θ − θₚ]; its Jacobian in the world-frame pose
    // increments is constant: J = diag(R(−θₚ), 1).
    let (sp, cp) = prediction.theta.sin_cos();
    let j_prior = Matrix3::new(cp, sp, 0.0, -sp, cp, 0.0, 0.0, 0.0, 1.0);
    let h_prior = j_prior.transpose() * info_prior * j_prior;
    let mut pose = prediction;
    let mut iterations = 0;
    for _ in 0..s.max_iterations {
        iterations += 1;
        let mut h = h_prior;
        let offset = prediction.between(pose);
        let e_prior = Vector3::new(offset.x, offset.y, offset.theta);
        let mut g = j_prior.transpose() * (info_prior * e_prior);
        let (sin, cos) = pose.theta.sin_cos();
        let world_from_robot = pose.to_transform();
        // The normal equations' six distinct entries (H is symmetric) and the gradient,
        // summed as scalars: a 3×3 outer product per return costs twice as much.
        let (mut hxx, mut hxy, mut hxt, mut hyy, mut hyt, mut htt) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let (mut gx, mut gy, mut gt) = (0.0, 0.0, 0.0);
        for &p in points_in_robot {
            let q = world_from_robot.transform_point(p);
            let (r, grad) = field.distance_and_gradient(q);
            if r.abs() >= s.outlier_distance_m {
                continue;
            }
            let weight = if r.abs() <= huber_m {
                w_hit
            } else {
                w_hit * huber_m / r.abs()
            };
            // ∂q/∂θ for q = R(θ) p + t.
            let dq_dtheta = Point2::new(-sin * p.x - cos * p.y, cos * p.x - sin * p.y);
            let (jx, jy, jt) = (grad.x, grad.y, grad.dot(dq_dtheta));
            let (wx, wy, wt) = (weight * jx, weight * jy, weight * jt);
            hxx += wx * jx;
            hxy += wx * jy;
            hxt += wx * jt;
            hyy += wy * jy;
            hyt += wy * jt;
            htt += wt * jt;
            gx += wx * r;
            gy += wy * r;
            gt += wt * r;
        }
        h += Matrix3::new(hxx, hxy, hxt, hxy, hyy, hyt, hxt, hyt, htt);
        g += Vector3::new(gx, gy, gt);
        let Some(h_inv) = h.try_inverse() else { break };
        let step = -(h_inv * g);
        if !(step[0].is_finite() && step[1].is_finite() && step[2].is_finite()) {
            break;
        }
        pose = Pose2::new(pose.x + step[0], pose.y + step[1], pose.theta + step[2]);
        if step[0].hypot(step[1]) < s.converged_step_m && step[2].abs() < s.converged_step_m {
            break;
        }
    }
    let (mut inliers, mut sum_sq, mut counted) = (0usize, 0.0, 0usize);
    let world_from_robot = pose.to_transform();
    for &p in points_in_robot {
        let r = field.distance(world_from_robot.transform_point(p));
        if r.abs() < s.inlier_distance_m {
            inliers += 1;
        }
        if r.abs() < s.outlier_distance_m {
            sum_sq += r * r;
            counted += 1;
        }
    }
    let n = points_in_robot.len().max(1) as f64;
    MatchResult {
        world_from_robot: pose,
        iterations,
        inlier_fraction: inliers as f64 / n,
        rms_residual_m: if counted > 0 {
            (sum_sq / counted as f64).sqrt()
        } else {
            f64::NAN
        },
    }
}
