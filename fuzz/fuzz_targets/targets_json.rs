#![no_main]
//! Fuzz target `targets_json`: see `modik_fuzz::targets_json` for what it exercises.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    modik_fuzz::targets_json(data);
});
