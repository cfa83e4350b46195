//! From the spec as written ([`RawSpec`]) to a validated [`Model`]: every number finite,
//! required quantities positive, names Rust identifiers, thruster directions unit vectors,
//! propeller data consistent; then the physics checks on the assembled model: the mass
//! matrix M = M_RB + M_A of the modelled DOFs symmetric and positive definite, and every
//! modelled DOF acted on by some thruster.

use crate::coefficients::{parse_added_mass_key, parse_damping_key, DampingKey};
use crate::error::{ErrorKind, Source, SpecError};
use crate::fields::{finite, positive, square, vec3};
use crate::limits::{MAX_NAME_LEN, MAX_THRUSTERS};
use crate::model::*;
use crate::names::check_identifier;
use crate::raw::*;
use std::collections::HashMap;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

/// Tolerance on |e| − 1 for thruster directions.
pub const UNIT_VECTOR_TOLERANCE: f64 = 1e-6;
/// Relative tolerance of the symmetry checks: |A_ij − A_ji| ≤ tol · max_kl |A_kl|.
pub const SYMMETRY_TOLERANCE: f64 = 1e-9;
/// A configuration-matrix row whose entries are all below this (N per N of thrust, or m for
/// moments) counts as zero: no thruster acts on that DOF.
pub const ZERO_ROW_TOLERANCE: f64 = 1e-9;

/// Relative difference |X_ij − X_ji| / max(|X_ij|, |X_ji|) up to which an asymmetric pair of
/// added-mass derivatives is taken for rounding of one matrix (published tables round each
/// entry on its own: 10.774 against 10.775 is 9.3e-5) and symmetrized to its mean, with a
/// note that gives both values; a larger difference is refused.
pub const ADDED_MASS_SYMMETRIZE_TOLERANCE: f64 = 1e-3;

/// Where an entry of a 6×6 derivative table was written: (field path, span).
type EntrySpans = HashMap<(usize, usize), (String, Range<usize>)>;

/// Build and validate the model. `base_dir` resolves `propeller_file` references. `notes`
/// receives what validation changed (an added-mass pair symmetrized within
/// [`ADDED_MASS_SYMMETRIZE_TOLERANCE`]), one sentence each.
pub(crate) fn build(
    raw: &RawSpec,
    src: &Source<'_>,
    base_dir: &Path,
    notes: &mut Vec<String>,
) -> Result<Model, SpecError> {
    name_length(src, &raw.name, "name")?;
    check_identifier(raw.name.get_ref())
        .map_err(|m| src.error(ErrorKind::BadName, raw.name.span(), "name", m))?;

    let (dofs, dof_spans) = dofs(raw, src)?;
    let environment = environment(raw, src)?;
    let (rigid_body, inertia_at) = rigid_body(&raw.rigid_body, src, &dofs)?;
    let (mut added_mass, am_spans) = added_mass(raw.added_mass.as_ref(), src)?;
    symmetrize_added_mass(&mut added_mass, &dofs, notes);
    let (linear_damping, quadratic_damping) = damping(raw, src, &dofs)?;
    let options = options(raw.options.as_ref());
    let thrusters = thrusters(&raw.thruster, src, base_dir)?;

    let model = Model {
        name: raw.name.get_ref().clone(),
        source: None,
        dofs,
        environment,
        rigid_body,
        added_mass,
        linear_damping,
        quadratic_damping,
        thrusters,
        options,
    };
    crate::derived::check(&model, raw, src)?;
    check_mass_matrix(&model, src, raw, inertia_at, &am_spans)?;
    check_controllability(&model, src, &dof_spans)?;
    Ok(model)
}

