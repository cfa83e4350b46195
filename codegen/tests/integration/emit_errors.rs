//! Bad emitter input gives a clear error, never a panic.

use crate::support::pendulum;

use codegen::Graph;
use codegen::{emit_file, emit_module, Arg, EmitError, Function, Module, ParamMode, Shape};

fn base() -> (Graph, Module) {
    let mut g = Graph::new();
    let p = pendulum::build(&mut g);
    (g, p.module)
}

fn err(g: &mut Graph, m: &Module) -> EmitError {
    emit_module(g, m, ParamMode::Runtime).unwrap_err()
}

#[test]
fn invalid_and_duplicate_names() {
    let (mut g, mut m) = base();
    m.name = "fn".into();
    assert_eq!(
        err(&mut g, &m),
        EmitError::InvalidIdent {
            what: "module name".into(),
            name: "fn".into()
        }
    );
    let (mut g, mut m) = base();
    m.params[1].name = "X udot".into();
    assert!(matches!(err(&mut g, &m), EmitError::InvalidIdent { .. }));
    let (mut g, mut m) = base();
    m.params[1].name = "g".into();
    assert_eq!(
        err(&mut g, &m),
        EmitError::DuplicateName {
            what: "parameter".into(),
            name: "g".into()
        }
    );
    let (mut g, mut m) = base();
    m.functions[1].name = "xdot".into();
    let e = err(&mut g, &m);
    assert_eq!(
        e,
        EmitError::DuplicateName {
            what: "function".into(),
            name: "xdot".into()
        }
    );
    assert_eq!(e.to_string(), "duplicate function `xdot`");
    let (mut g, mut m) = base();
    m.functions[0].name = "new".into();
    assert!(matches!(err(&mut g, &m), EmitError::DuplicateName { .. }));
    let (mut g, mut m) = base();
    m.functions[0].args[1].name = "x".into();
    assert!(matches!(err(&mut g, &m), EmitError::DuplicateName { .. }));
    // Element locals are named after their symbols (`theta`); an argument of that name makes
    // the element fall back to `<arg><index>` instead of clashing.
    let (mut g, mut m) = base();
    m.functions[0].args[1].name = "theta".into();
    let src = emit_module(&mut g, &m, ParamMode::Runtime).expect("no clash");
    assert!(
        src.contains("let x0 = x[0];") && src.contains("theta: f64"),
        "{src}"
    );
    let (mut g, m) = base();
    let e = emit_file(
        &mut g,
        &[(m.clone(), ParamMode::Runtime), (m, ParamMode::Baked)],
        "",
    )
    .unwrap_err();
    assert_eq!(
        e,
        EmitError::DuplicateName {
            what: "module".into(),
            name: "pendulum".into()
        }
    );
}

#[test]
fn unbound_and_doubly_bound_symbols() {
    let (mut g, mut m) = base();
    // drop `tau` from xdot's arguments
    m.functions[0].args.pop();
    let e = err(&mut g, &m);
    assert_eq!(
        e,
        EmitError::UnboundSymbol {
            function: "xdot".into(),
            symbol: "tau".into()
        }
    );
    assert!(e.to_string().contains("`tau`"));
    // Baked mode: parameters are gone, an unknown symbol is still an error
    let (mut g, mut m) = base();
    m.params.pop(); // no parameter for `m`
    assert_eq!(
        emit_module(&mut g, &m, ParamMode::Baked).unwrap_err(),
        EmitError::UnboundSymbol {
            function: "xdot".into(),
            symbol: "m".into()
        }
    );
    let (mut g, mut m) = base();
    let theta = g.symbol("theta");
    m.functions[0].args.push(Arg {
        name: "again".into(),
        symbols: vec![theta],
        scalar: true,
    });
    assert_eq!(
        err(&mut g, &m),
        EmitError::DoublyBound {
            function: "xdot".into(),
            symbol: "theta".into()
        }
    );
    let (mut g, mut m) = base();
    let l = g.symbol("l");
    m.functions[0].args.push(Arg {
        name: "len".into(),
        symbols: vec![l],
        scalar: true,
    });
    assert!(matches!(err(&mut g, &m), EmitError::DoublyBound { .. }));
    let (mut g, mut m) = base();
    let s = g.symbol("theta");
    let not_sym = g.sin(s);
    m.functions[0].args[0].symbols[0] = not_sym;
    assert!(matches!(err(&mut g, &m), EmitError::NotASymbol { .. }));
}

