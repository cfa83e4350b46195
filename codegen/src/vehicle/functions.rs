//! The generated functions of one vehicle: names, argument order, documentation.

use super::VehicleSystem;
use crate::emit::{Arg, Function, Module, Shape};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

fn vector(ids: &[crate::expr::Id]) -> Shape {
    Shape::Vector(ids.to_vec())
}
fn matrix(rows: &[Vec<crate::expr::Id>]) -> Shape {
    Shape::Matrix(rows.to_vec())
}

/// Names of the state vector, joined for docs.
fn list(names: &[String]) -> String {
    names.join(", ")
}

/// The emitter module for `sys`, with every function of the public model API.
pub fn module(sys: &VehicleSystem) -> Module {
    let m = &sys.model;
    let nd = sys.n_dof();
    let ns = sys.n_states();
    let nt = sys.n_thrusters();
    let states: Vec<String> = m.state_names().iter().map(|s| s.to_string()).collect();
    let dofs: Vec<String> = m.dofs.iter().map(|d| d.name().to_string()).collect();
    let thr: Vec<String> = m.thrusters.iter().map(|t| t.name.clone()).collect();
    let x_arg = Arg {
        name: "x".into(),
        symbols: sys.states.clone(),
        scalar: false,
    };
    let n_arg = Arg {
        name: "n".into(),
        symbols: sys.speeds.clone(),
        scalar: false,
    };
    let tau_arg = Arg {
        name: "tau".into(),
        symbols: sys.forces.clone(),
        scalar: false,
    };
    let io = format!(
        "Inputs: `x` = [{}] (m, rad, m/s, rad/s; positions inertial NED, velocities body frame)",
        list(&states)
    );
    let n_in = format!("`n` = [{}] propeller speeds, rev/s", list(&thr));
    let tau_in = format!(
        "`tau` = [{}] generalized force, N and N·m, body frame",
        list(&dofs)
    );
    let xdot_labels: Vec<String> = states.iter().map(|s| format!("d{s}/dt")).collect();
    let mut functions = vec![
        Function {
            name: "xdot".into(),
            doc: format!(
                "State derivative ẋ = f(x, n) (Eqs. 1–13): η̇ = J(η)ν, \
                 ν̇ = M⁻¹(τ_T(x, n) − C(ν)ν − D(ν)ν − g(η)), with τ_T = Σ_k [e_k; r_k × e_k] T_k \
                 and T_k from the four-quadrant model at the inflow V_a,k = e_k·(v + ω × r_k).\n\n\
                 {io}; {n_in}.\nOutput: ẋ in the order of `x`."
            ),
            args: vec![x_arg.clone(), n_arg.clone()],
            output: vector(&sys.xdot),
            output_labels: xdot_labels.clone(),
        },
        Function {
            name: "xdot_tau".into(),
            doc: format!(
                "State derivative ẋ = f_τ(x, τ) with the generalized force given (Eq. 3): \
                 η̇ = J(η)ν, ν̇ = M⁻¹(τ − C(ν)ν − D(ν)ν − g(η)).\n\n{io}; {tau_in}.\n\
                 Output: ẋ in the order of `x`."
            ),
            args: vec![x_arg.clone(), tau_arg.clone()],
            output: vector(&sys.xdot_tau),
            output_labels: xdot_labels,
        },
        Function {
            name: "dfdx".into(),
            doc: format!(
                "Exact Jacobian ∂f/∂x of `xdot` (symbolic differentiation).\n\n{io}; {n_in}.\n\
                 Output: row i = ∂ẋ_i/∂x_j, {ns}×{ns}."
            ),
            args: vec![x_arg.clone(), n_arg.clone()],
            output: matrix(&sys.dfdx),
            output_labels: vec![],
        },
        Function {
            name: "dfdn".into(),
            doc: format!(
                "Exact Jacobian ∂f/∂n of `xdot` with respect to the propeller speeds.\n\n\
                 {io}; {n_in}.\nOutput: row i = ∂ẋ_i/∂n_k, {ns}×{nt}."
            ),
            args: vec![x_arg.clone(), n_arg.clone()],
            output: matrix(&sys.dfdn),
            output_labels: vec![],
        },
        Function {
            name: "dftau_dx".into(),
            doc: format!(
                "Exact Jacobian ∂f_τ/∂x of `xdot_tau`.\n\n{io}; {tau_in}.\n\
                 Output: row i = ∂ẋ_i/∂x_j, {ns}×{ns}."
            ),
            args: vec![x_arg.clone(), tau_arg.clone()],
            output: matrix(&sys.dftau_dx),
            output_labels: vec![],
        },
        Function {
            name: "dftau_dtau".into(),
            doc: format!(
                "Exact Jacobian ∂f_τ/∂τ = [0; M⁻¹] of `xdot_tau` (independent of the state).\n\n\
                 Output: row i = ∂ẋ_i/∂τ_j, {ns}×{nd}."
            ),
            args: vec![],
            output: matrix(&sys.dftau_dtau),
            output_labels: vec![],
        },
        Function {
            name: "inflow".into(),
            doc: format!(
                "Axial inflow of every thruster (Eq. 13, corrected per NOTES): \
                 V_a,k = e_k·(v + ω × r_k), m/s, body frame.\n\n{io}.\nOutput: [{}].",
                list(&thr)
            ),
            args: vec![x_arg.clone()],
            output: vector(&sys.inflow),
            output_labels: thr.iter().map(|t| format!("V_a of thruster {t}")).collect(),
        },
        Function {
            name: "dinflow_dx".into(),
            doc: format!(
                "Jacobian ∂V_a/∂x of `inflow` (constant: the inflow is linear in ν).\n\n\
                 Output: row k = ∂V_a,k/∂x_j, {nt}×{ns}."
            ),
            args: vec![],
            output: matrix(&sys.dinflow_dx),
            output_labels: vec![],
        },
        Function {
            name: "mass_matrix".into(),
            doc: format!(
                "Mass matrix M = M_RB + M_A (Eq. 4), about the body origin, rows and columns \
                 [{}]; kg, kg·m, kg·m².",
                list(&dofs)
            ),
            args: vec![],
            output: matrix(&sys.mass),
            output_labels: vec![],
        },
        Function {
            name: "mass_matrix_inv".into(),
            doc: "Inverse mass matrix M⁻¹ (exact symbolic Gauss–Jordan elimination of the SPD \
                  matrix M; computed once when the parameters are set)."
                .into(),
            args: vec![],
            output: matrix(&sys.mass_inv),
            output_labels: vec![],
        },
        Function {
            name: "fl_terms".into(),
            doc: format!(
                "Feedback-linearization terms of Eq. 15: M_θ = M J⁻¹(η) and \
                 Λ = −M_θ J̇ν + C(ν)ν + D(ν)ν + g(η) (NOTES' correction), so that τ = Λ + M_θ a \
                 gives η̈ = a for the nominal model.\n\n{io}.\n\
                 Output: (M_θ, {nd}×{nd}; Λ, {nd}: [{}])",
                list(&dofs)
            ),
            args: vec![x_arg.clone()],
            output: Shape::Tuple(vec![matrix(&sys.m_theta), vector(&sys.lambda)]),
            output_labels: vec![],
        },
        Function {
            name: "fl_terms_jacobian".into(),
            doc: format!(
                "Exact Jacobians of `fl_terms`: (∂M_θ/∂x with row i·{nd} + j = ∂(M_θ)_ij/∂x, \
                 {}×{ns}; ∂Λ/∂x, {nd}×{ns}).\n\n{io}.",
                nd * nd
            ),
            args: vec![x_arg.clone()],
            output: Shape::Tuple(vec![matrix(&sys.dm_theta_dx), matrix(&sys.dlambda_dx)]),
            output_labels: vec![],
        },
        Function {
            name: "accel_map".into(),
            doc: format!(
                "Plant acceleration map, affine in the generalized force: η̈ = P(x) τ + p₀(x) with \
                 P = J(η) M⁻¹ and p₀ = (∂η̇/∂x) f_τ(x, 0) = J̇ν − J M⁻¹(C(ν)ν + D(ν)ν + g(η)) \
                 (the inertial acceleration an ideal accelerometer would report; a body-frame \
                 disturbance d adds P d).\n\n{io}.\nOutput: (P, {nd}×{nd}; p₀, {nd})."
            ),
            args: vec![x_arg.clone()],
            output: Shape::Tuple(vec![matrix(&sys.accel_p), vector(&sys.accel_p0)]),
            output_labels: vec![],
        },
        Function {
            name: "accel_map_jacobian".into(),
            doc: format!(
                "Exact Jacobians of `accel_map`: (∂P/∂x with row i·{nd} + j = ∂P_ij/∂x, {}×{ns}; \
                 ∂p₀/∂x, {nd}×{ns}).\n\n{io}.",
                nd * nd
            ),
            args: vec![x_arg.clone()],
            output: Shape::Tuple(vec![matrix(&sys.daccel_p_dx), matrix(&sys.daccel_p0_dx)]),
            output_labels: vec![],
        },
    ];
    let n_arg_vec = n_arg;
    let n_arg = Arg {
        name: "n".into(),
        symbols: vec![sys.n_scalar],
        scalar: true,
    };
    let va_arg = Arg {
        name: "va".into(),
        symbols: vec![sys.va_scalar],
        scalar: true,
    };
    for (t, o) in m.thrusters.iter().zip(&sys.thrusters) {
        let p = &t.propeller;
        let what = format!(
            "thruster `{}` (D = {} m, {} harmonics of `{}`), at n rev/s and inflow va m/s",
            t.name,
            t.diameter,
            p.at.len(),
            p.name
        );
        functions.push(Function {
            name: format!("thrust_{}", t.name),
            doc: format!(
                "Thrust T = C_T*(β) π/8 ρ (V_a² + (0.7πnD)²) D², N (Eq. 10), \
                 β = atan2(V_a, 0.7πnD) (Eq. 9), of {what}."
            ),
            args: vec![n_arg.clone(), va_arg.clone()],
            output: Shape::Scalar(o.thrust),
            output_labels: vec![],
        });
        functions.push(Function {
            name: format!("torque_{}", t.name),
            doc: format!(
                "Torque Q = C_Q*(β) π/8 ρ (V_a² + (0.7πnD)²) D³, N·m (Eq. 11), of {what}."
            ),
            args: vec![n_arg.clone(), va_arg.clone()],
            output: Shape::Scalar(o.torque),
            output_labels: vec![],
        });
        functions.push(Function {
            name: format!("dthrust_{}", t.name),
            doc: format!(
                "Exact partial derivatives (∂T/∂n in N·s, ∂T/∂V_a in N·s/m) of the thrust of \
                 {what}; at n = V_a = 0 the atan2 derivative is taken as 0."
            ),
            args: vec![n_arg.clone(), va_arg.clone()],
            output: Shape::Tuple(vec![
                Shape::Scalar(o.dthrust_dn),
                Shape::Scalar(o.dthrust_dva),
            ]),
            output_labels: vec![],
        });
    }
    // Fused functions: one CSE'd schedule for several outputs (shared subexpressions computed
    // once; each output bit-identical to the function that computes it alone).
    for (t, o) in m.thrusters.iter().zip(&sys.thrusters) {
        functions.push(Function {
            name: format!("thrust_and_dthrust_{}", t.name),
            doc: format!(
                "Thrust and its exact partial derivatives in one pass: (T in N, as \
                 `thrust_{0}`; ∂T/∂n in N·s and ∂T/∂V_a in N·s/m, as `dthrust_{0}`) of \
                 thruster `{0}` at n rev/s and inflow va m/s (Eqs. 9–12; at n = V_a = 0 the \
                 derivatives are those of `dthrust_{0}`).",
                t.name
            ),
            args: vec![n_arg.clone(), va_arg.clone()],
            output: Shape::Tuple(vec![
                Shape::Scalar(o.thrust),
                Shape::Scalar(o.dthrust_dn),
                Shape::Scalar(o.dthrust_dva),
            ]),
            output_labels: vec![],
        });
    }
    functions.push(Function {
        name: "xdot_and_jacobians".into(),
        doc: format!(
            "ẋ = f(x, n) and its exact Jacobians in one pass: (ẋ as `xdot`, {ns}; ∂f/∂x as \
             `dfdx`, {ns}×{ns}; ∂f/∂n as `dfdn`, {ns}×{nt}), from one CSE'd schedule.\n\n\
             {io}; {n_in}."
        ),
        args: vec![x_arg.clone(), n_arg_vec.clone()],
        output: Shape::Tuple(vec![
            vector(&sys.xdot),
            matrix(&sys.dfdx),
            matrix(&sys.dfdn),
        ]),
        output_labels: vec![],
    });

    Module {
        name: m.name.clone(),
        doc: module_doc(sys),
        params: sys.params.clone(),
        functions,
        items: items(sys),
    }
}

