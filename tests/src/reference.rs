//! An independent hand implementation of the paper's testbed AUV in 3 DOF (surge, heave,
//! pitch), written straight from the paper (Gurung et al., Eq. 1–13, Table II) with the
//! corrections listed in `docs/guide/model.md`. It implements [`verify::VehicleModel`] so that the
//! simulator and controllers can be tested before (and against) the generated code: it is
//! the oracle the compiled model and the interpreter are compared with.
//!
//! States x = [x, z, θ, u, w, q] (η inertial, z down; ν body), thrusters [p, vf, va].
//!
//! - Kinematics (Eq. 1–2): ẋ = u cosθ + w sinθ, ż = −u sinθ + w cosθ, θ̇ = q.
//! - M = M_RB + M_A (Eq. 4, docs/guide/model.md): M_RB = [[m, 0, m z_g], [0, m, −m x_g], [m z_g, −m x_g, I_yy]],
//!   M_A = −[[X_u̇, 0, 0], [0, Z_ẇ, Z_q̇], [0, M_ẇ, M_q̇]].
//! - C(ν)ν, Fossen's general form (rigid body + Kirchhoff added mass):
//!   surge  m(w q − x_g q²) − Z_ẇ w q − Z_q̇ q²,
//!   heave  −m(u q + z_g q²) + X_u̇ u q,
//!   pitch  m(x_g u q + z_g w q) + (Z_ẇ − X_u̇) u w + Z_q̇ u q
//!   (the corrected skew matrix times ν, plus the Z_q̇ terms).
//! - D(ν)ν = −[X_u u + X_|u|u |u|u; Z_w w + Z_|w|w |w|w + Z_q q + Z_|q|q |q|q;
//!   M_w w + M_|w|w |w|w + M_q q + M_|q|q |q|q] (SNAME signs, docs/guide/model.md).
//! - g(η) (Eq. 7): [(W − B) sinθ; −(W − B) cosθ; (z_g W − z_b B) sinθ + (x_g W − x_b B) cosθ].
//! - Thrusters: p at the origin pushing +x, vf at x = +0.585 m and va at x = −0.585 m pushing
//!   −z: τ = B T with B = [[1, 0, 0], [0, −1, −1], [0, 0.585, −0.585]] (Eq. 8), inflow
//!   V_p = u, V_vf = −w + 0.585 q, V_va = −w − 0.585 q (Eq. 13 corrected).
//! - Propeller (Eq. 9–12): β = atan2(V_a, 0.7 π n D), T = C_T*(β) π/8 ρ (V_a² + (0.7 π n D)²) D²,
//!   Q = C_Q*(β) π/8 ρ (V_a² + (0.7 π n D)²) D³, with the Wageningen B4-70 stand-in
//!   coefficients of `specs/propellers/wageningen-b4-70-pd1.0.toml` copied here, ρ = 1025 kg/m³.
//!
//! Jacobians are central finite differences (this is a test double, not a fast path); the
//! thrust derivative is analytic.

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use model_spec::Dof;
use verify::VehicleModel;