#[test]
fn bad_shapes_labels_and_values() {
    let (mut g, mut m) = base();
    m.functions[0].args[1].scalar = true;
    m.functions[0].args[1].symbols.push(g.symbol("theta"));
    assert!(matches!(
        err(&mut g, &m),
        EmitError::ScalarArgLen { len: 2, .. }
    ));
    let (mut g, mut m) = base();
    if let Shape::Matrix(rows) = &mut m.functions[1].output {
        rows[1].pop();
    }
    assert_eq!(
        err(&mut g, &m),
        EmitError::RaggedMatrix {
            function: "jacobian".into()
        }
    );
    let (mut g, mut m) = base();
    m.functions[0].output_labels.pop();
    assert_eq!(
        err(&mut g, &m),
        EmitError::LabelCount {
            function: "xdot".into(),
            expected: 2,
            got: 1
        }
    );
    let (mut g, mut m) = base();
    m.params[0].nominal = f64::NAN;
    assert!(matches!(err(&mut g, &m), EmitError::NonFinite { .. }));
    // an output that is the (unfoldable) constant expression 1/0
    let (mut g, mut m) = base();
    let one = g.constant(1.0);
    let zero = g.constant(0.0);
    let inf = g.div(one, zero);
    let x = g.symbol("theta");
    let f = g.mul(inf, x);
    m.functions.push(Function {
        name: "bad".into(),
        doc: String::new(),
        args: vec![Arg {
            name: "x".into(),
            symbols: vec![x],
            scalar: true,
        }],
        output: Shape::Scalar(f),
        output_labels: vec![],
    });
    // 1/0 itself is computed (not printed): fine; a non-finite literal is refused
    assert!(emit_module(&mut g, &m, ParamMode::Runtime).is_ok());
    let inf_c = g.constant(f64::INFINITY);
    let f2 = g.add(inf_c, x);
    m.functions.last_mut().unwrap().output = Shape::Scalar(f2);
    assert!(matches!(err(&mut g, &m), EmitError::NonFinite { .. }));
    // extra items that do not parse
    let (mut g, mut m) = base();
    m.items.push(quote::quote!(pub fn broken -> u8 {}));
    assert!(matches!(err(&mut g, &m), EmitError::Parse(_)));
}

#[test]
fn long_and_multiline_labels_become_comments() {
    let (mut g, mut m) = base();
    let long = "ω̇ = ".to_string() + &"very long label text ".repeat(12) + "\"quoted\" ); end";
    m.functions[0].output_labels = vec![long.clone(), "first line\nsecond line".into()];
    let src = emit_module(&mut g, &m, ParamMode::Runtime).unwrap();
    assert!(src.contains(&format!("            // {long}\n")), "{src}");
    assert!(src.contains("            // first line\n            // second line\n"));
    assert!(!src.contains("__fathom_comment"));
}

#[test]
fn empty_shapes_are_fine() {
    let (mut g, mut m) = base();
    m.functions.push(Function {
        name: "nothing".into(),
        doc: "Empty outputs.".into(),
        args: vec![Arg {
            name: "x".into(),
            symbols: vec![],
            scalar: false,
        }],
        output: Shape::Tuple(vec![
            Shape::Vector(vec![]),
            Shape::Matrix(vec![]),
            Shape::Tuple(vec![]),
        ]),
        output_labels: vec![],
    });
    let src = emit_module(&mut g, &m, ParamMode::Runtime).unwrap();
    assert!(
        src.contains("pub fn nothing(&self, x: &[f64; 0]) -> ([f64; 0], [[f64; 0]; 0], ()) {"),
        "{src}"
    );
}
