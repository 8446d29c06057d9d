//! Map localisation in simulation: the robot follows the leader down the paper's hallway
//! (`scenarios/hallway.toml`, 40 s, ≈ 26 m) with drifting wheel odometry; the
//! [`MapLocalizer`] matches every scan against the hallway map rasterised at 5 cm.
//! Must show: pose error ≤ 5 cm / 2° RMS while odometry alone drifts more than 0.5 m.

#![allow(clippy::unwrap_used)]

#[path = "fusion_support/mod.rs"]
mod support;

use footsteps_core::{Message, Odometry, Pose2, angle_diff, unicycle_step};
use footsteps_estimation::localization::{LocalizationStatus, LocalizerParams, MapLocalizer};
use footsteps_sim::Simulator;

struct Run {
    scans: usize,
    matched: usize,
    rms_position_m: f64,
    rms_heading_rad: f64,
    max_position_m: f64,
    odometry_drift_m: f64,
    driven_m: f64,
}

fn run(seed: u64) -> Run {
    let mut scenario = support::scenario("hallway");
    // Stronger miscalibration than the default, so that dead reckoning alone is clearly
    // off by more than half a metre by the end of the hallway.
    scenario.sensors.odometry.yaw_rate_bias_rad_s = 0.003;
    scenario.sensors.odometry.speed_scale_error = 0.02;
    let mut sim = Simulator::new(&scenario, seed).unwrap();
    let grid = sim.map().to_occupancy_grid(0.05, 1.0).unwrap();
    let start = sim.truth();
    let mounts = *sim.mounts();
    let mut localizer = MapLocalizer::new(
        &grid,
        mounts.robot_from_lidar,
        start.robot,
        LocalizerParams::default(),
    )
    .unwrap();
    let mut follower = support::TrailFollower::default();
    let mut last_odometry: Option<Odometry> = None;
    let (mut sum_p, mut sum_h, mut max_p, mut scans, mut matched, mut drift) =
        (0.0, 0.0, 0.0f64, 0usize, 0usize, 0.0f64);
    let mut command = footsteps_core::Twist::ZERO;
    let mut driven = 0.0;
    let mut previous = start.robot.position();
    while !sim.is_finished() {
        let out = sim.step(command);
        for message in &out.messages {
            match message {
                Message::Odometry(o) => last_odometry = Some(o.clone()),
                Message::Scan(scan) => {
                    let Some(o) = &last_odometry else { continue };
                    let odom_now = unicycle_step(o.pose, o.twist, scan.stamp.secs_since(o.stamp));
                    let update = localizer.update(odom_now, scan).unwrap();
                    let truth = out.truth.robot;
                    let e_p = update
                        .world_from_robot
                        .position()
                        .distance(truth.position());
                    let e_h = angle_diff(update.world_from_robot.theta, truth.theta);
                    sum_p += e_p * e_p;
                    sum_h += e_h * e_h;
                    max_p = max_p.max(e_p);
                    scans += 1;
                    matched += usize::from(update.status == LocalizationStatus::Matched);
                    let dead_reckoned: Pose2 = start.world_from_odom * odom_now;
                    drift = drift.max(dead_reckoned.position().distance(truth.position()));
                }
                _ => {}
            }
        }
        driven += out.truth.robot.position().distance(previous);
        previous = out.truth.robot.position();
        command = follower.command(out.truth.robot, out.truth.leader.body);
    }
    Run {
        scans,
        matched,
        rms_position_m: (sum_p / scans as f64).sqrt(),
        rms_heading_rad: (sum_h / scans as f64).sqrt(),
        max_position_m: max_p,
        odometry_drift_m: drift,
        driven_m: driven,
    }
}

#[test]
fn hallway_run_stays_within_5_cm_and_2_degrees_rms_while_odometry_drifts() {
    for seed in [1, 2] {
        let r = run(seed);
        println!(
            "seed {seed}: {:.1} m driven, {} scans, {} matched, RMS {:.4} m / {:.3}°, max {:.4} m; odometry drift {:.3} m",
            r.driven_m,
            r.scans,
            r.matched,
            r.rms_position_m,
            r.rms_heading_rad.to_degrees(),
            r.max_position_m,
            r.odometry_drift_m
        );
        assert!(
            r.driven_m > 20.0,
            "seed {seed}: the robot drove only {:.1} m",
            r.driven_m
        );
        assert!(r.scans > 700, "seed {seed}: only {} scans", r.scans);
        assert!(
            r.odometry_drift_m > 0.5,
            "seed {seed}: odometry drift only {:.3} m",
            r.odometry_drift_m
        );
        assert!(
            r.rms_position_m <= 0.05,
            "seed {seed}: RMS position error {:.4} m",
            r.rms_position_m
        );
        assert!(
            r.rms_heading_rad <= 2f64.to_radians(),
            "seed {seed}: RMS heading error {:.3}°",
            r.rms_heading_rad.to_degrees()
        );
        assert!(
            r.matched as f64 >= 0.9 * r.scans as f64,
            "seed {seed}: {} of {} matched",
            r.matched,
            r.scans
        );
    }
}
