//! A hand-written nalgebra implementation of the testbed AUV's ẋ = f(x, n) and its exact
//! Jacobians ∂f/∂x and ∂f/∂n: the baseline the generated code is timed against
//! (`cargo bench -p fathom-benches --bench model`).
//!
//! The equations are those of [`crate::reference`] (the paper's Eqs. 1–13 with the
//! corrections, 3 DOF surge/heave/pitch), written the way one would by hand with nalgebra's
//! fixed-size types; the Jacobians are derived analytically (chain rule), not by finite
//! differences. States x = [x, z, θ, u, w, q] (m, rad, m/s, rad/s; η inertial NED, ν body
//! frame), propeller speeds n = [p, vf, va] in rev/s.
//!
//! - η̇ = J(θ)ν with J = [[cθ, sθ, 0], [−sθ, cθ, 0], [0, 0, 1]].
//! - ν̇ = M⁻¹(B T − C(ν)ν − D(ν)ν − g(θ)), M⁻¹ computed once (nalgebra `try_inverse`).
//! - Inflow V_a = S ν with S = [[1, 0, 0], [0, −1, l_vf], [0, −1, l_va]] (Eq. 13 corrected).
//! - Propeller (Eqs. 9–12): β = atan2(V_a, c n), c = 0.7πD, cos kβ and sin kβ by the
//!   angle-addition recurrence from (sin β, cos β) = sin_cos(β), C_T(β) = Σ A_k cos kβ +
//!   B_k sin kβ, T = K C_T(β) (V_a² + (c n)²) with K = π/8 ρ D².
//! - ∂β/∂n = −V_a c / r², ∂β/∂V_a = c n / r² (r² = V_a² + (c n)²), so
//!   ∂T/∂n = K (−C_T'(β) V_a c + 2 C_T c² n) and ∂T/∂V_a = K (C_T'(β) c n + 2 C_T V_a),
//!   C_T'(β) = Σ k (B_k cos kβ − A_k sin kβ).

use crate::reference::{TestbedParams, AT, BT};
use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3, Vector6};

/// ∂f/∂n, 6×3.
pub type Matrix6x3 = SMatrix<f64, 6, 3>;

/// The testbed in nalgebra (see the module documentation).
#[derive(Clone, Debug)]
pub struct NalgebraTestbed {
    p: TestbedParams,
    m_inv: Matrix3<f64>,
    b: Matrix3<f64>,
    s: Matrix3<f64>,
    k_thrust: f64,
    c_speed: f64,
}

impl NalgebraTestbed {
    /// The paper's testbed (Table II, full Coriolis), the parameters of
    /// `specs/testbed_auv.toml`.
    pub fn paper() -> Self {
        Self::new(TestbedParams::paper())
    }

