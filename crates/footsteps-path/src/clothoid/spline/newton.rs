//! The damped Newton solve of the G2 spline's node angles.

use super::banded::{Factored, Tridiagonal};
use super::{SplineEnds, SplineFit, SplineParams, guess_angles, validate_points};
use crate::clothoid::g1::{G1Derivatives, fit_g1_with_derivatives};
use crate::clothoid::path::ClothoidPath;
use crate::clothoid::segment::ClothoidSegment;
use crate::error::PathError;
use footsteps_core::{Point2, wrap_angle};
use std::f64::consts::TAU;

/// Smallest damping factor tried before a step is taken anyway.
const MIN_ALPHA: f64 = 1e-10;

/// Fits the G2 clothoid spline through `points` with the given end conditions.
///
/// Needs 2 points (3 for `Cyclic`), all finite, no two consecutive ones closer than
/// `params.min_segment_length`. Cost: O(n) per Newton iteration, 3–6 iterations typical.
pub fn fit_spline(
    points: &[Point2],
    ends: SplineEnds,
    params: &SplineParams,
) -> Result<SplineFit, PathError> {
    let needed = if matches!(ends, SplineEnds::Cyclic) {
        3
    } else {
        2
    };
    validate_points(points, needed, params)?;
    for (name, v) in end_angles(&ends) {
        if !v.is_finite() {
            return Err(PathError::NonFinite {
                what: name,
                index: 0,
                value: v,
            });
        }
    }
    let guess = guess_angles(points);
    let problem = Problem::new(points, ends, &guess);
    let mut x = problem.initial(&guess);
    let mut eval = problem.evaluate(&x)?;
    let mut iterations = 0;
    let mut residual = max_abs(&eval.f);
    while residual > params.tolerance && iterations < params.max_iterations {
        let factored = eval.jacobian.factor()?;
        let d0 = factored.solve(&eval.f);
        let nd0 = norm2(&d0);
        let nf0 = norm1(&eval.f);
        let (x1, eval1) = damped_step(&problem, &factored, &x, &d0, nd0, nf0)?;
        x = x1;
        eval = eval1;
        iterations += 1;
        residual = max_abs(&eval.f);
    }
    let accepted = residual <= params.accept_tolerance;
    if !accepted {
        return Err(PathError::NotConverged {
            solver: "G2 clothoid spline",
            iterations,
            residual,
        });
    }
    let theta = problem.full_angles(&x);
    let segments = unwrap_segments(eval.segments, theta[0]);
    let mut theta_unwrapped = Vec::with_capacity(theta.len());
    theta_unwrapped.push(segments[0].theta0);
    theta_unwrapped.extend(segments.iter().map(|s| s.theta1()));
    Ok(SplineFit {
        path: ClothoidPath::new(segments)?,
        theta: theta_unwrapped,
        theta_guess: guess,
        iterations,
        residual,
    })
}

/// One damped step: shrink α until the affine-invariant monotonicity test passes.
fn damped_step(
    problem: &Problem<'_>,
    factored: &Factored,
    x: &[f64],
    d0: &[f64],
    nd0: f64,
    nf0: f64,
) -> Result<(Vec<f64>, Evaluation), PathError> {
    let mut alpha = 1.0;
    let mut fallback = None;
    loop {
        let x1: Vec<f64> = x.iter().zip(d0).map(|(xi, di)| xi - alpha * di).collect();
        if let Ok(eval1) = problem.evaluate(&x1)
            && eval1.f.iter().all(|v| v.is_finite())
        {
            let d1 = factored.solve(&eval1.f);
            if norm2(&d1) <= nd0 * (1.0 - 0.5 * alpha) || norm1(&eval1.f) < 0.99 * nf0 {
                return Ok((x1, eval1));
            }
            fallback = Some((x1, eval1));
        }
        alpha *= 0.75;
        if alpha < MIN_ALPHA {
            // Take the smallest evaluable step, as the reference solver does.
            return fallback.ok_or(PathError::NotConverged {
                solver: "G2 clothoid spline (line search)",
                iterations: 0,
                residual: nf0,
            });
        }
    }
}

/// Sets every segment's start heading to the previous segment's end heading, so the
/// heading is continuous (not only modulo 2π) along the path.
fn unwrap_segments(mut segments: Vec<ClothoidSegment>, theta0: f64) -> Vec<ClothoidSegment> {
    let mut heading = theta0;
    for seg in &mut segments {
        seg.theta0 = heading;
        heading = seg.theta1();
    }
    segments
}

fn end_angles(ends: &SplineEnds) -> Vec<(&'static str, f64)> {
    match *ends {
        SplineEnds::Clamped {
            theta_start,
            theta_end,
        } => {
            let mut v = Vec::new();
            if let Some(a) = theta_start {
                v.push(("theta_start", a));
            }
            if let Some(b) = theta_end {
                v.push(("theta_end", b));
            }
            v
        }
        SplineEnds::Free {
            theta_start: Some(a),
        } => vec![("theta_start", a)],
        _ => Vec::new(),
    }
}

/// Residuals, Jacobian and segments at one set of angles.
pub(crate) struct Evaluation {
    /// Residual vector.
    pub f: Vec<f64>,
    /// Its (cyclic) tridiagonal Jacobian.
    pub jacobian: Tridiagonal,
    /// The G1 segments at these angles.
    pub segments: Vec<ClothoidSegment>,
}

