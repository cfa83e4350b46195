//! "Never a panic, whatever the bytes": arbitrary text and mutated testbed specs go through
//! `parse_str` (and arbitrary bytes through `load`); the only check is that a result comes
//! back, and that an error's position lies inside the text.

use model_spec::{parse_str, warnings};
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn spec_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/testbed_auv.toml")
}

fn testbed() -> String {
    std::fs::read_to_string(spec_path()).unwrap()
}

fn check(text: &str) {
    match parse_str(text, &spec_path()) {
        Ok(model) => {
            // A valid model must also survive the non-fatal checks.
            let _ = warnings(&model);
        }
        Err(e) => {
            let lines = text.split('\n').count();
            if e.kind != model_spec::ErrorKind::Io {
                assert!(
                    e.line >= 1 && e.line <= lines.max(1),
                    "line {} of {lines}: {e}",
                    e.line
                );
                assert!(e.column >= 1, "{e}");
            }
            let _ = e.to_string();
        }
    }
}

/// Snap a byte index down to a char boundary.
fn boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Tokens that make mutations likely to hit interesting paths.
const TOKENS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e308",
    "1e-320",
    "\"x\"",
    "[",
    "]",
    "{",
    "}",
    "=",
    "\n",
    "[[thruster]]",
    "[added_mass]",
    "matrix = [[1.0]]",
    "X_uu",
    "Z_qdot = 1e9",
    "dofs = []",
    "\"yaw\"",
    "true",
    "1979-05-27",
    ",",
    "#",
    "'",
    "\"\"\"",
    "inertia_matrix = [[1,0,0],[0,1,0],[0,0,1]]",
    "I_xx = -1",
    "max_speed = 0",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_strings(s in any::<String>()) {
        check(&s);
    }

    #[test]
    fn toml_like_strings(s in "([a-zA-Z_\\[\\]\\{\\}=\", .0-9\\n#-]|nan|inf|thruster|dofs){0,200}") {
        check(&s);
    }

    #[test]
    fn deleted_ranges(a in any::<prop::sample::Index>(), len in 0usize..400) {
        let t = testbed();
        let start = boundary(&t, a.index(t.len()));
        let end = boundary(&t, start + len);
        check(&format!("{}{}", &t[..start], &t[end..]));
    }

    #[test]
    fn inserted_tokens(edits in prop::collection::vec((any::<prop::sample::Index>(), 0..TOKENS.len()), 1..6)) {
        let mut t = testbed();
        for (at, k) in edits {
            let i = boundary(&t, at.index(t.len() + 1));
            t.insert_str(i, TOKENS[k]);
        }
        check(&t);
    }

    #[test]
    fn replaced_numbers(picks in prop::collection::vec((any::<prop::sample::Index>(), any::<f64>()), 1..5)) {
        // Replace whole numbers of the testbed with arbitrary floats (NaN, ±inf, subnormals…).
        let t = testbed();
        let mut spans = Vec::new();
        let bytes = t.as_bytes();
        let mut i = 0;
        while i < bytes.len() {
            let c = bytes[i];
            if c.is_ascii_digit() || (c == b'-' && i + 1 < bytes.len() && bytes[i + 1].is_ascii_digit()) {
                let s = i;
                i += 1;
                while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.' || bytes[i] == b'e') {
                    i += 1;
                }
                spans.push(s..i);
            } else {
                i += 1;
            }
        }
        let mut chosen: Vec<(std::ops::Range<usize>, f64)> =
            picks.iter().map(|(k, x)| (spans[k.index(spans.len())].clone(), *x)).collect();
        chosen.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
        chosen.dedup_by_key(|(r, _)| r.start);
        let mut out = t.clone();
        for (r, x) in chosen {
            let text = if x.is_nan() { "nan".to_string() } else if x.is_infinite() { if x > 0.0 { "inf".into() } else { "-inf".into() } } else { format!("{x:e}") };
            out.replace_range(r, &text);
        }
        check(&out);
    }

    #[test]
    fn swapped_lines(a in any::<prop::sample::Index>(), b in any::<prop::sample::Index>()) {
        let t = testbed();
        let mut lines: Vec<&str> = t.lines().collect();
        let (i, j) = (a.index(lines.len()), b.index(lines.len()));
        lines.swap(i, j);
        check(&lines.join("\n"));
    }
}

#[test]
fn arbitrary_bytes_through_load() {
    let dir = std::env::temp_dir().join(format!("fathom-no-panic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("spec.toml");
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases: 64,
        ..ProptestConfig::default()
    });
    let result = runner.run(&prop::collection::vec(any::<u8>(), 0..512), |bytes| {
        std::fs::write(&path, &bytes).unwrap();
        let _ = model_spec::load(&path).map(|m| warnings(&m));
        Ok(())
    });
    std::fs::remove_dir_all(&dir).ok();
    result.unwrap();
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    for n in [100usize, 10_000, 100_000] {
        let inputs = [
            format!("name = {}1{}", "[".repeat(n), "]".repeat(n)),
            format!("name = {}1{}", "{a=".repeat(n), "}".repeat(n)),
            format!("{} = 1", vec!["a"; n].join(".")),
            format!("[{}]\nx = 1", vec!["a"; n].join(".")),
        ];
        for s in &inputs {
            let e = parse_str(s, Path::new("deep.toml")).unwrap_err();
            assert_eq!(e.kind, model_spec::ErrorKind::Syntax, "{e}");
        }
    }
}
