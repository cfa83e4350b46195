//! The one entry point of the spec fuzz target (`fuzz/fuzz_targets/spec.rs`) and of its
//! bounded proptest run in CI (`tests/tests/integration/spec_fuzz.rs`): parse + validate a spec text,
//! list its warnings, and build the model's symbolic system (`codegen::vehicle::assemble`).
//! Whatever the bytes, nothing may panic; an error must be located inside the text.

use std::path::Path;

/// Run the pipeline on `text` (named `file`, whose directory resolves propeller files).
/// Returns whether the text was a valid spec.
pub fn run(text: &str, file: &Path) -> bool {
    match model_spec::parse_str(text, file) {
        Ok(model) => {
            let _ = model_spec::warnings(&model);
            // Building must succeed for every valid model.
            if let Err(e) = codegen::vehicle::assemble(&model) {
                panic!("a valid spec failed to assemble: {e}");
            }
            true
        }
        Err(e) => {
            if e.kind != model_spec::ErrorKind::Io || e.line > 0 {
                let lines = text.split('\n').count().max(1);
                assert!(
                    e.line >= 1 && e.line <= lines,
                    "line {} of {lines}: {e}",
                    e.line
                );
                assert!(e.column >= 1, "{e}");
            }
            let _ = e.to_string();
            false
        }
    }
}

/// Bytes as the fuzzer gives them: invalid UTF-8 is not a spec.
#[allow(dead_code)]
pub fn run_bytes(bytes: &[u8], file: &Path) -> bool {
    std::str::from_utf8(bytes).is_ok_and(|text| run(text, file))
}