/// The spline equations for one waypoint set and end condition.
pub(crate) struct Problem<'a> {
    points: &'a [Point2],
    ends: SplineEnds,
    /// Fixed start angle (P1, Free).
    theta_start: f64,
    /// Fixed end angle (P1), shifted by 2πk to the guess's branch.
    theta_end: f64,
    /// P2: `θ_{n−1} = θ_0 + winding` (a multiple of 2π).
    winding: f64,
}

impl<'a> Problem<'a> {
    pub fn new(points: &'a [Point2], ends: SplineEnds, guess: &[f64]) -> Self {
        let n = points.len();
        let (start, end) = match ends {
            SplineEnds::Clamped {
                theta_start,
                theta_end,
            } => (theta_start, theta_end),
            SplineEnds::Free { theta_start } => (theta_start, None),
            SplineEnds::Cyclic => (None, None),
        };
        let theta_start = start.unwrap_or(guess[0]);
        // Bring the guess's branch to θ_start, then the end angle to the guess's branch.
        let shift = TAU * ((theta_start - guess[0]) / TAU).round();
        let guess_end = guess[n - 1] + shift;
        let theta_end = end.map_or(guess_end, |b| b + TAU * ((guess_end - b) / TAU).round());
        let winding = TAU * ((guess[n - 1] - guess[0]) / TAU).round();
        Self {
            points,
            ends,
            theta_start,
            theta_end,
            winding,
        }
    }

    /// The unknown vector's starting value.
    pub fn initial(&self, guess: &[f64]) -> Vec<f64> {
        let n = self.points.len();
        match self.ends {
            SplineEnds::Cyclic => guess[..n - 1].to_vec(),
            _ => {
                let shift = TAU * ((self.theta_start - guess[0]) / TAU).round();
                let mut x: Vec<f64> = guess.iter().map(|g| g + shift).collect();
                x[0] = self.theta_start;
                if matches!(self.ends, SplineEnds::Clamped { .. }) {
                    x[n - 1] = self.theta_end;
                }
                x
            }
        }
    }

    /// The node angles θ_0..θ_{n−1} from the unknown vector.
    pub fn full_angles(&self, x: &[f64]) -> Vec<f64> {
        match self.ends {
            SplineEnds::Cyclic => {
                let mut t = x.to_vec();
                t.push(x[0] + self.winding);
                t
            }
            _ => x.to_vec(),
        }
    }

    /// Residuals and Jacobian at `x`.
    pub fn evaluate(&self, x: &[f64]) -> Result<Evaluation, PathError> {
        let theta = self.full_angles(x);
        let n = self.points.len();
        let mut segments = Vec::with_capacity(n - 1);
        let mut derivs: Vec<G1Derivatives> = Vec::with_capacity(n - 1);
        for j in 0..n - 1 {
            let (fit, d) =
                fit_g1_with_derivatives(self.points[j], theta[j], self.points[j + 1], theta[j + 1])
                    .map_err(|e| reindex(e, j))?;
            segments.push(fit.segment);
            derivs.push(d);
        }
        let k1 = |j: usize| segments[j].kappa1();
        let k0 = |j: usize| segments[j].kappa0;
        let m = x.len();
        let mut f = vec![0.0; m];
        let mut jac = Tridiagonal::zeros(m);
        // Interior continuity rows, node j = 1..n−2 (row j in every formulation).
        for j in 1..n - 1 {
            f[j] = k1(j - 1) - k0(j);
            jac.sub[j] = derivs[j - 1].dkappa1_dtheta0;
            jac.diag[j] = derivs[j - 1].dkappa1_dtheta1 - derivs[j].dkappa0_dtheta0;
            let right = -derivs[j].dkappa0_dtheta1;
            if j + 1 < m {
                jac.sup[j] = right;
            } else {
                // Cyclic: θ_{n−1} = θ_0 + winding sits in column 0.
                jac.bottom_left = right;
            }
        }
        match self.ends {
            SplineEnds::Cyclic => {
                f[0] = k1(n - 2) - k0(0);
                jac.top_right = derivs[n - 2].dkappa1_dtheta0;
                jac.diag[0] = derivs[n - 2].dkappa1_dtheta1 - derivs[0].dkappa0_dtheta0;
                jac.sup[0] = -derivs[0].dkappa0_dtheta1;
            }
            SplineEnds::Clamped { .. } => {
                f[0] = wrap_angle(theta[0] - self.theta_start);
                jac.diag[0] = 1.0;
                f[n - 1] = wrap_angle(theta[n - 1] - self.theta_end);
                jac.diag[n - 1] = 1.0;
            }
            SplineEnds::Free { .. } => {
                f[0] = wrap_angle(theta[0] - self.theta_start);
                jac.diag[0] = 1.0;
                f[n - 1] = k1(n - 2);
                jac.sub[n - 1] = derivs[n - 2].dkappa1_dtheta0;
                jac.diag[n - 1] = derivs[n - 2].dkappa1_dtheta1;
            }
        }
        Ok(Evaluation {
            f,
            jacobian: jac,
            segments,
        })
    }
}

/// Names the segment in a G1 error (the G1 fit reports index 0).
fn reindex(e: PathError, j: usize) -> PathError {
    match e {
        PathError::DuplicatePoints { distance, .. } => {
            PathError::DuplicatePoints { index: j, distance }
        }
        other => other,
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(
        0.0,
        |m, x| if x.is_nan() { f64::NAN } else { m.max(x.abs()) },
    )
}

fn norm1(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).sum()
}

fn norm2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}
