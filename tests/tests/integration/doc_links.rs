//! The documentation's references resolve: every relative link and `#anchor` in `README.md`,
//! `ARCHITECTURE.md`, `CHANGELOG.md` and `docs/**/*.md` (anchors by GitHub's heading slugs),
//! and every repository path (`docs/…`, `specs/…`, `scenarios/…`, `examples/…`, a crate's
//! `src/` or `tests/` file) that those pages or the shipped scenario and spec files name.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Files below `dir` (relative to the root) whose name ends with `ext`.
fn files(dir: &str, ext: &str, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(root().join(dir)) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        let rel = p.strip_prefix(root()).unwrap().to_path_buf();
        if p.is_dir() {
            files(rel.to_str().unwrap(), ext, out);
        } else if rel.to_string_lossy().ends_with(ext) {
            out.push(rel);
        }
    }
}

fn pages() -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = ["README.md", "ARCHITECTURE.md", "CHANGELOG.md"]
        .iter()
        .map(PathBuf::from)
        .collect();
    files("docs", ".md", &mut out);
    out
}

/// The text outside fenced code blocks (fenced lines blank, so line numbers stay).
fn prose(text: &str) -> Vec<String> {
    let mut fence = false;
    text.lines()
        .map(|l| {
            if l.trim_start().starts_with("```") {
                fence = !fence;
                String::new()
            } else if fence {
                String::new()
            } else {
                l.to_string()
            }
        })
        .collect()
}

/// GitHub's slug of a heading: lower case, letters, digits, spaces, `-` and `_` kept, spaces
/// to `-`.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

fn anchors(page: &Path) -> BTreeSet<String> {
    let text = std::fs::read_to_string(root().join(page)).unwrap();
    let mut seen = std::collections::BTreeMap::<String, usize>::new();
    let mut out = BTreeSet::new();
    for line in prose(&text) {
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if !(1..=6).contains(&hashes) || !line[hashes..].starts_with(' ') {
            continue;
        }
        let s = slug(line[hashes..].trim_end_matches('#'));
        let n = seen.entry(s.clone()).or_insert(0);
        out.insert(if *n == 0 {
            s.clone()
        } else {
            format!("{s}-{n}")
        });
        *n += 1;
    }
    out
}

/// The link targets `[text](target)` of a line, inline code removed.
fn link_targets(line: &str) -> Vec<String> {
    let mut no_code = String::new();
    let mut in_code = false;
    for c in line.chars() {
        if c == '`' {
            in_code = !in_code;
        } else if !in_code {
            no_code.push(c);
        }
    }
    let mut out = Vec::new();
    let mut rest = no_code.as_str();
    while let Some(i) = rest.find("](") {
        let after = &rest[i + 2..];
        let end = after.find([')', ' ']).unwrap_or(after.len());
        out.push(after[..end].to_string());
        rest = &after[end..];
    }
    out
}

/// Repository paths named in `text`: a word that starts with one of the top-level folders
/// and ends with a file extension, made of `[A-Za-z0-9_./-]`.
fn repo_paths(text: &str) -> Vec<String> {
    const TOPS: [&str; 13] = [
        "docs/",
        "specs/",
        "scenarios/",
        "examples/",
        "verify/",
        "control/",
        "cli/",
        "codegen/",
        "model-spec/",
        "plant/",
        "generated/",
        "jit/",
        "benches/",
    ];
    const EXTS: [&str; 7] = [".md", ".toml", ".rs", ".json", ".svg", ".yml", ".csv"];
    let word = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '/' | '-');
    let mut out = Vec::new();
    let bytes: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < bytes.len() {
        let starts = (i == 0 || !word(bytes[i - 1])) && word(bytes[i]);
        if !starts {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < bytes.len() && word(bytes[j]) {
            j += 1;
        }
        let w: String = bytes[i..j].iter().collect();
        let w = w.trim_end_matches(['.', '/']).to_string();
        if TOPS.iter().any(|t| w.starts_with(t)) && EXTS.iter().any(|e| w.ends_with(e)) {
            out.push(w);
        }
        i = j;
    }
    out
}

#[test]
fn every_relative_link_and_anchor_resolves() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(root().join(&page)).unwrap();
        for (n, line) in prose(&text).iter().enumerate() {
            for url in link_targets(line) {
                if url.contains("://") || url.starts_with("mailto:") {
                    continue;
                }
                checked += 1;
                let (path, frag) = url.split_once('#').unwrap_or((url.as_str(), ""));
                let target = if path.is_empty() {
                    page.clone()
                } else {
                    page.parent().unwrap().join(path)
                };
                let full = root().join(&target);
                if !full.exists() {
                    broken.push(format!("{}:{}: missing {url}", page.display(), n + 1));
                } else if !frag.is_empty() {
                    let normal: PathBuf = full.canonicalize().unwrap();
                    let rel = normal.strip_prefix(root().canonicalize().unwrap()).unwrap();
                    if !rel.to_string_lossy().ends_with(".md") || !anchors(rel).contains(frag) {
                        broken.push(format!("{}:{}: no anchor {url}", page.display(), n + 1));
                    }
                }
            }
        }
    }
    assert!(
        checked > 50,
        "only {checked} links found: the parser is broken"
    );
    assert!(
        broken.is_empty(),
        "{} broken:\n{}",
        broken.len(),
        broken.join("\n")
    );
}

/// Paths the guide names as the user's own files, not the repository's: the CI recipe's
/// `$SCENARIO`-style examples, the getting-started reader's repository, and the development
/// recipe's hypothetical controller `pd`.
const ILLUSTRATIVE: [&str; 5] = [
    "scenarios/destabilized.toml",
    "specs/hover_rov.toml",
    "scenarios/hold.toml",
    "control/src/pd.rs",
    "verify/src/scenario/controllers/pd.rs",
];

#[test]
fn every_repository_path_the_docs_and_shipped_files_name_exists() {
    let mut sources = pages();
    for (dir, ext) in [
        ("scenarios", ".toml"),
        ("specs", ".toml"),
        ("examples", ".toml"),
    ] {
        files(dir, ext, &mut sources);
    }
    let mut missing = Vec::new();
    let mut checked = 0;
    for src in &sources {
        if src.ends_with("CHANGELOG.md") {
            continue; // history names files that were moved or removed since
        }
        let text = std::fs::read_to_string(root().join(src)).unwrap();
        for (n, line) in text.lines().enumerate() {
            for p in repo_paths(line) {
                if ILLUSTRATIVE.contains(&p.as_str()) {
                    continue;
                }
                checked += 1;
                if !root().join(&p).exists() {
                    missing.push(format!("{}:{}: {p}", src.display(), n + 1));
                }
            }
        }
    }
    assert!(
        checked > 50,
        "only {checked} paths found: the scanner is broken"
    );
    assert!(
        missing.is_empty(),
        "{} missing:\n{}",
        missing.len(),
        missing.join("\n")
    );
}

#[test]
fn the_slugs_and_scanners_by_hand() {
    assert_eq!(
        slug("Every controller side by side"),
        "every-controller-side-by-side"
    );
    assert_eq!(
        slug("`control/` — the control laws"),
        "control--the-control-laws"
    );
    assert_eq!(
        link_targets("see [a](b.md#c) and `[x](y)` and ![i](img.svg)"),
        ["b.md#c", "img.svg"]
    );
    assert_eq!(
        repo_paths("run specs/testbed_auv.toml, then docs/guide/ci.md."),
        ["specs/testbed_auv.toml", "docs/guide/ci.md"]
    );
}