/// Replace each pair of off-diagonal added-mass derivatives of modelled DOFs that differ by
/// at most [`ADDED_MASS_SYMMETRIZE_TOLERANCE`] (relative) by its mean, noting both values.
fn symmetrize_added_mass(a: &mut [[f64; 6]; 6], dofs: &[Dof], notes: &mut Vec<String>) {
    for (k, di) in dofs.iter().enumerate() {
        for dj in &dofs[..k] {
            let (i, j) = (di.index(), dj.index());
            let (x, y) = (a[i][j], a[j][i]);
            let big = x.abs().max(y.abs());
            if x != y && (x - y).abs() <= ADDED_MASS_SYMMETRIZE_TOLERANCE * big {
                let mean = 0.5 * (x + y);
                a[i][j] = mean;
                a[j][i] = mean;
                // The mean to 9 decimals, trailing zeros dropped (the value kept is exact).
                let shown = format!("{mean:.9}");
                let shown = shown.trim_end_matches('0').trim_end_matches('.');
                notes.push(format!(
                    "added mass {} = {x} and {} = {y} differ by {:.2e} (relative, within {}): \
                     taken as rounding of a symmetric M_A and symmetrized to {shown}",
                    crate::model::added_mass_name(i, j),
                    crate::model::added_mass_name(j, i),
                    (x - y).abs() / big,
                    ADDED_MASS_SYMMETRIZE_TOLERANCE
                ));
            }
        }
    }
}

/// Where each DOF was listed: (field path, span).
type DofSpans = HashMap<Dof, (String, Range<usize>)>;

fn dofs(raw: &RawSpec, src: &Source<'_>) -> Result<(Vec<Dof>, DofSpans), SpecError> {
    let list = raw.dofs.get_ref();
    if list.is_empty() {
        return Err(src.error(
            ErrorKind::Empty,
            raw.dofs.span(),
            "dofs",
            "no DOFs: list at least one of surge, sway, heave, roll, pitch, yaw",
        ));
    }
    let mut spans = HashMap::new();
    for (i, d) in list.iter().enumerate() {
        let field = format!("dofs[{i}]");
        let Some(dof) = Dof::from_name(d.get_ref()) else {
            return Err(src.error(
                ErrorKind::InvalidValue,
                d.span(),
                field,
                format!(
                    "unknown DOF `{}`: expected one of {}",
                    d.get_ref(),
                    DOF_NAMES.join(", ")
                ),
            ));
        };
        if spans.contains_key(&dof) {
            return Err(src.error(
                ErrorKind::DuplicateName,
                d.span(),
                field,
                format!("DOF `{}` is listed twice", dof.name()),
            ));
        }
        spans.insert(dof, (field, d.span()));
    }
    let mut dofs: Vec<Dof> = spans.keys().copied().collect();
    dofs.sort();
    Ok((dofs, spans))
}

fn environment(raw: &RawSpec, src: &Source<'_>) -> Result<Environment, SpecError> {
    let mut env = Environment {
        water_density: 1025.0,
        gravity: 9.81,
    };
    if let Some(e) = &raw.environment {
        let e = e.get_ref();
        if let Some(rho) = &e.water_density {
            env.water_density = positive(
                src,
                rho,
                "environment.water_density",
                "the water density ρ (kg/m³)",
            )?;
        }
        if let Some(g) = &e.gravity {
            env.gravity = positive(
                src,
                g,
                "environment.gravity",
                "the gravitational acceleration g (m/s²)",
            )?;
        }
    }
    Ok(env)
}

/// The rigid body, and the span to blame for a rigid-body mass matrix that is not positive
/// definite (the inertia entry).
fn rigid_body(
    rb: &Spanned<RawRigidBody>,
    src: &Source<'_>,
    dofs: &[Dof],
) -> Result<(RigidBody, (String, Range<usize>)), SpecError> {
    let r = rb.get_ref();
    let mass = positive(src, &r.mass, "rigid_body.mass", "the mass m (kg)")?;
    let (inertia, inertia_at) = match (&r.inertia, &r.inertia_matrix) {
        (Some(_), Some(m)) => {
            return Err(src.error(
                ErrorKind::Conflict,
                m.span(),
                "rigid_body.inertia_matrix",
                "give either `inertia = { I_xx = …, … }` or `inertia_matrix = [[…], […], […]]`, not both",
            ))
        }
        (None, None) => {
            return Err(src.error(
                ErrorKind::MissingField,
                rb.span(),
                "rigid_body.inertia",
                "missing the inertia: give `inertia = { I_yy = … }` (moments/products about the body origin, kg·m²) or `inertia_matrix = [[…], […], […]]`",
            ))
        }
        (Some(i), None) => (keyed_inertia(i, src, dofs)?, ("rigid_body.inertia".to_string(), i.span())),
        (None, Some(m)) => (inertia_matrix(m, src)?, ("rigid_body.inertia_matrix".to_string(), m.span())),
    };
    let center_of_gravity = vec3(src, &r.center_of_gravity, "rigid_body.center_of_gravity")?;
    let center_of_buoyancy = vec3(src, &r.center_of_buoyancy, "rigid_body.center_of_buoyancy")?;
    let weight = positive(src, &r.weight, "rigid_body.weight", "the weight W (N)")?;
    let buoyancy = positive(
        src,
        &r.buoyancy,
        "rigid_body.buoyancy",
        "the buoyancy B (N)",
    )?;
    Ok((
        RigidBody {
            mass,
            inertia,
            center_of_gravity,
            center_of_buoyancy,
            weight,
            buoyancy,
        },
        inertia_at,
    ))
}

