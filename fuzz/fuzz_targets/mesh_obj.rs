#![no_main]
//! Fuzz target `mesh_obj`: see `modik_fuzz::mesh_obj` for what it exercises.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    modik_fuzz::mesh_obj(data);
});
