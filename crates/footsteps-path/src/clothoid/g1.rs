//! The G1 Hermite problem (Bertolazzi & Frego 2015): the clothoid joining two points with
//! given headings.
//!
//! With `r, φ` the polar form of `p1 − p0`, `φ0 = wrap(θ0 − φ)`, `φ1 = wrap(θ1 − φ)` and
//! `δ = φ1 − φ0`, the three equations in `(L, κ0, κ′)` reduce to one in `A = κ′L²/2`:
//!
//! ```text
//!   g(A) = Y_0(2A, δ − A, φ0) = 0,     g′(A) = X_2 − X_1,
//!   L = r / X_0(2A, δ − A, φ0),   κ0 = (δ − A)/L,   κ′ = 2A/L².
//! ```
//!
//! Newton starts from the paper's guess `A ≈ (φ0+φ1)(c1 + c2 φ̄0 φ̄1 + c3(φ̄0² + φ̄1²))`,
//! `φ̄ = φ/π`, which lands within the quadratic-convergence basin for every `φ0, φ1 ∈ [−π, π]`
//! (typically 2–4 iterations to 1e-14).
//!
//! The derivatives of `κ0`, `κ1` and `L` with respect to the two end headings follow by
//! implicit differentiation of `g(A(θ0, θ1), θ0, θ1) = 0`; the G2 spline's Newton
//! Jacobian is made of them.

use super::segment::ClothoidSegment;
use crate::error::PathError;
use crate::fresnel::generalized_fresnel;
use footsteps_core::{Point2, wrap_angle};
use std::f64::consts::PI;

/// Newton stops once `|g(A)| ≤ this` (g is dimensionless, of order 1).
const G1_TOLERANCE: f64 = 1e-14;
/// A fit whose final `|g(A)|` exceeds this is reported as not converged.
const G1_ACCEPT: f64 = 1e-10;
/// A Newton step at most this long ends the iteration with a Taylor update, once the
/// iteration is seen to converge quadratically: the error left in `A` (~step²·|g″/2g′|)
/// and in `X_0` (~step²·|X_0″|/2) is then ≤ 1e-14. (Measured |g″/2g′|: 5e-6 to 0.06.)
const G1_TAYLOR_STEP: f64 = 1e-7;
/// Quadratic convergence is taken as shown when `|step| ≤ this · previous_step²`.
const G1_QUADRATIC_RATIO: f64 = 1.0;
/// Without a previous step to judge convergence by, the first step must be this short.
const G1_TAYLOR_STEP_FIRST: f64 = 1e-10;
/// Newton iteration cap (the guess needs ≤ 5 in practice).
const G1_MAX_ITERATIONS: usize = 30;

/// Coefficients of the published initial guess for `A`.
const GUESS_C1: f64 = 3.070645;
const GUESS_C2: f64 = 0.947923;
const GUESS_C3: f64 = -0.673029;

/// A fitted G1 clothoid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct G1Fit {
    /// The segment from the first to the second point.
    pub segment: ClothoidSegment,
    /// Newton iterations used.
    pub iterations: usize,
}

/// Derivatives of a G1 fit with respect to its end headings `θ0`, `θ1`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct G1Derivatives {
    /// ∂κ0/∂θ0, 1/(m·rad).
    pub dkappa0_dtheta0: f64,
    /// ∂κ0/∂θ1.
    pub dkappa0_dtheta1: f64,
    /// ∂κ1/∂θ0 (κ1 is the end curvature).
    pub dkappa1_dtheta0: f64,
    /// ∂κ1/∂θ1.
    pub dkappa1_dtheta1: f64,
    /// ∂L/∂θ0, m/rad.
    pub dlength_dtheta0: f64,
    /// ∂L/∂θ1, m/rad.
    pub dlength_dtheta1: f64,
}

/// Fits the clothoid from `(p0, θ0)` to `(p1, θ1)`; angles in rad, any range.
///
/// The segment keeps `θ0` as given (unwrapped); its end heading equals `θ1` modulo 2π.
pub fn fit_g1(p0: Point2, theta0: f64, p1: Point2, theta1: f64) -> Result<G1Fit, PathError> {
    fit_g1_with_derivatives(p0, theta0, p1, theta1).map(|(fit, _)| fit)
}

