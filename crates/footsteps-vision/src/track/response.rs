//! Correlation responses: the peak (with sub-cell accuracy) and the peak-to-sidelobe ratio.

/// The maximum of a response map and the shift it stands for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Column index of the maximum.
    pub ix: usize,
    /// Row index of the maximum.
    pub iy: usize,
    /// Horizontal shift (array units, sub-cell), wrapped into `(-w/2, w/2]`.
    pub dx: f64,
    /// Vertical shift (array units, sub-cell), wrapped into `(-h/2, h/2]`.
    pub dy: f64,
    /// Response value at the maximum.
    pub value: f32,
}

/// Finds the maximum of the row-major `h × w` map `resp`, whose index (0, 0) means no shift.
pub fn find_peak(resp: &[f32], w: usize, h: usize) -> Peak {
    let mut best = 0;
    let mut value = f32::NEG_INFINITY;
    for (i, &v) in resp.iter().enumerate() {
        if v > value {
            value = v;
            best = i;
        }
    }
    let (ix, iy) = (best % w, best / w);
    let at = |x: usize, y: usize| resp[y * w + x];
    // A parabola through the peak and its two (circular) neighbours on each axis.
    let sub = |m: f32, c: f32, p: f32| -> f64 {
        let den = m - 2.0 * c + p;
        if den.abs() < 1e-12 {
            0.0
        } else {
            (0.5 * (m - p) / den).clamp(-0.5, 0.5) as f64
        }
    };
    let ox = if w >= 3 {
        sub(at((ix + w - 1) % w, iy), value, at((ix + 1) % w, iy))
    } else {
        0.0
    };
    let oy = if h >= 3 {
        sub(at(ix, (iy + h - 1) % h), value, at(ix, (iy + 1) % h))
    } else {
        0.0
    };
    let wrap = |i: usize, o: f64, n: usize| -> f64 {
        let v = i as f64 + o;
        if v > n as f64 / 2.0 { v - n as f64 } else { v }
    };
    Peak {
        ix,
        iy,
        dx: wrap(ix, ox, w),
        dy: wrap(iy, oy, h),
        value,
    }
}

/// Peak-to-sidelobe ratio (Bolme 2010): `(peak − μ) / σ` of the map outside a
/// `(2r+1) × (2r+1)` window (wrapped) around the peak.
pub fn psr(resp: &[f32], w: usize, h: usize, peak: &Peak, r: usize) -> f64 {
    let (mut s, mut s2) = (0.0f64, 0.0f64);
    for &v in resp {
        s += v as f64;
        s2 += (v as f64) * (v as f64);
    }
    let rx = r.min((w.saturating_sub(1)) / 2);
    let ry = r.min((h.saturating_sub(1)) / 2);
    let (mut es, mut es2, mut en) = (0.0f64, 0.0f64, 0usize);
    for oy in 0..=2 * ry {
        let y = (peak.iy + h + oy - ry) % h;
        for ox in 0..=2 * rx {
            let x = (peak.ix + w + ox - rx) % w;
            let v = resp[y * w + x] as f64;
            es += v;
            es2 += v * v;
            en += 1;
        }
    }
    let n = (w * h).saturating_sub(en);
    if n < 2 {
        return 0.0;
    }
    let mean = (s - es) / n as f64;
    let var = ((s2 - es2) / n as f64 - mean * mean).max(0.0);
    let sd = var.sqrt().max(1e-9);
    (peak.value as f64 - mean) / sd
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::windows::gaussian_target;

    #[test]
    fn peak_of_a_shifted_gaussian() {
        let (w, h) = (32, 24);
        let g = gaussian_target(w, h, 2.0, 2.0);
        // Shift the target by (-3, +5) circularly.
        let mut shifted = vec![0.0; w * h];
        for y in 0..h {
            for x in 0..w {
                shifted[((y + 5) % h) * w + (x + w - 3) % w] = g[y * w + x];
            }
        }
        let p = find_peak(&shifted, w, h);
        assert!(
            (p.dx + 3.0).abs() < 1e-6 && (p.dy - 5.0).abs() < 1e-6,
            "{p:?}"
        );
        let sharp = psr(&shifted, w, h, &p, 5);
        assert!(sharp > 10.0, "{sharp}");
        let flat: Vec<f32> = (0..w * h).map(|i| ((i * 37) % 11) as f32).collect();
        let pf = find_peak(&flat, w, h);
        assert!(psr(&flat, w, h, &pf, 5) < 3.0);
    }
}
