//! Helpers shared by the modules of this test binary.

use model_spec::Model;
use std::path::{Path, PathBuf};

/// `p` relative to the workspace root.
pub fn root(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

/// A xorshift64* generator: deterministic random inputs.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform on [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform on [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// One module of the `generated` crate's registry (`generated::COMPILED`) with the spec it
/// was generated from.
pub struct CompiledSpec {
    /// Module name (`generated::<module>`).
    pub module: &'static str,
    /// Fingerprint of its spec (`codegen::fingerprint`).
    pub fingerprint: &'static str,
    /// Runtime parameters (else baked).
    pub runtime: bool,
    /// The spec file under `specs/` with that fingerprint.
    pub path: PathBuf,
    /// The spec, loaded.
    pub model: Model,
}

/// Every entry of `generated::COMPILED`, in its order, with its spec: the file of `specs/`
/// whose fingerprint it records (every entry must have one).
pub fn compiled_specs() -> Vec<CompiledSpec> {
    let mut shipped: Vec<(PathBuf, Model, String)> = Vec::new();
    for e in std::fs::read_dir(root("specs")).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "toml") {
            if let Ok(model) = model_spec::load(&path) {
                let fp = codegen::fingerprint(&model);
                shipped.push((path, model, fp));
            }
        }
    }
    generated::COMPILED
        .iter()
        .map(|&(module, fingerprint, runtime)| {
            let (path, model, _) = shipped
                .iter()
                .find(|(_, _, fp)| fp == fingerprint)
                .unwrap_or_else(|| panic!("no spec in specs/ has {module}'s fingerprint"))
                .clone();
            CompiledSpec {
                module,
                fingerprint,
                runtime,
                path,
                model,
            }
        })
        .collect()
}
