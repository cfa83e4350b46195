//! THE table of generated functions: name, inputs, output shape (in terms of nd, ns, nt),
//! documentation, equation, and how the outputs are taken from the [`VehicleSystem`].
//!
//! Everything else is derived from [`FUNCTIONS`]:
//! - the emitter's functions of a vehicle module ([`super::module`](mod@super::module)) and its
//!   `impl fathom_plant::Plant for Model` ([`super::module::plant_items`]);
//! - the interpreter's tapes and its `Plant` implementation ([`crate::interp`]);
//! - the generated-function part of the `fathom_plant::Plant` trait and its index-dispatch
//!   macro ([`super::plant_source`], checked byte for byte by the `golden` test).
//!
//! Adding a generated function: one entry here (plus its equations in [`VehicleSystem`]),
//! then `FATHOM_BLESS=1 cargo test --release -p codegen --test integration golden`.

use super::VehicleSystem;
use crate::emit::Shape;
use crate::expr::Id;

/// A size in terms of the model's dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dim {
    /// Modelled DOFs `nd`.
    Nd,
    /// States `ns = 2·nd + nl` (nl: thrusters with a motor lag).
    Ns,
    /// Thrusters `nt`.
    Nt,
    /// `nd²` (flattened nd×nd matrices, row `i·nd + j`).
    NdNd,
}

impl Dim {
    /// The size for a model with `nd` DOFs, `ns` states and `nt` thrusters.
    pub fn size(self, nd: usize, ns: usize, nt: usize) -> usize {
        match self {
            Dim::Nd => nd,
            Dim::Ns => ns,
            Dim::Nt => nt,
            Dim::NdNd => nd * nd,
        }
    }
    /// The symbol used in docs (`nd`, `ns`, `nt`, `nd²`).
    pub fn symbol(self) -> &'static str {
        match self {
            Dim::Nd => "nd",
            Dim::Ns => "ns",
            Dim::Nt => "nt",
            Dim::NdNd => "nd·nd",
        }
    }
}

/// An input of a generated function.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    /// The state x = [η; ν; n_lag] (ns).
    X,
    /// Propeller speeds n, rev/s (nt): for a thruster with a motor lag, its command n_cmd.
    N,
    /// Generalized force τ, N and N·m (nd).
    Tau,
    /// Propeller speed of one thruster, rev/s (scalar).
    Speed,
    /// Axial inflow of one thruster, m/s (scalar).
    Inflow,
}

impl Input {
    /// Argument name.
    pub fn name(self) -> &'static str {
        match self {
            Input::X => "x",
            Input::N | Input::Speed => "n",
            Input::Tau => "tau",
            Input::Inflow => "va",
        }
    }
    /// Length of a vector input (`None` for the scalars).
    pub fn dim(self) -> Option<Dim> {
        match self {
            Input::X => Some(Dim::Ns),
            Input::N => Some(Dim::Nt),
            Input::Tau => Some(Dim::Nd),
            Input::Speed | Input::Inflow => None,
        }
    }
    /// The graph symbols of this input in `sys`.
    pub fn symbols(self, sys: &VehicleSystem) -> Vec<Id> {
        match self {
            Input::X => sys.states.clone(),
            Input::N => sys.speeds.clone(),
            Input::Tau => sys.forces.clone(),
            Input::Speed => vec![sys.n_scalar],
            Input::Inflow => vec![sys.va_scalar],
        }
    }
}

/// The shape of one output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutShape {
    /// One `f64`.
    Scalar,
    /// A vector.
    Vector(Dim),
    /// A row-major matrix, rows × columns.
    Matrix(Dim, Dim),
}

impl OutShape {
    /// Number of scalars.
    pub fn len(self, nd: usize, ns: usize, nt: usize) -> usize {
        match self {
            OutShape::Scalar => 1,
            OutShape::Vector(d) => d.size(nd, ns, nt),
            OutShape::Matrix(r, c) => r.size(nd, ns, nt) * c.size(nd, ns, nt),
        }
    }
}

