//! `footsteps-node`: the footsteps follower as a ROS 2 node (also run as `footsteps node`).

mod cli;

fn main() -> std::process::ExitCode {
    // Rust ignores SIGPIPE, so printing to a closed pipe would panic; the default action
    // ends the process quietly, as for any Unix filter.
    sigpipe::reset();
    match cli::run(std::env::args_os().skip(1).collect()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("footsteps node: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