/// Table II of the paper (SI, SNAME signs) plus the thruster geometry.
#[derive(Clone, Debug, PartialEq)]
pub struct TestbedParams {
    /// Mass m, kg.
    pub m: f64,
    /// Weight W, N.
    pub w: f64,
    /// Buoyancy B, N.
    pub b: f64,
    /// Pitch inertia I_yy, kg·m².
    pub i_yy: f64,
    /// Centre of gravity x_g, m.
    pub x_g: f64,
    /// Centre of gravity z_g, m (down).
    pub z_g: f64,
    /// Centre of buoyancy x_b, m.
    pub x_b: f64,
    /// Centre of buoyancy z_b, m (down).
    pub z_b: f64,
    /// Propeller diameter D, m.
    pub d_prop: f64,
    /// Fore vertical thruster x-position l_vf, m.
    pub l_vf: f64,
    /// Aft vertical thruster x-position l_va, m.
    pub l_va: f64,
    /// Added mass X_u̇, kg.
    pub x_udot: f64,
    /// Added mass Z_ẇ, kg.
    pub z_wdot: f64,
    /// Added mass Z_q̇, kg·m.
    pub z_qdot: f64,
    /// Added mass M_ẇ, kg·m.
    pub m_wdot: f64,
    /// Added inertia M_q̇, kg·m².
    pub m_qdot: f64,
    /// Linear damping X_u, kg/s.
    pub x_u: f64,
    /// Quadratic damping X_u|u|, kg/m.
    pub x_uu: f64,
    /// Linear damping Z_w, kg/s.
    pub z_w: f64,
    /// Quadratic damping Z_w|w|, kg/m.
    pub z_ww: f64,
    /// Linear damping M_w, kg·m/s.
    pub m_w: f64,
    /// Quadratic damping M_w|w|, kg.
    pub m_ww: f64,
    /// Linear damping Z_q, kg·m/s.
    pub z_q: f64,
    /// Quadratic damping Z_q|q|, kg·m.
    pub z_qq: f64,
    /// Linear damping M_q, kg·m²/s.
    pub m_q: f64,
    /// Quadratic damping M_q|q|, kg·m².
    pub m_qq: f64,
    /// Water density ρ, kg/m³.
    pub rho: f64,
    /// Include the Z_q̇ Coriolis terms (Fossen's general C_A). `false` gives the paper's Eq. 5.
    pub full_coriolis: bool,
}

impl TestbedParams {
    /// Table II, with the full (Fossen) Coriolis matrix.
    pub fn paper() -> Self {
        TestbedParams {
            m: 80.100,
            w: 780.870,
            b: 785.780,
            i_yy: 12.010,
            x_g: 0.0,
            z_g: 0.025,
            x_b: 0.0,
            z_b: 0.0,
            d_prop: 0.073,
            l_vf: 0.585,
            l_va: -0.585,
            x_udot: -4.018,
            z_wdot: -89.168,
            z_qdot: 0.240,
            m_wdot: 0.240,
            m_qdot: -19.560,
            x_u: -0.230,
            x_uu: -8.070,
            z_w: -26.561,
            z_ww: -119.456,
            m_w: 15.264,
            m_ww: -16.862,
            z_q: -2.848,
            z_qq: -290.363,
            m_q: -2.763,
            m_qq: -252.996,
            rho: 1025.0,
            full_coriolis: true,
        }
    }
}

/// Wageningen B4-70 (P/D = 1.0) four-quadrant Fourier coefficients (k = 0..20): A_k of C_T*(β).
pub const AT: [f64; 21] = [
    2.5350e-02,
    1.7820e-01,
    1.4674e-02,
    2.8054e-02,
    -1.6328e-02,
    -5.3041e-02,
    6.0605e-04,
    3.6823e-02,
    -2.5429e-03,
    -1.7680e-02,
    2.7331e-03,
    2.1436e-02,
    -2.4782e-03,
    1.2317e-03,
    5.0980e-03,
    7.8076e-03,
    -3.7816e-03,
    3.5353e-03,
    5.3014e-03,
    2.1940e-03,
    -2.8306e-03,
];
/// B_k of C_T*(β) (k = 0..20).
pub const BT: [f64; 21] = [
    0.0,
    -7.4777e-01,
    -1.3822e-02,
    1.0077e-01,
    -1.1318e-02,
    4.7186e-02,
    1.0666e-02,
    -9.0239e-03,
    -7.8452e-03,
    2.3941e-02,
    8.0787e-03,
    -1.4942e-04,
    -3.1925e-03,
    9.2620e-03,
    1.5527e-03,
    -6.5683e-03,
    -6.1655e-04,
    5.1033e-03,
    -6.0263e-04,
    -8.2244e-03,
    -6.3789e-04,
];
/// A_k of C_Q*(β) (k = 0..20).
pub const AQ: [f64; 21] = [
    2.4645e-03,
    2.6718e-02,
    1.6056e-03,
    6.5822e-03,
    -2.2497e-03,
    -7.8062e-03,
    2.4126e-04,
    6.1475e-03,
    -1.6065e-03,
    -3.3291e-03,
    1.2311e-03,
    3.1123e-03,
    -1.2559e-03,
    1.3948e-03,
    8.8397e-04,
    5.0358e-05,
    -7.9990e-04,
    1.3345e-03,
    1.1928e-03,
    -1.3556e-04,
    -7.0825e-04,
];
/// B_k of C_Q*(β) (k = 0..20).
pub const BQ: [f64; 21] = [
    0.0,
    -1.1081e-01,
    1.5909e-04,
    1.6455e-02,
    -2.0601e-03,
    8.5343e-03,
    8.7856e-04,
    -3.1327e-03,
    -9.6650e-04,
    4.3190e-03,
    1.2453e-03,
    9.5986e-05,
    -7.9986e-04,
    1.5073e-03,
    2.4595e-04,
    -1.6918e-03,
    5.1603e-04,
    1.1504e-03,
    -4.7976e-04,
    -1.4566e-03,
    2.3280e-04,
];

