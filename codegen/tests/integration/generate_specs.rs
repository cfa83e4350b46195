//! Generation of the shipped specs: deterministic bytes, no forbidden constructs, the files
//! read reported for `rerun-if-changed`, and the output parses as Rust.

use codegen::Builder;
use std::path::PathBuf;

fn spec(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../specs")
        .join(name)
}

fn generate() -> (String, Vec<PathBuf>) {
    Builder::new()
        .emit_rerun_if_changed(false)
        .spec(spec("testbed_auv.toml"))
        .spec_baked(spec("testbed_auv.toml"), "testbed_auv_baked")
        .generate()
        .expect("testbed generates")
}

#[test]
fn same_spec_gives_same_bytes() {
    let (a, _) = generate();
    let (b, _) = generate();
    assert_eq!(a, b);
}

/// The BlueROV2 with its T200 bollard tables (piecewise nodes and their shim).
fn generate_t200() -> String {
    Builder::new()
        .emit_rerun_if_changed(false)
        .spec(spec("bluerov2_heavy_t200.toml"))
        .generate()
        .expect("the T200 spec generates")
        .0
}

/// No heap, no panic, no `std` in `src`: none of the identifiers that would mean one.
fn assert_no_heap_no_panics(src: &str) {
    syn::parse_file(src).expect("generated code parses as Rust");
    // Every identifier of the code (doc text and string literals excluded).
    fn idents(ts: proc_macro2::TokenStream, out: &mut Vec<String>) {
        for t in ts {
            match t {
                proc_macro2::TokenTree::Ident(i) => out.push(i.to_string()),
                proc_macro2::TokenTree::Group(g) => idents(g.stream(), out),
                _ => {}
            }
        }
    }
    let mut ids = Vec::new();
    idents(src.parse().expect("tokenizes"), &mut ids);
    assert!(ids.len() > 10_000);
    for bad in [
        "Vec",
        "vec",
        "Box",
        "String",
        "unwrap",
        "expect",
        "panic",
        "unreachable",
        "todo",
        "alloc",
        "unsafe",
        "std",
    ] {
        assert!(!ids.iter().any(|i| i == bad), "generated code uses `{bad}`");
    }
}

#[test]
fn generated_code_has_no_heap_no_panics() {
    assert_no_heap_no_panics(&generate().0);
    // and with the tables' piecewise shim
    let t200 = generate_t200();
    assert!(t200.contains("pub fn piecewise("));
    assert_no_heap_no_panics(&t200);
}

/// A table thruster's functions state the table's equations, not the four-quadrant ones.
#[test]
fn table_thrusters_document_their_own_equations() {
    let t200 = generate_t200();
    assert!(!t200.contains("C_T*(β)") && !t200.contains("atan2 derivative"));
    let per_thruster = |what: &str| t200.matches(what).count();
    assert_eq!(
        per_thruster("Thrust T(n), N: the monotone PCHIP of the bollard table"),
        8
    );
    assert_eq!(
        per_thruster("Torque Q = 0, N·m (the table gives electrical power P(n)"),
        8
    );
    assert_eq!(per_thruster("∂T/∂n is the slope of the PCHIP segment"), 8);
}

#[test]
fn every_function_documents_its_equation() {
    let (src, _) = generate();
    let file = syn::parse_file(&src).unwrap();
    let mut n = 0;
    for item in &file.items {
        let syn::Item::Mod(m) = item else { continue };
        for it in &m.content.as_ref().unwrap().1 {
            let syn::Item::Impl(imp) = it else { continue };
            for ii in &imp.items {
                if let syn::ImplItem::Fn(f) = ii {
                    let doc = f.attrs.iter().any(|a| a.path().is_ident("doc"));
                    assert!(doc, "{} has no doc comment", f.sig.ident);
                    n += 1;
                }
            }
        }
    }
    assert!(n > 20, "only {n} functions found");
    assert!(src.contains("(Eq. 10)") && src.contains("Eq. 15") && src.contains("Eqs. 1–13"));
}

#[test]
fn reports_spec_and_propeller_files_read() {
    let (_, read) = generate();
    assert!(read.iter().any(|p| p.ends_with("testbed_auv.toml")));
    assert!(read
        .iter()
        .any(|p| p.ends_with("wageningen-b4-70-pd1.0.toml")));
}

#[test]
fn invalid_spec_is_an_error_not_a_panic() {
    let dir = std::env::temp_dir().join(format!("fathom-gen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\ndofs = [\"heave\"]\n").unwrap();
    let err = Builder::new()
        .emit_rerun_if_changed(false)
        .spec(&bad)
        .generate()
        .unwrap_err();
    assert!(err.to_string().contains("bad.toml"), "{err}");
}

/// The bracketed words of doc lines (`///`, `//!`) outside code spans that rustdoc would
/// take for a link: `[word]`, `word` one identifier, not escaped, no `(` or `[` after.
fn bare_links(src: &str) -> Vec<String> {
    let mut found = Vec::new();
    for line in src.lines() {
        let t = line.trim_start();
        let Some(doc) = t.strip_prefix("///").or_else(|| t.strip_prefix("//!")) else {
            continue;
        };
        // Drop code spans: every other piece between backticks.
        let prose: String = doc
            .split('`')
            .enumerate()
            .map(|(i, p)| if i % 2 == 0 { p } else { " " })
            .collect();
        let b: Vec<char> = prose.chars().collect();
        for (i, &c) in b.iter().enumerate() {
            if c != '[' || (i > 0 && b[i - 1] == '\\') {
                continue;
            }
            let end = (i + 1..b.len()).find(|&j| !(b[j].is_alphanumeric() || b[j] == '_'));
            let Some(end) = end else { continue };
            let word: String = b[i + 1..end].iter().collect();
            let ident = word
                .chars()
                .next()
                .is_some_and(|f| f.is_alphabetic() || f == '_');
            let next = b.get(end + 1).copied();
            if ident && b[end] == ']' && next != Some('(') && next != Some('[') {
                found.push(format!("[{word}] in: {}", line.trim()));
            }
        }
    }
    found
}

/// A vehicle with one DOF and one thruster (the embedding example's) lists them as one name;
/// its generated docs escape it, so `cargo doc` of a crate that embeds the model does not
/// warn of a link to an item `heave`. The shipped specs' docs have no bare link either.
#[test]
fn generated_docs_have_no_bare_links() {
    let one = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/embed-model/spec/heave_rov.toml");
    let (src, _) = Builder::new()
        .emit_rerun_if_changed(false)
        .spec(one)
        .generate()
        .expect("the one-DOF example generates");
    assert!(
        src.contains("DOFs \\[heave\\]"),
        "the one-name list is escaped"
    );
    assert_eq!(bare_links(&src), Vec::<String>::new());
    assert_eq!(bare_links(&generate().0), Vec::<String>::new());
    assert_eq!(bare_links(&generate_t200()), Vec::<String>::new());
    // The check finds what it looks for.
    assert_eq!(
        bare_links("/// the DOFs [heave], `[i]`, [`X`], [a, b], \\[z\\]").len(),
        1
    );
}
