//! The drift gate of eq. 2.

use footsteps_core::BoxPx;

/// Eq. 2: `d = t·s·(w/100)²` pixels, with `t_ms` the time since the last correct detection
/// (ms), `s` the tuning constant and `width_px` the last leader box's width, floored at
/// `min_px`. Non-finite or negative inputs give the floor.
pub fn drift_radius_px(t_ms: f64, s: f64, width_px: f64, min_px: f64) -> f64 {
    let d = t_ms * s * (width_px / 100.0).powi(2);
    if d.is_finite() && d > min_px {
        d
    } else {
        min_px.max(0.0)
    }
}

/// Whether the centre of `bbox` lies within `radius_px` of `centre_px`.
pub fn inside_gate(bbox: &BoxPx, centre_px: (f64, f64), radius_px: f64) -> bool {
    let (u, v) = bbox.centre();
    let (du, dv) = (u - centre_px.0, v - centre_px.1);
    (du * du + dv * dv).sqrt() <= radius_px
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn eq2_in_milliseconds_and_pixels() {
        // A 100 px wide leader, 200 ms after the last detection: 200·0.05·1 = 10 px.
        assert!((drift_radius_px(200.0, 0.05, 100.0, 0.0) - 10.0).abs() < 1e-12);
        // Twice as wide (twice as close): four times the radius.
        assert!((drift_radius_px(200.0, 0.05, 200.0, 0.0) - 40.0).abs() < 1e-12);
        assert_eq!(drift_radius_px(200.0, 0.05, 100.0, 25.0), 25.0);
        assert_eq!(drift_radius_px(f64::NAN, 0.05, 100.0, 25.0), 25.0);
        let b = BoxPx::new(0.0, 0.0, 10.0, 10.0);
        assert!(inside_gate(&b, (5.0, 15.0), 10.0));
        assert!(!inside_gate(&b, (5.0, 15.1), 10.0));
    }

    proptest! {
        #![proptest_config(ProptestConfig { rng_seed: proptest::test_runner::RngSeed::Fixed(20261217), ..ProptestConfig::default() })]
        #[test]
        fn the_radius_grows_with_time_and_width(t in 0.0..1e5f64, w in 1.0..2000.0f64, dt in 0.0..1e4f64) {
            let r = drift_radius_px(t, 0.05, w, 5.0);
            prop_assert!(r >= 5.0);
            prop_assert!(drift_radius_px(t + dt, 0.05, w, 5.0) >= r);
            prop_assert!(drift_radius_px(t, 0.05, w * 1.5, 5.0) >= r);
        }
    }
}