fn series(a: &[f64; 21], b: &[f64; 21], beta: f64) -> f64 {
    (0..21)
        .map(|k| a[k] * (k as f64 * beta).cos() + b[k] * (k as f64 * beta).sin())
        .sum()
}
fn series_deriv(a: &[f64; 21], b: &[f64; 21], beta: f64) -> f64 {
    (0..21)
        .map(|k| {
            let kf = k as f64;
            -a[k] * kf * (kf * beta).sin() + b[k] * kf * (kf * beta).cos()
        })
        .sum()
}

/// The reference 3-DOF testbed model.
#[derive(Clone, Debug)]
pub struct ReferenceTestbed {
    /// Its parameters.
    pub p: TestbedParams,
    dofs: [Dof; 3],
}

const NS: usize = 6;
const ND: usize = 3;
const NT: usize = 3;
/// Thruster positions along x (m) and directions (e_x, e_z).
const THRUSTER_NAMES: [&str; 3] = ["p", "vf", "va"];

impl Default for ReferenceTestbed {
    fn default() -> Self {
        Self::paper()
    }
}

impl ReferenceTestbed {
    /// The paper's testbed (Table II, full Coriolis).
    pub fn paper() -> Self {
        Self::new(TestbedParams::paper())
    }
    /// The testbed with parameters `p`.
    pub fn new(p: TestbedParams) -> Self {
        ReferenceTestbed {
            p,
            dofs: [Dof::Surge, Dof::Heave, Dof::Pitch],
        }
    }

    /// M (Eq. 4 as corrected in docs/guide/model.md), row-major 3×3.
    pub fn m(&self) -> [[f64; 3]; 3] {
        let p = &self.p;
        [
            [p.m - p.x_udot, 0.0, p.m * p.z_g],
            [0.0, p.m - p.z_wdot, -p.m * p.x_g - p.z_qdot],
            [p.m * p.z_g, -p.m * p.x_g - p.m_wdot, p.i_yy - p.m_qdot],
        ]
    }

    /// M⁻¹ by the adjugate.
    pub fn m_inv(&self) -> [[f64; 3]; 3] {
        inv3(&self.m())
    }

    /// C(ν)ν (see module doc).
    pub fn coriolis(&self, nu: [f64; 3]) -> [f64; 3] {
        let p = &self.p;
        let [u, w, q] = nu;
        let zq = if p.full_coriolis { p.z_qdot } else { 0.0 };
        [
            p.m * (w * q - p.x_g * q * q) - p.z_wdot * w * q - zq * q * q,
            -p.m * (u * q + p.z_g * q * q) + p.x_udot * u * q,
            p.m * (p.x_g * u * q + p.z_g * w * q) + (p.z_wdot - p.x_udot) * u * w + zq * u * q,
        ]
    }

