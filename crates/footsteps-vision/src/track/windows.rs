//! Cosine windows and Gaussian regression targets.

/// The separable Hann (cosine) window of a row-major `h × w` array.
///
/// Multiplying a patch by it suppresses the edges, which the FFT would otherwise wrap
/// around into spurious correlations.
pub fn hann(w: usize, h: usize) -> Vec<f32> {
    let axis = |n: usize| -> Vec<f32> {
        (0..n)
            .map(|i| {
                // The periodic form keeps the peak at the centre of even sizes and never
                // zeroes two samples.
                0.5 - 0.5 * (2.0 * std::f64::consts::PI * (i as f64 + 0.5) / n as f64).cos()
            })
            .map(|v| v as f32)
            .collect()
    };
    let (wx, wy) = (axis(w), axis(h));
    let mut out = Vec::with_capacity(w * h);
    for y in &wy {
        out.extend(wx.iter().map(|x| x * y));
    }
    out
}

/// A Gaussian of standard deviations `sigma_x`, `sigma_y` (array units) peaking at index
/// (0, 0) and wrapped circularly, so that the correlation peak's index is the shift.
pub fn gaussian_target(w: usize, h: usize, sigma_x: f64, sigma_y: f64) -> Vec<f32> {
    let wrap = |i: usize, n: usize| -> f64 {
        let i = i as f64;
        if i > n as f64 / 2.0 { i - n as f64 } else { i }
    };
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        let dy = wrap(y, h) / sigma_y;
        for x in 0..w {
            let dx = wrap(x, w) / sigma_x;
            out.push((-0.5 * (dx * dx + dy * dy)).exp() as f32);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hann_peaks_in_the_middle_and_target_at_the_origin() {
        let win = hann(8, 4);
        let max = win.iter().cloned().fold(0.0, f32::max);
        assert!(win[0] < 0.05 && max > 0.8);
        let g = gaussian_target(8, 6, 1.0, 2.0);
        assert_eq!(g[0], 1.0);
        // Wrapped: index 7 is one to the left of the origin.
        assert!((g[7] - g[1]).abs() < 1e-6);
        assert!((g[6] - (-0.5f64 * 4.0).exp() as f32).abs() < 1e-6);
    }
}
