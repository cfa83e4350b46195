//! Non-fatal findings about a valid model, in two kinds: [`warnings()`], values that are
//! physically legal but usually a mistake (a unit, a sign, a missing term: `fathom check
//! --deny-warnings` fails on them), and [`notes()`], facts the user should know when reading
//! results (a net buoyancy, couplings the DOF restriction drops), which no gate fails on.

use crate::model::*;

/// Relative mismatch |W − m g| / (m g) above which a warning is given.
pub const WEIGHT_MISMATCH: f64 = 0.01;

/// Factor by which m·g and the buoyancy B = ρ g ∇ may differ before a warning says the mass
/// (or the displaced volume) is probably in the wrong unit: a vehicle is near neutral, so
/// m ≈ ρ ∇ within a few per cent; a mass in grams is off by 1000.
pub const MASS_BUOYANCY_RATIO: f64 = 2.0;

/// The probable mistakes, one sentence each, in a fixed order.
pub fn warnings(model: &Model) -> Vec<String> {
    findings(model).0
}

/// The informational findings, one sentence each, in a fixed order.
pub fn notes(model: &Model) -> Vec<String> {
    findings(model).1
}

/// (warnings, notes).
fn findings(model: &Model) -> (Vec<String>, Vec<String>) {
    let (mut out, mut info) = (Vec::new(), Vec::new());
    restoring(model, &mut out, &mut info);
    dropped_coupling(model, &mut info);
    coefficient_signs(model, &mut out, &mut info);
    actuation(model, &mut out);
    thruster_reach(model, &mut out);
    thrusters_on_unmodelled_dofs(model, &mut out);
    propellers(model, &mut out);
    (out, info)
}

/// Weight, mass and buoyancy; the centres of gravity and buoyancy (the net buoyancy and a
/// static trim moment are notes).
fn restoring(model: &Model, out: &mut Vec<String>, info: &mut Vec<String>) {
    let rb = &model.rigid_body;
    let g = model.environment.gravity;
    let mg = rb.mass * g;
    let (w, b) = (rb.weight, rb.buoyancy);
    let has = |d: Dof| model.dofs.contains(&d);

    // Weight vs. mass.
    if ((w - mg) / mg).abs() > WEIGHT_MISMATCH {
        out.push(format!(
            "weight W = {w} N differs from m·g = {mg:.3} N by {:.2} % (more than {} %)",
            100.0 * (w - mg) / mg,
            100.0 * WEIGHT_MISMATCH
        ));
    }
    // Mass vs. displaced mass ρ∇ = B / g (a mass in grams, a volume in litres).
    let ratio = mg / b;
    if !(1.0 / MASS_BUOYANCY_RATIO..=MASS_BUOYANCY_RATIO).contains(&ratio) {
        let rho = model.environment.water_density;
        out.push(format!(
            "the mass m = {} kg is not near the displaced mass ρ∇ = B/g = {:.4} kg (∇ = {:.4e} m³ at ρ = {rho} kg/m³):              m·g/B = {ratio:.4e}; is a value in the wrong unit (grams, litres)?",
            rb.mass,
            b / g,
            b / (rho * g),
        ));
    }
    // Net buoyancy.
    let net = b - w;
    if net.abs() > 1e-9 * w.max(b) {
        let (kind, dir) = if net > 0.0 {
            ("positively", "rises")
        } else {
            ("negatively", "sinks")
        };
        info.push(format!(
            "the vehicle is {kind} buoyant: B − W = {net:.3} N (it {dir} when the thrusters stop; a controller must hold this force)"
        ));
    }
    // Metacentric stability: BG = z_g − z_b must be > 0 (CG below CB, z down).
    let [xg, yg, zg] = rb.center_of_gravity;
    let [xb, yb, zb] = rb.center_of_buoyancy;
    if has(Dof::Roll) || has(Dof::Pitch) {
        if zg < zb {
            out.push(format!(
                "the centre of gravity is above the centre of buoyancy (z_g = {zg} m < z_b = {zb} m, z down): \
                 the vehicle is statically unstable in roll and pitch"
            ));
        } else if zg == zb {
            out.push(format!(
                "the centres of gravity and buoyancy are at the same depth (z = {zg} m): no restoring moment in roll or pitch"
            ));
        }
    }
    // Static moments at level attitude: g(η) at φ = θ = 0 has K = −(y_g W − y_b B), M = x_g W − x_b B.
    if has(Dof::Pitch) {
        let m0 = xg * w - xb * b;
        if m0.abs() > 1e-9 * mg {
            info.push(format!(
                "x_g W − x_b B = {m0:.4} N·m: the restoring pitch moment is not zero at θ = 0, the vehicle trims at a non-zero pitch"
            ));
        }
    }
    if has(Dof::Roll) {
        let k0 = yg * w - yb * b;
        if k0.abs() > 1e-9 * mg {
            info.push(format!(
                "y_g W − y_b B = {k0:.4} N·m: the restoring roll moment is not zero at φ = 0, the vehicle lists"
            ));
        }
    }
}

