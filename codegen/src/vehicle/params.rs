//! Model parameters as symbols of the expression graph.
//!
//! Every non-zero numeric entry of the rigid body, restoring, added-mass and damping data of a
//! spec becomes a named parameter symbol (`m`, `I_yy`, `z_g`, `W`, `B`, `X_udot`, `Z_ww`, …);
//! zero entries are the constant 0 and fold away. Emitted code keeps the symbols either baked
//! in as constants or in a runtime `Params` struct (for parameter-uncertainty studies).
//! Thruster geometry, propeller coefficients, ρ and g are always constants.

use crate::emit::Param;
use crate::expr::{Graph, Id};
use model_spec::{added_mass_name, linear_damping_name, quadratic_damping_name, Model};

/// The parameter symbols of one model, with nominal values.
pub struct ParamSet {
    /// In a fixed, documented order: rigid body, restoring, added mass, damping.
    pub params: Vec<Param>,
}

impl ParamSet {
    /// A parameter symbol for a non-zero value, else the constant 0.
    fn add(&mut self, g: &mut Graph, name: &str, value: f64, doc: &str) -> Id {
        if value == 0.0 {
            return g.constant(0.0);
        }
        let symbol = g.symbol(name);
        self.params.push(Param {
            name: name.to_string(),
            symbol,
            nominal: value,
            doc: format!("`{name}`: {doc} Nominal {value}."),
        });
        symbol
    }
}

impl ParamSet {
    /// A 6×6 matrix of SNAME derivatives, entry (i, j) named `name(i, j)`.
    fn add_matrix(
        &mut self,
        g: &mut Graph,
        values: &[[f64; 6]; 6],
        name: fn(usize, usize) -> String,
        doc: &str,
    ) -> [[Id; 6]; 6] {
        let mut out = [[g.constant(0.0); 6]; 6];
        for (i, row) in values.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                out[i][j] = self.add(g, &name(i, j), v, doc);
            }
        }
        out
    }
}

/// Symbolic model data: every entry is a graph node (a parameter symbol or a constant).
pub struct SymbolicData {
    /// Mass m, kg.
    pub mass: Id,
    /// Inertia about CO, 3×3.
    pub inertia: [[Id; 3]; 3],
    /// Centre of gravity r_g in the body frame, m.
    pub r_g: [Id; 3],
    /// Centre of buoyancy r_b in the body frame, m.
    pub r_b: [Id; 3],
    /// Weight W, N.
    pub weight: Id,
    /// Buoyancy B, N.
    pub buoyancy: Id,
    /// SNAME added-mass derivatives, 6×6 (M_A = −this).
    pub added_mass: [[Id; 6]; 6],
    /// SNAME linear damping derivatives, 6×6.
    pub linear_damping: [[Id; 6]; 6],
    /// SNAME quadratic damping derivatives (coefficient of |ν_j|ν_j), 6×6.
    pub quadratic_damping: [[Id; 6]; 6],
}

/// Create the parameter symbols of `model` in `g`.
pub fn symbolic_data(g: &mut Graph, model: &Model) -> (SymbolicData, ParamSet) {
    let mut ps = ParamSet { params: Vec::new() };
    let rb = &model.rigid_body;
    let mass = ps.add(g, "m", rb.mass, "mass m, kg.");
    let axes = ["x", "y", "z"];
    let mut inertia = [[g.constant(0.0); 3]; 3];
    for i in 0..3 {
        for j in i..3 {
            let name = format!("I_{}{}", axes[i], axes[j]);
            let doc = format!("inertia {name} about the body origin, kg·m².");
            let id = ps.add(g, &name, rb.inertia[i][j], &doc);
            inertia[i][j] = id;
            inertia[j][i] = id;
        }
    }
    let mut r_g = [g.constant(0.0); 3];
    let mut r_b = [g.constant(0.0); 3];
    for i in 0..3 {
        r_g[i] = ps.add(
            g,
            &format!("{}_g", axes[i]),
            rb.center_of_gravity[i],
            "centre of gravity, body frame, m.",
        );
    }
    for i in 0..3 {
        r_b[i] = ps.add(
            g,
            &format!("{}_b", axes[i]),
            rb.center_of_buoyancy[i],
            "centre of buoyancy, body frame, m.",
        );
    }
    let weight = ps.add(g, "W", rb.weight, "weight W, N.");
    let buoyancy = ps.add(g, "B", rb.buoyancy, "buoyancy B, N.");
    let added_mass = ps.add_matrix(
        g,
        &model.added_mass,
        added_mass_name,
        "added-mass derivative (SNAME; M_A = −derivative), kg, kg·m or kg·m².",
    );
    let linear_damping = ps.add_matrix(
        g,
        &model.linear_damping,
        linear_damping_name,
        "linear damping derivative (SNAME; force = derivative × velocity).",
    );
    let quadratic_damping = ps.add_matrix(
        g,
        &model.quadratic_damping,
        quadratic_damping_name,
        "quadratic damping derivative (SNAME; force = derivative × |ν|ν).",
    );
    (
        SymbolicData {
            mass,
            inertia,
            r_g,
            r_b,
            weight,
            buoyancy,
            added_mass,
            linear_damping,
            quadratic_damping,
        },
        ps,
    )
}