/// One output of a generated function.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Output {
    /// Name of the `&mut [f64]` argument in the `Plant` trait.
    pub name: &'static str,
    /// Shape.
    pub shape: OutShape,
}

/// Whether a function exists once per model or once per thruster.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// One function of the model (slices in and out in the `Plant` trait).
    Model,
    /// One function per thruster `k` (`<name>_<thruster>` in the generated module, dispatched
    /// by index in the `Plant` trait: `name(k, n, va)`).
    PerThruster,
}

/// Per-output comment labels in the generated code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Labels {
    /// None.
    None,
    /// `d<state>/dt`.
    StateDerivatives,
    /// `V_a of thruster <name>`.
    Inflows,
}

/// Text the generated docs are written from.
pub struct DocContext {
    /// `Inputs: x = [..] (..)`.
    pub io: String,
    /// `` `n` = [..] propeller speeds, rev/s ``.
    pub n_in: String,
    /// `` `tau` = [..] generalized force ``.
    pub tau_in: String,
    /// DOF names, comma-separated.
    pub dofs: String,
    /// Thruster names, comma-separated.
    pub thrusters: String,
    /// nd, ns, nt.
    pub nd: usize,
    /// States.
    pub ns: usize,
    /// Thrusters.
    pub nt: usize,
    /// Per-thruster functions: a description of thruster `k` (empty otherwise).
    pub what: String,
    /// Per-thruster functions: the equations of thruster `k`'s model
    /// ([`crate::vehicle::thrust::equations`]; the four-quadrant ones otherwise).
    pub model: crate::vehicle::thrust::Equations,
}

/// One generated function.
pub struct GeneratedFn {
    /// Name (the `Plant` method; per-thruster functions are `<name>_<thruster>` in the module).
    pub name: &'static str,
    /// Model-wide or per thruster.
    pub kind: Kind,
    /// Arguments of the `Plant` method, in order (per-thruster methods take `k` first).
    pub inputs: &'static [Input],
    /// The subset of `inputs` the generated function takes (the others do not change the
    /// result: state-independent outputs).
    pub uses: &'static [Input],
    /// Outputs, in order.
    pub outputs: &'static [Output],
    /// One-line summary (the `Plant` method's doc).
    pub summary: &'static str,
    /// The equation (the `Plant` method's doc).
    pub equation: &'static str,
    /// Output comment labels in the generated code.
    pub labels: Labels,
    /// Doc of the generated function.
    pub doc: fn(&DocContext) -> String,
    /// The outputs in `sys` (for thruster `k` when per thruster), one [`Shape`] per output.
    pub take: fn(&VehicleSystem, usize) -> Vec<Shape>,
}

impl GeneratedFn {
    /// The generated function's return shape: the one output, or a tuple.
    pub fn shape(&self, sys: &VehicleSystem, k: usize) -> Shape {
        let mut parts = (self.take)(sys, k);
        if parts.len() == 1 {
            parts.remove(0)
        } else {
            Shape::Tuple(parts)
        }
    }
    /// Total number of output scalars.
    pub fn output_len(&self, nd: usize, ns: usize, nt: usize) -> usize {
        self.outputs.iter().map(|o| o.shape.len(nd, ns, nt)).sum()
    }
    /// Whether `inputs` and `outputs` are one slice per input and output of this function,
    /// each of its length for a model of nd DOFs, ns states and nt thrusters (what a
    /// by-index evaluation checks before it reads or writes them).
    pub fn fits(
        &self,
        inputs: &[&[f64]],
        outputs: &[&mut [f64]],
        (nd, ns, nt): (usize, usize, usize),
    ) -> bool {
        inputs.len() == self.inputs.len()
            && outputs.len() == self.outputs.len()
            && self
                .inputs
                .iter()
                .zip(inputs)
                .all(|(i, s)| Some(s.len()) == i.dim().map(|d| d.size(nd, ns, nt)))
            && self
                .outputs
                .iter()
                .zip(outputs)
                .all(|(o, s)| s.len() == o.shape.len(nd, ns, nt))
    }
}

