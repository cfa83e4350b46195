//! Empty on purpose. This crate only declares dependencies (`Cargo.toml`): the features that
//! the tests' dev-dependencies switch on in shared crates (approx, bitflags, fnv, once_cell,
//! smallvec), so that `cargo doc --workspace` resolves every dependency with the same features
//! as `cargo clippy --all-targets` and reuses its checked dependencies instead of checking
//! them again (`.ci/run`). Nothing depends on it.

#![deny(missing_docs)]
