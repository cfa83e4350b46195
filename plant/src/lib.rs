//! The plant interface of Fathom vehicle models: what every generated model (and Fathom's
//! interpreter) implements, as `prost` is to `prost-build`.
//!
//! `#![no_std]`, no dependencies, no allocation: a crate that embeds a generated model
//! depends on this crate and on nothing else of Fathom's at run time.
//!
//! Conventions (SI units; body frame x forward, y starboard, z down):
//! - `nd` modelled DOFs in Fossen's order (surge, sway, heave, roll, pitch, yaw restricted to
//!   the spec's `dofs`), `ns = 2·nd + nl` states x = [η; ν; n_lag] (η inertial NED positions
//!   and zyx Euler angles, ν body-frame velocities, then the propeller speeds `n_<thruster>`
//!   in rev/s of the nl thrusters with a motor lag ṅ = (n_cmd − n)/T_m), `nt` thrusters in
//!   spec order, propeller speeds n in rev/s (for a lagged thruster the input `n` is its
//!   command n_cmd), generalized force τ (N, N·m) on the modelled DOFs.
//! - Matrices are row-major slices: `out[i * cols + j]`.
//! - A slice of the wrong length makes every output of that call NaN; nothing panics.
//!
//! The generated-function part of [`Plant`] (between the `@generated` markers in
//! `src/lib.rs`) is written from `codegen`'s table of generated functions
//! (`codegen::vehicle::functions::FUNCTIONS`); `codegen`'s `golden` tests check it byte for
//! byte and `FATHOM_BLESS=1 cargo test --release -p codegen --test integration golden`
//! rewrites it.
#![no_std]
#![deny(missing_docs)]

pub mod adapt;
mod error;

pub use error::PlantError;

/// A vehicle model: metadata, parameters, dynamics ẋ = f(x, n) and ẋ = f_τ(x, τ), exact
/// Jacobians, thruster maps and the feedback-linearization terms.
pub trait Plant: Send + Sync {
    /// Vehicle name (the spec's `name`).
    fn name(&self) -> &str;
    /// Fingerprint of the validated spec (`codegen::fingerprint`, 16 hex digits).
    fn fingerprint(&self) -> &str;
    /// Number of modelled DOFs `nd`.
    fn n_dof(&self) -> usize;
    /// Number of states `ns = 2·nd + nl` (nl: thrusters with a motor lag; the default is
    /// `2·nd`, a model with lagged thrusters overrides it).
    fn n_states(&self) -> usize {
        2 * self.n_dof()
    }
    /// Number of thrusters `nt`.
    fn n_thrusters(&self) -> usize;
    /// Name of DOF `i` (`"surge"`, `"heave"`, `"pitch"`, …); `""` when `i ≥ nd`.
    fn dof_name(&self, i: usize) -> &str;
    /// Name of state `i` (`"x"`, `"z"`, `"theta"`, `"u"`, `"w"`, `"q"`, …); `""` when `i ≥ ns`.
    fn state_name(&self, i: usize) -> &str;
    /// Name of thruster `k` (spec order); `""` when `k ≥ nt`.
    fn thruster_name(&self, k: usize) -> &str;

