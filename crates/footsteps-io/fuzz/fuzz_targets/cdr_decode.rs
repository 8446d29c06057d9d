//! libFuzzer target: see `footsteps_io_fuzz::cdr`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| footsteps_io_fuzz::cdr(data));
