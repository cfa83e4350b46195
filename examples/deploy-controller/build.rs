//! Generate the testbed AUV's model from the repository's `specs/testbed_auv.toml` into
//! `$OUT_DIR/fathom_models.rs`, as a vehicle's firmware crate would from its own spec.

fn main() {
    let spec = concat!(env!("CARGO_MANIFEST_DIR"), "/../../specs/testbed_auv.toml");
    if let Err(e) = codegen::build::Builder::new().spec(spec).compile() {
        eprintln!("fathom codegen failed: {e}");
        std::process::exit(1);
    }
}
