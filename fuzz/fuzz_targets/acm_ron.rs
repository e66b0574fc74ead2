#![no_main]
//! Fuzz target `acm_ron`: see `modik_fuzz::acm_ron` for what it exercises.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    modik_fuzz::acm_ron(data);
});
