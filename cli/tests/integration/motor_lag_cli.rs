//! A malformed `motor_time_constant` is a located error: `fathom check` exits 2 naming the
//! field and its line.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

fn check(text: &str) -> (Option<i32>, String) {
    let dir = std::env::temp_dir().join(format!("fathom-lag-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("propellers")).unwrap();
    std::fs::copy(
        root("specs/propellers/wageningen-b4-70-pd1.0.toml"),
        dir.join("propellers/wageningen-b4-70-pd1.0.toml"),
    )
    .unwrap();
    let f = dir.join(format!("bad{}.toml", text.len()));
    std::fs::write(&f, text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_fathom"))
        .arg("check")
        .arg(&f)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn malformed_motor_time_constant_exits_2_with_its_line() {
    let text = std::fs::read_to_string(root("specs/testbed_auv_lag.toml")).unwrap();
    let line = text
        .lines()
        .position(|l| l.starts_with("motor_time_constant"))
        .unwrap()
        + 1;
    for bad in ["-0.1", "0.0", "nan", "\"fast\""] {
        let t = text.replacen(
            "motor_time_constant = 0.1",
            &format!("motor_time_constant = {bad}"),
            1,
        );
        let (code, err) = check(&t);
        assert_eq!(code, Some(2), "{bad}: {err}");
        assert!(err.contains(&format!(":{line}:")), "{bad}: {err}");
        assert!(err.contains("motor_time_constant"), "{bad}: {err}");
    }
}
