//! The validated vehicle model: plain data, SI units, body frame x forward, y starboard,
//! z down, origin at the body-frame origin CO.
//!
//! A [`Model`] is what every later stage consumes (code generation, interpretation,
//! verification). It is produced only by [`crate::load`] / [`crate::parse_str`], which
//! guarantee the invariants listed on each field.

// Every model's type, with `ThrustModel` and what the models share (the registry's models
// need no line here).
pub use crate::thrust::*;
use std::path::PathBuf;

/// One rigid-body degree of freedom, in Fossen's order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Dof {
    /// Translation along body x (forward); velocity u, m/s; force X, N.
    Surge,
    /// Translation along body y (starboard); velocity v, m/s; force Y, N.
    Sway,
    /// Translation along body z (down); velocity w, m/s; force Z, N; position z, m.
    Heave,
    /// Rotation about body x; rate p, rad/s; moment K, N·m; angle φ, rad.
    Roll,
    /// Rotation about body y; rate q, rad/s; moment M, N·m; angle θ, rad.
    Pitch,
    /// Rotation about body z; rate r, rad/s; moment N, N·m; angle ψ, rad.
    Yaw,
}

/// SNAME force/moment letters, indexed by [`Dof::index`].
pub const FORCE_LETTERS: [&str; 6] = ["X", "Y", "Z", "K", "M", "N"];
/// SNAME body velocity letters, indexed by [`Dof::index`].
pub const VELOCITY_LETTERS: [&str; 6] = ["u", "v", "w", "p", "q", "r"];
/// Inertial position / Euler angle names, indexed by [`Dof::index`].
pub const POSITION_NAMES: [&str; 6] = ["x", "y", "z", "phi", "theta", "psi"];
/// Spec names of the DOFs, indexed by [`Dof::index`].
pub const DOF_NAMES: [&str; 6] = ["surge", "sway", "heave", "roll", "pitch", "yaw"];

impl Dof {
    /// All six, in Fossen's order.
    pub const ALL: [Dof; 6] = [
        Dof::Surge,
        Dof::Sway,
        Dof::Heave,
        Dof::Roll,
        Dof::Pitch,
        Dof::Yaw,
    ];

    /// Index in Fossen's 6-DOF ordering: surge 0, sway 1, heave 2, roll 3, pitch 4, yaw 5.
    pub fn index(self) -> usize {
        self as usize
    }
    /// The spec name (`"surge"`, …).
    pub fn name(self) -> &'static str {
        DOF_NAMES[self.index()]
    }
    /// The position / attitude state name (`"x"`, `"z"`, `"theta"`, …).
    pub fn position_name(self) -> &'static str {
        POSITION_NAMES[self.index()]
    }
    /// The body velocity state name (`"u"`, `"w"`, `"q"`, …).
    pub fn velocity_name(self) -> &'static str {
        VELOCITY_LETTERS[self.index()]
    }
    /// The SNAME force letter (`"X"`, `"Z"`, `"M"`, …).
    pub fn force_letter(self) -> &'static str {
        FORCE_LETTERS[self.index()]
    }
    /// Rotational DOF (roll, pitch, yaw)?
    pub fn is_rotational(self) -> bool {
        self.index() >= 3
    }
    /// Parse a spec name.
    pub fn from_name(s: &str) -> Option<Dof> {
        DOF_NAMES.iter().position(|n| *n == s).map(|i| Dof::ALL[i])
    }
}

/// Environment constants.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// Water density ρ, kg/m³ (> 0).
    pub water_density: f64,
    /// Gravitational acceleration g, m/s² (> 0).
    pub gravity: f64,
}

/// Rigid-body and restoring data.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBody {
    /// Mass m, kg (> 0).
    pub mass: f64,
    /// Inertia tensor about the body-frame origin CO, kg·m², symmetric, rows/cols x, y, z
    /// (the paper's I_yy enters M₃₃ = I_yy − M_q̇ directly, so it is about CO).
    /// Diagonal entries of modelled rotational DOFs are > 0.
    pub inertia: [[f64; 3]; 3],
    /// Centre of gravity r_g = (x_g, y_g, z_g) in the body frame, m.
    pub center_of_gravity: [f64; 3],
    /// Centre of buoyancy r_b = (x_b, y_b, z_b) in the body frame, m.
    pub center_of_buoyancy: [f64; 3],
    /// Weight W, N (> 0).
    pub weight: f64,
    /// Buoyancy B, N (> 0).
    pub buoyancy: f64,
}

/// How the Coriolis–centripetal matrix of the added mass is formed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CoriolisModel {
    /// Fossen's general C_A(ν) from the full (symmetric) added-mass matrix. Default.
    #[default]
    Full,
    /// C_A(ν) from the diagonal of M_A only. In 3 DOF (surge, heave, pitch) this reproduces
    /// the paper's Eq. 5 exactly: it drops the −Z_q̇ q² surge term and +Z_q̇ u q pitch term.
    PaperEq5,
}

