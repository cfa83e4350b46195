//! Build-script integration, in the manner of `prost-build`: spec paths in, one formatted `.rs`
//! file in `OUT_DIR` out, `cargo:rerun-if-changed` on every spec and propeller file read.
//!
//! ```no_run
//! // build.rs, in `fn main`:
//! codegen::Builder::new()
//!     .spec("specs/my_vehicle.toml")
//!     .compile()
//!     .unwrap_or_else(|e| panic!("{e}"));
//! // lib.rs
//! // include!(concat!(env!("OUT_DIR"), "/fathom_models.rs"));
//! ```
//!
//! Every emitted `Model` implements `fathom_plant::Plant`, so the including crate depends on
//! `fathom-plant`. With [`Builder::registry`] the file also lists its modules (`COMPILED`) and,
//! when the including crate's `std` feature is on, `compiled(fingerprint)` returns the model
//! of a spec by its fingerprint as a `Box<dyn fathom_plant::Plant>` and `compiled_module(name)`
//! any module by its name.

use crate::emit::{self, MulAdd, ParamMode};
use crate::vehicle::{self, VehicleError};
use std::path::{Path, PathBuf};

/// Errors generating code.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// A spec could not be read or is invalid (located).
    #[error("{0}")]
    Spec(#[from] model_spec::SpecError),
    /// The equations could not be built for the spec at `path`.
    #[error("{path}: {source}")]
    Vehicle {
        /// The spec file.
        path: PathBuf,
        /// Why.
        source: VehicleError,
    },
    /// The generated Rust could not be emitted (formatted) for the spec at `path`.
    #[error("emitting Rust for {path}: {message}")]
    Emit {
        /// The spec file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// An output file could not be written.
    #[error("writing {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Called outside a build script without an explicit output directory.
    #[error(
        "OUT_DIR is not set and no out_dir was given (call from a build script, or use `out_dir`)"
    )]
    NoOutDir,
}

/// One spec to generate, and how.
#[derive(Clone, Debug)]
struct Entry {
    path: PathBuf,
    mode: ParamMode,
    module: Option<String>,
}

/// Configures code generation for one or more vehicle specs.
#[derive(Clone, Debug, Default)]
pub struct Builder {
    entries: Vec<Entry>,
    out_dir: Option<PathBuf>,
    file_name: Option<String>,
    emit_rerun: bool,
    registry: bool,
    mul_add: MulAdd,
}

impl Builder {
    /// A builder writing `fathom_models.rs` into `OUT_DIR`.
    pub fn new() -> Self {
        Builder {
            emit_rerun: true,
            ..Default::default()
        }
    }
    /// Generate the spec at `path` with its parameters in a runtime `Params` struct.
    pub fn spec(mut self, path: impl AsRef<Path>) -> Self {
        self.entries.push(Entry {
            path: path.as_ref().into(),
            mode: ParamMode::Runtime,
            module: None,
        });
        self
    }
    /// Generate the spec at `path` with its parameters baked in as constants, in a module
    /// named `module` (so the same spec can be generated in both modes).
    pub fn spec_baked(mut self, path: impl AsRef<Path>, module: &str) -> Self {
        self.entries.push(Entry {
            path: path.as_ref().into(),
            mode: ParamMode::Baked,
            module: Some(module.into()),
        });
        self
    }
    /// Write into `dir` instead of `OUT_DIR`.
    pub fn out_dir(mut self, dir: impl AsRef<Path>) -> Self {
        self.out_dir = Some(dir.as_ref().into());
        self
    }
    /// Name of the generated file (default `fathom_models.rs`).
    pub fn file_name(mut self, name: &str) -> Self {
        self.file_name = Some(name.into());
        self
    }
    /// Also emit the registry of the generated modules: `COMPILED`, a list of (module name,
    /// spec fingerprint, runtime parameters?), and (with the including crate's `std` feature)
    /// `compiled(fingerprint) -> Option<Box<dyn fathom_plant::Plant>>`, the model of the spec
    /// with that fingerprint at its nominal parameters, preferring a runtime-parameter module
    /// over a baked one, and `compiled_module(name)`, any module of the file by its name.
    pub fn registry(mut self) -> Self {
        self.registry = true;
        self
    }
    /// How every module of the file writes a product that feeds a sum (default
    /// [`MulAdd::Separate`]; see [`MulAdd::Fused`] for the target features it wants).
    pub fn mul_add(mut self, mul_add: MulAdd) -> Self {
        self.mul_add = mul_add;
        self
    }
    /// Whether to print `cargo:rerun-if-changed` lines (default true).
    pub fn emit_rerun_if_changed(mut self, yes: bool) -> Self {
        self.emit_rerun = yes;
        self
    }

