//! A leader who walks, then stands still for a long time, still measured by the LIDAR:
//! the world filter's uncertainty must stay bounded and never raise the fault (scenario
//! e_long_stop in small).
#![allow(clippy::unwrap_used)]

use footsteps_core::{Point2, Timestamp};
use footsteps_estimation::filter::{FilterMethod, LeaderFilter, LeaderFilterParams};
use nalgebra::Matrix2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Walks at 1.1 m/s along x for 5 s, stands for 30 s, walks on for 5 s; 20 Hz LIDAR
/// measurements with σ = `sigma` m. Returns the largest position σ while standing and
/// whether the fault was raised.
fn walk_stand_walk(method: FilterMethod, seed: u64, sigma: f64) -> (f64, bool) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, sigma).unwrap();
    let params = LeaderFilterParams {
        method,
        ..LeaderFilterParams::default()
    };
    let mut filter = LeaderFilter::new(params).unwrap();
    let r = Matrix2::identity() * (sigma * sigma);
    let mut worst_standing: f64 = 0.0;
    let mut fault = false;
    for k in 0..800 {
        let t = 0.05 * k as f64;
        let x = if t < 5.0 {
            1.1 * t
        } else if t < 35.0 {
            5.5
        } else {
            5.5 + 1.1 * (t - 35.0)
        };
        let z = Point2::new(x + noise.sample(&mut rng), noise.sample(&mut rng));
        if let Some(e) = filter
            .update_with_covariance(Timestamp::from_secs_f64(t), z, r)
            .unwrap()
        {
            fault |= e.fault;
            if (8.0..35.0).contains(&t) {
                worst_standing = worst_standing.max(e.position_sigma_m);
            }
        }
    }
    (worst_standing, fault)
}

#[test]
fn a_standing_leader_seen_by_the_lidar_never_faults() {
    for method in [
        FilterMethod::Gpb1,
        FilterMethod::Imm,
        FilterMethod::ConstantVelocity,
        FilterMethod::Unicycle,
    ] {
        for seed in 1..=5 {
            let (sigma, fault) = walk_stand_walk(method, seed, 0.08);
            assert!(!fault, "{method:?} seed {seed}: fault while standing");
            assert!(
                sigma < 0.1,
                "{method:?} seed {seed}: σ {sigma} while standing"
            );
        }
    }
}
