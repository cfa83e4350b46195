//! A bounded run, in CI, of the spec fuzz target's entry point (parse + validate + warnings +
//! `codegen::vehicle::assemble`) on mutations of the shipped specs. The unbounded run is
//! `cargo +nightly fuzz run spec` in `fuzz/` (see its README).

use crate::spec_fuzz_entry;

use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn specs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs")
}

fn shipped(k: usize) -> (String, PathBuf) {
    let names = ["testbed_auv.toml", "bluerov2_heavy.toml"];
    let path = specs().join(names[k % names.len()]);
    (std::fs::read_to_string(&path).unwrap(), path)
}

fn boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Replacement values that keep a spec parseable but stress the physics and the limits.
const VALUES: &[&str] = &[
    "0", "-1", "1e308", "-1e308", "1e-308", "5e-324", "1e155", "0.5", "1", "-0.0", "1e9",
];

#[test]
fn shipped_specs_pass_the_pipeline() {
    for k in 0..2 {
        let (text, path) = shipped(k);
        assert!(spec_fuzz_entry::run(&text, &path), "{}", path.display());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Replace numbers of a shipped spec: many results stay valid and reach `assemble`.
    #[test]
    fn replaced_numbers_reach_assembly(k in 0usize..2, picks in prop::collection::vec((any::<prop::sample::Index>(), 0..VALUES.len()), 1..4)) {
        let (text, path) = shipped(k);
        let mut spans = Vec::new();
        let b = text.as_bytes();
        let mut i = 0;
        while i < b.len() {
            // Numbers after `= ` or in arrays, not inside comments or names.
            if b[i].is_ascii_digit() && i > 0 && matches!(b[i - 1], b' ' | b'[' | b'-') {
                let s = if b[i - 1] == b'-' { i - 1 } else { i };
                while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.' || b[i] == b'e' || b[i] == b'-') {
                    i += 1;
                }
                let line_start = text[..s].rfind('\n').map_or(0, |p| p + 1);
                if !text[line_start..s].contains('#') {
                    spans.push(s..i);
                }
            } else {
                i += 1;
            }
        }
        let mut chosen: Vec<(std::ops::Range<usize>, &str)> =
            picks.iter().map(|(ix, v)| (spans[ix.index(spans.len())].clone(), VALUES[*v])).collect();
        chosen.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
        chosen.dedup_by_key(|(r, _)| r.start);
        let mut out = text.clone();
        for (r, v) in chosen {
            out.replace_range(r, v);
        }
        spec_fuzz_entry::run(&out, &path);
    }

    /// Deleted byte ranges and arbitrary bytes.
    #[test]
    fn deleted_ranges_and_bytes(k in 0usize..2, a in any::<prop::sample::Index>(), len in 0usize..200, junk in prop::collection::vec(any::<u8>(), 0..16)) {
        let (text, path) = shipped(k);
        let start = boundary(&text, a.index(text.len()));
        let end = boundary(&text, start + len);
        let mut bytes = text.as_bytes()[..start].to_vec();
        bytes.extend_from_slice(&junk);
        bytes.extend_from_slice(&text.as_bytes()[end..]);
        spec_fuzz_entry::run_bytes(&bytes, &path);
    }
}