fn v(ids: &[Id]) -> Shape {
    Shape::Vector(ids.to_vec())
}
fn m(rows: &[Vec<Id>]) -> Shape {
    Shape::Matrix(rows.to_vec())
}

use Input::{Inflow, Speed, Tau, X};
use OutShape::{Matrix, Scalar, Vector};
const XN: &[Input] = &[X, Input::N];
const XT: &[Input] = &[X, Tau];
const NVA: &[Input] = &[Speed, Inflow];
const fn out(name: &'static str, shape: OutShape) -> Output {
    Output { name, shape }
}

/// The generated functions, in the order of the generated module and the `Plant` trait.
pub static FUNCTIONS: &[GeneratedFn] = &[
    GeneratedFn {
        name: "xdot",
        kind: Kind::Model,
        inputs: XN,
        uses: XN,
        outputs: &[out("out", Vector(Dim::Ns))],
        summary: "State derivative ẋ = f(x, n).",
        equation: "η̇ = J(η)ν, ν̇ = M⁻¹(τ_T(x, n) − C(ν)ν − D(ν)ν − g(η)) (Eqs. 1–13).",
        labels: Labels::StateDerivatives,
        doc: |c| {
            format!(
                "State derivative ẋ = f(x, n) (Eqs. 1–13): η̇ = J(η)ν, \
                 ν̇ = M⁻¹(τ_T(x, n) − C(ν)ν − D(ν)ν − g(η)), with τ_T = Σ_k [e_k; r_k × e_k] T_k \
                 and T_k from the four-quadrant model at the inflow V_a,k = e_k·(v + ω × r_k).\n\n\
                 {}; {}.\nOutput: ẋ in the order of `x`.",
                c.io, c.n_in
            )
        },
        take: |s, _| vec![v(&s.xdot)],
    },
    GeneratedFn {
        name: "xdot_tau",
        kind: Kind::Model,
        inputs: XT,
        uses: XT,
        outputs: &[out("out", Vector(Dim::Ns))],
        summary: "State derivative ẋ = f_τ(x, τ) with the generalized force given.",
        equation: "η̇ = J(η)ν, ν̇ = M⁻¹(τ − C(ν)ν − D(ν)ν − g(η)) (Eq. 3).",
        labels: Labels::StateDerivatives,
        doc: |c| {
            format!(
                "State derivative ẋ = f_τ(x, τ) with the generalized force given (Eq. 3): \
                 η̇ = J(η)ν, ν̇ = M⁻¹(τ − C(ν)ν − D(ν)ν − g(η)).\n\n{}; {}.\n\
                 Output: ẋ in the order of `x`.",
                c.io, c.tau_in
            )
        },
        take: |s, _| vec![v(&s.xdot_tau)],
    },
    GeneratedFn {
        name: "dfdx",
        kind: Kind::Model,
        inputs: XN,
        uses: XN,
        outputs: &[out("out", Matrix(Dim::Ns, Dim::Ns))],
        summary: "Exact Jacobian ∂f/∂x of `xdot`.",
        equation: "row i = ∂ẋ_i/∂x_j (symbolic differentiation).",
        labels: Labels::None,
        doc: |c| {
            format!(
                "Exact Jacobian ∂f/∂x of `xdot` (symbolic differentiation).\n\n{}; {}.\n\
                 Output: row i = ∂ẋ_i/∂x_j, {ns}×{ns}.",
                c.io,
                c.n_in,
                ns = c.ns
            )
        },
        take: |s, _| vec![m(&s.dfdx)],
    },
    GeneratedFn {
        name: "dfdn",
        kind: Kind::Model,
        inputs: XN,
        uses: XN,
        outputs: &[out("out", Matrix(Dim::Ns, Dim::Nt))],
        summary: "Exact Jacobian ∂f/∂n of `xdot` with respect to the propeller speeds.",
        equation: "row i = ∂ẋ_i/∂n_k.",
        labels: Labels::None,
        doc: |c| {
            format!(
                "Exact Jacobian ∂f/∂n of `xdot` with respect to the propeller speeds.\n\n\
                 {}; {}.\nOutput: row i = ∂ẋ_i/∂n_k, {}×{}.",
                c.io, c.n_in, c.ns, c.nt
            )
        },
        take: |s, _| vec![m(&s.dfdn)],
    },
    GeneratedFn {
        name: "dftau_dx",
        kind: Kind::Model,
        inputs: XT,
        uses: XT,
        outputs: &[out("out", Matrix(Dim::Ns, Dim::Ns))],
        summary: "Exact Jacobian ∂f_τ/∂x of `xdot_tau`.",
        equation: "row i = ∂ẋ_i/∂x_j.",
        labels: Labels::None,
        doc: |c| {
            format!(
                "Exact Jacobian ∂f_τ/∂x of `xdot_tau`.\n\n{}; {}.\n\
                 Output: row i = ∂ẋ_i/∂x_j, {ns}×{ns}.",
                c.io,
                c.tau_in,
                ns = c.ns
            )
        },
        take: |s, _| vec![m(&s.dftau_dx)],
    },
    GeneratedFn {
        name: "dftau_dtau",
        kind: Kind::Model,
        inputs: XT,
        uses: &[],
        outputs: &[out("out", Matrix(Dim::Ns, Dim::Nd))],
        summary: "Exact Jacobian ∂f_τ/∂τ of `xdot_tau` (independent of the state).",
        equation: "∂f_τ/∂τ = [0; M⁻¹], row i = ∂ẋ_i/∂τ_j.",
        labels: Labels::None,
        doc: |c| {
            format!(
                "Exact Jacobian ∂f_τ/∂τ = [0; M⁻¹] of `xdot_tau` (independent of the state).\n\n\
                 Output: row i = ∂ẋ_i/∂τ_j, {}×{}.",
                c.ns, c.nd
            )
        },
        take: |s, _| vec![m(&s.dftau_dtau)],
    },
    GeneratedFn {
        name: "inflow",
        kind: Kind::Model,
        inputs: &[X],
        uses: &[X],
        outputs: &[out("out", Vector(Dim::Nt))],
        summary: "Axial inflow of every thruster, m/s.",
        equation: "V_a,k = e_k·(v + ω × r_k) (Eq. 13, corrected: docs/guide/model.md), body frame.",
        labels: Labels::Inflows,
        doc: |c| {
            format!(
                "Axial inflow of every thruster (Eq. 13, corrected: docs/guide/model.md): \
                 V_a,k = e_k·(v + ω × r_k), m/s, body frame.\n\n{}.\nOutput: [{}].",
                c.io, c.thrusters
            )
        },
        take: |s, _| vec![v(&s.inflow)],
    },
    GeneratedFn {
        name: "dinflow_dx",
        kind: Kind::Model,
        inputs: &[X],
        uses: &[],
        outputs: &[out("out", Matrix(Dim::Nt, Dim::Ns))],
        summary: "Jacobian ∂V_a/∂x of `inflow` (constant: the inflow is linear in ν).",
        equation: "row k = ∂V_a,k/∂x_j.",
        labels: Labels::None,
        doc: |c| {
            format!(
                "Jacobian ∂V_a/∂x of `inflow` (constant: the inflow is linear in ν).\n\n\
                 Output: row k = ∂V_a,k/∂x_j, {}×{}.",
                c.nt, c.ns
            )
        },
        take: |s, _| vec![m(&s.dinflow_dx)],
    },
    GeneratedFn {
        name: "mass_matrix",
        kind: Kind::Model,
        inputs: &[],
        uses: &[],
        outputs: &[out("out", Matrix(Dim::Nd, Dim::Nd))],
        summary: "Mass matrix M = M_RB + M_A about the body origin; kg, kg·m, kg·m².",
        equation: "M = M_RB + M_A (Eq. 4).",
        labels: Labels::None,
        doc: |c| {
            format!(
                "Mass matrix M = M_RB + M_A (Eq. 4), about the body origin, rows and columns \
                 [{}]; kg, kg·m, kg·m².",
                c.dofs
            )
        },
        take: |s, _| vec![m(&s.mass)],
    },
    GeneratedFn {
        name: "mass_matrix_inv",
        kind: Kind::Model,
        inputs: &[],
        uses: &[],
        outputs: &[out("out", Matrix(Dim::Nd, Dim::Nd))],
        summary: "Inverse mass matrix M⁻¹.",
        equation: "exact symbolic Gauss–Jordan elimination of the SPD matrix M.",
        labels: Labels::None,
        doc: |_| {
            "Inverse mass matrix M⁻¹ (exact symbolic Gauss–Jordan elimination of the SPD \
             matrix M; computed once when the parameters are set)."
                .into()
        },
        take: |s, _| vec![m(&s.mass_inv)],
    },
    GeneratedFn {
        name: "fl_terms",
        kind: Kind::Model,
        inputs: &[X],
        uses: &[X],
        outputs: &[
            out("m_theta", Matrix(Dim::Nd, Dim::Nd)),
            out("lambda", Vector(Dim::Nd)),
        ],
        summary: "Feedback-linearization terms of Eq. 15 (M_θ, Λ).",
        equation: "M_θ = M J⁻¹(η), Λ = −M_θ J̇ν + C(ν)ν + D(ν)ν + g(η), so that \
                   τ = Λ + M_θ a gives η̈ = a.",
        labels: Labels::None,
        doc: |c| {
            format!(
                "Feedback-linearization terms of Eq. 15: M_θ = M J⁻¹(η) and \
                 Λ = −M_θ J̇ν + C(ν)ν + D(ν)ν + g(η) (the corrected Eq. 15, docs/guide/model.md), so that τ = Λ + M_θ a \
                 gives η̈ = a for the nominal model.\n\n{}.\n\
                 Output: (M_θ, {nd}×{nd}; Λ, {nd}: [{}])",
                c.io,
                c.dofs,
                nd = c.nd
            )
        },
        take: |s, _| vec![m(&s.m_theta), v(&s.lambda)],
    },
    GeneratedFn {
        name: "fl_terms_jacobian",
        kind: Kind::Model,
        inputs: &[X],
        uses: &[X],
        outputs: &[
            out("dm_theta_dx", Matrix(Dim::NdNd, Dim::Ns)),
            out("dlambda_dx", Matrix(Dim::Nd, Dim::Ns)),
        ],
        summary: "Exact Jacobians of `fl_terms` (∂M_θ/∂x, ∂Λ/∂x).",
        equation: "row i·nd + j of ∂M_θ/∂x is ∂(M_θ)_ij/∂x.",
        labels: Labels::None,
        doc: |c| {
            format!(
                "Exact Jacobians of `fl_terms`: (∂M_θ/∂x with row i·{nd} + j = ∂(M_θ)_ij/∂x, \
                 {}×{ns}; ∂Λ/∂x, {nd}×{ns}).\n\n{}.",
                c.nd * c.nd,
                c.io,
                nd = c.nd,
                ns = c.ns
            )
        },
        take: |s, _| vec![m(&s.dm_theta_dx), m(&s.dlambda_dx)],
    },
    GeneratedFn {
        name: "accel_map",
        kind: Kind::Model,
        inputs: &[X],
        uses: &[X],
        outputs: &[
            out("p", Matrix(Dim::Nd, Dim::Nd)),
            out("p0", Vector(Dim::Nd)),
        ],
        summary: "Plant acceleration map η̈ = P(x) τ + p₀(x), affine in the generalized force.",
        equation: "P = J(η) M⁻¹, p₀ = η̈ at τ = 0 = J̇ν − J M⁻¹(C(ν)ν + D(ν)ν + g(η)); a \
                   body-frame disturbance d adds P d.",
        labels: Labels::None,
        doc: |c| {
            format!(
                "Plant acceleration map, affine in the generalized force: η̈ = P(x) τ + p₀(x) with \
                 P = J(η) M⁻¹ and p₀ = (∂η̇/∂x) f_τ(x, 0) = J̇ν − J M⁻¹(C(ν)ν + D(ν)ν + g(η)) \
                 (the inertial acceleration an ideal accelerometer would report; a body-frame \
                 disturbance d adds P d).\n\n{}.\nOutput: (P, {nd}×{nd}; p₀, {nd}).",
                c.io,
                nd = c.nd
            )
        },
        take: |s, _| vec![m(&s.accel_p), v(&s.accel_p0)],
    },
    GeneratedFn {
        name: "accel_map_jacobian",
        kind: Kind::Model,
        inputs: &[X],
        uses: &[X],
        outputs: &[
            out("dp", Matrix(Dim::NdNd, Dim::Ns)),
            out("dp0", Matrix(Dim::Nd, Dim::Ns)),
        ],
        summary: "Exact Jacobians of `accel_map` (∂P/∂x, ∂p₀/∂x).",
        equation: "row i·nd + j of ∂P/∂x is ∂P_ij/∂x.",
        labels: Labels::None,
        doc: |c| {
            format!(
                "Exact Jacobians of `accel_map`: (∂P/∂x with row i·{nd} + j = ∂P_ij/∂x, {}×{ns}; \
                 ∂p₀/∂x, {nd}×{ns}).\n\n{}.",
                c.nd * c.nd,
                c.io,
                nd = c.nd,
                ns = c.ns
            )
        },
        take: |s, _| vec![m(&s.daccel_p_dx), m(&s.daccel_p0_dx)],
    },
    GeneratedFn {
        name: "control_terms",
        kind: Kind::Model,
        inputs: &[X],
        uses: &[X],
        outputs: &[
            out("eta_dot", Vector(Dim::Nd)),
            out("m_theta", Matrix(Dim::Nd, Dim::Nd)),
            out("lambda", Vector(Dim::Nd)),
            out("va", Vector(Dim::Nt)),
        ],
        summary: "The model terms of one control step in one pass: η̇ = J(η)ν, M_θ, Λ, V_a.",
        equation: "η̇ = J(η)ν (the kinematic rows of `xdot_tau`), M_θ and Λ as `fl_terms`, V_a \
                   as `inflow`, from one CSE'd schedule (sin θ and cos θ formed once).",
        labels: Labels::None,
        doc: |c| {
            format!(
                "The model terms a control step reads, in one pass: (η̇ = J(η)ν, the kinematic \
                 rows of `xdot_tau`, {nd}: [{}]; M_θ, {nd}×{nd}, and Λ, {nd}, as `fl_terms`; \
                 V_a, {nt}, as `inflow`: [{}]), from one CSE'd schedule, so the trigonometry \
                 of the attitude is formed once. Equal bit for bit to the three separate \
                 functions.\n\n{}.",
                c.dofs,
                c.thrusters,
                c.io,
                nd = c.nd,
                nt = c.nt
            )
        },
        take: |s, _| {
            let nd = s.lambda.len();
            vec![
                v(&s.xdot_tau[..nd]),
                m(&s.m_theta),
                v(&s.lambda),
                v(&s.inflow),
            ]
        },
    },
    GeneratedFn {
        name: "xdot_and_jacobians",
        kind: Kind::Model,
        inputs: XN,
        uses: XN,
        outputs: &[
            out("xdot", Vector(Dim::Ns)),
            out("dfdx", Matrix(Dim::Ns, Dim::Ns)),
            out("dfdn", Matrix(Dim::Ns, Dim::Nt)),
        ],
        summary: "ẋ = f(x, n) and its exact Jacobians ∂f/∂x, ∂f/∂n in one pass.",
        equation: "as `xdot`, `dfdx` and `dfdn`, from one CSE'd schedule (shared \
                   subexpressions computed once).",
        labels: Labels::None,
        doc: |c| {
            format!(
                "ẋ = f(x, n) and its exact Jacobians in one pass: (ẋ as `xdot`, {ns}; ∂f/∂x as \
                 `dfdx`, {ns}×{ns}; ∂f/∂n as `dfdn`, {ns}×{nt}), from one CSE'd schedule.\n\n\
                 {}; {}.",
                c.io,
                c.n_in,
                ns = c.ns,
                nt = c.nt
            )
        },
        take: |s, _| vec![v(&s.xdot), m(&s.dfdx), m(&s.dfdn)],
    },
    GeneratedFn {
        name: "thrust",
        kind: Kind::PerThruster,
        inputs: NVA,
        uses: NVA,
        outputs: &[out("thrust", Scalar)],
        summary: "Thrust T_k(n, V_a) of thruster `k`, N; NaN for `k ≥ nt`.",
        equation: "T from the thruster's model: the four-quadrant propeller's \
                   T = C_T*(β) π/8 ρ (V_a² + (0.7πnD)²) D² (Eq. 10), β = atan2(V_a, 0.7πnD) \
                   (Eq. 9), or a quadratic, open-water or table model (each generated function \
                   states its thruster's).",
        labels: Labels::None,
        doc: |c| format!("{}, of {}.", c.model.thrust, c.what),
        take: |s, k| vec![Shape::Scalar(s.thrusters[k].thrust)],
    },
    GeneratedFn {
        name: "torque",
        kind: Kind::PerThruster,
        inputs: NVA,
        uses: NVA,
        outputs: &[out("torque", Scalar)],
        summary: "Torque Q_k(n, V_a) of thruster `k`, N·m; NaN for `k ≥ nt`.",
        equation: "Q from the thruster's model: the four-quadrant propeller's \
                   Q = C_Q*(β) π/8 ρ (V_a² + (0.7πnD)²) D³ (Eq. 11), or a quadratic, open-water \
                   or table model (each generated function states its thruster's).",
        labels: Labels::None,
        doc: |c| format!("{}, of {}.", c.model.torque, c.what),
        take: |s, k| vec![Shape::Scalar(s.thrusters[k].torque)],
    },
    GeneratedFn {
        name: "dthrust",
        kind: Kind::PerThruster,
        inputs: NVA,
        uses: NVA,
        outputs: &[out("dthrust_dn", Scalar), out("dthrust_dva", Scalar)],
        summary: "(∂T_k/∂n in N·s, ∂T_k/∂V_a in N·s/m) of thruster `k`; NaN for `k ≥ nt`.",
        equation: "exact partial derivatives of the thrust; for the four-quadrant propeller \
                   at n = V_a = 0 the atan2 derivative is taken as 0.",
        labels: Labels::None,
        doc: |c| {
            format!(
                "Exact partial derivatives (∂T/∂n in N·s, ∂T/∂V_a in N·s/m) of the thrust of \
                 {}; {}.",
                c.what, c.model.derivatives
            )
        },
        take: |s, k| {
            let t = &s.thrusters[k];
            vec![Shape::Scalar(t.dthrust_dn), Shape::Scalar(t.dthrust_dva)]
        },
    },
    GeneratedFn {
        name: "thrust_and_dthrust",
        kind: Kind::PerThruster,
        inputs: NVA,
        uses: NVA,
        outputs: &[
            out("thrust", Scalar),
            out("dthrust_dn", Scalar),
            out("dthrust_dva", Scalar),
        ],
        summary: "(T_k in N, ∂T_k/∂n in N·s, ∂T_k/∂V_a in N·s/m) of thruster `k` in one pass; \
                  NaN for `k ≥ nt`.",
        equation: "as `thrust` and `dthrust`, from one CSE'd schedule.",
        labels: Labels::None,
        doc: |c| {
            format!(
                "Thrust and its exact partial derivatives in one pass: (T in N as `thrust`; \
                 ∂T/∂n in N·s and ∂T/∂V_a in N·s/m as `dthrust`) of {}.",
                c.what
            )
        },
        take: |s, k| {
            let t = &s.thrusters[k];
            vec![
                Shape::Scalar(t.thrust),
                Shape::Scalar(t.dthrust_dn),
                Shape::Scalar(t.dthrust_dva),
            ]
        },
    },
];
