//! Compiling and running emitted code with `rustc` in the emitter's tests.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A scratch directory under cargo's per-target temporary directory.
pub fn scratch_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Run `rustc args` in `dir` (`$RUSTC` if set); panics with rustc's messages on failure.
pub fn rustc(args: &[&str], dir: &Path) {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let out = Command::new(rustc)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run rustc");
    assert!(
        out.status.success(),
        "rustc {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `src` plus its `main` as `main.rs` in the scratch directory `name`, compiled warning-free
/// with `-O` into `exe`, run; its standard output.
pub fn compile_and_run(name: &str, main: &str, exe: &str) -> String {
    let dir = scratch_dir(name);
    std::fs::write(dir.join("main.rs"), main).unwrap();
    rustc(
        &[
            "--edition",
            "2021",
            "-D",
            "warnings",
            "-O",
            "-o",
            exe,
            "main.rs",
        ],
        &dir,
    );
    let out = Command::new(dir.join(exe))
        .output()
        .expect("run compiled test program");
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
}

/// Build the emitted module `src` as a `#![no_std]` rlib with the `libm` feature, against a
/// `no_std` stand-in crate named `libm` (every function the shim may call, `fma` included):
/// it compiles only if the module uses nothing from `std` or `alloc`.
pub fn build_no_std_with_libm(name: &str, src: &str) {
    let dir = scratch_dir(name);
    std::fs::write(
        dir.join("libm.rs"),
        "#![no_std]\npub fn sqrt(x: f64) -> f64 { x }\npub fn sin(x: f64) -> f64 { x }\n\
         pub fn cos(x: f64) -> f64 { x }\npub fn atan2(y: f64, x: f64) -> f64 { y + x }\n\
         pub fn sincos(x: f64) -> (f64, f64) { (x, x) }\n\
         pub fn fma(x: f64, y: f64, z: f64) -> f64 { x * y + z }\n",
    )
    .unwrap();
    rustc(
        &[
            "--edition",
            "2021",
            "--crate-type",
            "rlib",
            "--crate-name",
            "libm",
            "libm.rs",
        ],
        &dir,
    );
    std::fs::write(dir.join("model.rs"), format!("#![no_std]\n{src}")).unwrap();
    rustc(
        &[
            "--edition",
            "2021",
            "-D",
            "warnings",
            "--crate-type",
            "rlib",
            "--cfg",
            "feature=\"libm\"",
            "--extern",
            "libm=liblibm.rlib",
            "model.rs",
        ],
        &dir,
    );
}