fn module_doc(sys: &VehicleSystem) -> String {
    let m = &sys.model;
    let src = m
        .source
        .as_ref()
        .and_then(|p| p.file_name())
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| "<string>".into());
    format!(
        "Vehicle `{}` generated by Fathom from `{}`. Do not edit.\n\n\
         Fossen's model restricted to the DOFs [{}]: η̇ = J(η)ν, \
         M ν̇ + C(ν)ν + D(ν)ν + g(η) = τ. Body frame x forward, y starboard, z down; SI units; \
         propeller speeds in rev/s. Coriolis: {:?}.",
        m.name,
        src,
        m.dofs
            .iter()
            .map(|d| d.name())
            .collect::<Vec<_>>()
            .join(", "),
        m.options.coriolis
    )
}

fn str_array(items: &[String]) -> TokenStream {
    let lits = items.iter().map(|s| Literal::string(s));
    quote! { [#(#lits),*] }
}

fn f64_lit(v: f64) -> Literal {
    Literal::f64_suffixed(v)
}

/// Constants (names, sizes, the configuration matrix, speed limits) and the index-dispatched
/// thruster functions.
fn items(sys: &VehicleSystem) -> Vec<TokenStream> {
    let m = &sys.model;
    let nd = sys.n_dof();
    let ns = sys.n_states();
    let nt = sys.n_thrusters();
    let dofs = str_array(
        &m.dofs
            .iter()
            .map(|d| d.name().to_string())
            .collect::<Vec<_>>(),
    );
    let states = str_array(
        &m.state_names()
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>(),
    );
    let thr = str_array(
        &m.thrusters
            .iter()
            .map(|t| t.name.clone())
            .collect::<Vec<_>>(),
    );
    let b = m.configuration_matrix();
    let rows = (0..nd).map(|i| {
        let cols = (0..nt).map(|k| f64_lit(b[(i, k)] + 0.0));
        quote! { [#(#cols),*] }
    });
    let limits = m.thrusters.iter().map(|t| match t.max_speed {
        Some(v) => {
            let v = f64_lit(v);
            quote! { Some(#v) }
        }
        None => quote! { None },
    });
    let arms = |prefix: &str| {
        let arms = m.thrusters.iter().enumerate().map(|(k, t)| {
            let f = format_ident!("{}_{}", prefix, t.name);
            quote! { #k => self.#f(n, va), }
        });
        quote! { #(#arms)* }
    };
    let thrust_arms = arms("thrust");
    let torque_arms = arms("torque");
    let dthrust_arms = arms("dthrust");
    let fused_arms = arms("thrust_and_dthrust");
    let fp = crate::fingerprint::fingerprint(m);
    vec![
        quote! {
            /// Fingerprint of the validated spec this module was generated from
            /// (`codegen::fingerprint`).
            pub const SPEC_FINGERPRINT: &str = #fp;
            /// Number of modelled DOFs.
            pub const N_DOF: usize = #nd;
            /// Number of states (positions, then velocities).
            pub const N_STATES: usize = #ns;
            /// Number of thrusters.
            pub const N_THRUSTERS: usize = #nt;
            /// Modelled DOFs, in order.
            pub const DOF_NAMES: [&str; #nd] = #dofs;
            /// State names, in order.
            pub const STATE_NAMES: [&str; #ns] = #states;
            /// Thruster names, in spec order.
            pub const THRUSTER_NAMES: [&str; #nt] = #thr;
            /// Thruster configuration matrix B, τ = B T (Eq. 8): rows DOFs, columns thrusters.
            pub const CONFIGURATION: [[f64; #nt]; #nd] = [#(#rows),*];
            /// Speed limit of each thruster, rev/s (`None`: unlimited).
            pub const MAX_SPEED: [Option<f64>; #nt] = [#(#limits),*];
        },
        quote! {
            impl Model {
                /// Thrust of thruster `k` (index into `THRUSTER_NAMES`), N; NaN for a bad index.
                pub fn thrust(&self, k: usize, n: f64, va: f64) -> f64 {
                    match k { #thrust_arms _ => f64::NAN }
                }
                /// Torque of thruster `k`, N·m; NaN for a bad index.
                pub fn torque(&self, k: usize, n: f64, va: f64) -> f64 {
                    match k { #torque_arms _ => f64::NAN }
                }
                /// (∂T/∂n, ∂T/∂V_a) of thruster `k`; NaN for a bad index.
                pub fn dthrust(&self, k: usize, n: f64, va: f64) -> (f64, f64) {
                    match k { #dthrust_arms _ => (f64::NAN, f64::NAN) }
                }
                /// (T, ∂T/∂n, ∂T/∂V_a) of thruster `k` in one pass; NaN for a bad index.
                pub fn thrust_and_dthrust(&self, k: usize, n: f64, va: f64) -> (f64, f64, f64) {
                    match k { #fused_arms _ => (f64::NAN, f64::NAN, f64::NAN) }
                }
            }
        },
    ]
}
