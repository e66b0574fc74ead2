#![no_main]
//! Fuzz target `obstacles_ron`: see `modik_fuzz::obstacles_ron` for what it exercises.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    modik_fuzz::obstacles_ron(data);
});
