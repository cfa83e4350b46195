//! Generate the vehicle model from `spec/heave_rov.toml` into `$OUT_DIR/fathom_models.rs`.

fn main() {
    let spec = concat!(env!("CARGO_MANIFEST_DIR"), "/spec/heave_rov.toml");
    if let Err(e) = codegen::build::Builder::new()
        .spec_baked(spec, "heave_rov")
        .compile()
    {
        eprintln!("fathom codegen failed: {e}");
        std::process::exit(1);
    }
}
