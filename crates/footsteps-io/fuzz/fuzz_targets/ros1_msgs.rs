//! libFuzzer target: see `footsteps_io_fuzz::ros1_message`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| footsteps_io_fuzz::ros1_message(data));