    /// Number of model parameters (SNAME names: mass, inertia, added mass, damping,
    /// restoring terms).
    fn n_params(&self) -> usize;
    /// Name of parameter `i` (e.g. `"Z_wdot"`); `""` when `i ≥ n_params`.
    fn param_name(&self, i: usize) -> &str;
    /// Current value of parameter `i` (SI units); NaN when `i ≥ n_params`.
    fn param(&self, i: usize) -> f64;
    /// Set parameter `i` to `v` and recompute what depends on it.
    ///
    /// # Errors
    /// [`PlantError::UnknownParameter`] for a bad index, [`PlantError::NotFinite`] for a NaN
    /// or infinite `v`, [`PlantError::ParametersBaked`] when the parameters are constants.
    fn set_param(&mut self, i: usize, v: f64) -> Result<(), PlantError>;
    /// Index of the parameter named `name`.
    fn param_index(&self, name: &str) -> Option<usize> {
        (0..self.n_params()).find(|&i| self.param_name(i) == name)
    }
    /// Set the parameter named `name` to `v` (see [`Plant::set_param`]).
    ///
    /// # Errors
    /// As [`Plant::set_param`]; [`PlantError::UnknownParameter`] for an unknown name.
    fn set_param_by_name(&mut self, name: &str, v: f64) -> Result<(), PlantError> {
        match self.param_index(name) {
            Some(i) => self.set_param(i, v),
            None => Err(PlantError::UnknownParameter),
        }
    }
    /// Set several parameters by name. All names and values are checked before any is set,
    /// so on an error the model is unchanged. Implementations may override this to recompute
    /// once instead of once per parameter.
    ///
    /// # Errors
    /// As [`Plant::set_param_by_name`].
    fn set_params_by_name(&mut self, values: &[(&str, f64)]) -> Result<(), PlantError> {
        for &(name, v) in values {
            if self.param_index(name).is_none() {
                return Err(PlantError::UnknownParameter);
            }
            if !v.is_finite() {
                return Err(PlantError::NotFinite);
            }
        }
        for &(name, v) in values {
            self.set_param_by_name(name, v)?;
        }
        Ok(())
    }

    /// Thruster configuration matrix B (Eq. 8), τ = B T: row i = DOF i, column k = thruster
    /// k, entries [e_k; r_k × e_k] restricted to the modelled DOFs (m for moments). `out`:
    /// nd×nt.
    fn configuration_matrix(&self, out: &mut [f64]);
    /// Speed limit of thruster `k`, rev/s, if the spec gives one (`None` also for `k ≥ nt`).
    fn max_speed(&self, k: usize) -> Option<f64>;
    /// Motor time constant T_m of thruster `k`, s, if its speed lags its command
    /// (ṅ = (n_cmd − n)/T_m; its speed is then the state `n_<thruster>`). `None` for an
    /// instantaneous thruster and for `k ≥ nt`; the default is `None` for every thruster.
    fn motor_time_constant(&self, k: usize) -> Option<f64> {
        let _ = k;
        None
    }

    // @generated begin: generated functions (codegen::vehicle::functions::FUNCTIONS)
    /// State derivative ẋ = f(x, n).
    ///
    /// η̇ = J(η)ν, ν̇ = M⁻¹(τ_T(x, n) − C(ν)ν − D(ν)ν − g(η)) (Eqs. 1–13).
    ///
    /// Inputs: `x`: ns, `n`: nt. Outputs (row-major): `out`: ns.
    fn xdot(&self, x: &[f64], n: &[f64], out: &mut [f64]);

    /// State derivative ẋ = f_τ(x, τ) with the generalized force given.
    ///
    /// η̇ = J(η)ν, ν̇ = M⁻¹(τ − C(ν)ν − D(ν)ν − g(η)) (Eq. 3).
    ///
    /// Inputs: `x`: ns, `tau`: nd. Outputs (row-major): `out`: ns.
    fn xdot_tau(&self, x: &[f64], tau: &[f64], out: &mut [f64]);

    /// Exact Jacobian ∂f/∂x of `xdot`.
    ///
    /// row i = ∂ẋ_i/∂x_j (symbolic differentiation).
    ///
    /// Inputs: `x`: ns, `n`: nt. Outputs (row-major): `out`: ns×ns.
    fn dfdx(&self, x: &[f64], n: &[f64], out: &mut [f64]);

    /// Exact Jacobian ∂f/∂n of `xdot` with respect to the propeller speeds.
    ///
    /// row i = ∂ẋ_i/∂n_k.
    ///
    /// Inputs: `x`: ns, `n`: nt. Outputs (row-major): `out`: ns×nt.
    fn dfdn(&self, x: &[f64], n: &[f64], out: &mut [f64]);

