#![no_main]
//! Fuzz target `params_ron`: see `modik_fuzz::params_ron` for what it exercises.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    modik_fuzz::params_ron(data);
});