/// I_o = [[I_xx, −I_xy, −I_xz], [−I_xy, I_yy, −I_yz], [−I_xz, −I_yz, I_zz]] (Fossen 3.34,
/// products of inertia I_xy = ∫ x y dm).
fn keyed_inertia(
    i: &Spanned<RawInertia>,
    src: &Source<'_>,
    dofs: &[Dof],
) -> Result<[[f64; 3]; 3], SpecError> {
    let raw = i.get_ref();
    let get = |v: &Option<Spanned<f64>>, key: &str| -> Result<f64, SpecError> {
        match v {
            Some(x) => finite(src, x, &format!("rigid_body.inertia.{key}")),
            None => Ok(0.0),
        }
    };
    let (ixx, iyy, izz) = (
        get(&raw.i_xx, "I_xx")?,
        get(&raw.i_yy, "I_yy")?,
        get(&raw.i_zz, "I_zz")?,
    );
    let (ixy, ixz, iyz) = (
        get(&raw.i_xy, "I_xy")?,
        get(&raw.i_xz, "I_xz")?,
        get(&raw.i_yz, "I_yz")?,
    );
    let diag = [
        (Dof::Roll, &raw.i_xx, "I_xx", ixx),
        (Dof::Pitch, &raw.i_yy, "I_yy", iyy),
        (Dof::Yaw, &raw.i_zz, "I_zz", izz),
    ];
    for (dof, v, key, x) in diag {
        if !dofs.contains(&dof) {
            continue;
        }
        let field = format!("rigid_body.inertia.{key}");
        match v {
            None => {
                return Err(src.error(
                    ErrorKind::MissingField,
                    i.span(),
                    field,
                    format!("{} is modelled, so its moment of inertia `{key}` (kg·m², about the body origin) is required", dof.name()),
                ))
            }
            Some(s) if x <= 0.0 => {
                return Err(src.error(
                    ErrorKind::NonPositive,
                    s.span(),
                    field,
                    format!("the moment of inertia `{key}` of the modelled DOF {} must be > 0, got {x}", dof.name()),
                ))
            }
            Some(_) => {}
        }
    }
    Ok([[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]])
}

fn inertia_matrix(m: &Matrix, src: &Source<'_>) -> Result<[[f64; 3]; 3], SpecError> {
    let field = "rigid_body.inertia_matrix";
    let v = square(src, m, field, 3)?;
    let mut out = [[0.0; 3]; 3];
    for (row, vals) in out.iter_mut().zip(&v) {
        row.copy_from_slice(vals);
    }
    let scale = out.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
    for (i, j) in [(1, 0), (2, 0), (2, 1)] {
        if (out[i][j] - out[j][i]).abs() > SYMMETRY_TOLERANCE * scale {
            let at = m.get_ref()[i].get_ref()[j].span();
            return Err(src.error(
                ErrorKind::InertiaNotSymmetric,
                at,
                format!("{field}[{i}][{j}]"),
                format!(
                    "the inertia tensor must be symmetric: [{i}][{j}] = {} but [{j}][{i}] = {}",
                    out[i][j], out[j][i]
                ),
            ));
        }
    }
    let mat = nalgebra::Matrix3::from_fn(|i, j| out[i][j]);
    if nalgebra::Cholesky::new(mat).is_none() {
        let eig = nalgebra::SymmetricEigen::new(mat).eigenvalues;
        return Err(src.error(
            ErrorKind::InertiaNotPositiveDefinite,
            m.span(),
            field,
            format!(
                "the inertia tensor must be positive definite, its eigenvalues are {} (to give only the modelled moments, use `inertia = {{ I_yy = … }}`)",
                fmt_list(eig.as_slice())
            ),
        ));
    }
    Ok(out)
}

