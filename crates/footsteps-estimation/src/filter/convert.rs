//! Conversions between the two state spaces, for mixing Gaussians of different dimension.
//!
//! - Unicycle → CV: vx = v cos θ, vy = v sin θ; the covariance goes through the Jacobian.
//! - CV → unicycle: θ = atan2(vy, vx), v = |(vx, vy)|; ω and its variance come from the
//!   target unicycle filter's own prior, with zero cross-covariance (the CV model carries
//!   no information on ω).

use super::unicycle::{Matrix5, Vector5};
use footsteps_core::{angle_diff, wrap_angle};
use nalgebra::{Matrix4, SMatrix, Vector4};

/// Below this speed (m/s) the heading of a CV velocity is meaningless: the prior heading is
/// kept and its variance set to [`UNKNOWN_HEADING_VARIANCE`].
const MIN_SPEED_FOR_HEADING: f64 = 1e-3;
/// The variance of a heading uniform on (−π, π]: π²/3.
const UNKNOWN_HEADING_VARIANCE: f64 = std::f64::consts::PI * std::f64::consts::PI / 3.0;

/// A unicycle Gaussian expressed in CV space.
pub fn unicycle_to_cv(state: &Vector5, covariance: &Matrix5) -> (Vector4<f64>, Matrix4<f64>) {
    let (th, v) = (state[2], state[3]);
    let (s, c) = th.sin_cos();
    let x = Vector4::new(state[0], state[1], v * c, v * s);
    let mut j = SMatrix::<f64, 4, 5>::zeros();
    j[(0, 0)] = 1.0;
    j[(1, 1)] = 1.0;
    j[(2, 2)] = -v * s;
    j[(2, 3)] = c;
    j[(3, 2)] = v * c;
    j[(3, 3)] = s;
    let p = j * covariance * j.transpose();
    (x, (p + p.transpose()) * 0.5)
}

/// A CV Gaussian expressed in unicycle space, taking ω, its variance and (for a standing
/// target) the heading from `prior`, the target unicycle filter's own state.
pub fn cv_to_unicycle(
    state: &Vector4<f64>,
    covariance: &Matrix4<f64>,
    prior_state: &Vector5,
    prior_covariance: &Matrix5,
) -> (Vector5, Matrix5) {
    let (vx, vy) = (state[2], state[3]);
    let speed = vx.hypot(vy);
    let mut j = SMatrix::<f64, 4, 4>::zeros();
    j[(0, 0)] = 1.0;
    j[(1, 1)] = 1.0;
    let heading = if speed > MIN_SPEED_FOR_HEADING {
        let s2 = speed * speed;
        j[(2, 2)] = -vy / s2;
        j[(2, 3)] = vx / s2;
        j[(3, 2)] = vx / speed;
        j[(3, 3)] = vy / speed;
        vy.atan2(vx)
    } else {
        // The speed's direction is undefined at rest; its magnitude is ~|v| ± the spread.
        j[(3, 2)] = std::f64::consts::FRAC_1_SQRT_2;
        j[(3, 3)] = std::f64::consts::FRAC_1_SQRT_2;
        prior_state[2]
    };
    let p4 = j * covariance * j.transpose();
    let mut x = Vector5::zeros();
    x[0] = state[0];
    x[1] = state[1];
    x[2] = wrap_angle(heading);
    x[3] = speed;
    x[4] = prior_state[4];
    let mut p = Matrix5::zeros();
    p.fixed_view_mut::<4, 4>(0, 0)
        .copy_from(&((p4 + p4.transpose()) * 0.5));
    if speed <= MIN_SPEED_FOR_HEADING {
        for k in 0..4 {
            p[(2, k)] = 0.0;
            p[(k, 2)] = 0.0;
        }
        p[(2, 2)] = UNKNOWN_HEADING_VARIANCE;
    }
    p[(4, 4)] = prior_covariance[(4, 4)];
    (x, p)
}

/// The moment-matched mixture Σ wᵢ N(xᵢ, Pᵢ) of CV Gaussians (weights sum to 1).
pub fn mix_cv(components: &[(f64, Vector4<f64>, Matrix4<f64>)]) -> (Vector4<f64>, Matrix4<f64>) {
    let mean = components
        .iter()
        .fold(Vector4::zeros(), |acc, (w, x, _)| acc + x * *w);
    let cov = components.iter().fold(Matrix4::zeros(), |acc, (w, x, p)| {
        let d = x - mean;
        acc + (p + d * d.transpose()) * *w
    });
    (mean, (cov + cov.transpose()) * 0.5)
}

/// The moment-matched mixture of unicycle Gaussians, with headings averaged as wrapped
/// differences from the first component's heading.
pub fn mix_unicycle(components: &[(f64, Vector5, Matrix5)]) -> (Vector5, Matrix5) {
    let reference = components.first().map_or(0.0, |c| c.1[2]);
    let diff = |x: &Vector5, mean: &Vector5| {
        let mut d = x - mean;
        d[2] = angle_diff(x[2], mean[2]);
        d
    };
    let mut mean = Vector5::zeros();
    let mut offset = 0.0;
    for (w, x, _) in components {
        mean += x * *w;
        offset += *w * angle_diff(x[2], reference);
    }
    mean[2] = wrap_angle(reference + offset);
    let cov = components.iter().fold(Matrix5::zeros(), |acc, (w, x, p)| {
        let d = diff(x, &mean);
        acc + (p + d * d.transpose()) * *w
    });
    (mean, (cov + cov.transpose()) * 0.5)
}