    /// The model for `p`.
    ///
    /// # Panics
    /// If M is singular (not for physical parameters).
    pub fn new(p: TestbedParams) -> Self {
        let m = Matrix3::new(
            p.m - p.x_udot,
            0.0,
            p.m * p.z_g,
            0.0,
            p.m - p.z_wdot,
            -p.m * p.x_g - p.z_qdot,
            p.m * p.z_g,
            -p.m * p.x_g - p.m_wdot,
            p.i_yy - p.m_qdot,
        );
        let m_inv = m
            .try_inverse()
            .expect("the testbed mass matrix is invertible");
        let b = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, -1.0, 0.0, p.l_vf, p.l_va);
        let s = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, p.l_vf, 0.0, -1.0, p.l_va);
        let k_thrust = std::f64::consts::PI / 8.0 * p.rho * p.d_prop * p.d_prop;
        let c_speed = 0.7 * std::f64::consts::PI * p.d_prop;
        NalgebraTestbed {
            p,
            m_inv,
            b,
            s,
            k_thrust,
            c_speed,
        }
    }

    /// (C_T(β), C_T'(β)) by the angle-addition recurrence.
    fn coefficient(beta: f64) -> (f64, f64) {
        let (s1, c1) = beta.sin_cos();
        let (mut c, mut s) = (1.0, 0.0);
        let (mut ct, mut dct) = (AT[0], 0.0);
        for k in 1..AT.len() {
            let cn = c * c1 - s * s1;
            s = s * c1 + c * s1;
            c = cn;
            let kf = k as f64;
            ct += AT[k] * c + BT[k] * s;
            dct += kf * (BT[k] * c - AT[k] * s);
        }
        (ct, dct)
    }

    /// Thrust T (N) at n rev/s and inflow va m/s.
    pub fn thrust(&self, n: f64, va: f64) -> f64 {
        let vr = self.c_speed * n;
        let beta = va.atan2(vr);
        let (ct, _) = Self::coefficient(beta);
        self.k_thrust * ct * (va * va + vr * vr)
    }

    /// (T, ∂T/∂n, ∂T/∂V_a).
    pub fn thrust_and_derivatives(&self, n: f64, va: f64) -> (f64, f64, f64) {
        let c = self.c_speed;
        let vr = c * n;
        let beta = va.atan2(vr);
        let (ct, dct) = Self::coefficient(beta);
        let k = self.k_thrust;
        let t = k * ct * (va * va + vr * vr);
        let dn = k * (-dct * va * c + 2.0 * ct * c * vr);
        let dva = k * (dct * vr + 2.0 * ct * va);
        (t, dn, dva)
    }

    fn nu(x: &Vector6<f64>) -> Vector3<f64> {
        Vector3::new(x[3], x[4], x[5])
    }

    /// C(ν)ν + D(ν)ν + g(θ).
    fn nonlinear(&self, theta: f64, nu: &Vector3<f64>) -> Vector3<f64> {
        let p = &self.p;
        let (u, w, q) = (nu[0], nu[1], nu[2]);
        let zq = if p.full_coriolis { p.z_qdot } else { 0.0 };
        let c = Vector3::new(
            p.m * (w * q - p.x_g * q * q) - p.z_wdot * w * q - zq * q * q,
            -p.m * (u * q + p.z_g * q * q) + p.x_udot * u * q,
            p.m * (p.x_g * u * q + p.z_g * w * q) + (p.z_wdot - p.x_udot) * u * w + zq * u * q,
        );
        let d = -Vector3::new(
            p.x_u * u + p.x_uu * u.abs() * u,
            p.z_w * w + p.z_ww * w.abs() * w + p.z_q * q + p.z_qq * q.abs() * q,
            p.m_w * w + p.m_ww * w.abs() * w + p.m_q * q + p.m_qq * q.abs() * q,
        );
        let (s, cth) = theta.sin_cos();
        let g = Vector3::new(
            (p.w - p.b) * s,
            -(p.w - p.b) * cth,
            (p.z_g * p.w - p.z_b * p.b) * s + (p.x_g * p.w - p.x_b * p.b) * cth,
        );
        c + d + g
    }

    /// ẋ = f(x, n).
    pub fn xdot(&self, x: &Vector6<f64>, n: &Vector3<f64>) -> Vector6<f64> {
        let theta = x[2];
        let nu = Self::nu(x);
        let (s, c) = theta.sin_cos();
        let j = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
        let eta_dot = j * nu;
        let va = self.s * nu;
        let t = Vector3::new(
            self.thrust(n[0], va[0]),
            self.thrust(n[1], va[1]),
            self.thrust(n[2], va[2]),
        );
        let nu_dot = self.m_inv * (self.b * t - self.nonlinear(theta, &nu));
        Vector6::new(
            eta_dot[0], eta_dot[1], eta_dot[2], nu_dot[0], nu_dot[1], nu_dot[2],
        )
    }

    /// ∂(C(ν)ν + D(ν)ν)/∂ν.
    fn dnonlinear_dnu(&self, nu: &Vector3<f64>) -> Matrix3<f64> {
        let p = &self.p;
        let (u, w, q) = (nu[0], nu[1], nu[2]);
        let zq = if p.full_coriolis { p.z_qdot } else { 0.0 };
        let dc = Matrix3::new(
            0.0,
            p.m * q - p.z_wdot * q,
            p.m * w - 2.0 * p.m * p.x_g * q - p.z_wdot * w - 2.0 * zq * q,
            -p.m * q + p.x_udot * q,
            0.0,
            -p.m * u - 2.0 * p.m * p.z_g * q + p.x_udot * u,
            p.m * p.x_g * q + (p.z_wdot - p.x_udot) * w + zq * q,
            p.m * p.z_g * q + (p.z_wdot - p.x_udot) * u,
            p.m * p.x_g * u + p.m * p.z_g * w + zq * u,
        );
        let dd = -Matrix3::new(
            p.x_u + 2.0 * p.x_uu * u.abs(),
            0.0,
            0.0,
            0.0,
            p.z_w + 2.0 * p.z_ww * w.abs(),
            p.z_q + 2.0 * p.z_qq * q.abs(),
            0.0,
            p.m_w + 2.0 * p.m_ww * w.abs(),
            p.m_q + 2.0 * p.m_qq * q.abs(),
        );
        dc + dd
    }

    /// (∂T_k/∂n_k, ∂T_k/∂V_a,k) of the three thrusters.
    fn thrust_derivatives(
        &self,
        x: &Vector6<f64>,
        n: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let va = self.s * Self::nu(x);
        let mut dn = Vector3::zeros();
        let mut dva = Vector3::zeros();
        for k in 0..3 {
            let (_, a, b) = self.thrust_and_derivatives(n[k], va[k]);
            dn[k] = a;
            dva[k] = b;
        }
        (dn, dva)
    }

    /// ∂f/∂x, 6×6 (row i = ∂ẋ_i/∂x_j).
    pub fn dfdx(&self, x: &Vector6<f64>, n: &Vector3<f64>) -> Matrix6<f64> {
        let p = &self.p;
        let theta = x[2];
        let nu = Self::nu(x);
        let (u, w) = (nu[0], nu[1]);
        let (s, c) = theta.sin_cos();
        let mut out = Matrix6::zeros();
        // η̇ = J(θ)ν
        out[(0, 2)] = -u * s + w * c;
        out[(1, 2)] = -u * c - w * s;
        let j = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&j);
        // ν̇ = M⁻¹(B T(n, S ν) − C(ν)ν − D(ν)ν − g(θ))
        let dg = Vector3::new(
            (p.w - p.b) * c,
            (p.w - p.b) * s,
            (p.z_g * p.w - p.z_b * p.b) * c - (p.x_g * p.w - p.x_b * p.b) * s,
        );
        let col_theta = -(self.m_inv * dg);
        out.fixed_view_mut::<3, 1>(3, 2).copy_from(&col_theta);
        let (_, dva) = self.thrust_derivatives(x, n);
        let dtau_dnu = self.b * Matrix3::from_diagonal(&dva) * self.s;
        let dnu = self.m_inv * (dtau_dnu - self.dnonlinear_dnu(&nu));
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&dnu);
        out
    }

    /// ∂f/∂n, 6×3 (row i = ∂ẋ_i/∂n_k).
    pub fn dfdn(&self, x: &Vector6<f64>, n: &Vector3<f64>) -> Matrix6x3 {
        let (dn, _) = self.thrust_derivatives(x, n);
        let block = self.m_inv * self.b * Matrix3::from_diagonal(&dn);
        let mut out = Matrix6x3::zeros();
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&block);
        out
    }
}
