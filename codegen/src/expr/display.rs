//! Human-readable infix rendering of expressions (debugging, error messages).

use super::{Graph, Id, Node};

impl Graph {
    /// `id` written out as an infix expression tree with symbol names, e.g.
    /// `x + (2.0 * sin(y))`; operands that are themselves binary operations are
    /// parenthesized. Shared subexpressions are written at every use, so the text is cut at
    /// about `max_chars` characters (ending in `…`).
    pub fn to_infix(&self, id: Id, max_chars: usize) -> String {
        let mut out = String::new();
        self.write_infix(id, max_chars, &mut out);
        if out.len() > max_chars {
            let mut cut = max_chars;
            while !out.is_char_boundary(cut) {
                cut -= 1;
            }
            out.truncate(cut);
            out.push('…');
        }
        out
    }

    fn write_infix(&self, id: Id, max: usize, out: &mut String) {
        if out.len() > max {
            return;
        }
        let operand = |g: &Graph, a: Id, out: &mut String| {
            let binary = matches!(
                g.node(a),
                Node::Add(..) | Node::Mul(..) | Node::Div(..) | Node::Powi(..) | Node::Neg(_)
            );
            if binary {
                out.push('(');
            }
            g.write_infix(a, max, out);
            if binary {
                out.push(')');
            }
        };
        let call = |g: &Graph, name: &str, args: &[Id], out: &mut String| {
            out.push_str(name);
            out.push('(');
            for (i, &a) in args.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                g.write_infix(a, max, out);
            }
            out.push(')');
        };
        let infix = |g: &Graph, a: Id, op: &str, b: Id, out: &mut String| {
            operand(g, a, out);
            out.push_str(op);
            operand(g, b, out);
        };
        match *self.node(id) {
            Node::Const(bits) => out.push_str(&format!("{:?}", f64::from_bits(bits))),
            Node::Sym(_) => out.push_str(self.symbol_name(id).unwrap_or("?")),
            Node::Add(a, b) => infix(self, a, " + ", b, out),
            Node::Mul(a, b) => infix(self, a, " * ", b, out),
            Node::Div(a, b) => infix(self, a, " / ", b, out),
            Node::Neg(a) => {
                out.push('-');
                operand(self, a, out);
            }
            Node::Powi(a, n) => {
                operand(self, a, out);
                out.push_str(&format!("^{n}"));
            }
            Node::Sqrt(a) => call(self, "sqrt", &[a], out),
            Node::Sin(a) => call(self, "sin", &[a], out),
            Node::Cos(a) => call(self, "cos", &[a], out),
            Node::Atan2(y, x) => call(self, "atan2", &[y, x], out),
            Node::Abs(a) => call(self, "abs", &[a], out),
            Node::Sign(a) => call(self, "sign", &[a], out),
            Node::Min(a, b) => call(self, "min", &[a, b], out),
            Node::Max(a, b) => call(self, "max", &[a, b], out),
            Node::Select(c, a, b) => call(self, "select", &[c, a, b], out),
            Node::Piecewise(a, k, order) => {
                let name = format!("table{k}{}", "'".repeat(usize::from(order)));
                call(self, &name, &[a], out)
            }
        }
    }
}
