#![no_main]
//! Fuzz target `catalog_ron`: see `modik_fuzz::catalog_ron` for what it exercises.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    modik_fuzz::catalog_ron(data);
});
