//! Example: a `#![no_std]` library that embeds a Fathom-generated vehicle model.
//!
//! `build.rs` runs `codegen::build::Builder` on `spec/heave_rov.toml` and writes
//! `$OUT_DIR/fathom_models.rs`; it is included here. With the `libm` feature (default) the
//! generated math goes through `libm`, so this library builds without `std`, as it would on a
//! vehicle computer. No heap, no panics on the model's hot path.
#![no_std]

include!(concat!(env!("OUT_DIR"), "/fathom_models.rs"));
