//! One controller's analysis: trim, exact linearization, eigenvalues, matching against the
//! designed spectrum, verdict; and the sampled loop's discrete-time view.

use super::closed_loop::{ClosedLoop, Trim};
use super::eigen::eigenvalues;
use super::spectrum::{match_modes, DesignedPole, Mode, ModeKind};
use super::StabilityError;
use nalgebra::DMatrix;
use serde::Serialize;

/// Pass/fail criteria.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Criteria {
    /// Every controlled mode must have Re λ < −margin (1/s). Default 0.
    pub margin: f64,
    /// … and |λ − λ_designed| ≤ tol·(1 + |λ_designed|). Default 1e-6.
    pub tol: f64,
    /// Also require the sampled loop's controlled eigenvalues |z| < exp(−margin·dt).
    pub discrete: bool,
}

impl Default for Criteria {
    fn default() -> Self {
        Criteria {
            margin: 0.0,
            tol: 1e-6,
            discrete: false,
        }
    }
}

/// An eigenvalue z of the one-step map matched to exp(λ_designed dt).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DiscreteMode {
    pub re: f64,
    pub im: f64,
    /// |z|.
    pub abs: f64,
    /// exp(λ_designed dt) (0 for a memory entry: a one-step delay).
    pub designed_re: f64,
    pub designed_im: f64,
    pub kind: ModeKind,
    pub dof: String,
    /// |z − exp(λ_designed dt)|.
    pub error: f64,
}

/// The sampled loop's eigenvalues.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteView {
    /// Step, s.
    pub dt: f64,
    pub modes: Vec<DiscreteMode>,
    /// max |z| over the controlled modes.
    pub spectral_radius: f64,
    /// Every controlled |z| < exp(−margin·dt).
    pub stable: bool,
    /// The one-step map's Jacobian.
    pub jacobian: DMatrix<f64>,
}

/// The result for one controller at one operating point.
#[derive(Clone, Debug)]
pub struct Analysis {
    pub controller: String,
    /// Closed-loop state names (ns + nz).
    pub state_names: Vec<String>,
    pub thruster_names: Vec<String>,
    pub trim: Trim,
    /// A = ∂F/∂X at the trim.
    pub a: DMatrix<f64>,
    /// Eigenvalues of A (sorted by real part).
    pub eigenvalues: Vec<(f64, f64)>,
    /// Matched modes, in the order designed, filter, uncontrolled, free integrator.
    pub modes: Vec<Mode>,
    /// max Re λ over the controlled (designed and filter) modes.
    pub spectral_abscissa: f64,
    /// max Re λ over the uncontrolled modes (free integrators excluded), −∞ if none.
    pub uncontrolled_abscissa: f64,
    /// Every controlled mode has Re λ < −margin.
    pub stable: bool,
    /// Every controlled mode is within the tolerance of its designed pole.
    pub matches_design: bool,
    /// The discrete-time view (an error message if it could not be evaluated).
    pub discrete: Result<DiscreteView, String>,
    /// Stable, matching, and (with `Criteria::discrete`) discretely stable.
    pub pass: bool,
    /// Why it does not pass (one line per failing mode).
    pub failures: Vec<String>,
    /// Notes that do not fail the verdict (e.g. an unstable uncontrolled mode).
    pub warnings: Vec<String>,
}

