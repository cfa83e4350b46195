//! Operation counts before/after CSE and the instruction schedule.

use codegen::{dag_counts, schedule, tree_counts, Graph, OpCounts};

#[test]
fn tree_versus_dag_counts_by_hand() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let y = g.symbol("y");
    let sx = g.sin(x);
    let s = g.add(sx, y); // s = sin x + y
    let a = g.mul(s, x);
    let b = g.mul(s, y);
    let f = g.add(a, b); // f = s·x + s·y
                         // As a tree: f has 1 add + 2 mul + 2 copies of s (1 add + 1 sin each).
    assert_eq!(
        tree_counts(&g, &[f]),
        OpCounts {
            add: 3,
            mul: 2,
            div: 0,
            transcendental: 2,
            other: 0
        }
    );
    assert_eq!(
        dag_counts(&g, &[f]),
        OpCounts {
            add: 2,
            mul: 2,
            div: 0,
            transcendental: 1,
            other: 0
        }
    );
    // Across outputs: [f, s] as trees counts s three times; as a DAG still once.
    assert_eq!(tree_counts(&g, &[f, s]).add, 4);
    assert_eq!(dag_counts(&g, &[f, s]).add, 2);
    // powi: x^5 = ((x²)²)·x is 3 multiplications; x^-3 = 1/((x²)·x) 2 mul + 1 div
    let p5 = g.powi(x, 5);
    let pm3 = g.powi(y, -3);
    let c = dag_counts(&g, &[p5, pm3]);
    assert_eq!((c.mul, c.div), (5, 1));
    let n = g.neg(x);
    let ab = g.abs(n); // abs(-x) = abs(x)
    let sel = g.select(x, ab, y);
    assert_eq!(dag_counts(&g, &[sel]).other, 2);
}

#[test]
fn tree_counts_saturate_instead_of_overflowing() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let y = g.symbol("y");
    let mut e = x;
    for _ in 0..200 {
        // each level uses sin(e) twice: the tree doubles, the DAG grows by 3 nodes
        let s = g.sin(e);
        let t = g.add(s, y);
        e = g.mul(t, s);
    }
    let t = tree_counts(&g, &[e]);
    let d = dag_counts(&g, &[e]);
    assert_eq!(t.transcendental, usize::MAX);
    assert_eq!(d.transcendental, 200);
    assert_eq!(d.add, 200);
    assert_eq!(t.total(), usize::MAX);
}

#[test]
fn schedule_is_topological_each_once_and_deterministic() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let y = g.symbol("y");
    let a = g.mul(x, y);
    let s = g.sin(a);
    let c = g.cos(a);
    let f = g.add(s, c);
    let h = g.div(s, y);
    let order = schedule(&g, &[f, h]);
    assert_eq!(order, vec![a, s, c, f, h]);
    assert_eq!(order, schedule(&g, &[f, h]));
    // leaves are not instructions; outputs that are leaves give nothing
    assert!(schedule(&g, &[x, y]).is_empty());
    // operands always come first
    for (i, &id) in order.iter().enumerate() {
        for op in g.node(id).operands() {
            if let Some(j) = order.iter().position(|&o| o == op) {
                assert!(j < i);
            }
        }
    }
}