    /// D(ν)ν (positive on the left-hand side of Eq. 3).
    pub fn damping(&self, nu: [f64; 3]) -> [f64; 3] {
        let p = &self.p;
        let [u, w, q] = nu;
        [
            -(p.x_u * u + p.x_uu * u.abs() * u),
            -(p.z_w * w + p.z_ww * w.abs() * w + p.z_q * q + p.z_qq * q.abs() * q),
            -(p.m_w * w + p.m_ww * w.abs() * w + p.m_q * q + p.m_qq * q.abs() * q),
        ]
    }

    /// g(η), Eq. 7.
    pub fn restoring(&self, theta: f64) -> [f64; 3] {
        let p = &self.p;
        let (s, c) = theta.sin_cos();
        [
            (p.w - p.b) * s,
            -(p.w - p.b) * c,
            (p.z_g * p.w - p.z_b * p.b) * s + (p.x_g * p.w - p.x_b * p.b) * c,
        ]
    }

    /// B of Eq. 8.
    pub fn b_matrix(&self) -> [[f64; 3]; 3] {
        [
            [1.0, 0.0, 0.0],
            [0.0, -1.0, -1.0],
            [0.0, self.p.l_vf, self.p.l_va],
        ]
    }

    fn nu_dot(&self, x: &[f64], tau: [f64; 3]) -> [f64; 3] {
        let nu = [x[3], x[4], x[5]];
        let c = self.coriolis(nu);
        let d = self.damping(nu);
        let g = self.restoring(x[2]);
        let rhs = [0, 1, 2].map(|i| tau[i] - c[i] - d[i] - g[i]);
        mat_vec(&self.m_inv(), rhs)
    }

    fn f_tau(&self, x: &[f64], tau: [f64; 3], out: &mut [f64]) {
        let (s, c) = x[2].sin_cos();
        let (u, w, q) = (x[3], x[4], x[5]);
        out[0] = u * c + w * s;
        out[1] = -u * s + w * c;
        out[2] = q;
        let nd = self.nu_dot(x, tau);
        out[3..6].copy_from_slice(&nd);
    }

    fn tau_of(&self, x: &[f64], n: &[f64]) -> [f64; 3] {
        let mut va = [0.0; 3];
        self.inflow(x, &mut va);
        let t = [0, 1, 2].map(|k| self.thrust(k, n[k], va[k]));
        mat_vec(&self.b_matrix(), t)
    }

    fn k_thrust(&self) -> f64 {
        std::f64::consts::PI / 8.0 * self.p.rho * self.p.d_prop.powi(2)
    }
    fn c_speed(&self) -> f64 {
        0.7 * std::f64::consts::PI * self.p.d_prop
    }
}

fn inv3(a: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
        - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            // cofactor of a[j][i]
            let (r0, r1) = (((j + 1) % 3), ((j + 2) % 3));
            let (c0, c1) = (((i + 1) % 3), ((i + 2) % 3));
            r[i][j] = (a[r0][c0] * a[r1][c1] - a[r0][c1] * a[r1][c0]) / det;
        }
    }
    r
}