fn added_mass(
    am: Option<&Spanned<RawAddedMass>>,
    src: &Source<'_>,
) -> Result<([[f64; 6]; 6], EntrySpans), SpecError> {
    let mut out = [[0.0; 6]; 6];
    let mut spans = EntrySpans::new();
    let Some(am) = am else {
        return Ok((out, spans));
    };
    let raw = am.get_ref();
    if let Some((key, matrix)) = &raw.matrix {
        if let Some((first, _)) = raw.derivatives.first() {
            return Err(src.error(
                ErrorKind::Conflict,
                key.span(),
                "added_mass.matrix",
                format!(
                    "give either SNAME derivatives (such as `{}`) or `matrix`, not both",
                    first.get_ref()
                ),
            ));
        }
        let field = "added_mass.matrix";
        let v = square(src, matrix, field, 6)?;
        for i in 0..6 {
            for j in 0..6 {
                // `matrix` is M_A (Fossen's sign): the derivative is its negative.
                out[i][j] = -v[i][j];
                let at = matrix.get_ref()[i].get_ref()[j].span();
                spans.insert((i, j), (format!("{field}[{i}][{j}]"), at));
            }
        }
        return Ok((out, spans));
    }
    for (key, value) in &raw.derivatives {
        let field = format!("added_mass.{}", key.get_ref());
        let (i, j) = parse_added_mass_key(key.get_ref())
            .map_err(|m| src.error(ErrorKind::UnknownKey, key.span(), &field, m))?;
        out[i][j] = finite(src, value, &field)?;
        spans.insert((i, j), (field, key.span()));
    }
    Ok((out, spans))
}

type Damping = ([[f64; 6]; 6], [[f64; 6]; 6]);

/// The damping derivatives. A diagonal one of a modelled DOF that is positive (SNAME: a
/// negative one damps) injects energy; it is refused unless `[options]
/// allow_negative_damping` gives the reason (a non-empty string).
fn damping(raw: &RawSpec, src: &Source<'_>, dofs: &[Dof]) -> Result<Damping, SpecError> {
    let allow = raw
        .options
        .as_ref()
        .and_then(|o| o.get_ref().allow_negative_damping.as_ref());
    if let Some(reason) = allow.filter(|r| r.get_ref().trim().is_empty()) {
        return Err(src.error(
            ErrorKind::InvalidValue,
            reason.span(),
            "options.allow_negative_damping",
            "give the reason the damping may inject energy (a non-empty string)",
        ));
    }
    let (mut lin, mut quad) = ([[0.0; 6]; 6], [[0.0; 6]; 6]);
    if let Some(d) = raw.damping.as_ref() {
        for (key, value) in &d.get_ref().0 {
            let name = key.get_ref();
            let field = format!("damping.{name}");
            let k = parse_damping_key(name)
                .map_err(|m| src.error(ErrorKind::UnknownKey, key.span(), &field, m))?;
            let x = finite(src, value, &field)?;
            let (DampingKey::Linear { force, vel } | DampingKey::Quadratic { force, vel }) = k;
            if allow.is_none() && force == vel && x > 0.0 && dofs.iter().any(|d| d.index() == force)
            {
                return Err(src.error(
                    ErrorKind::EnergyInjectingDamping,
                    value.span(),
                    field,
                    format!(
                        "{name} = {x} > 0 injects energy (SNAME sign: a negative derivative \
                         damps; a drag magnitude D = diag(...) is written with a minus sign). If \
                         the vehicle really has negative damping there, say why in [options] \
                         allow_negative_damping = \"...\""
                    ),
                ));
            }
            match k {
                DampingKey::Linear { .. } => lin[force][vel] = x,
                DampingKey::Quadratic { .. } => quad[force][vel] = x,
            }
        }
    }
    Ok((lin, quad))
}

fn options(o: Option<&Spanned<RawOptions>>) -> Options {
    let coriolis = o
        .and_then(|o| o.get_ref().coriolis.as_ref())
        .map(|c| *c.get_ref());
    Options {
        coriolis: match coriolis {
            None | Some(RawCoriolis::Full) => CoriolisModel::Full,
            Some(RawCoriolis::PaperEq5) => CoriolisModel::PaperEq5,
        },
    }
}