/// Couplings and coefficients of unmodelled DOFs, which the model drops.
fn dropped_coupling(model: &Model, out: &mut Vec<String>) {
    // Coupling to unmodelled DOFs that the restriction drops.
    let m = full_mass_matrix(model);
    for &d in &model.dofs {
        for e in Dof::ALL {
            if model.dofs.contains(&e) {
                continue;
            }
            let c = m[d.index()][e.index()]
                .abs()
                .max(m[e.index()][d.index()].abs());
            if c > 0.0 {
                out.push(format!(
                    "the mass matrix couples modelled {} with unmodelled {} (|M| = {c:.4}); the model drops this coupling",
                    d.name(),
                    e.name()
                ));
            }
        }
    }
    // Coefficients that the modelled DOFs never use.
    let unused = unused_coefficients(model);
    if !unused.is_empty() {
        out.push(format!(
            "coefficients of unmodelled DOFs are ignored: {}",
            unused.join(", ")
        ));
    }
}

/// Damping that adds energy (a note: validation refuses it unless the spec gives the reason),
/// added mass of the wrong sign, none of either.
fn coefficient_signs(model: &Model, out: &mut Vec<String>, info: &mut Vec<String>) {
    // Diagonal damping that adds energy (allowed with a reason, else refused).
    for &d in &model.dofs {
        let i = d.index();
        if model.linear_damping[i][i] > 0.0 {
            info.push(format!(
                "{} = {} > 0 adds energy (SNAME sign: a negative derivative damps)",
                linear_damping_name(i, i),
                model.linear_damping[i][i]
            ));
        }
        if model.quadratic_damping[i][i] > 0.0 {
            info.push(format!(
                "{} = {} > 0 adds energy (SNAME sign: a negative derivative damps)",
                quadratic_damping_name(i, i),
                model.quadratic_damping[i][i]
            ));
        }
    }
    // Added-mass diagonal derivatives are negative in SNAME (X_udot < 0 adds mass).
    for &d in &model.dofs {
        let i = d.index();
        if model.added_mass[i][i] > 0.0 {
            out.push(format!(
                "{} = {} > 0: SNAME added-mass derivatives on the diagonal are negative (X_udot < 0 adds mass); \
                 a positive value removes mass (was M_A's sign given?)",
                added_mass_name(i, i),
                model.added_mass[i][i]
            ));
        }
    }
    if model
        .dofs
        .iter()
        .all(|d| model.added_mass[d.index()][d.index()] == 0.0)
    {
        out.push("no added mass on any modelled DOF (M_A = 0 on the diagonal)".to_string());
    }
    if model.dofs.iter().all(|d| {
        let i = d.index();
        model.linear_damping[i][i] == 0.0 && model.quadratic_damping[i][i] == 0.0
    }) {
        out.push("no damping on any modelled DOF".to_string());
    }
}

