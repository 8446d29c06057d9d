//! Teach and repeat in the simulator: follow the leader round the lab loop, save the path
//! in footsteps-path's file format, load it and drive it again without the leader.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::deviation;
use common::sim::{follow, repeat, scenario};
use footsteps_control::{ControlError, MotionState, StartTolerance, SupervisorParams, check_start};
use footsteps_core::{Frame, Pose2, Timestamp};
use footsteps_path::{PathFile, PathMetadata};

#[test]
fn taught_path_is_repeated_within_five_centimetres() {
    let mut teach = scenario("g_teach_repeat.toml");
    let taught = follow(&teach, SupervisorParams::default(), |_, _| {});
    assert!(taught.collisions.is_empty(), "{:?}", taught.collisions);
    let path = taught.final_path.expect("a path was recorded");
    assert!(path.length() > 15.0, "{}", path.length());

    // Save and load it back in the path crate's format.
    let file = std::env::temp_dir().join(format!(
        "footsteps-control-teach-{}.json",
        std::process::id()
    ));
    let metadata = PathMetadata {
        frame: Frame::World,
        recorded_at: Timestamp::ZERO,
        map_id: Some("lab".into()),
    };
    PathFile {
        metadata,
        path: path.clone(),
    }
    .save(&file)
    .unwrap();
    let loaded = PathFile::load(&file).unwrap();
    std::fs::remove_file(&file).ok();
    assert_eq!(loaded.path, path);

    // The teaching run's robot stood 1.8 m behind the leader: not at the path's start.
    let err = check_start(&loaded.path, teach.robot.start, &StartTolerance::default()).unwrap_err();
    assert!(matches!(err, ControlError::StartTooFar { .. }), "{err}");

    // Put the robot at the start, take the leader out of the world, and repeat.
    teach.robot.start = loaded.path.pose_at(0.0);
    teach.duration_s = 60.0;
    teach.leader.hidden_before_start = true;
    teach.leader.start_time_s = teach.duration_s + 1.0;
    // (The simulator still tests collisions with a hidden person: park it far away.)
    teach.leader.start = Pose2::new(-50.0, -50.0, 0.0);
    // Its route stays there too: a leg from there into the room crosses the walls.
    teach.leader.behaviour = footsteps_sim::Behaviour::Route(vec![footsteps_sim::Waypoint {
        position: teach.leader.start.position(),
        speed_m_s: 1.0,
        stop_s: 0.0,
    }]);
    check_start(&loaded.path, teach.robot.start, &StartTolerance::default()).unwrap();
    let run = repeat(&teach, SupervisorParams::default(), &loaded.path);
    assert!(run.collisions.is_empty(), "{:?}", run.collisions);
    assert_eq!(
        run.states.last().unwrap().1,
        MotionState::Arrived,
        "{:?}",
        run.events
    );
    let poses: Vec<_> = run.robot.iter().map(|(_, p)| *p).collect();
    let (rms, max) = deviation(&loaded.path, &poses);
    eprintln!(
        "repeat: rms {rms:.4} m, max {max:.4} m over {:.1} m",
        loaded.path.length()
    );
    assert!(rms <= 0.05, "rms {rms}");
    let end = loaded.path.pose_at(loaded.path.length()).position();
    assert!(poses.last().unwrap().position().distance(end) < 0.1);
}
