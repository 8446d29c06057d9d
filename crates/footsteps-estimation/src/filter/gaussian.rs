//! The Kalman measurement update shared by both models (they measure the same thing:
//! the position, the first two state components).

use super::FilterError;
use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

/// The result of one position update of an N-dimensional Gaussian.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PositionUpdate<const N: usize> {
    /// The corrected state.
    pub state: SVector<f64, N>,
    /// The corrected covariance (Joseph form, symmetrised).
    pub covariance: SMatrix<f64, N, N>,
    /// log N(z; H x, H P Hᵀ + R), the model likelihood of the measurement.
    pub log_likelihood: f64,
}

/// Makes a square matrix exactly symmetric (rounding drifts it apart over many steps).
pub(crate) fn symmetrise<const N: usize>(m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    (m + m.transpose()) * 0.5
}

/// `m` itself when it has a Cholesky factor, else `m` plus the smallest of
/// 10⁻¹², 10⁻¹¹, … 10⁻⁶ times its largest diagonal entry on the diagonal that gives it one
/// (the identity if none does). A covariance whose process noise reaches two states through
/// one noise term can round to singular; a positive definite one is returned untouched.
pub(crate) fn repair_definite<const N: usize>(m: SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    if m.cholesky().is_some() {
        return m;
    }
    let scale = (0..N)
        .map(|i| m[(i, i)].abs())
        .fold(0.0, f64::max)
        .max(1e-12);
    (0..7)
        .map(|k| m + SMatrix::<f64, N, N>::identity() * (scale * 10f64.powi(k - 12)))
        .find(|candidate| candidate.cholesky().is_some())
        .unwrap_or_else(SMatrix::<f64, N, N>::identity)
}

/// The position update z = H x + r, H = [I₂ 0], r ~ N(0, R). `innovation` may be given
/// by the caller when the model needs a special subtraction (it is z − H x here).
pub(crate) fn update_position<const N: usize>(
    state: &SVector<f64, N>,
    covariance: &SMatrix<f64, N, N>,
    z: &Vector2<f64>,
    r: &Matrix2<f64>,
) -> Result<PositionUpdate<N>, FilterError> {
    let innovation = z - state.fixed_rows::<2>(0);
    let s: Matrix2<f64> = covariance.fixed_view::<2, 2>(0, 0) + r;
    let s = (s + s.transpose()) * 0.5;
    let chol = s.cholesky().ok_or(FilterError::SingularInnovation {
        s00: s[(0, 0)],
        s11: s[(1, 1)],
        s01: s[(0, 1)],
    })?;
    let s_inv = chol.inverse();
    let pht: SMatrix<f64, N, 2> = covariance.fixed_view::<N, 2>(0, 0).into_owned();
    let gain: SMatrix<f64, N, 2> = pht * s_inv;
    let new_state = state + gain * innovation;
    // Joseph form: (I − K H) P (I − K H)ᵀ + K R Kᵀ stays positive definite under rounding.
    let mut i_kh = SMatrix::<f64, N, N>::identity();
    for row in 0..N {
        i_kh[(row, 0)] -= gain[(row, 0)];
        i_kh[(row, 1)] -= gain[(row, 1)];
    }
    let new_cov = i_kh * covariance * i_kh.transpose() + gain * r * gain.transpose();
    let mahalanobis = innovation.dot(&(s_inv * innovation));
    let log_det = 2.0 * chol.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
    let log_likelihood = -0.5 * (mahalanobis + log_det + 2.0 * (2.0 * std::f64::consts::PI).ln());
    Ok(PositionUpdate {
        state: new_state,
        covariance: symmetrise(&new_cov),
        log_likelihood,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    #[test]
    fn a_definite_covariance_is_returned_untouched_and_a_singular_one_repaired() {
        let good = Matrix3::new(2.0, 0.3, 0.0, 0.3, 1.0, 0.1, 0.0, 0.1, 0.5);
        assert_eq!(repair_definite(good), good);
        // Rank one in the last two states, as the unicycle's (θ, ω) block can round to.
        let singular = Matrix3::new(1.0, 0.0, 0.0, 0.0, 4.0, 6.0, 0.0, 6.0, 9.0);
        assert!(singular.cholesky().is_none());
        let repaired = repair_definite(singular);
        assert!(repaired.cholesky().is_some());
        assert!((repaired - singular).abs().max() <= 9.0 * 1e-6);
    }
}
