//! Fuzz target: spec parsing + validation + warnings + model building, on arbitrary bytes.
//! The entry point is shared with the bounded CI run (`tests/tests/integration/spec_fuzz.rs`).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../tests/tests/integration/spec_fuzz_entry/mod.rs"]
mod spec_fuzz_entry;

fuzz_target!(|data: &[u8]| {
    // Named inside specs/ so that `propeller_file = "propellers/…"` resolves.
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/fuzz_input.toml");
    spec_fuzz_entry::run_bytes(data, std::path::Path::new(file));
});
