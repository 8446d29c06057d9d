//! libFuzzer target: see `footsteps_io_fuzz::mcap`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| footsteps_io_fuzz::mcap(data));
