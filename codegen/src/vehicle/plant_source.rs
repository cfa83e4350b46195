//! The generated-function part of the `fathom_plant::Plant` trait, written from
//! [`FUNCTIONS`] (the `plant` crate cannot depend on codegen, so the text is committed there
//! between `@generated` markers and the `golden` test compares it byte for byte).

use super::functions::{GeneratedFn, Kind, OutShape, FUNCTIONS};

/// The `@generated` region markers in `plant/src/lib.rs`, (begin, end) for the trait methods.
pub const TRAIT_MARKERS: (&str, &str) = (
    "    // @generated begin: generated functions (codegen::vehicle::functions::FUNCTIONS)\n",
    "    // @generated end\n",
);
/// The markers of the index-dispatch macro region.
pub const DISPATCH_MARKERS: (&str, &str) = (
    "// @generated begin: index dispatch (codegen::vehicle::functions::FUNCTIONS)\n",
    "// @generated end\n",
);

/// Greedy word wrap of `text` into `///` lines of at most 100 columns after `indent`.
fn doc_lines(out: &mut String, indent: &str, text: &str) {
    let width = 100 - indent.len() - 4;
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            out.push_str(&format!("{indent}/// {line}\n"));
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        out.push_str(&format!("{indent}/// {line}\n"));
    }
}

fn shape_text(s: OutShape) -> String {
    match s {
        OutShape::Scalar => "1".into(),
        OutShape::Vector(d) => d.symbol().into(),
        OutShape::Matrix(r, c) => format!("{}×{}", r.symbol(), c.symbol()),
    }
}

/// The method's signature at `indent`, followed by `tail` (`;` or ` {`), laid out as rustfmt
/// does (max width 100): on one line when it fits, else one parameter per line.
fn signature(f: &GeneratedFn, indent: &str, tail: &str) -> String {
    let mut args = vec!["&self".to_string()];
    let ret = match f.kind {
        Kind::Model => {
            args.extend(f.inputs.iter().map(|i| format!("{}: &[f64]", i.name())));
            args.extend(f.outputs.iter().map(|o| format!("{}: &mut [f64]", o.name)));
            String::new()
        }
        Kind::PerThruster => {
            args.extend(["k: usize", "n: f64", "va: f64"].map(String::from));
            format!(" -> {}", ret(f))
        }
    };
    let one_line = format!("{indent}fn {}({}){ret}{tail}", f.name, args.join(", "));
    if one_line.chars().count() <= 100 {
        return one_line;
    }
    let params: String = args.iter().map(|a| format!("{indent}    {a},\n")).collect();
    format!("{indent}fn {}(\n{params}{indent}){ret}{tail}", f.name)
}

fn ret(f: &GeneratedFn) -> String {
    if f.outputs.len() == 1 {
        "f64".into()
    } else {
        format!("({})", vec!["f64"; f.outputs.len()].join(", "))
    }
}

/// The trait methods (text between [`TRAIT_MARKERS`]).
pub fn trait_methods() -> String {
    let mut out = String::new();
    for (i, f) in FUNCTIONS.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        doc_lines(&mut out, "    ", f.summary);
        out.push_str("    ///\n");
        doc_lines(&mut out, "    ", f.equation);
        if f.kind == Kind::Model {
            let ins: Vec<String> = f
                .inputs
                .iter()
                .map(|i| format!("`{}`: {}", i.name(), i.dim().map_or("1", |d| d.symbol())))
                .collect();
            let outs: Vec<String> = f
                .outputs
                .iter()
                .map(|o| format!("`{}`: {}", o.name, shape_text(o.shape)))
                .collect();
            out.push_str("    ///\n");
            let ins = if ins.is_empty() {
                "none".to_string()
            } else {
                ins.join(", ")
            };
            doc_lines(
                &mut out,
                "    ",
                &format!("Inputs: {ins}. Outputs (row-major): {}.", outs.join(", ")),
            );
        }
        out.push_str(&signature(f, "    ", ";"));
        out.push('\n');
    }
    out
}

/// The index-dispatch macro (text between [`DISPATCH_MARKERS`]).
pub fn dispatch_macro() -> String {
    let mut out = String::from(
        "/// Implements the generated-function methods of [`Plant`] by their index in codegen's table\n\
         /// (`codegen::vehicle::functions::FUNCTIONS`): `self.$model(index, inputs, outputs)` for a\n\
         /// model function (`&[&[f64]]`, `&mut [&mut [f64]]`), `self.$thruster(index, k, n, va,\n\
         /// outputs)` for a per-thruster one. Used by `codegen::interp`; not a stable API.\n\
         #[doc(hidden)]\n\
         #[macro_export]\n\
         macro_rules! plant_functions_by_index {\n    \
         ($model:ident, $thruster:ident) => {\n",
    );
    for (i, f) in FUNCTIONS.iter().enumerate() {
        out.push_str(&signature(f, "        ", " {"));
        out.push('\n');
        match f.kind {
            Kind::Model => {
                let ins: Vec<&str> = f.inputs.iter().map(|i| i.name()).collect();
                let outs: Vec<&str> = f.outputs.iter().map(|o| o.name).collect();
                out.push_str(&format!(
                    "            self.${{model}}({i}, &[{}], &mut [{}])\n",
                    ins.join(", "),
                    outs.join(", ")
                ));
            }
            Kind::PerThruster => {
                let n = f.outputs.len();
                out.push_str(&format!("            let mut o = [f64::NAN; {n}];\n"));
                out.push_str(&format!(
                    "            self.${{thruster}}({i}, k, n, va, &mut o);\n"
                ));
                if n == 1 {
                    out.push_str("            o[0]\n");
                } else {
                    let parts: Vec<String> = (0..n).map(|j| format!("o[{j}]")).collect();
                    out.push_str(&format!("            ({})\n", parts.join(", ")));
                }
            }
        }
        out.push_str("        }\n");
    }
    out.push_str("    };\n}\n");
    out.replace("${model}", "$model")
        .replace("${thruster}", "$thruster")
}

/// `source` with the text between `markers` replaced by `body` (`None` if the markers are
/// missing).
pub fn splice(source: &str, markers: (&str, &str), body: &str) -> Option<String> {
    let start = source.find(markers.0)? + markers.0.len();
    let end = start + source[start..].find(markers.1)?;
    Some(format!("{}{}{}", &source[..start], body, &source[end..]))
}
