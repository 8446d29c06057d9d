//! O(m) solves of tridiagonal and cyclic-tridiagonal systems (Thomas + Sherman–Morrison).

use crate::error::PathError;

/// A factored (cyclic) tridiagonal matrix, reusable for several right-hand sides.
///
/// Row `i` is `sub[i]·x[i−1] + diag[i]·x[i] + sup[i]·x[i+1]`; for a cyclic matrix row 0
/// also has `top_right·x[m−1]` and row `m−1` has `bottom_left·x[0]`.
#[derive(Debug, Clone, Default)]
pub(crate) struct Tridiagonal {
    /// Sub-diagonal, `sub[0]` unused.
    pub sub: Vec<f64>,
    /// Diagonal.
    pub diag: Vec<f64>,
    /// Super-diagonal, `sup[m−1]` unused.
    pub sup: Vec<f64>,
    /// Corner `A[0][m−1]` (cyclic systems).
    pub top_right: f64,
    /// Corner `A[m−1][0]` (cyclic systems).
    pub bottom_left: f64,
}

/// The LU factors of [`Tridiagonal`], plus the Sherman–Morrison vector for corners.
#[derive(Debug, Clone, Default)]
pub(crate) struct Factored {
    /// Elimination multipliers.
    w: Vec<f64>,
    /// Pivots.
    pivots: Vec<f64>,
    /// Super-diagonal (copied).
    sup: Vec<f64>,
    /// For cyclic systems: `(z, v0, v_last, 1 + v·z)` of the rank-one correction.
    correction: Option<(Vec<f64>, f64, f64, f64)>,
}

impl Tridiagonal {
    /// A zero matrix of size `m`.
    pub fn zeros(m: usize) -> Self {
        Self {
            sub: vec![0.0; m],
            diag: vec![0.0; m],
            sup: vec![0.0; m],
            top_right: 0.0,
            bottom_left: 0.0,
        }
    }

    /// Size.
    pub fn len(&self) -> usize {
        self.diag.len()
    }

    /// Factors the matrix (O(m)); a vanishing pivot is an error.
    pub fn factor(&self) -> Result<Factored, PathError> {
        let m = self.len();
        let cyclic = self.top_right != 0.0 || self.bottom_left != 0.0;
        if !cyclic || m <= 2 {
            let mut sub = self.sub.clone();
            let mut sup = self.sup.clone();
            if m == 2 {
                // The corners of a 2×2 cyclic matrix sit on the off-diagonals.
                sup[0] += self.top_right;
                sub[1] += self.bottom_left;
            } else if m == 1 {
                let mut d = self.diag.clone();
                d[0] += self.top_right + self.bottom_left;
                return thomas(&sub, &d, &sup);
            }
            return thomas(&sub, &self.diag, &sup);
        }
        // Sherman–Morrison: A = T' + u vᵀ, u = (γ, 0, …, β), v = (1, 0, …, α/γ).
        let alpha = self.top_right;
        let beta = self.bottom_left;
        let gamma = if self.diag[0] != 0.0 {
            -self.diag[0]
        } else {
            -1.0
        };
        let mut d = self.diag.clone();
        d[0] -= gamma;
        d[m - 1] -= alpha * beta / gamma;
        let mut f = thomas(&self.sub, &d, &self.sup)?;
        let mut u = vec![0.0; m];
        u[0] = gamma;
        u[m - 1] = beta;
        let z = f.solve(&u);
        let v_last = alpha / gamma;
        let denom = 1.0 + z[0] + v_last * z[m - 1];
        if denom == 0.0 || !denom.is_finite() {
            return Err(PathError::Singular { row: m - 1 });
        }
        f.correction = Some((z, 1.0, v_last, denom));
        Ok(f)
    }
}

impl Factored {
    /// Solves `A x = rhs`.
    pub fn solve(&self, rhs: &[f64]) -> Vec<f64> {
        let m = self.pivots.len();
        let mut x = rhs.to_vec();
        for i in 1..m {
            x[i] -= self.w[i] * x[i - 1];
        }
        x[m - 1] /= self.pivots[m - 1];
        for i in (0..m - 1).rev() {
            x[i] = (x[i] - self.sup[i] * x[i + 1]) / self.pivots[i];
        }
        if let Some((z, v0, v_last, denom)) = &self.correction {
            let k = (v0 * x[0] + v_last * x[m - 1]) / denom;
            for (xi, zi) in x.iter_mut().zip(z) {
                *xi -= k * zi;
            }
        }
        x
    }
}

/// Thomas factorisation (no pivoting; the spline's Jacobian is diagonally dominant).
fn thomas(sub: &[f64], diag: &[f64], sup: &[f64]) -> Result<Factored, PathError> {
    let m = diag.len();
    let mut w = vec![0.0; m];
    let mut pivots = vec![0.0; m];
    pivots[0] = diag[0];
    for i in 0..m {
        if i > 0 {
            w[i] = sub[i] / pivots[i - 1];
            pivots[i] = diag[i] - w[i] * sup[i - 1];
        }
        let scale = diag[i].abs() + sub[i].abs() + sup[i].abs();
        let usable = pivots[i].abs() > 1e-300 + 1e-14 * scale && pivots[i].is_finite();
        if !usable {
            return Err(PathError::Singular { row: i });
        }
    }
    Ok(Factored {
        w,
        pivots,
        sup: sup.to_vec(),
        correction: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mul(t: &Tridiagonal, x: &[f64]) -> Vec<f64> {
        let m = t.len();
        (0..m)
            .map(|i| {
                let mut s = t.diag[i] * x[i];
                if i > 0 {
                    s += t.sub[i] * x[i - 1];
                }
                if i + 1 < m {
                    s += t.sup[i] * x[i + 1];
                }
                if m > 1 && i == 0 {
                    s += t.top_right * x[m - 1];
                }
                if m > 1 && i == m - 1 {
                    s += t.bottom_left * x[0];
                }
                s
            })
            .collect()
    }

    #[test]
    fn solves_plain_and_cyclic_systems() {
        for m in [1usize, 2, 3, 7, 50] {
            for cyclic in [false, true] {
                let mut t = Tridiagonal::zeros(m);
                for i in 0..m {
                    t.diag[i] = 4.0 + i as f64 * 0.1;
                    t.sub[i] = if i > 0 { 1.0 - 0.01 * i as f64 } else { 0.0 };
                    t.sup[i] = if i + 1 < m { -1.3 } else { 0.0 };
                }
                if cyclic && m > 1 {
                    t.top_right = 0.7;
                    t.bottom_left = -0.9;
                }
                let x: Vec<f64> = (0..m).map(|i| (i as f64 * 0.37).sin() + 0.5).collect();
                let b = mul(&t, &x);
                let got = t.factor().expect("factor").solve(&b);
                for (g, w) in got.iter().zip(&x) {
                    assert!((g - w).abs() < 1e-12, "m {m} cyclic {cyclic}: {g} vs {w}");
                }
            }
        }
    }

    #[test]
    fn singular_matrix_is_an_error() {
        let t = Tridiagonal::zeros(3);
        assert!(matches!(t.factor(), Err(PathError::Singular { row: 0 })));
    }
}