fn mat_vec(a: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

/// Central finite-difference Jacobian of `f` (m outputs) at `x` (n inputs) into row-major
/// `out` (m×n), with a relative step.
fn fd_jacobian(f: impl Fn(&[f64], &mut [f64]), x: &[f64], m: usize, out: &mut [f64]) {
    let n = x.len();
    let mut xp = x.to_vec();
    let mut fp = vec![0.0; m];
    let mut fm = vec![0.0; m];
    for j in 0..n {
        let h = 1e-6 * (1.0 + x[j].abs());
        xp[j] = x[j] + h;
        f(&xp, &mut fp);
        xp[j] = x[j] - h;
        f(&xp, &mut fm);
        xp[j] = x[j];
        for i in 0..m {
            out[i * n + j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
}

impl VehicleModel for ReferenceTestbed {
    fn name(&self) -> &str {
        "testbed_auv_reference"
    }
    /// Not generated from a spec: no fingerprint.
    fn fingerprint(&self) -> &str {
        ""
    }
    fn n_dof(&self) -> usize {
        ND
    }
    fn dof_name(&self, i: usize) -> &str {
        self.dofs.get(i).map_or("", |d| d.name())
    }
    fn state_name(&self, i: usize) -> &str {
        match (
            self.dofs.get(i),
            i.checked_sub(ND).and_then(|j| self.dofs.get(j)),
        ) {
            (Some(d), _) => d.position_name(),
            (None, Some(d)) => d.velocity_name(),
            (None, None) => "",
        }
    }
    fn thruster_name(&self, k: usize) -> &str {
        THRUSTER_NAMES.get(k).copied().unwrap_or("")
    }
    fn n_thrusters(&self) -> usize {
        NT
    }
    /// The reference's constants are fixed: no settable parameters.
    fn n_params(&self) -> usize {
        0
    }
    fn param_name(&self, _i: usize) -> &str {
        ""
    }
    fn param(&self, _i: usize) -> f64 {
        f64::NAN
    }
    fn set_param(&mut self, _i: usize, _v: f64) -> Result<(), verify::PlantError> {
        Err(verify::PlantError::UnknownParameter)
    }
    fn xdot(&self, x: &[f64], n: &[f64], out: &mut [f64]) {
        let tau = self.tau_of(x, n);
        self.f_tau(x, tau, out);
    }
    fn xdot_tau(&self, x: &[f64], tau: &[f64], out: &mut [f64]) {
        self.f_tau(x, [tau[0], tau[1], tau[2]], out);
    }
    fn dfdx(&self, x: &[f64], n: &[f64], out: &mut [f64]) {
        fd_jacobian(|xx, o| self.xdot(xx, n, o), x, NS, out);
    }
    fn dfdn(&self, x: &[f64], n: &[f64], out: &mut [f64]) {
        fd_jacobian(|nn, o| self.xdot(x, nn, o), n, NS, out);
    }
    fn dftau_dx(&self, x: &[f64], tau: &[f64], out: &mut [f64]) {
        fd_jacobian(|xx, o| self.xdot_tau(xx, tau, o), x, NS, out);
    }
    fn dftau_dtau(&self, _x: &[f64], _tau: &[f64], out: &mut [f64]) {
        let mi = self.m_inv();
        for v in out[..NS * ND].iter_mut() {
            *v = 0.0;
        }
        for i in 0..3 {
            for j in 0..3 {
                out[(3 + i) * ND + j] = mi[i][j];
            }
        }
    }
    fn inflow(&self, x: &[f64], out: &mut [f64]) {
        let (u, w, q) = (x[3], x[4], x[5]);
        out[0] = u;
        out[1] = -w + self.p.l_vf * q;
        out[2] = -w + self.p.l_va * q;
    }
    fn dinflow_dx(&self, _x: &[f64], out: &mut [f64]) {
        for v in out[..NT * NS].iter_mut() {
            *v = 0.0;
        }
        out[3] = 1.0;
        out[NS + 4] = -1.0;
        out[NS + 5] = self.p.l_vf;
        out[2 * NS + 4] = -1.0;
        out[2 * NS + 5] = self.p.l_va;
    }
    fn control_terms(
        &self,
        x: &[f64],
        eta_dot: &mut [f64],
        m_theta: &mut [f64],
        lambda: &mut [f64],
        va: &mut [f64],
    ) {
        crate::compose::control_terms_separately(self, x, eta_dot, m_theta, lambda, va)
    }
    fn xdot_and_jacobians(
        &self,
        x: &[f64],
        n: &[f64],
        xdot: &mut [f64],
        dfdx: &mut [f64],
        dfdn: &mut [f64],
    ) {
        self.xdot(x, n, xdot);
        self.dfdx(x, n, dfdx);
        self.dfdn(x, n, dfdn);
    }
    fn thrust_and_dthrust(&self, k: usize, n: f64, va: f64) -> (f64, f64, f64) {
        let (dn, dva) = self.dthrust(k, n, va);
        (self.thrust(k, n, va), dn, dva)
    }
    fn thrust(&self, _k: usize, n: f64, va: f64) -> f64 {
        let cn = self.c_speed() * n;
        let beta = va.atan2(cn);
        series(&AT, &BT, beta) * self.k_thrust() * (va * va + cn * cn)
    }
    fn torque(&self, _k: usize, n: f64, va: f64) -> f64 {
        let cn = self.c_speed() * n;
        let beta = va.atan2(cn);
        series(&AQ, &BQ, beta) * self.k_thrust() * self.p.d_prop * (va * va + cn * cn)
    }
    fn dthrust(&self, _k: usize, n: f64, va: f64) -> (f64, f64) {
        // T = K C(β) R, R = V² + c²n², β = atan2(V, c n):
        // ∂β/∂n = −V c / R, ∂β/∂V = c n / R  ⇒
        // ∂T/∂n = K (−C'(β) V c + 2 c² n C(β)), ∂T/∂V = K (C'(β) c n + 2 V C(β)).
        let c = self.c_speed();
        let k = self.k_thrust();
        let beta = va.atan2(c * n);
        let ct = series(&AT, &BT, beta);
        let dct = series_deriv(&AT, &BT, beta);
        (
            k * (-dct * va * c + 2.0 * c * c * n * ct),
            k * (dct * c * n + 2.0 * va * ct),
        )
    }
    fn mass_matrix(&self, out: &mut [f64]) {
        let m = self.m();
        for i in 0..3 {
            for j in 0..3 {
                out[i * 3 + j] = m[i][j];
            }
        }
    }
    fn mass_matrix_inv(&self, out: &mut [f64]) {
        let m = self.m_inv();
        for i in 0..3 {
            for j in 0..3 {
                out[i * 3 + j] = m[i][j];
            }
        }
    }
    fn configuration_matrix(&self, out: &mut [f64]) {
        let b = self.b_matrix();
        for i in 0..3 {
            for j in 0..3 {
                out[i * 3 + j] = b[i][j];
            }
        }
    }
    fn fl_terms(&self, x: &[f64], m_theta: &mut [f64], lambda: &mut [f64]) {
        // J⁻¹ = Jᵀ; M_θ = M Jᵀ; J̇ = q [[−s, c, 0], [−c, −s, 0], [0, 0, 0]].
        let (s, c) = x[2].sin_cos();
        let (u, w, q) = (x[3], x[4], x[5]);
        let jt = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
        let m = self.m();
        let mut mt = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                mt[i][j] = (0..3).map(|k| m[i][k] * jt[k][j]).sum();
                m_theta[i * 3 + j] = mt[i][j];
            }
        }
        let jdot_nu = [q * (-s * u + c * w), q * (-c * u - s * w), 0.0];
        let mj = mat_vec(&mt, jdot_nu);
        let cc = self.coriolis([u, w, q]);
        let d = self.damping([u, w, q]);
        let g = self.restoring(x[2]);
        for i in 0..3 {
            lambda[i] = -mj[i] + cc[i] + d[i] + g[i];
        }
    }
    fn fl_terms_jacobian(&self, x: &[f64], dm_theta_dx: &mut [f64], dlambda_dx: &mut [f64]) {
        fd_jacobian(
            |xx, o| {
                let mut l = [0.0; 3];
                self.fl_terms(xx, o, &mut l);
            },
            x,
            ND * ND,
            dm_theta_dx,
        );
        fd_jacobian(
            |xx, o| {
                let mut mt = [0.0; 9];
                self.fl_terms(xx, &mut mt, o);
            },
            x,
            ND,
            dlambda_dx,
        );
    }
    fn accel_map(&self, x: &[f64], p: &mut [f64], p0: &mut [f64]) {
        // η̈ = J ν̇ + J̇ ν, ν̇ = M⁻¹(τ − Cν − Dν − g): P = J M⁻¹, p₀ = J ν̇|_{τ=0} + J̇ ν.
        let (s, c) = x[2].sin_cos();
        let (u, w, q) = (x[3], x[4], x[5]);
        let j = [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]];
        let mi = self.m_inv();
        for r in 0..3 {
            for col in 0..3 {
                p[r * 3 + col] = (0..3).map(|k| j[r][k] * mi[k][col]).sum();
            }
        }
        let nud = self.nu_dot(x, [0.0; 3]);
        let jn = mat_vec(&j, nud);
        let jdot_nu = [q * (-s * u + c * w), q * (-c * u - s * w), 0.0];
        for r in 0..3 {
            p0[r] = jn[r] + jdot_nu[r];
        }
    }
    fn accel_map_jacobian(&self, x: &[f64], dp: &mut [f64], dp0: &mut [f64]) {
        fd_jacobian(
            |xx, o| {
                let mut p0 = [0.0; 3];
                self.accel_map(xx, o, &mut p0);
            },
            x,
            ND * ND,
            dp,
        );
        fd_jacobian(
            |xx, o| {
                let mut p = [0.0; 9];
                self.accel_map(xx, &mut p, o);
            },
            x,
            ND,
            dp0,
        );
    }
    fn max_speed(&self, _k: usize) -> Option<f64> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kt0_matches_file_check() {
        // File header: C_T*(0) π³ 0.49 / 8 = 0.445.
        let kt0 = series(&AT, &BT, 0.0) * std::f64::consts::PI.powi(3) * 0.49 / 8.0;
        assert!((kt0 - 0.445).abs() < 1e-3, "{kt0}");
    }

    #[test]
    fn fl_terms_linearize_exactly() {
        // τ = Λ + M_θ a ⇒ η̈ = J ν̇ + J̇ ν = a.
        let m = ReferenceTestbed::paper();
        let x = [1.0, 2.0, 0.3, 0.5, -0.2, 0.1];
        let a = [0.2, -0.1, 0.05];
        let (mut mt, mut l) = ([0.0; 9], [0.0; 3]);
        m.fl_terms(&x, &mut mt, &mut l);
        let tau: Vec<f64> = (0..3)
            .map(|i| l[i] + (0..3).map(|j| mt[i * 3 + j] * a[j]).sum::<f64>())
            .collect();
        let mut xd = [0.0; 6];
        m.xdot_tau(&x, &tau, &mut xd);
        let (s, c) = x[2].sin_cos();
        let (u, w, q) = (x[3], x[4], x[5]);
        let (ud, wd, qd) = (xd[3], xd[4], xd[5]);
        let xdd = ud * c + wd * s + q * (-u * s + w * c);
        let zdd = -ud * s + wd * c + q * (-u * c - w * s);
        assert!((xdd - a[0]).abs() < 1e-12);
        assert!((zdd - a[1]).abs() < 1e-12);
        assert!((qd - a[2]).abs() < 1e-12);
    }

    #[test]
    fn dthrust_matches_fd() {
        let m = ReferenceTestbed::paper();
        for &(n, va) in &[(10.0, 0.3), (-5.0, 1.0), (0.0, -0.5), (3.0, 0.0)] {
            let h = 1e-6;
            let (dn, dv) = m.dthrust(0, n, va);
            let fdn = (m.thrust(0, n + h, va) - m.thrust(0, n - h, va)) / (2.0 * h);
            let fdv = (m.thrust(0, n, va + h) - m.thrust(0, n, va - h)) / (2.0 * h);
            assert!((dn - fdn).abs() < 1e-6 * (1.0 + dn.abs()));
            assert!((dv - fdv).abs() < 1e-6 * (1.0 + dv.abs()));
        }
    }
}