/// Factor by which a thruster's distance from the body origin may exceed the vehicle's largest
/// radius of gyration before a warning asks whether its position is in the wrong unit: on a
/// real vehicle the thrusters sit within a few radii of gyration of the origin (the testbed's
/// 2.3, the BlueROV2's 1.3), a position in millimetres puts them a thousand times further.
pub const THRUSTER_REACH: f64 = 10.0;

/// Thrusters far outside the vehicle: |r| against the largest radius of gyration
/// k = √(I_max / m) of the inertia the spec gives.
fn thruster_reach(model: &Model, out: &mut Vec<String>) {
    let rb = &model.rigid_body;
    let i_max = (0..3).map(|i| rb.inertia[i][i]).fold(0.0_f64, f64::max);
    let k = (i_max / rb.mass).sqrt();
    if !(k > 0.0 && k.is_finite()) {
        return;
    }
    for t in &model.thrusters {
        let r = t.position.iter().map(|x| x * x).sum::<f64>().sqrt();
        if r > THRUSTER_REACH * k {
            out.push(format!(
                "thruster `{}` is {r:.4} m from the body origin, {:.0} times the vehicle's largest \
                 radius of gyration k = √(I/m) = {k:.4} m: is its position in the wrong unit \
                 (millimetres)?",
                t.name,
                r / k
            ));
        }
    }
}

/// Can the thrusters produce every generalized force?
fn actuation(model: &Model, out: &mut Vec<String>) {
    // Actuation: can the thrusters produce any generalized force?
    let b = model.configuration_matrix();
    let rank = b.clone().svd(false, false).rank(1e-9 * b.amax().max(1.0));
    if rank < model.n_dof() {
        out.push(format!(
            "the configuration matrix has rank {rank} < {} modelled DOFs: not every generalized force can be produced",
            model.n_dof()
        ));
    }
}

/// Force and moment components of the thrusters in DOFs that the spec does not model: the
/// restricted model drops them, so the real vehicle would also move in those DOFs.
fn thrusters_on_unmodelled_dofs(model: &Model, out: &mut Vec<String>) {
    let cols = model.configuration_matrix_full();
    let mut items = Vec::new();
    for (t, col) in model.thrusters.iter().zip(&cols) {
        let parts: Vec<String> = Dof::ALL
            .iter()
            .filter(|d| !model.dofs.contains(d))
            .filter(|d| col[d.index()].abs() > crate::ZERO_ROW_TOLERANCE)
            .map(|d| {
                let unit = if d.is_rotational() { " m" } else { "" };
                format!("{} {:.4}{unit}", d.force_letter(), col[d.index()])
            })
            .collect();
        if !parts.is_empty() {
            items.push(format!("{} ({})", t.name, parts.join(", ")));
        }
    }
    if !items.is_empty() {
        out.push(format!(
            "thrusters produce force or moment per newton of thrust in DOFs the spec does not model, which the model drops: {}",
            items.join("; ")
        ));
    }
}

/// The findings of each thruster's model (a four-quadrant propeller that cannot reverse, …).
fn propellers(model: &Model, out: &mut Vec<String>) {
    for t in &model.thrusters {
        t.model.warnings(&t.name, out);
    }
}

fn full_mass_matrix(model: &Model) -> [[f64; 6]; 6] {
    let rb = model.rigid_body_mass_matrix();
    let ma = model.added_mass_matrix();
    let mut m = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            m[i][j] = rb[i][j] + ma[i][j];
        }
    }
    m
}

fn unused_coefficients(model: &Model) -> Vec<String> {
    let modelled = |i: usize| model.dofs.iter().any(|d| d.index() == i);
    let mut out = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            if modelled(i) && modelled(j) {
                continue;
            }
            if model.added_mass[i][j] != 0.0 {
                out.push(added_mass_name(i, j));
            }
            if model.linear_damping[i][j] != 0.0 {
                out.push(linear_damping_name(i, j));
            }
            if model.quadratic_damping[i][j] != 0.0 {
                out.push(quadratic_damping_name(i, j));
            }
        }
    }
    out
}
