//! A pendulum θ̈ = −(g/l)·sin θ − (c/(m l²))·θ̇ as a test model for the emitter.

use codegen::{Arg, Function, Module, Param, Shape};
use codegen::{Graph, Id};

pub const G: f64 = 9.81;
pub const L: f64 = 0.7;
pub const C: f64 = 0.1;
pub const M: f64 = 2.0;

pub struct Pendulum {
    pub module: Module,
    pub theta: Id,
    pub omega: Id,
    pub torque: Id,
    pub xdot: Vec<Id>,
    pub jac: Vec<Vec<Id>>,
}

/// `xdot(x = [θ, ω], tau) = [ω, −(g/l) sin θ − c ω/(m l²) + tau/(m l²)]`, its Jacobian in x,
/// and a scalar energy function `E = ½ m l² ω² + m g l (1 − cos θ)`.
pub fn build(g: &mut Graph) -> Pendulum {
    let (theta, omega, tau) = (g.symbol("theta"), g.symbol("omega"), g.symbol("tau"));
    let (pg, pl, pc, pm) = (g.symbol("g"), g.symbol("l"), g.symbol("c"), g.symbol("m"));
    let s = g.sin(theta);
    let gl = g.div(pg, pl);
    let a1 = g.mul(gl, s);
    let ml2 = {
        let l2 = g.powi(pl, 2);
        g.mul(pm, l2)
    };
    let damp = {
        let co = g.mul(pc, omega);
        g.div(co, ml2)
    };
    let drive = g.div(tau, ml2);
    let acc = {
        let t = g.sub(drive, a1);
        g.sub(t, damp)
    };
    let xdot = vec![omega, acc];
    let jac = g.jacobian(&xdot, &[theta, omega]);
    let energy = {
        let half = g.constant(0.5);
        let w2 = g.powi(omega, 2);
        let k = g.mul(half, ml2);
        let kin = g.mul(k, w2);
        let one = g.constant(1.0);
        let c = g.cos(theta);
        let omc = g.sub(one, c);
        let mgl = {
            let mg = g.mul(pm, pg);
            g.mul(mg, pl)
        };
        let pot = g.mul(mgl, omc);
        g.add(kin, pot)
    };
    let x_arg = Arg {
        name: "x".into(),
        symbols: vec![theta, omega],
        scalar: false,
    };
    let tau_arg = Arg {
        name: "tau".into(),
        symbols: vec![tau],
        scalar: true,
    };
    let p = |name: &str, symbol: Id, nominal: f64, doc: &str| Param {
        name: name.into(),
        symbol,
        nominal,
        doc: doc.into(),
    };
    let module = Module {
        name: "pendulum".into(),
        doc: "A damped pendulum.\n\nState `x = [θ, ω]`.".into(),
        params: vec![
            p("g", pg, G, "Gravitational acceleration, m/s²."),
            p("l", pl, L, "Length, m."),
            p("c", pc, C, "Viscous damping, N·m·s."),
            p("m", pm, M, "Mass, kg."),
        ],
        functions: vec![
            Function {
                name: "xdot".into(),
                doc: "State derivative `[θ̇, ω̇]`.\n\nω̇ = −(g/l) sin θ − c ω/(m l²) + τ/(m l²)"
                    .into(),
                args: vec![x_arg.clone(), tau_arg.clone()],
                output: Shape::Vector(xdot.clone()),
                output_labels: vec!["xdot[0] = θ̇".into(), "xdot[1] = ω̇".into()],
            },
            Function {
                name: "jacobian".into(),
                doc: "∂xdot/∂x, row-major.".into(),
                args: vec![x_arg.clone()],
                output: Shape::Matrix(jac.clone()),
                output_labels: vec![],
            },
            Function {
                name: "energy_and_xdot".into(),
                doc: "Energy (J) and the state derivative.".into(),
                args: vec![x_arg, tau_arg],
                output: Shape::Tuple(vec![Shape::Scalar(energy), Shape::Vector(xdot.clone())]),
                output_labels: vec![],
            },
        ],
        items: vec![quote::quote! {
            /// Number of states.
            pub const N_STATES: usize = 2;
        }],
    };
    Pendulum {
        module,
        theta,
        omega,
        torque: tau,
        xdot,
        jac,
    }
}