    /// Generate the source text without writing it; returns it with the files that were read.
    pub fn generate(&self) -> Result<(String, Vec<PathBuf>), BuildError> {
        let mut read = Vec::new();
        let mut modules = Vec::new();
        let mut graphs = Vec::new();
        let mut fingerprints = Vec::new();
        for e in &self.entries {
            let model = model_spec::load(&e.path)?;
            read.push(e.path.clone());
            for t in &model.thrusters {
                if let Some(src) = t.four_quadrant().and_then(|f| f.propeller.source.as_ref()) {
                    if !read.contains(src) {
                        read.push(src.clone());
                    }
                }
            }
            let sys = vehicle::assemble(&model).map_err(|source| BuildError::Vehicle {
                path: e.path.clone(),
                source,
            })?;
            let mut module = vehicle::compiled_module(&sys, e.mode);
            if let Some(name) = &e.module {
                module.name = name.clone();
            }
            fingerprints.push(crate::fingerprint::fingerprint(&model));
            graphs.push(sys.graph);
            modules.push((module, e.mode));
        }
        let mut out = String::new();
        out.push_str(HEADER);
        for (g, (m, mode)) in graphs.iter_mut().zip(&modules) {
            let src = emit::emit_module_with(g, m, *mode, self.mul_add).map_err(|err| {
                BuildError::Emit {
                    path: PathBuf::from(&m.name),
                    message: err.to_string(),
                }
            })?;
            out.push_str(&src);
            out.push('\n');
        }
        if self.registry {
            let entries: Vec<(&str, &str, bool)> = modules
                .iter()
                .zip(&fingerprints)
                .map(|((m, mode), fp)| (m.name.as_str(), fp.as_str(), *mode == ParamMode::Runtime))
                .collect();
            out.push_str(&registry_source(&entries));
        }
        Ok((out, read))
    }

    /// Generate and write the file; returns its path.
    pub fn compile(&self) -> Result<PathBuf, BuildError> {
        let (src, read) = self.generate()?;
        if self.emit_rerun {
            for p in &read {
                println!("cargo:rerun-if-changed={}", p.display());
            }
        }
        let dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or(BuildError::NoOutDir)?,
        };
        let path = dir.join(self.file_name.as_deref().unwrap_or("fathom_models.rs"));
        // Write only when the bytes change, so downstream crates are not rebuilt needlessly.
        if std::fs::read_to_string(&path).ok().as_deref() != Some(src.as_str()) {
            std::fs::write(&path, &src).map_err(|source| BuildError::Io {
                path: path.clone(),
                source,
            })?;
        }
        Ok(path)
    }
}

/// The registry of `entries` (module, fingerprint, runtime?): `COMPILED`, `compiled` and
/// `compiled_module`.
fn registry_source(entries: &[(&str, &str, bool)]) -> String {
    let mut s = String::from(
        "/// The modules of this file: (module name, spec fingerprint, runtime parameters?).\n",
    );
    s.push_str(&format!(
        "pub const COMPILED: [(&str, &str, bool); {}] = [\n",
        entries.len()
    ));
    for (m, fp, rt) in entries {
        s.push_str(&format!("    ({m:?}, {fp:?}, {rt}),\n"));
    }
    s.push_str("];\n\n");
    s.push_str(
        "/// The compiled model of the spec with `fingerprint` (`codegen::fingerprint`) at its\n\
         /// nominal parameters, or `None` when no module was generated from that spec. A\n\
         /// runtime-parameter module is preferred over a baked one.\n\
         #[allow(unexpected_cfgs)]\n\
         #[cfg(feature = \"std\")]\n\
         pub fn compiled(fingerprint: &str) -> Option<::std::boxed::Box<dyn ::fathom_plant::Plant>> {\n    \
         match fingerprint {\n",
    );
    let mut seen: Vec<&str> = Vec::new();
    let mut ordered: Vec<&(&str, &str, bool)> = entries.iter().filter(|e| e.2).collect();
    ordered.extend(entries.iter().filter(|e| !e.2));
    for (m, fp, _) in ordered {
        if seen.contains(fp) {
            continue;
        }
        seen.push(fp);
        s.push_str(&format!(
            "        {fp:?} => Some(::std::boxed::Box::new({m}::Model::nominal())),\n"
        ));
    }
    s.push_str("        _ => None,\n    }\n}\n\n");
    s.push_str(
        "/// The module named `module` of this file (a name of [`COMPILED`], baked modules\n\
         /// included) at its nominal parameters, or `None` for another name.\n\
         #[allow(unexpected_cfgs)]\n\
         #[cfg(feature = \"std\")]\n\
         pub fn compiled_module(module: &str) -> Option<::std::boxed::Box<dyn ::fathom_plant::Plant>> {\n    \
         match module {\n",
    );
    for (m, _, _) in entries {
        s.push_str(&format!(
            "        {m:?} => Some(::std::boxed::Box::new({m}::Model::nominal())),\n"
        ));
    }
    s.push_str("        _ => None,\n    }\n}\n");
    s
}

const HEADER: &str =
    "// @generated by Fathom (codegen crate) from vehicle spec files. Do not edit.\n\
// Each module below implements one vehicle's equations; see the module docs.\n\n";
