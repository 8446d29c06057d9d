//! The calling thread's CPU time, for timing the pipeline on a machine other work shares:
//! the wall clock counts the time the thread waited for a core, the CPU clock does not.

/// CPU time (s) the calling thread has run so far, where the platform has such a clock.
#[cfg(unix)]
pub fn thread_cpu_s() -> Option<f64> {
    use nix::time::{ClockId, clock_gettime};
    clock_gettime(ClockId::CLOCK_THREAD_CPUTIME_ID)
        .ok()
        .map(|t| t.tv_sec() as f64 + t.tv_nsec() as f64 * 1e-9)
}

/// CPU time (s) the calling thread has run so far, where the platform has such a clock.
#[cfg(not(unix))]
pub fn thread_cpu_s() -> Option<f64> {
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn the_thread_clock_advances_with_work_and_not_with_sleep() {
        let start = thread_cpu_s().expect("a thread CPU clock on unix");
        std::thread::sleep(std::time::Duration::from_millis(50));
        let slept = thread_cpu_s().unwrap() - start;
        let mut x = 0u64;
        let busy_from = std::time::Instant::now();
        while busy_from.elapsed() < std::time::Duration::from_millis(30) {
            x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
        }
        let busy = thread_cpu_s().unwrap() - start - slept;
        assert!(busy > 0.0, "30 ms of work cost {busy} s of CPU");
        assert!(
            slept < busy,
            "sleeping cost {slept} s of CPU, working {busy} s"
        );
    }
}