/// The designed spectrum of `cl` (see [`super::spectrum`]), given A at the trim.
pub fn designed_poles(
    cl: &ClosedLoop<'_>,
    a: &DMatrix<f64>,
    trim: &Trim,
) -> Result<Vec<DesignedPole>, StabilityError> {
    let s = &cl.setup;
    let st = cl.law.structure();
    // The controller's own poles (designed, then filter), then the uncontrolled block.
    let mut out = cl.law.designed_poles(&s.dof_names);
    // Uncontrolled block of Ã = T A T⁻¹, T = ∂(η, J(η)ν, z)/∂(η, ν, z).
    let (nd, ns) = (s.nd, s.ns);
    let ny = a.nrows();
    let free = &st.free;
    if !free.is_empty() {
        let mut kin = vec![0.0; ns * ns];
        cl.plant
            .dftau_dx(&trim.state[..ns], &vec![0.0; nd], &mut kin);
        let mut t = DMatrix::<f64>::identity(ny, ny);
        for i in 0..nd {
            for j in 0..ns {
                t[(nd + i, j)] = kin[i * ns + j];
            }
        }
        let tinv = t.clone().lu().try_inverse().ok_or_else(|| {
            StabilityError::Evaluation("the kinematics J(η) is singular at the trim".into())
        })?;
        let at = &t * a * tinv;
        // The whole uncontrolled block (positions and inertial velocities); its eigenvalues
        // include one 0 per free integrator (A is triangular in them), which are dropped here
        // (the k nearest to 0) and listed as free integrators below.
        let idx: Vec<usize> = free
            .iter()
            .copied()
            .chain(free.iter().map(|&f| nd + f))
            .collect();
        let block = DMatrix::from_fn(idx.len(), idx.len(), |i, j| at[(idx[i], idx[j])]);
        let label = free
            .iter()
            .map(|&f| s.dof_names[f].as_str())
            .collect::<Vec<_>>()
            .join("+");
        let mut ev = eigenvalues(&block)?;
        for _ in &trim.free_integrators {
            let nearest = (0..ev.len())
                .min_by(|&a, &b| ev[a].0.hypot(ev[a].1).total_cmp(&ev[b].0.hypot(ev[b].1)));
            if let Some(k) = nearest {
                ev.remove(k);
            }
        }
        for (re, im) in ev {
            out.push(DesignedPole {
                re,
                im,
                kind: ModeKind::Uncontrolled,
                dof: label.clone(),
            });
        }
        for &p in &trim.free_integrators {
            out.push(DesignedPole {
                re: 0.0,
                im: 0.0,
                kind: ModeKind::FreeIntegrator,
                dof: s.state_names[p].clone(),
            });
        }
    }
    if out.len() != ny {
        return Err(StabilityError::Evaluation(format!(
            "designed spectrum has {} poles for {ny} closed-loop states",
            out.len()
        )));
    }
    Ok(out)
}

fn fmt_c(re: f64, im: f64) -> String {
    if im >= 0.0 {
        format!("{re:.6}+{im:.6}i")
    } else {
        format!("{re:.6}-{:.6}i", -im)
    }
}

/// exp(λ dt).
fn cexp(re: f64, im: f64, dt: f64) -> (f64, f64) {
    let m = (re * dt).exp();
    (m * (im * dt).cos(), m * (im * dt).sin())
}