/// [`fit_g1`] plus the derivatives of `κ0`, `κ1`, `L` with respect to `θ0`, `θ1`.
pub fn fit_g1_with_derivatives(
    p0: Point2,
    theta0: f64,
    p1: Point2,
    theta1: f64,
) -> Result<(G1Fit, G1Derivatives), PathError> {
    let inputs = [
        ("x0", p0.x),
        ("y0", p0.y),
        ("theta0", theta0),
        ("x1", p1.x),
        ("y1", p1.y),
        ("theta1", theta1),
    ];
    for (index, (_, value)) in inputs.iter().enumerate() {
        if !value.is_finite() {
            return Err(PathError::NonFinite {
                what: inputs[index].0,
                index: 0,
                value: *value,
            });
        }
    }
    let d = p1 - p0;
    let r = d.norm();
    if r == 0.0 {
        return Err(PathError::DuplicatePoints {
            index: 0,
            distance: r,
        });
    }
    let phi = d.angle();
    let phi0 = wrap_angle(theta0 - phi);
    let phi1 = wrap_angle(theta1 - phi);
    let delta = phi1 - phi0;

    let mut a = initial_guess(phi0, phi1);
    let mut iterations = 0;
    let (mut xs, mut ys) = generalized_fresnel(2.0 * a, delta - a, phi0);
    let mut previous_step = 0.0;
    while ys[0].abs() > G1_TOLERANCE && iterations < G1_MAX_ITERATIONS {
        let dg = xs[2] - xs[1];
        let step = -ys[0] / dg;
        a += step;
        iterations += 1;
        let quadratic = step.abs() <= G1_QUADRATIC_RATIO * previous_step * previous_step;
        if step.abs() <= G1_TAYLOR_STEP && (quadratic || step.abs() <= G1_TAYLOR_STEP_FIRST) {
            // Newton's error after this step is ~step², at rounding level, so the
            // integrals at the new A follow from first-order Taylor terms instead of one
            // more (the most expensive) evaluation: dX_0/dA = Y_1 − Y_2, dY_0/dA = X_2 − X_1.
            // X_1, X_2, Y_1, Y_2 stay at the previous A; they only feed the derivatives,
            // whose relative error is then ~step, harmless for the spline's Jacobian.
            xs[0] += (ys[1] - ys[2]) * step;
            ys[0] += dg * step;
            break;
        }
        previous_step = step;
        (xs, ys) = generalized_fresnel(2.0 * a, delta - a, phi0);
    }
    let accepted = ys[0].abs() <= G1_ACCEPT && xs[0] > 0.0;
    if !accepted {
        return Err(PathError::NotConverged {
            solver: "G1 Hermite clothoid",
            iterations,
            residual: ys[0].abs(),
        });
    }
    let length = r / xs[0];
    let kappa0 = (delta - a) / length;
    let dkappa = 2.0 * a / (length * length);
    let kappa1 = (delta + a) / length;
    let segment = ClothoidSegment {
        x0: p0.x,
        y0: p0.y,
        theta0,
        kappa0,
        dkappa,
        length,
    };

    // Implicit differentiation of Y_0(2A, φ1 − φ0 − A, φ0) = 0 (θj moves φj one to one).
    let dg_da = xs[2] - xs[1];
    let da_dphi0 = -(xs[0] - xs[1]) / dg_da;
    let da_dphi1 = -xs[1] / dg_da;
    // X_0's total derivative: explicit parts plus ∂X_0/∂A = Y_1 − Y_2 times dA/dφj.
    let dx_da = ys[1] - ys[2];
    let dx0_dphi0 = dx_da * da_dphi0 + ys[1] - ys[0];
    let dx0_dphi1 = dx_da * da_dphi1 - ys[1];
    let dl0 = -length * dx0_dphi0 / xs[0];
    let dl1 = -length * dx0_dphi1 / xs[0];
    let derivatives = G1Derivatives {
        dkappa0_dtheta0: ((-1.0 - da_dphi0) - kappa0 * dl0) / length,
        dkappa0_dtheta1: ((1.0 - da_dphi1) - kappa0 * dl1) / length,
        dkappa1_dtheta0: ((-1.0 + da_dphi0) - kappa1 * dl0) / length,
        dkappa1_dtheta1: ((1.0 + da_dphi1) - kappa1 * dl1) / length,
        dlength_dtheta0: dl0,
        dlength_dtheta1: dl1,
    };
    Ok((
        G1Fit {
            segment,
            iterations,
        },
        derivatives,
    ))
}

/// The published guess for `A` (exact, zero, for circular arcs `φ0 = −φ1`).
fn initial_guess(phi0: f64, phi1: f64) -> f64 {
    let x = phi0 / PI;
    let y = phi1 / PI;
    (phi0 + phi1) * (GUESS_C1 + GUESS_C2 * x * y + GUESS_C3 * (x * x + y * y))
}
