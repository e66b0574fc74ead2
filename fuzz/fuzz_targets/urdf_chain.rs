#![no_main]
//! Fuzz target `urdf_chain`: see `modik_fuzz::urdf_chain` for what it exercises.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    modik_fuzz::urdf_chain(data);
});