    /// Exact Jacobian ∂f_τ/∂x of `xdot_tau`.
    ///
    /// row i = ∂ẋ_i/∂x_j.
    ///
    /// Inputs: `x`: ns, `tau`: nd. Outputs (row-major): `out`: ns×ns.
    fn dftau_dx(&self, x: &[f64], tau: &[f64], out: &mut [f64]);

    /// Exact Jacobian ∂f_τ/∂τ of `xdot_tau` (independent of the state).
    ///
    /// ∂f_τ/∂τ = [0; M⁻¹], row i = ∂ẋ_i/∂τ_j.
    ///
    /// Inputs: `x`: ns, `tau`: nd. Outputs (row-major): `out`: ns×nd.
    fn dftau_dtau(&self, x: &[f64], tau: &[f64], out: &mut [f64]);

    /// Axial inflow of every thruster, m/s.
    ///
    /// V_a,k = e_k·(v + ω × r_k) (Eq. 13, corrected: docs/guide/model.md), body frame.
    ///
    /// Inputs: `x`: ns. Outputs (row-major): `out`: nt.
    fn inflow(&self, x: &[f64], out: &mut [f64]);

    /// Jacobian ∂V_a/∂x of `inflow` (constant: the inflow is linear in ν).
    ///
    /// row k = ∂V_a,k/∂x_j.
    ///
    /// Inputs: `x`: ns. Outputs (row-major): `out`: nt×ns.
    fn dinflow_dx(&self, x: &[f64], out: &mut [f64]);

    /// Mass matrix M = M_RB + M_A about the body origin; kg, kg·m, kg·m².
    ///
    /// M = M_RB + M_A (Eq. 4).
    ///
    /// Inputs: none. Outputs (row-major): `out`: nd×nd.
    fn mass_matrix(&self, out: &mut [f64]);

    /// Inverse mass matrix M⁻¹.
    ///
    /// exact symbolic Gauss–Jordan elimination of the SPD matrix M.
    ///
    /// Inputs: none. Outputs (row-major): `out`: nd×nd.
    fn mass_matrix_inv(&self, out: &mut [f64]);

    /// Feedback-linearization terms of Eq. 15 (M_θ, Λ).
    ///
    /// M_θ = M J⁻¹(η), Λ = −M_θ J̇ν + C(ν)ν + D(ν)ν + g(η), so that τ = Λ + M_θ a gives η̈ = a.
    ///
    /// Inputs: `x`: ns. Outputs (row-major): `m_theta`: nd×nd, `lambda`: nd.
    fn fl_terms(&self, x: &[f64], m_theta: &mut [f64], lambda: &mut [f64]);

    /// Exact Jacobians of `fl_terms` (∂M_θ/∂x, ∂Λ/∂x).
    ///
    /// row i·nd + j of ∂M_θ/∂x is ∂(M_θ)_ij/∂x.
    ///
    /// Inputs: `x`: ns. Outputs (row-major): `dm_theta_dx`: nd·nd×ns, `dlambda_dx`: nd×ns.
    fn fl_terms_jacobian(&self, x: &[f64], dm_theta_dx: &mut [f64], dlambda_dx: &mut [f64]);

    /// Plant acceleration map η̈ = P(x) τ + p₀(x), affine in the generalized force.
    ///
    /// P = J(η) M⁻¹, p₀ = η̈ at τ = 0 = J̇ν − J M⁻¹(C(ν)ν + D(ν)ν + g(η)); a body-frame disturbance
    /// d adds P d.
    ///
    /// Inputs: `x`: ns. Outputs (row-major): `p`: nd×nd, `p0`: nd.
    fn accel_map(&self, x: &[f64], p: &mut [f64], p0: &mut [f64]);

