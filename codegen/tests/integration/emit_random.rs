//! Random expressions over every operation (and their gradients), emitted in both parameter
//! modes, compiled with `rustc -D warnings`, run, and compared bit for bit with the tape.

use codegen::Tape;
use codegen::{bake_params, emit_file, Arg, Function, Module, Param, ParamMode, Shape};
use codegen::{Graph, Id, Piecewise};

use crate::support::rustc::compile_and_run;

/// xorshift64*: a fixed, reproducible stream.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn float(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn random_expr(g: &mut Graph, rng: &mut Rng, leaves: &[Id], depth: u32) -> Id {
    if depth == 0 || rng.below(5) == 0 {
        return match rng.below(3) {
            0 => {
                let c = rng.float(-4.0, 4.0);
                g.constant(c)
            }
            _ => leaves[rng.below(leaves.len() as u64) as usize],
        };
    }
    let sub = |g: &mut Graph, rng: &mut Rng| random_expr(g, rng, leaves, depth - 1);
    match rng.below(17) {
        0 => {
            let (a, b) = (sub(g, rng), sub(g, rng));
            g.add(a, b)
        }
        1 => {
            let (a, b) = (sub(g, rng), sub(g, rng));
            g.sub(a, b)
        }
        2 => {
            let (a, b) = (sub(g, rng), sub(g, rng));
            g.mul(a, b)
        }
        3 => {
            let (a, b) = (sub(g, rng), sub(g, rng));
            g.div(a, b)
        }
        4 => {
            let a = sub(g, rng);
            g.neg(a)
        }
        5 => {
            let a = sub(g, rng);
            let n = rng.below(41) as i32 - 20;
            g.powi(a, n)
        }
        6 => {
            let a = sub(g, rng);
            g.sqrt(a)
        }
        7 => {
            let a = sub(g, rng);
            g.sin(a)
        }
        8 => {
            let a = sub(g, rng);
            g.cos(a)
        }
        9 => {
            let (a, b) = (sub(g, rng), sub(g, rng));
            g.atan2(a, b)
        }
        10 => {
            let a = sub(g, rng);
            g.abs(a)
        }
        11 => {
            let a = sub(g, rng);
            g.sign(a)
        }
        12 => {
            let (a, b) = (sub(g, rng), sub(g, rng));
            g.min(a, b)
        }
        13 => {
            let (a, b) = (sub(g, rng), sub(g, rng));
            g.max(a, b)
        }
        14 => {
            let (c, a, b) = (sub(g, rng), sub(g, rng), sub(g, rng));
            g.select(c, a, b)
        }
        15 => {
            // a piecewise cubic (one of two tables) of a random order
            let a = sub(g, rng);
            let table = g.piecewise_table(test_curve(rng.below(2) == 0));
            g.piecewise(a, table, rng.below(4) as u8)
        }
        _ => {
            let (a, b) = (sub(g, rng), sub(g, rng));
            let s = g.sin(a);
            g.mul(s, b)
        }
    }
}

/// One of two piecewise cubics over [−3, 3] (4 and 2 segments).
fn test_curve(first: bool) -> Piecewise {
    let r = if first {
        Piecewise::new(
            vec![-3.0, -1.0, 0.0, 0.5, 3.0],
            vec![
                [-2.0, 0.5, 0.25, -0.125],
                [-0.5, 1.5, -0.75, 0.3],
                [0.0, 0.8, 0.2, -0.1],
                [0.45, 0.6, -0.05, 0.01],
            ],
            -2.0,
            1.7,
        )
    } else {
        Piecewise::new(
            vec![-1.5, 0.25, 2.0],
            vec![[1.0, -0.5, 0.1, 0.2], [0.3, 0.2, -0.4, 0.05]],
            1.0,
            0.6,
        )
    };
    r.expect("a valid test curve")
}

const N_X: usize = 4;
const N_FUN: usize = 12;
const N_POINTS: usize = 6;

