//! Property: over random paths (lines and arcs with curvature jumps), random start states,
//! random limits, control periods and obstacles, no command ever breaks a speed or
//! acceleration limit given the time since the previous one.

#![allow(clippy::unwrap_used)]

use footsteps_control::{
    ControlInput, DriveMode, FrenetPath, MotionLimits, MotionState, PiecewisePath, Supervisor,
    SupervisorParams,
};
use footsteps_core::{Point2, Pose2, Timestamp, Twist, unicycle_step_exact};
use proptest::prelude::*;

fn pieces() -> impl Strategy<Value = Vec<(f64, f64)>> {
    prop::collection::vec((-2.5..2.5f64, 0.3..4.0f64), 1..6)
}

fn limits() -> impl Strategy<Value = MotionLimits> {
    (
        0.3..1.6f64,
        0.8..2.5f64,
        0.2..1.5f64,
        0.4..2.0f64,
        0.8..5.0f64,
    )
        .prop_map(
            |(v_max, omega_max, accel_max, decel_max, alpha_max)| MotionLimits {
                v_max,
                omega_max,
                accel_max,
                decel_max,
                alpha_max,
            },
        )
}

/// One random run; see the file's docs.
#[allow(clippy::too_many_arguments)]
fn run_case(
    pieces: Vec<(f64, f64)>,
    lim: MotionLimits,
    (lateral, heading, along): (f64, f64, f64),
    dt: f64,
    obstacle: Option<(f64, f64, f64)>,
    follow: bool,
    require_gentle: bool,
) -> Result<(), TestCaseError> {
    let path = PiecewisePath::new(Pose2::new(1.0, -2.0, 0.4), &pieces).unwrap();
    // Paths without tight, long spirals and starts near the path must never need an
    // emergency stop.
    let gentle = pieces.iter().all(|&(c, l)| c.abs() <= 1.0 && l >= 1.0)
        && lateral.abs() <= 0.3
        && heading.abs() <= 0.4;
    if require_gentle {
        prop_assert!(gentle);
    }
    let base = path.pose_at(0.0);
    let start = base * Pose2::new(along, lateral, heading);
    let params = SupervisorParams {
        limits: lim,
        ..SupervisorParams::default()
    };
    let mode = if follow {
        DriveMode::Follow
    } else {
        DriveMode::Repeat
    };
    let mut sup = Supervisor::new(params, mode).unwrap();
    let mut pose = start;
    let mut stamp = Timestamp::ZERO;
    let mut previous = Twist::ZERO;
    let mut previous_stamp = stamp;
    // An obstacle: a small cluster at a fraction of the path, from t0 for a duration.
    let cluster: Vec<Point2> = obstacle
        .map(|(f, _, _)| {
            let p = path.pose_at(f * path.length());
            (0..5)
                .map(|k| p * Point2::new(0.0, -0.1 + 0.05 * k as f64))
                .collect()
        })
        .unwrap_or_default();
    let steps = (40.0 / dt) as usize;
    for k in 0..steps {
        let t = k as f64 * dt;
        let present = obstacle.is_some_and(|(_, t0, len)| t >= t0 && t < t0 + len);
        let robot_from_world = pose.inverse();
        let scan: Vec<Point2> = if present {
            cluster.iter().map(|&p| robot_from_world * p).collect()
        } else {
            Vec::new()
        };
        let input = ControlInput::new(stamp, pose, Some(&path)).with_scan(&scan);
        let (twist, _) = sup.step(&input);
        // The time the supervisor saw since the previous command (stamps are integer
        // nanoseconds); the first step starts from rest after the nominal period.
        let step_dt = if k == 0 {
            params.nominal_period_s
        } else {
            stamp.secs_since(previous_stamp)
        };
        previous_stamp = stamp;
        // The one exception: an emergency stop for a robot off the path (the random
        // spirals may put the start nearer another pass of the path).
        let emergency = sup.state() == MotionState::Idle && twist == Twist::ZERO;
        prop_assert!(
            lim.admits(previous, twist, step_dt) || emergency,
            "step {k}: {previous:?} -> {twist:?} ({:?})",
            sup.reason()
        );
        prop_assert!(sup.state() != MotionState::Idle || twist == Twist::ZERO);
        if gentle && k > 0 {
            prop_assert!(
                sup.state() != MotionState::Idle,
                "emergency stop at step {k}: {:?}",
                sup.reason()
            );
        }
        previous = twist;
        pose = unicycle_step_exact(pose, twist, dt);
        stamp = stamp.add_secs(dt);
        if sup.state() == MotionState::Arrived {
            break;
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, rng_seed: proptest::test_runner::RngSeed::Fixed(20261217), ..ProptestConfig::default() })]

    #[test]
    fn commands_never_break_the_limits(
        pieces in pieces(),
        lim in limits(),
        start in (-0.4..0.4f64, -0.6..0.6f64, -0.5..0.3f64),
        dt in 0.02..0.1f64,
        obstacle in prop::option::of((0.2..0.9f64, 2.0..20.0f64, 1.0..10.0f64)),
        follow in any::<bool>(),
    ) {
        run_case(pieces, lim, start, dt, obstacle, follow, false)?;
    }

    #[test]
    fn gentle_paths_never_need_an_emergency_stop(
        pieces in prop::collection::vec((-1.0..1.0f64, 1.0..4.0f64), 1..6),
        lim in limits(),
        start in (-0.3..0.3f64, -0.4..0.4f64, -0.5..0.3f64),
        dt in 0.02..0.1f64,
        obstacle in prop::option::of((0.2..0.9f64, 2.0..20.0f64, 1.0..10.0f64)),
        follow in any::<bool>(),
    ) {
        run_case(pieces, lim, start, dt, obstacle, follow, true)?;
    }
}
