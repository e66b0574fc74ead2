#![no_main]
//! Fuzz target `inventory_ron`: see `modik_fuzz::inventory_ron` for what it exercises.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    modik_fuzz::inventory_ron(data);
});