    /// Exact Jacobians of `accel_map` (∂P/∂x, ∂p₀/∂x).
    ///
    /// row i·nd + j of ∂P/∂x is ∂P_ij/∂x.
    ///
    /// Inputs: `x`: ns. Outputs (row-major): `dp`: nd·nd×ns, `dp0`: nd×ns.
    fn accel_map_jacobian(&self, x: &[f64], dp: &mut [f64], dp0: &mut [f64]);

    /// The model terms of one control step in one pass: η̇ = J(η)ν, M_θ, Λ, V_a.
    ///
    /// η̇ = J(η)ν (the kinematic rows of `xdot_tau`), M_θ and Λ as `fl_terms`, V_a as `inflow`,
    /// from one CSE'd schedule (sin θ and cos θ formed once).
    ///
    /// Inputs: `x`: ns. Outputs (row-major): `eta_dot`: nd, `m_theta`: nd×nd, `lambda`: nd, `va`:
    /// nt.
    fn control_terms(
        &self,
        x: &[f64],
        eta_dot: &mut [f64],
        m_theta: &mut [f64],
        lambda: &mut [f64],
        va: &mut [f64],
    );

    /// ẋ = f(x, n) and its exact Jacobians ∂f/∂x, ∂f/∂n in one pass.
    ///
    /// as `xdot`, `dfdx` and `dfdn`, from one CSE'd schedule (shared subexpressions computed once).
    ///
    /// Inputs: `x`: ns, `n`: nt. Outputs (row-major): `xdot`: ns, `dfdx`: ns×ns, `dfdn`: ns×nt.
    fn xdot_and_jacobians(
        &self,
        x: &[f64],
        n: &[f64],
        xdot: &mut [f64],
        dfdx: &mut [f64],
        dfdn: &mut [f64],
    );

    /// Thrust T_k(n, V_a) of thruster `k`, N; NaN for `k ≥ nt`.
    ///
    /// T from the thruster's model: the four-quadrant propeller's T = C_T*(β) π/8 ρ (V_a² +
    /// (0.7πnD)²) D² (Eq. 10), β = atan2(V_a, 0.7πnD) (Eq. 9), or a quadratic, open-water or table
    /// model (each generated function states its thruster's).
    fn thrust(&self, k: usize, n: f64, va: f64) -> f64;

    /// Torque Q_k(n, V_a) of thruster `k`, N·m; NaN for `k ≥ nt`.
    ///
    /// Q from the thruster's model: the four-quadrant propeller's Q = C_Q*(β) π/8 ρ (V_a² +
    /// (0.7πnD)²) D³ (Eq. 11), or a quadratic, open-water or table model (each generated function
    /// states its thruster's).
    fn torque(&self, k: usize, n: f64, va: f64) -> f64;

    /// (∂T_k/∂n in N·s, ∂T_k/∂V_a in N·s/m) of thruster `k`; NaN for `k ≥ nt`.
    ///
    /// exact partial derivatives of the thrust; for the four-quadrant propeller at n = V_a = 0 the
    /// atan2 derivative is taken as 0.
    fn dthrust(&self, k: usize, n: f64, va: f64) -> (f64, f64);

    /// (T_k in N, ∂T_k/∂n in N·s, ∂T_k/∂V_a in N·s/m) of thruster `k` in one pass; NaN for `k ≥
    /// nt`.
    ///
    /// as `thrust` and `dthrust`, from one CSE'd schedule.
    fn thrust_and_dthrust(&self, k: usize, n: f64, va: f64) -> (f64, f64, f64);
    // @generated end
}