#[test]
fn random_modules_compile_and_match_tape_bitwise() {
    let mut g = Graph::new();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let xs: Vec<Id> = (0..N_X).map(|i| g.symbol(&format!("x{i}"))).collect();
    let (pa, pb) = (g.symbol("alpha"), g.symbol("beta"));
    let params = vec![
        Param {
            name: "alpha".into(),
            symbol: pa,
            nominal: 0.75,
            doc: "α.".into(),
        },
        Param {
            name: "beta".into(),
            symbol: pb,
            nominal: -1.25,
            doc: "β.".into(),
        },
    ];
    let mut leaves = xs.clone();
    leaves.extend([pa, pb]);
    let mut functions = Vec::new();
    let mut all_outs: Vec<Vec<Id>> = Vec::new();
    for k in 0..N_FUN {
        let f = random_expr(&mut g, &mut rng, &leaves, 6);
        let h = random_expr(&mut g, &mut rng, &leaves, 4);
        let mut outs = vec![f, h];
        outs.extend(g.gradient(f, &xs));
        functions.push(Function {
            name: format!("f{k}"),
            doc: format!("Random function {k}."),
            args: vec![Arg {
                name: "x".into(),
                symbols: xs.clone(),
                scalar: false,
            }],
            output: Shape::Vector(outs.clone()),
            output_labels: (0..outs.len()).map(|i| format!("out {i}")).collect(),
        });
        all_outs.push(outs);
    }
    let module = |name: &str| Module {
        name: name.into(),
        doc: "Random.".into(),
        params: params.clone(),
        functions: functions.clone(),
        items: vec![],
    };
    let src = emit_file(
        &mut g,
        &[
            (module("rt"), ParamMode::Runtime),
            (module("bk"), ParamMode::Baked),
        ],
        "random",
    )
    .unwrap();
    let points: Vec<[f64; N_X]> = (0..N_POINTS)
        .map(|_| std::array::from_fn(|_| rng.float(-3.0, 3.0)))
        .collect();

    // main: print the bits of every output of every function at every point, both modes.
    let mut main = src;
    main.push_str(
        "\nfn main() {\n    let rt = rt::Model::nominal();\n    let bk = bk::Model::nominal();\n",
    );
    for p in &points {
        main.push_str(&format!("    let x: [f64; {N_X}] = {:?};\n", p));
        for k in 0..N_FUN {
            for m in ["rt", "bk"] {
                main.push_str(&format!(
                    "    for y in {m}.f{k}(&x) {{ print!(\"{{}} \", y.to_bits()); }}\n    println!();\n"
                ));
            }
        }
    }
    main.push_str("}\n");
    let printed = compile_and_run("emit_random", &main, "random_bin");
    let mut lines = printed.lines();

    let mut inputs = xs.clone();
    inputs.extend([pa, pb]);
    let tapes: Vec<(Tape, Tape)> = all_outs
        .iter()
        .map(|outs| {
            let rt = Tape::new(&g, &inputs, outs).unwrap();
            let baked = bake_params(&mut g, &params, outs);
            (rt, Tape::new(&g, &xs, &baked).unwrap())
        })
        .collect();
    let mut scratch = Vec::new();
    let mut compared = 0;
    let mut finite = 0;
    for p in &points {
        let mut full = p.to_vec();
        full.extend([0.75, -1.25]);
        for (k, (rt, bk)) in tapes.iter().enumerate() {
            for (mode, tape, inp) in [("rt", rt, &full[..]), ("bk", bk, &p[..])] {
                let mut out = vec![0.0; tape.n_outputs()];
                tape.eval(inp, &mut out, &mut scratch);
                let line = lines.next().expect("a line per function call");
                let got: Vec<f64> = line
                    .split_whitespace()
                    .map(|w| f64::from_bits(w.parse().unwrap()))
                    .collect();
                assert_eq!(got.len(), out.len());
                for (i, (a, b)) in got.iter().zip(&out).enumerate() {
                    assert!(
                        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                        "{mode}.f{k} output {i} at {p:?}: compiled {a} vs tape {b}"
                    );
                    compared += 1;
                    finite += usize::from(a.is_finite());
                }
            }
        }
    }
    assert_eq!(compared, N_POINTS * N_FUN * 2 * (2 + N_X));
    // the comparison is meaningful: most values are ordinary numbers (750 of 864 with this seed)
    assert!(finite * 4 > compared * 3, "{finite} finite of {compared}");
}
