//! Empty: Fathom's criterion benchmarks are the bench targets of this crate (`benches/`),
//! run with `cargo bench -p fathom-benches --bench <name>`: `expr` (the symbolic core,
//! emitter and interpreter), `model` (the generated model against a hand-written nalgebra
//! one), `allocation` (the QP allocator), `paper` (the paper's simulation).

#![deny(missing_docs)]