/// Model options.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Options {
    /// How the added-mass Coriolis–centripetal matrix C_A(ν) is formed (full by default).
    pub coriolis: CoriolisModel,
}

/// One thruster.
#[derive(Clone, PartialEq)]
pub struct Thruster {
    /// Unique name (a Rust identifier: `[a-z_][a-z0-9_]*`).
    pub name: String,
    /// Position r of the propeller in the body frame, m.
    pub position: [f64; 3],
    /// Unit vector e: direction of the force on the vehicle for positive thrust, body frame.
    pub direction: [f64; 3],
    /// How thrust and torque follow from the propeller speed and the inflow.
    pub model: ThrustModel,
    /// Optional speed limit |n| ≤ max_speed, rev/s (> 0). A table thruster without one gets
    /// the larger end of its tabulated speeds (the table holds its end values beyond).
    pub max_speed: Option<f64>,
    /// Optional first-order motor lag ṅ = (n_cmd − n)/T_m: the time constant T_m, s (> 0).
    /// With it the thruster's speed n is a state of the model (named `n_<name>`, after the
    /// DOF states) and the model's speed input for this thruster is the command n_cmd.
    pub motor_time_constant: Option<f64>,
}

impl Thruster {
    /// The four-quadrant model's diameter and propeller, if that is the model.
    pub fn four_quadrant(&self) -> Option<&FourQuadrant> {
        match &self.model {
            ThrustModel::FourQuadrant(f) => Some(f),
            _ => None,
        }
    }
}

/// The `Debug` form is the input of `codegen::fingerprint`: a four-quadrant thruster prints
/// the fields it had before thrust models were an extension point (`diameter`, `propeller`),
/// so the fingerprints of existing specs, and the generated code that embeds them, are
/// unchanged; other models print `model`.
impl std::fmt::Debug for Thruster {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut s = f.debug_struct("Thruster");
        s.field("name", &self.name)
            .field("position", &self.position)
            .field("direction", &self.direction);
        match &self.model {
            ThrustModel::FourQuadrant(fq) => {
                s.field("diameter", &fq.diameter)
                    .field("propeller", &fq.propeller);
            }
            other => {
                s.field("model", other);
            }
        }
        s.field("max_speed", &self.max_speed);
        // Printed only when given, so the fingerprints of specs without a lag are unchanged.
        if let Some(tm) = &self.motor_time_constant {
            s.field("motor_time_constant", tm);
        }
        s.finish()
    }
}

/// A validated vehicle model.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// Vehicle name (a Rust identifier; used as the generated module name).
    pub name: String,
    /// Spec file the model was read from (`None` for a string).
    pub source: Option<PathBuf>,
    /// Modelled DOFs, sorted in Fossen's order, no duplicates, non-empty.
    pub dofs: Vec<Dof>,
    /// Water density and gravity (SI).
    pub environment: Environment,
    /// Mass, inertia about CO, r_g and r_b (body frame), weight W and buoyancy B (SI units).
    pub rigid_body: RigidBody,
    /// Added-mass hydrodynamic derivatives in SNAME notation, 6×6 in Fossen's order:
    /// `added_mass[i][j]` is the derivative of force i with respect to the acceleration of
    /// velocity j (e.g. `[0][0]` = X_u̇, `[2][4]` = Z_q̇, `[4][2]` = M_ẇ). The added-mass
    /// matrix is M_A = −added_mass (Fossen's sign).
    pub added_mass: [[f64; 6]; 6],
    /// Linear damping derivatives, SNAME: `linear_damping[i][j]` is the derivative of force i
    /// with respect to velocity j (`[0][0]` = X_u, `[2][4]` = Z_q). Hydrodynamic force
    /// `τ_i = Σ_j linear_damping[i][j] ν_j`, so negative values damp.
    pub linear_damping: [[f64; 6]; 6],
    /// Quadratic damping derivatives, SNAME: `quadratic_damping[i][j]` multiplies |ν_j| ν_j
    /// in force i (`[0][0]` = X_{|u|u}, spelled `X_uu` in a spec).
    pub quadratic_damping: [[f64; 6]; 6],
    /// Thrusters, in spec order (non-empty, unique names).
    pub thrusters: Vec<Thruster>,
    /// Modelling options.
    pub options: Options,
}

/// Name of the speed state of a thruster with a motor lag: `n_<thruster>`.
pub fn speed_state_name(thruster: &str) -> String {
    format!("n_{thruster}")
}

