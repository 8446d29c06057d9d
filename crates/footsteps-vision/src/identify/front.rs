//! Who stands in front of the robot at the bootstrap. The paper's leader stands before the
//! robot for the bootstrap; the paper takes the largest box for them, which is the nearest
//! person, not the one in front: a companion half a step nearer and half a metre to the
//! side has the larger box. Here where the leader stands is a Gaussian in front of the
//! camera, narrow across its axis and long along it, and the leader is the box whose
//! person is most likely under it. A box's person is placed by the pinhole model: at the
//! range where a standing person's height fills the box, on the ray through its centre.

use super::IdentifierParams;
use footsteps_core::{BoxPx, CameraIntrinsics};

/// The squared Mahalanobis distance of `bbox`'s person from the camera under the
/// bootstrap's prior of where the leader stands (lower: more likely the leader). NaN
/// for a box without height or a camera without focal lengths.
pub fn front_cost(bbox: &BoxPx, intrinsics: &CameraIntrinsics, params: &IdentifierParams) -> f64 {
    let range_m = intrinsics.fy * params.person_height_m / bbox.h;
    let (u, _) = bbox.centre();
    let across_m = (u - intrinsics.cx) / intrinsics.fx * range_m;
    (across_m / params.bootstrap_across_sigma_m).powi(2)
        + (range_m / params.bootstrap_along_sigma_m).powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The box of a 1.7 m person at `range_m` ahead and `across_m` to the side.
    fn person_box(k: &CameraIntrinsics, range_m: f64, across_m: f64) -> BoxPx {
        let h = k.fy * 1.7 / range_m;
        let u = k.cx + k.fx * across_m / range_m;
        BoxPx::new(u - 0.15 * h, k.cy - 0.5 * h, 0.3 * h, h)
    }

    #[test]
    fn the_person_in_front_wins_over_a_nearer_one_beside_them() {
        let k = CameraIntrinsics::from_hfov(640, 480, 69f64.to_radians());
        let p = IdentifierParams::default();
        let leader = front_cost(&person_box(&k, 1.8, 0.0), &k, &p);
        let companion = front_cost(&person_box(&k, 1.3, 0.6), &k, &p);
        let far_ahead = front_cost(&person_box(&k, 6.0, 0.0), &k, &p);
        let near_slightly_off = front_cost(&person_box(&k, 1.2, 0.15), &k, &p);
        assert!(leader < companion, "{leader} {companion}");
        assert!(leader < far_ahead, "{leader} {far_ahead}");
        assert!(near_slightly_off < leader, "{near_slightly_off} {leader}");
        // Placed by the pinhole model: 1.8 m ahead on the axis costs (1.8 / σ_along)².
        assert!((leader - (1.8f64 / p.bootstrap_along_sigma_m).powi(2)).abs() < 1e-9);
        let flat = BoxPx::new(10.0, 10.0, 10.0, 0.0);
        assert!(!front_cost(&flat, &k, &p).is_finite() || front_cost(&flat, &k, &p).is_nan());
    }
}
