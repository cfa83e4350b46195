//! Generates the shipped vehicle models with Fathom's codegen, as prost-build does for
//! protobuf: `specs/*.toml` in, `$OUT_DIR/fathom_models.rs` out, and the baked testbed with
//! fused multiply-adds in `$OUT_DIR/fathom_models_fma.rs` (not in the registry).

fn main() {
    let specs = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs");
    let result = codegen::Builder::new()
        .spec(format!("{specs}/testbed_auv.toml"))
        .spec_baked(format!("{specs}/testbed_auv.toml"), "testbed_auv_baked")
        .spec(format!("{specs}/bluerov2_heavy.toml"))
        .spec(format!("{specs}/testbed_auv_limited.toml"))
        .spec(format!("{specs}/bluerov2_heavy_t200.toml"))
        .spec(format!("{specs}/testbed_auv_lag.toml"))
        .registry()
        .compile()
        .and_then(|_| {
            codegen::Builder::new()
                .spec_baked(format!("{specs}/testbed_auv.toml"), "testbed_auv_baked_fma")
                .mul_add(codegen::MulAdd::Fused)
                .file_name("fathom_models_fma.rs")
                .compile()
        });
    if let Err(e) = result {
        // A build script reports failure by exiting non-zero with a message.
        eprintln!("fathom codegen failed: {e}");
        std::process::exit(1);
    }
}