/// SNAME name of an added-mass derivative: `added_mass_name(2, 4) == "Z_qdot"`.
pub fn added_mass_name(force: usize, vel: usize) -> String {
    format!("{}_{}dot", FORCE_LETTERS[force], VELOCITY_LETTERS[vel])
}
/// SNAME name of a linear damping derivative: `linear_damping_name(4, 4) == "M_q"`.
pub fn linear_damping_name(force: usize, vel: usize) -> String {
    format!("{}_{}", FORCE_LETTERS[force], VELOCITY_LETTERS[vel])
}
/// SNAME name of a quadratic damping derivative (X_{|u|u} spelled `X_uu`).
pub fn quadratic_damping_name(force: usize, vel: usize) -> String {
    format!(
        "{}_{}{}",
        FORCE_LETTERS[force], VELOCITY_LETTERS[vel], VELOCITY_LETTERS[vel]
    )
}

impl Model {
    /// Number of modelled DOFs.
    pub fn n_dof(&self) -> usize {
        self.dofs.len()
    }

    /// Full 6×6 rigid-body mass matrix about CO (Fossen Eq. 3.44):
    /// M_RB = [[m I, −m S(r_g)], [m S(r_g), I_o]].
    pub fn rigid_body_mass_matrix(&self) -> [[f64; 6]; 6] {
        let rb = &self.rigid_body;
        let m = rb.mass;
        let [xg, yg, zg] = rb.center_of_gravity;
        // S(r) = [[0, −z, y], [z, 0, −x], [−y, x, 0]]
        let s = [[0.0, -zg, yg], [zg, 0.0, -xg], [-yg, xg, 0.0]];
        let mut out = [[0.0; 6]; 6];
        for i in 0..3 {
            out[i][i] = m;
            for j in 0..3 {
                out[i][j + 3] = -m * s[i][j];
                out[i + 3][j] = m * s[i][j];
                out[i + 3][j + 3] = rb.inertia[i][j];
            }
        }
        out
    }

    /// Full 6×6 added-mass matrix M_A = −added_mass.
    pub fn added_mass_matrix(&self) -> [[f64; 6]; 6] {
        let mut out = [[0.0; 6]; 6];
        for (i, row) in self.added_mass.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                out[i][j] = -v;
            }
        }
        out
    }

    /// M = M_RB + M_A restricted to the modelled DOFs (rows and columns in `dofs` order);
    /// for the testbed this is the paper's Eq. 4.
    pub fn mass_matrix(&self) -> nalgebra::DMatrix<f64> {
        let rb = self.rigid_body_mass_matrix();
        let ma = self.added_mass_matrix();
        let n = self.n_dof();
        nalgebra::DMatrix::from_fn(n, n, |i, j| {
            let (a, b) = (self.dofs[i].index(), self.dofs[j].index());
            rb[a][b] + ma[a][b]
        })
    }

    /// Generalized force per unit thrust of every thruster: the 6×n_thrusters matrix whose
    /// column k is [e_k; r_k × e_k].
    pub fn configuration_matrix_full(&self) -> Vec<[f64; 6]> {
        self.thrusters
            .iter()
            .map(|t| {
                let [x, y, z] = t.position;
                let [ex, ey, ez] = t.direction;
                [
                    ex,
                    ey,
                    ez,
                    y * ez - z * ey,
                    z * ex - x * ez,
                    x * ey - y * ex,
                ]
            })
            .collect()
    }

    /// Thruster configuration matrix B (rows = modelled DOFs, columns = thrusters), so that
    /// τ = B T; for the testbed this is the paper's Eq. 8.
    pub fn configuration_matrix(&self) -> nalgebra::DMatrix<f64> {
        let cols = self.configuration_matrix_full();
        nalgebra::DMatrix::from_fn(self.n_dof(), self.thrusters.len(), |i, k| {
            cols[k][self.dofs[i].index()]
        })
    }

    /// Names of the state vector x = [η; ν; n_lag] in order, e.g.
    /// `["x","z","theta","u","w","q"]`; thrusters with a motor lag add `n_<thruster>` (spec
    /// order) after the velocities.
    pub fn state_names(&self) -> Vec<String> {
        self.dofs
            .iter()
            .map(|d| d.position_name().to_string())
            .chain(self.dofs.iter().map(|d| d.velocity_name().to_string()))
            .chain(
                self.lagged_thrusters()
                    .map(|k| speed_state_name(&self.thrusters[k].name)),
            )
            .collect()
    }

    /// Number of states ns = 2·nd + (number of thrusters with a motor lag).
    pub fn n_states(&self) -> usize {
        2 * self.n_dof() + self.lagged_thrusters().count()
    }

    /// Indices of the thrusters with a motor lag (`motor_time_constant`), in spec order.
    pub fn lagged_thrusters(&self) -> impl Iterator<Item = usize> + '_ {
        self.thrusters
            .iter()
            .enumerate()
            .filter(|(_, t)| t.motor_time_constant.is_some())
            .map(|(k, _)| k)
    }
}
