#![no_main]
//! Fuzz target `mesh_stl`: see `modik_fuzz::mesh_stl` for what it exercises.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    modik_fuzz::mesh_stl(data);
});
