//! Reading TOML into the [`crate::raw`] structures, and turning every TOML / serde failure
//! into a located [`SpecError`].

use crate::error::{ErrorKind, Source, SpecError};
use crate::locate::{locate, path_at};
use serde::de::DeserializeOwned;

/// Parse `src` as TOML and deserialize it into `T`. Syntax errors are
/// [`ErrorKind::Syntax`]; serde's errors are classified (unknown key, missing field, wrong
/// type, invalid value) and given the dotted path of the key they are about.
pub(crate) fn deserialize<T: DeserializeOwned>(src: &Source<'_>) -> Result<T, SpecError> {
    // Parse the document first so that syntax errors are told apart from structural ones.
    if let Err(e) = toml::de::DeTable::parse(src.text) {
        let span = e.span().unwrap_or(0..0);
        let field = syntax_error_field(src, span.start);
        return Err(src.error(
            ErrorKind::Syntax,
            span,
            field,
            format!("invalid TOML: {}", e.message()),
        ));
    }
    toml::from_str::<T>(src.text).map_err(|e| serde_error(src, &e))
}

/// The key a syntax error is in, from the partially recovered document; only trusted if the
/// key is on the error's line and its name is written there (recovery can misattribute).
fn syntax_error_field(src: &Source<'_>, at: usize) -> String {
    let Some((path, span)) = locate(src.text, at) else {
        return String::new();
    };
    let line = src.position(at).0;
    let line_text = src.text.lines().nth(line.saturating_sub(1)).unwrap_or("");
    let last_key = path
        .rsplit('.')
        .next()
        .unwrap_or("")
        .split('[')
        .next()
        .unwrap_or("");
    if src.position(span.start).0 == line && !last_key.is_empty() && line_text.contains(last_key) {
        path
    } else {
        String::new()
    }
}

fn serde_error(src: &Source<'_>, e: &toml::de::Error) -> SpecError {
    let message = e.message().replace("expected f64", "expected a number");
    let span = e.span().unwrap_or(0..0);
    let kind = if message.starts_with("unknown field") {
        ErrorKind::UnknownKey
    } else if message.starts_with("missing field") {
        ErrorKind::MissingField
    } else if message.starts_with("invalid type") || message.starts_with("invalid length") {
        ErrorKind::WrongType
    } else if message.starts_with("unknown variant") || message.starts_with("invalid value") {
        ErrorKind::InvalidValue
    } else {
        ErrorKind::Syntax
    };
    let mut field = if kind == ErrorKind::MissingField && span.is_empty() {
        String::new() // the document root
    } else {
        path_at(src.text, span.start)
    };
    if kind == ErrorKind::MissingField {
        if let Some(name) = message.split('`').nth(1) {
            if !field.is_empty() {
                field.push('.');
            }
            field.push_str(name);
        }
    }
    src.error(kind, span, field, message)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;
    use std::path::Path;

    #[derive(Deserialize, Debug)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct T {
        a: f64,
        b: Option<Inner>,
    }
    #[derive(Deserialize, Debug)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        c: f64,
    }

    fn err(text: &str) -> SpecError {
        deserialize::<T>(&Source::new(text, Path::new("t.toml"))).unwrap_err()
    }

    #[test]
    fn classifies_and_locates() {
        let e = err("a = 1\nzz = 2\n");
        assert_eq!(
            (e.kind, e.line, e.column, e.field.as_str()),
            (ErrorKind::UnknownKey, 2, 1, "zz")
        );
        let e = err("a = \"x\"\n");
        assert_eq!(
            (e.kind, e.line, e.column, e.field.as_str()),
            (ErrorKind::WrongType, 1, 5, "a")
        );
        assert!(e.message.contains("expected a number"), "{}", e.message);
        let e = err("a = 1\n[b]\nd = 1\n");
        assert_eq!(
            (e.kind, e.line, e.field.as_str()),
            (ErrorKind::UnknownKey, 3, "b.d")
        );
        let e = err("a = 1\n[b]\n");
        assert_eq!(
            (e.kind, e.line, e.field.as_str()),
            (ErrorKind::MissingField, 2, "b.c")
        );
        let e = err("b = { c = 1 }\n");
        assert_eq!(
            (e.kind, e.line, e.column, e.field.as_str()),
            (ErrorKind::MissingField, 1, 1, "a")
        );
        let e = err("a = 1\na = 2\n");
        assert_eq!((e.kind, e.line), (ErrorKind::Syntax, 2));
        let e = err("a = 1 x\n");
        assert_eq!((e.kind, e.line), (ErrorKind::Syntax, 1));
    }
}