fn thrusters(
    list: &Spanned<Vec<Spanned<RawThruster>>>,
    src: &Source<'_>,
    base_dir: &Path,
) -> Result<Vec<Thruster>, SpecError> {
    if list.get_ref().is_empty() {
        return Err(src.error(
            ErrorKind::Empty,
            list.span(),
            "thruster",
            "no thrusters: add at least one `[[thruster]]` table",
        ));
    }
    let count = list.get_ref().len();
    if count > MAX_THRUSTERS {
        return Err(src.error(
            ErrorKind::LimitExceeded,
            list.span(),
            "thruster",
            format!("{count} thrusters, the limit is {MAX_THRUSTERS}"),
        ));
    }
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = Vec::with_capacity(list.get_ref().len());
    for (k, t) in list.get_ref().iter().enumerate() {
        let prefix = format!("thruster[{k}]");
        let r = t.get_ref();
        let name = r.name.get_ref();
        name_length(src, &r.name, &format!("{prefix}.name"))?;
        check_identifier(name).map_err(|m| {
            src.error(
                ErrorKind::BadName,
                r.name.span(),
                format!("{prefix}.name"),
                m,
            )
        })?;
        if let Some(first) = seen.get(name) {
            return Err(src.error(
                ErrorKind::DuplicateName,
                r.name.span(),
                format!("{prefix}.name"),
                format!("thruster name `{name}` is already used by thruster[{first}]"),
            ));
        }
        seen.insert(name.clone(), k);
        let position = vec3(src, &r.position, &format!("{prefix}.position"))?;
        let direction = vec3(src, &r.direction, &format!("{prefix}.direction"))?;
        let norm = direction.iter().map(|x| x * x).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > UNIT_VECTOR_TOLERANCE {
            let hint = if norm > 0.0 {
                format!(
                    "; normalised it would be {}",
                    fmt_list(&direction.map(|x| x / norm))
                )
            } else {
                String::new()
            };
            return Err(src.error(
                ErrorKind::NotUnitVector,
                r.direction.span(),
                format!("{prefix}.direction"),
                format!("the thrust direction must be a unit vector (|e| = 1 ± {UNIT_VECTOR_TOLERANCE:e}), its norm is {norm}{hint}"),
            ));
        }
        let keys = crate::thrust::ThrusterKeys {
            name: &r.name,
            diameter: r.diameter.as_ref(),
            propeller_file: r.propeller_file.as_ref(),
            propeller: r.propeller.as_ref(),
            model: r.model.as_ref(),
        };
        let (model, default_max) =
            crate::thrust::thrust_model(src, &keys, t.span(), &prefix, base_dir)?;
        let max_speed = match &r.max_speed {
            Some(s) => Some(positive(
                src,
                s,
                &format!("{prefix}.max_speed"),
                "the speed limit (rev/s)",
            )?),
            None => default_max,
        };
        let motor_time_constant = match &r.motor_time_constant {
            Some(s) => Some(positive(
                src,
                s,
                &format!("{prefix}.motor_time_constant"),
                "the motor time constant T_m (s)",
            )?),
            None => None,
        };
        out.push(Thruster {
            name: name.clone(),
            position,
            direction,
            model,
            max_speed,
            motor_time_constant,
        });
    }
    Ok(out)
}

/// [`ErrorKind::LimitExceeded`] for a name longer than [`MAX_NAME_LEN`] characters.
fn name_length(src: &Source<'_>, name: &Spanned<String>, field: &str) -> Result<(), SpecError> {
    let len = name.get_ref().chars().count();
    if len > MAX_NAME_LEN {
        return Err(src.error(
            ErrorKind::LimitExceeded,
            name.span(),
            field,
            format!("the name has {len} characters, the limit is {MAX_NAME_LEN} (names become Rust identifiers)"),
        ));
    }
    Ok(())
}

/// Restrict a 6×6 matrix to the modelled DOFs.
fn restrict(m: &[[f64; 6]; 6], dofs: &[Dof]) -> nalgebra::DMatrix<f64> {
    nalgebra::DMatrix::from_fn(dofs.len(), dofs.len(), |i, j| {
        m[dofs[i].index()][dofs[j].index()]
    })
}

