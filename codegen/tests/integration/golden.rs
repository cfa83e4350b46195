//! Golden files, as prost-build does: the generated code for the shipped testbed (runtime
//! parameters, baked, and baked with fused multiply-adds) and the BlueROV2 Heavy is committed under `codegen/tests/golden/`,
//! and the generated-function part of the `fathom_plant::Plant` trait is committed in
//! `plant/src/lib.rs` (between its `@generated` markers); both are regenerated here and
//! compared byte for byte: deterministic across builds and machines.
//!
//! Refresh after an intended change of the generated code or of the table of generated
//! functions (`codegen::vehicle::functions::FUNCTIONS`):
//!
//! ```text
//! FATHOM_BLESS=1 cargo test --release -p codegen --test integration golden
//! ```

use codegen::vehicle::plant_source::{self, DISPATCH_MARKERS, TRAIT_MARKERS};
use codegen::Builder;
use codegen::MulAdd;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn bless() -> bool {
    std::env::var_os("FATHOM_BLESS").is_some_and(|v| v == "1")
}

/// Compare `got` with the file at `path`, or write it there when blessing.
fn check(path: &Path, got: &str) {
    if bless() {
        std::fs::write(path, got).unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
        return;
    }
    let want = std::fs::read_to_string(path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; run `FATHOM_BLESS=1 cargo test --release -p codegen --test integration golden`",
            path.display()
        )
    });
    if want != got {
        let line = want
            .lines()
            .zip(got.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| want.lines().count().min(got.lines().count()));
        panic!(
            "{} differs from the regenerated text (first at line {}: {:?} vs {:?}); if the \
             change is intended, run `FATHOM_BLESS=1 cargo test --release -p codegen --test integration golden`",
            path.display(),
            line + 1,
            want.lines().nth(line),
            got.lines().nth(line)
        );
    }
}

fn generated(spec: &str, baked: Option<&str>) -> String {
    generated_with(spec, baked, MulAdd::Separate)
}

fn generated_with(spec: &str, baked: Option<&str>, mul_add: MulAdd) -> String {
    let path = root().join("specs").join(spec);
    let b = Builder::new().emit_rerun_if_changed(false).mul_add(mul_add);
    let b = match baked {
        Some(module) => b.spec_baked(&path, module),
        None => b.spec(&path),
    };
    b.generate().expect("shipped spec generates").0
}

#[test]
fn testbed_runtime_matches_golden() {
    check(
        &root().join("codegen/tests/golden/testbed_auv.rs"),
        &generated("testbed_auv.toml", None),
    );
}

#[test]
fn testbed_baked_fma_matches_golden() {
    check(
        &root().join("codegen/tests/golden/testbed_auv_baked_fma.rs"),
        &generated_with(
            "testbed_auv.toml",
            Some("testbed_auv_baked_fma"),
            MulAdd::Fused,
        ),
    );
}

#[test]
fn testbed_baked_matches_golden() {
    check(
        &root().join("codegen/tests/golden/testbed_auv_baked.rs"),
        &generated("testbed_auv.toml", Some("testbed_auv_baked")),
    );
}

#[test]
fn bluerov2_matches_golden() {
    check(
        &root().join("codegen/tests/golden/bluerov2_heavy.rs"),
        &generated("bluerov2_heavy.toml", None),
    );
}

#[test]
fn plant_trait_matches_the_table() {
    let path = root().join("plant/src/lib.rs");
    let src = std::fs::read_to_string(&path).expect("plant/src/lib.rs");
    let with_trait = plant_source::splice(&src, TRAIT_MARKERS, &plant_source::trait_methods())
        .expect("trait markers present in plant/src/lib.rs");
    let regenerated = plant_source::splice(
        &with_trait,
        DISPATCH_MARKERS,
        &plant_source::dispatch_macro(),
    )
    .expect("dispatch markers present in plant/src/lib.rs");
    check(&path, &regenerated);
}

#[test]
fn registry_lists_modules_and_prefers_runtime_parameters() {
    let specs = root().join("specs");
    let (src, _) = Builder::new()
        .emit_rerun_if_changed(false)
        .spec_baked(specs.join("testbed_auv.toml"), "testbed_auv_baked")
        .spec(specs.join("testbed_auv.toml"))
        .registry()
        .generate()
        .unwrap();
    let model = model_spec::load(&specs.join("testbed_auv.toml")).unwrap();
    let fp = codegen::fingerprint(&model);
    assert!(src.contains(&format!("(\"testbed_auv_baked\", {fp:?}, false)")));
    assert!(src.contains(&format!("(\"testbed_auv\", {fp:?}, true)")));
    // One arm per fingerprint, the runtime module's.
    let arm = format!("{fp:?} => Some(::std::boxed::Box::new(testbed_auv::Model::nominal()))");
    let (compiled, by_name) = src
        .split_once("pub fn compiled_module")
        .expect("compiled_module follows compiled");
    assert_eq!(compiled.matches(&arm).count(), 1, "{src}");
    assert!(!compiled.contains("testbed_auv_baked::Model::nominal()"));
    // Every module by its name, the baked one too.
    for m in ["testbed_auv", "testbed_auv_baked"] {
        let arm = format!("{m:?} => Some(::std::boxed::Box::new({m}::Model::nominal()))");
        assert_eq!(by_name.matches(&arm).count(), 1, "{src}");
    }
    // Without `registry()`, none of it.
    let (plain, _) = Builder::new()
        .emit_rerun_if_changed(false)
        .spec(specs.join("testbed_auv.toml"))
        .generate()
        .unwrap();
    assert!(!plain.contains("pub const COMPILED"));
}