/// Trim, linearize, compute eigenvalues, match and judge.
pub fn analyse(cl: &ClosedLoop<'_>, criteria: &Criteria) -> Result<Analysis, StabilityError> {
    let trim = cl.trim()?;
    let mut warm = trim.speeds.clone();
    let (_, a) = cl.jacobian(&trim.state, &mut warm)?;
    let ev = eigenvalues(&a)?;
    let designed = designed_poles(cl, &a, &trim)?;
    let modes = match_modes(&ev, &designed);
    let mut failures = Vec::new();
    let mut warnings = Vec::new();
    let mut abscissa = f64::NEG_INFINITY;
    let mut unc = f64::NEG_INFINITY;
    let (mut stable, mut matches) = (true, true);
    for m in &modes {
        let name = format!(
            "{} {} mode (designed {})",
            m.dof,
            m.kind.as_str(),
            fmt_c(m.designed_re, m.designed_im)
        );
        if m.kind.is_controlled() {
            abscissa = abscissa.max(m.re);
            if m.re >= -criteria.margin || m.re.is_nan() {
                stable = false;
                failures.push(format!(
                    "{name}: Re λ = {:.6} is not below −M = {} (λ = {})",
                    m.re,
                    -criteria.margin + 0.0,
                    fmt_c(m.re, m.im)
                ));
            }
            let lim = criteria.tol * (1.0 + m.designed_re.hypot(m.designed_im));
            if m.error > lim || m.error.is_nan() {
                matches = false;
                failures.push(format!(
                    "{name}: computed {} differs by {:.3e} (> {:.1e})",
                    fmt_c(m.re, m.im),
                    m.error,
                    lim
                ));
            }
        } else if m.kind == ModeKind::Uncontrolled {
            unc = unc.max(m.re);
            if m.re >= 0.0 {
                warnings.push(format!(
                    "{name}: the uncontrolled mode is not stable (λ = {})",
                    fmt_c(m.re, m.im)
                ));
            }
        }
    }
    let discrete = discrete_view(cl, &trim, &designed, criteria).map_err(|e| e.to_string());
    let mut pass = stable && matches;
    if criteria.discrete {
        match &discrete {
            Ok(d) if !d.stable => {
                pass = false;
                for m in d.modes.iter().filter(|m| {
                    m.kind.is_controlled()
                        && (m.abs >= (-criteria.margin * d.dt).exp() || m.abs.is_nan())
                }) {
                    failures.push(format!(
                        "sampled loop: {} {} mode |z| = {:.9} is not < {:.9}",
                        m.dof,
                        m.kind.as_str(),
                        m.abs,
                        (-criteria.margin * d.dt).exp()
                    ));
                }
            }
            Err(e) => {
                pass = false;
                failures.push(format!("sampled loop: {e}"));
            }
            _ => {}
        }
    }
    Ok(Analysis {
        controller: cl.law.name().to_string(),
        state_names: cl.state_names(),
        thruster_names: cl.setup.thruster_names.clone(),
        trim,
        a,
        eigenvalues: ev,
        modes,
        spectral_abscissa: abscissa,
        uncontrolled_abscissa: unc,
        stable,
        matches_design: matches,
        discrete,
        pass,
        failures,
        warnings,
    })
}

/// The one-step map's eigenvalues at the trim, matched to exp(λ_designed dt) (memory entries
/// to 0, a one-step delay).
pub fn discrete_view(
    cl: &ClosedLoop<'_>,
    trim: &Trim,
    designed: &[DesignedPole],
    criteria: &Criteria,
) -> Result<DiscreteView, StabilityError> {
    let dt = cl.dt();
    let y = cl.discrete_state(trim);
    let mut warm = trim.speeds.clone();
    let (_, phi) = cl.step_jacobian(&y, &mut warm)?;
    let ev = eigenvalues(&phi)?;
    let mut dd: Vec<DesignedPole> = designed
        .iter()
        .map(|p| {
            let (re, im) = cexp(p.re, p.im, dt);
            DesignedPole {
                re,
                im,
                kind: p.kind,
                dof: p.dof.clone(),
            }
        })
        .collect();
    for &c in &cl.law.structure().controlled {
        if cl.law.n_memory() > 0 {
            dd.push(DesignedPole {
                re: 0.0,
                im: 0.0,
                kind: ModeKind::Filter,
                dof: format!("memory_{}", cl.setup.dof_names[c]),
            });
        }
    }
    let modes: Vec<DiscreteMode> = match_modes(&ev, &dd)
        .into_iter()
        .map(|m| DiscreteMode {
            re: m.re,
            im: m.im,
            abs: m.re.hypot(m.im),
            designed_re: m.designed_re,
            designed_im: m.designed_im,
            kind: m.kind,
            dof: m.dof,
            error: m.error,
        })
        .collect();
    let rho = modes
        .iter()
        .filter(|m| m.kind.is_controlled())
        .map(|m| m.abs)
        .fold(0.0, f64::max);
    let lim = (-criteria.margin * dt).exp();
    let stable = modes
        .iter()
        .filter(|m| m.kind.is_controlled())
        .all(|m| m.abs < lim);
    Ok(DiscreteView {
        dt,
        modes,
        spectral_radius: rho,
        stable,
        jacobian: phi,
    })
}