// @generated begin: index dispatch (codegen::vehicle::functions::FUNCTIONS)
/// Implements the generated-function methods of [`Plant`] by their index in codegen's table
/// (`codegen::vehicle::functions::FUNCTIONS`): `self.$model(index, inputs, outputs)` for a
/// model function (`&[&[f64]]`, `&mut [&mut [f64]]`), `self.$thruster(index, k, n, va,
/// outputs)` for a per-thruster one. Used by `codegen::interp`; not a stable API.
#[doc(hidden)]
#[macro_export]
macro_rules! plant_functions_by_index {
    ($model:ident, $thruster:ident) => {
        fn xdot(&self, x: &[f64], n: &[f64], out: &mut [f64]) {
            self.$model(0, &[x, n], &mut [out])
        }
        fn xdot_tau(&self, x: &[f64], tau: &[f64], out: &mut [f64]) {
            self.$model(1, &[x, tau], &mut [out])
        }
        fn dfdx(&self, x: &[f64], n: &[f64], out: &mut [f64]) {
            self.$model(2, &[x, n], &mut [out])
        }
        fn dfdn(&self, x: &[f64], n: &[f64], out: &mut [f64]) {
            self.$model(3, &[x, n], &mut [out])
        }
        fn dftau_dx(&self, x: &[f64], tau: &[f64], out: &mut [f64]) {
            self.$model(4, &[x, tau], &mut [out])
        }
        fn dftau_dtau(&self, x: &[f64], tau: &[f64], out: &mut [f64]) {
            self.$model(5, &[x, tau], &mut [out])
        }
        fn inflow(&self, x: &[f64], out: &mut [f64]) {
            self.$model(6, &[x], &mut [out])
        }
        fn dinflow_dx(&self, x: &[f64], out: &mut [f64]) {
            self.$model(7, &[x], &mut [out])
        }
        fn mass_matrix(&self, out: &mut [f64]) {
            self.$model(8, &[], &mut [out])
        }
        fn mass_matrix_inv(&self, out: &mut [f64]) {
            self.$model(9, &[], &mut [out])
        }
        fn fl_terms(&self, x: &[f64], m_theta: &mut [f64], lambda: &mut [f64]) {
            self.$model(10, &[x], &mut [m_theta, lambda])
        }
        fn fl_terms_jacobian(&self, x: &[f64], dm_theta_dx: &mut [f64], dlambda_dx: &mut [f64]) {
            self.$model(11, &[x], &mut [dm_theta_dx, dlambda_dx])
        }
        fn accel_map(&self, x: &[f64], p: &mut [f64], p0: &mut [f64]) {
            self.$model(12, &[x], &mut [p, p0])
        }
        fn accel_map_jacobian(&self, x: &[f64], dp: &mut [f64], dp0: &mut [f64]) {
            self.$model(13, &[x], &mut [dp, dp0])
        }
        fn control_terms(
            &self,
            x: &[f64],
            eta_dot: &mut [f64],
            m_theta: &mut [f64],
            lambda: &mut [f64],
            va: &mut [f64],
        ) {
            self.$model(14, &[x], &mut [eta_dot, m_theta, lambda, va])
        }
        fn xdot_and_jacobians(
            &self,
            x: &[f64],
            n: &[f64],
            xdot: &mut [f64],
            dfdx: &mut [f64],
            dfdn: &mut [f64],
        ) {
            self.$model(15, &[x, n], &mut [xdot, dfdx, dfdn])
        }
        fn thrust(&self, k: usize, n: f64, va: f64) -> f64 {
            let mut o = [f64::NAN; 1];
            self.$thruster(16, k, n, va, &mut o);
            o[0]
        }
        fn torque(&self, k: usize, n: f64, va: f64) -> f64 {
            let mut o = [f64::NAN; 1];
            self.$thruster(17, k, n, va, &mut o);
            o[0]
        }
        fn dthrust(&self, k: usize, n: f64, va: f64) -> (f64, f64) {
            let mut o = [f64::NAN; 2];
            self.$thruster(18, k, n, va, &mut o);
            (o[0], o[1])
        }
        fn thrust_and_dthrust(&self, k: usize, n: f64, va: f64) -> (f64, f64, f64) {
            let mut o = [f64::NAN; 3];
            self.$thruster(19, k, n, va, &mut o);
            (o[0], o[1], o[2])
        }
    };
}
// @generated end