fn check_mass_matrix(
    model: &Model,
    src: &Source<'_>,
    raw: &RawSpec,
    inertia_at: (String, Range<usize>),
    am_spans: &EntrySpans,
) -> Result<(), SpecError> {
    let dofs = &model.dofs;
    // The rigid-body part first: if it is not PD the inertia (about the origin) is to blame.
    let mrb = restrict(&model.rigid_body_mass_matrix(), dofs);
    if nalgebra::Cholesky::new(mrb.clone()).is_none() {
        let eig = nalgebra::SymmetricEigen::new(mrb).eigenvalues;
        return Err(src.error(
            ErrorKind::MassMatrixNotPositiveDefinite,
            inertia_at.1,
            inertia_at.0,
            format!(
                "the rigid-body mass matrix M_RB of the modelled DOFs is not positive definite (eigenvalues {}): \
                 the inertia about the body origin must be at least the parallel-axis term m·|r_g|²",
                fmt_list(eig.as_slice())
            ),
        ));
    }
    let m = model.mass_matrix();
    let n = m.nrows();
    let scale = m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let am_header = || match &raw.added_mass {
        Some(a) => ("added_mass".to_string(), a.span()),
        None => ("rigid_body".to_string(), raw.rigid_body.span()),
    };
    for i in 0..n {
        for j in 0..i {
            if (m[(i, j)] - m[(j, i)]).abs() > SYMMETRY_TOLERANCE * scale {
                let (a, b) = (dofs[i].index(), dofs[j].index());
                let (field, span) = am_spans
                    .get(&(a, b))
                    .or_else(|| am_spans.get(&(b, a)))
                    .cloned()
                    .unwrap_or_else(am_header);
                return Err(src.error(
                    ErrorKind::MassMatrixNotSymmetric,
                    span,
                    field,
                    format!(
                        "the mass matrix M = M_RB + M_A is not symmetric: M[{}][{}] = {} but M[{}][{}] = {} \
                         (added mass needs {} = {})",
                        dofs[i].name(),
                        dofs[j].name(),
                        m[(i, j)],
                        dofs[j].name(),
                        dofs[i].name(),
                        m[(j, i)],
                        added_mass_name(a, b),
                        added_mass_name(b, a),
                    ),
                ));
            }
        }
    }
    if nalgebra::Cholesky::new(m.clone()).is_none() {
        let eig = nalgebra::SymmetricEigen::new(m.clone()).eigenvalues;
        // Blame a non-positive diagonal entry's added-mass derivative if there is one.
        let bad_diag = (0..n).find(|&i| m[(i, i)] <= 0.0);
        let (field, span) = bad_diag
            .and_then(|i| am_spans.get(&(dofs[i].index(), dofs[i].index())).cloned())
            .unwrap_or_else(am_header);
        let detail = match bad_diag {
            Some(i) => format!(
                "; its diagonal entry for {} is {:.6} ≤ 0",
                dofs[i].name(),
                m[(i, i)]
            ),
            None => String::new(),
        };
        return Err(src.error(
            ErrorKind::MassMatrixNotPositiveDefinite,
            span,
            field,
            format!(
                "the mass matrix M = M_RB + M_A of the modelled DOFs is not positive definite (eigenvalues {}){detail} \
                 (added-mass derivatives are SNAME: X_udot < 0 adds mass)",
                fmt_list(eig.as_slice())
            ),
        ));
    }
    Ok(())
}

fn check_controllability(
    model: &Model,
    src: &Source<'_>,
    dof_spans: &DofSpans,
) -> Result<(), SpecError> {
    let b = model.configuration_matrix();
    for (i, dof) in model.dofs.iter().enumerate() {
        if b.row(i).iter().all(|x| x.abs() <= ZERO_ROW_TOLERANCE) {
            let (field, span) = dof_spans.get(dof).cloned().unwrap_or_default();
            let what = if dof.is_rotational() {
                "moment"
            } else {
                "force"
            };
            return Err(src.error(
                ErrorKind::UncontrollableDof,
                span,
                field,
                format!(
                    "no thruster acts on {} (its row of the configuration matrix is zero): no thruster produces a {} {what}; \
                     add a thruster or remove the DOF",
                    dof.name(),
                    dof.force_letter()
                ),
            ));
        }
    }
    Ok(())
}

pub(crate) fn fmt_list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.6}")).collect();
    format!("[{}]", items.join(", "))
}
