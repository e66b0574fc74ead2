#![no_main]
//! Fuzz target `assembly_ron`: see `modik_fuzz::assembly_ron` for what it exercises.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    modik_fuzz::assembly_ron(data);
});
