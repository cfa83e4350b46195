//! The guide's quoted numbers, rerun: a change that moves one fails here until the page is
//! updated.
//!
//! Two forms are checked on each page of [`PAGES`]:
//! - a ```` ```console ```` block whose first line is `$ fathom ARGS`: the command is run (in
//!   the page's directory, `<!-- doc-outputs cwd: DIR -->`, default the repository root;
//!   `--out DIR` goes to a scratch directory) and every quoted output line must be a line of
//!   its standard output or error (`…` elides: the pieces around it must appear in that
//!   order in one line; `wrote …` lines are not compared);
//! - a comment `<!-- doc-check: ARGS` / `expect: S1 S2 … -->` beside prose or a table: the
//!   command is run and each string S must appear in its output and in the page's text.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The pages whose quoted commands are rerun.
const PAGES: &[&str] = &[
    "docs/guide/getting-started.md",
    "docs/guide/paper.md",
    "docs/guide/saturation.md",
    "docs/guide/thrust-models.md",
    "docs/guide/verdicts.md",
    "docs/guide/ci.md",
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Run `fathom ARGS` in `cwd`, `--out` redirected to `scratch`: stdout + stderr.
fn run(args: &[String], cwd: &Path, scratch: &Path) -> String {
    let mut a: Vec<String> = args.to_vec();
    if let Some(i) = a.iter().position(|x| x == "--out") {
        if i + 1 < a.len() {
            a[i + 1] = scratch.display().to_string();
        }
    }
    let out = Command::new(env!("CARGO_BIN_EXE_fathom"))
        .args(&a)
        .current_dir(cwd)
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr)
}

/// Does `line` (with `…` elisions) match one line of `actual`?
fn matches(line: &str, actual: &str) -> bool {
    let pieces: Vec<&str> = line
        .split('…')
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .collect();
    actual.lines().any(|a| {
        if !line.contains('…') {
            return a.trim_end() == line.trim_end();
        }
        let mut rest = a;
        pieces.iter().all(|p| match rest.find(p) {
            Some(k) => {
                rest = &rest[k + p.len()..];
                true
            }
            None => false,
        })
    })
}

fn words(s: &str) -> Vec<String> {
    s.split_whitespace().map(str::to_string).collect()
}

#[test]
fn every_quoted_number_is_what_the_command_prints() {
    let scratch = std::env::temp_dir().join(format!("fathom_doc_outputs_{}", std::process::id()));
    let mut failures = Vec::new();
    let mut checked = 0;
    for page in PAGES {
        let text = std::fs::read_to_string(root().join(page)).unwrap();
        let cwd = text
            .split("<!-- doc-outputs cwd: ")
            .nth(1)
            .and_then(|r| r.split(" -->").next())
            .map_or(root(), |d| root().join(d));
        // Console blocks.
        for block in text.split("```console\n").skip(1) {
            let body = block.split("```").next().unwrap_or("");
            let mut lines = body.lines();
            let Some(cmd) = lines.next().and_then(|l| l.strip_prefix("$ fathom ")) else {
                continue;
            };
            let quoted: Vec<&str> = lines
                .filter(|l| !l.trim().is_empty() && l.trim() != "…")
                .filter(|l| !l.starts_with("wrote "))
                .collect();
            if quoted.is_empty() {
                continue;
            }
            let actual = run(&words(cmd), &cwd, &scratch);
            for q in quoted {
                checked += 1;
                if !matches(q, &actual) {
                    failures.push(format!(
                        "{page}: `fathom {cmd}` no longer prints\n    {q}\n  it prints:\n{actual}"
                    ));
                }
            }
        }
        // doc-check comments.
        for c in text.split("<!-- doc-check: ").skip(1) {
            let c = c.split("-->").next().unwrap_or("");
            let (cmd, expect) = c.split_once("expect:").unwrap_or((c, ""));
            let actual = run(&words(cmd.trim()), &cwd, &scratch);
            // The page writes minus signs as − (U+2212), the program as -.
            let prose = text.replace(c, "").replace('−', "-");
            for e in words(expect) {
                checked += 1;
                if !actual.contains(&e) {
                    failures.push(format!(
                        "{page}: `fathom {}` no longer prints `{e}`; it prints:\n{actual}",
                        cmd.trim()
                    ));
                } else if !prose.contains(&e) {
                    failures.push(format!(
                        "{page}: `{e}` (checked for `fathom {}`) is not quoted in the page",
                        cmd.trim()
                    ));
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(checked > 100, "only {checked} quoted values found");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// The matcher itself: exact lines, elisions in order, and a moved number failing.
#[test]
fn the_matcher_tells_a_moved_number() {
    let actual = "  fl: worst 0.114908 1/s at sample 55; max 1.1e0; stable 199/200\nverdict: FAIL";
    assert!(matches("verdict: FAIL", actual));
    assert!(matches("  fl: worst 0.114908 1/s … stable 199/200", actual));
    assert!(!matches(
        "  fl: worst 0.114909 1/s … stable 199/200",
        actual
    ));
    assert!(!matches("  fl: … stable 199/200 … worst 0.114908", actual));
    assert!(!matches("verdict: PASS", actual));
}
