//! One controller's analysis: trim, exact linearization, eigenvalues, matching against the
//! designed spectrum, verdict; and the sampled loop's discrete-time view.

use super::closed_loop::{ClosedLoop, Trim};
use super::cluster::{clusters, Cluster};
use super::criterion::{Criterion, Failure};
use super::eigen::eigenvalues;
use super::judged;
use super::spectrum::{match_modes, mode, DesignedPole, Mode, ModeKind};
use super::StabilityError;
use nalgebra::DMatrix;
use serde::Serialize;

/// Pass/fail criteria.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Criteria {
    /// Every controlled mode must have Re λ < −margin (1/s), margin ≥ 0 (a negative margin
    /// would admit unstable modes; [`analyse`] refuses it). Default 0.
    pub margin: f64,
    /// Every other judged mode (uncontrolled; everything but proven free integrators) must
    /// have Re λ < −margin_uncontrolled (1/s), ≥ 0. Default 0: asymptotically stable.
    pub margin_uncontrolled: f64,
    /// … and |λ − λ_designed| ≤ tol·(1 + |λ_designed|). Default 1e-6.
    pub tol: f64,
    /// Also require the sampled loop's judged eigenvalues |z| < exp(−margin·dt) (controlled)
    /// and |z| < exp(−margin_uncontrolled·dt) (the others).
    pub discrete: bool,
    /// Judge the match to the designed poles, as [`Criterion::Design`] (default), or as
    /// [`Criterion::Shift`] (the real loop against `--max-shift`), or not at all (`None`:
    /// the match is computed and reported, and fails nothing).
    pub judge_design: Option<Criterion>,
    /// With a separate design loop (motor lag or a disturbance), the bound B on the real
    /// loop's shifts from the designed poles, |λ − λ_d| ≤ B·(1 + |λ_d|) per controlled mode
    /// ([`Criterion::Shift`]); `None` (default): reported, not judged.
    pub max_shift: Option<f64>,
}

impl Criteria {
    /// The margins finite and ≥ 0 (so that "stable" always implies Re λ < 0 and |z| < 1),
    /// the tolerance in [0, 1] (above 1 any pole would match).
    pub fn check(&self) -> Result<(), StabilityError> {
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        let shift_ok = self.max_shift.is_none_or(|b| ok(b) && b <= 1.0);
        if ok(self.margin)
            && ok(self.margin_uncontrolled)
            && ok(self.tol)
            && self.tol <= 1.0
            && shift_ok
        {
            Ok(())
        } else {
            Err(StabilityError::Input(format!(
                "the margins must be finite and >= 0 (a negative margin would count unstable \
                 modes as stable) and the tolerance and the shift bound in [0, 1]: margin {}, \
                 margin_uncontrolled {}, tol {}, max_shift {}",
                self.margin,
                self.margin_uncontrolled,
                self.tol,
                self.max_shift.map_or("none".to_string(), |b| b.to_string())
            )))
        }
    }
}

impl Default for Criteria {
    fn default() -> Self {
        Criteria {
            margin: 0.0,
            margin_uncontrolled: 0.0,
            tol: 1e-6,
            discrete: false,
            judge_design: Some(Criterion::Design),
            max_shift: None,
        }
    }
}

/// An eigenvalue z of the one-step map matched to exp(λ_designed dt).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DiscreteMode {
    /// Re z (z an eigenvalue of the one-step map Φ).
    pub re: f64,
    /// Im z.
    pub im: f64,
    /// |z|.
    pub abs: f64,
    /// exp(λ_designed dt) (0 for a memory entry: a one-step delay).
    pub designed_re: f64,
    /// Im exp(λ_designed dt).
    pub designed_im: f64,
    /// What the matched designed mode is.
    #[serde(serialize_with = "super::spectrum::kind_name")]
    pub kind: ModeKind,
    /// The DOF of the matched designed mode.
    pub dof: String,
    /// |z − exp(λ_designed dt)|.
    pub error: f64,
}

/// The sampled loop's eigenvalues.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteView {
    /// Step, s.
    pub dt: f64,
    /// Eigenvalues of Φ matched to exp(λ_designed dt).
    pub modes: Vec<DiscreteMode>,
    /// max |z| over the judged modes (every eigenvalue of Φ except the proven free
    /// integrators' 1, see [`super::judged`]).
    pub spectral_radius: f64,
    /// max |z| over the controlled modes.
    pub controlled_spectral_radius: f64,
    /// Every judged |z| < 1.
    pub stable: bool,
    /// Every controlled |z| < exp(−margin·dt) and every other judged |z| <
    /// exp(−margin_uncontrolled·dt).
    pub meets_margin: bool,
    /// The one-step map's Jacobian.
    pub jacobian: DMatrix<f64>,
}

/// The result for one controller at one operating point.
#[derive(Clone, Debug)]
pub struct Analysis {
    /// The controller's scenario name.
    pub controller: String,
    /// Closed-loop state names (ns + nz).
    pub state_names: Vec<String>,
    /// Thruster names in spec order.
    pub thruster_names: Vec<String>,
    /// The steady motion the loop is linearized at.
    pub trim: Trim,
    /// A = ∂F/∂X at the trim.
    pub a: DMatrix<f64>,
    /// Eigenvalues of A (sorted by real part): those of A without the proven free
    /// integrators, and one exact 0 per free integrator ([`super::judged`]).
    pub eigenvalues: Vec<(f64, f64)>,
    /// Matched modes, in the order designed, filter, actuator, uncontrolled, free integrator.
    pub modes: Vec<Mode>,
    /// Repeated designed roots, judged as clusters ([`super::cluster`]).
    pub clusters: Vec<Cluster>,
    /// max Re λ over every judged mode (all but the proven free integrators).
    pub spectral_abscissa: f64,
    /// The judged mode with the largest real part (kind and DOF), if any.
    pub abscissa_mode: Option<(ModeKind, String)>,
    /// max Re λ over the controlled (designed and filter) modes.
    pub controlled_abscissa: f64,
    /// max Re λ over the uncontrolled modes (free integrators excluded), −∞ if none.
    pub uncontrolled_abscissa: f64,
    /// Every judged mode has Re λ < 0 ([`Criterion::Stable`]; with `Criteria::discrete` also
    /// |z| < 1 for the sampled loop).
    pub stable: bool,
    /// Every controlled mode has Re λ < −margin and every other judged mode
    /// Re λ < −margin_uncontrolled ([`Criterion::Margin`]; with `Criteria::discrete` also the
    /// sampled loop's |z| bounds). Implies `stable`.
    pub meets_margin: bool,
    /// Every controlled mode is within the tolerance of its designed pole (computed whether
    /// or not `Criteria::judge_design` judges it).
    pub matches_design: bool,
    /// The discrete-time view (an error message if it could not be evaluated).
    pub discrete: Result<DiscreteView, String>,
    /// No failure: meets the margin, and matches the design when the criteria judge it.
    pub pass: bool,
    /// Why it does not pass: one per failed criterion of a mode, naming both.
    pub failures: Vec<Failure>,
    /// Notes that do not fail the verdict.
    pub warnings: Vec<String>,
}

/// The designed spectrum of `cl` (see [`super::spectrum`]), given A at the trim.
pub fn designed_poles(
    cl: &ClosedLoop<'_>,
    a: &DMatrix<f64>,
    trim: &Trim,
    free_integrators: &[usize],
) -> Result<Vec<DesignedPole>, StabilityError> {
    let s = &cl.setup;
    let st = cl.law.structure();
    // The controller's own poles (designed, then filter), then the uncontrolled block.
    let design = super::design::design_model(cl, &trim.state)?;
    let mut out = cl
        .law
        .designed_poles(&s.dof_names, &design, &super::spectrum::eigenvalues_of);
    out.extend(super::actuator::actuator_poles(cl.plant));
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
        for _ in free_integrators {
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
        for &p in free_integrators {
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
///
/// Judged: every eigenvalue of A except the proven free integrators ([`judged`]): the
/// controlled modes (designed, filter) need Re λ < −margin and must match the design (simple
/// roots one by one, repeated roots as clusters, [`super::cluster`]); every other mode needs
/// Re λ < −margin_uncontrolled.
pub fn analyse(cl: &ClosedLoop<'_>, criteria: &Criteria) -> Result<Analysis, StabilityError> {
    criteria.check()?;
    let trim = cl.trim()?;
    let mut warm = trim.speeds.clone();
    let (_, a) = cl.jacobian(&trim.state, &mut warm)?;
    // Free integrators proven at the trim (a subset of those the trim excluded).
    let free = judged::free_integrators(&a, &trim.free_integrators);
    let a_judged = judged::reduced(&a, &free);
    let ev_judged = eigenvalues(&a_judged)?;
    let designed = designed_poles(cl, &a, &trim, &free)?;
    let judged_designed: Vec<DesignedPole> = designed
        .iter()
        .filter(|p| p.kind != ModeKind::FreeIntegrator)
        .cloned()
        .collect();
    let mut modes = match_modes(&ev_judged, &judged_designed);
    for p in designed
        .iter()
        .filter(|p| p.kind == ModeKind::FreeIntegrator)
    {
        modes.push(mode((0.0, 0.0), p));
    }
    let mut ev = ev_judged.clone();
    ev.extend(free.iter().map(|_| (0.0, 0.0)));
    ev.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let groups = clusters(&modes, criteria.tol, a_judged.nrows(), a_judged.norm());
    let in_cluster = |i: usize| groups.iter().any(|c| c.members.contains(&i));
    let mut failures = Vec::new();
    let warnings = Vec::new();
    let mut abscissa = f64::NEG_INFINITY;
    let mut abscissa_mode = None;
    let mut controlled = f64::NEG_INFINITY;
    let mut unc = f64::NEG_INFINITY;
    let (mut stable, mut meets_margin, mut matches) = (true, true, true);
    let design_words = |c: Option<Criterion>| match c {
        Some(Criterion::Shift) => "--max-shift",
        _ => "--tol",
    };
    for (i, m) in modes.iter().enumerate() {
        if m.kind == ModeKind::FreeIntegrator {
            continue;
        }
        let name = format!(
            "{} {} mode (designed {})",
            m.dof,
            m.kind.as_str(),
            fmt_c(m.designed_re, m.designed_im)
        );
        let fail = |criterion: Criterion, excess: f64, detail: String| Failure {
            criterion,
            dof: m.dof.clone(),
            mode: m.kind,
            sampled: false,
            excess,
            message: format!("{name}: {}: {detail}", criterion.failed()),
        };
        if m.re > abscissa || m.re.is_nan() || abscissa_mode.is_none() {
            abscissa = if m.re.is_nan() { f64::NAN } else { m.re };
            abscissa_mode = Some((m.kind, m.dof.clone()));
        }
        let (margin, flag) = if m.kind.is_controlled() {
            controlled = controlled.max(m.re);
            (criteria.margin, "--margin")
        } else {
            unc = unc.max(m.re);
            (criteria.margin_uncontrolled, "--margin-uncontrolled")
        };
        if !(m.re < 0.0) {
            stable = false;
            meets_margin = false;
            failures.push(fail(
                Criterion::Stable,
                m.re + margin,
                format!(
                    "Re λ = {:.6} is not below 0 (λ = {})",
                    m.re,
                    fmt_c(m.re, m.im)
                ),
            ));
        } else if m.re >= -margin {
            meets_margin = false;
            failures.push(fail(
                Criterion::Margin,
                m.re + margin,
                format!(
                    "Re λ = {:.6} is not below −{} ({flag} {}; λ = {})",
                    m.re,
                    margin + 0.0,
                    margin + 0.0,
                    fmt_c(m.re, m.im)
                ),
            ));
        }
        if m.kind.is_controlled() && !in_cluster(i) {
            let lim = criteria.tol * (1.0 + m.designed_re.hypot(m.designed_im));
            if m.error > lim || m.error.is_nan() {
                matches = false;
                if let Some(c) = criteria.judge_design {
                    failures.push(fail(
                        c,
                        m.error - lim,
                        format!(
                            "computed {} differs by {:.3e} (> {:.1e}, {} {:.1e} × (1 + |λ_d|))",
                            fmt_c(m.re, m.im),
                            m.error,
                            lim,
                            design_words(Some(c)),
                            criteria.tol
                        ),
                    ));
                }
            }
        }
    }
    for c in &groups {
        let what = format!(
            "{} {} root {} (×{})",
            c.dofs,
            if c.multiplicity == 2 {
                "double"
            } else {
                "repeated"
            },
            fmt_c(c.designed_re, c.designed_im),
            c.multiplicity,
        );
        let kind = c.kind;
        let mut fail = |excess: f64, detail: String| {
            matches = false;
            if let Some(criterion) = criteria.judge_design {
                failures.push(Failure {
                    criterion,
                    dof: c.dofs.clone(),
                    mode: kind,
                    sampled: false,
                    excess,
                    message: format!("{what}: {}: {detail}", criterion.failed()),
                });
            }
        };
        if !(c.mean_error <= c.mean_limit) {
            fail(
                c.mean_error - c.mean_limit,
                format!(
                    "the mean of its eigenvalues {} differs by {:.3e} (> {:.1e})",
                    fmt_c(c.mean_re, c.mean_im),
                    c.mean_error,
                    c.mean_limit
                ),
            );
        }
        if let Some(limit) = c.spread_limit {
            if !(c.spread <= limit) {
                fail(
                    c.spread - limit,
                    format!(
                        "its eigenvalues spread {:.3e} from it, more than the bound {:.1e}",
                        c.spread, limit
                    ),
                );
            }
        }
    }
    let discrete = discrete_view(cl, &trim, &designed, criteria).map_err(|e| e.to_string());
    if criteria.discrete {
        match &discrete {
            Ok(d) => {
                for m in &d.modes {
                    if m.kind == ModeKind::FreeIntegrator {
                        continue;
                    }
                    let lim = discrete_limit(m.kind, criteria, d.dt);
                    let criterion = if !(m.abs < 1.0) {
                        stable = false;
                        meets_margin = false;
                        Criterion::Stable
                    } else if m.abs >= lim {
                        meets_margin = false;
                        Criterion::Margin
                    } else {
                        continue;
                    };
                    let bound = if criterion == Criterion::Stable {
                        1.0
                    } else {
                        lim
                    };
                    failures.push(Failure {
                        criterion,
                        dof: m.dof.clone(),
                        mode: m.kind,
                        sampled: true,
                        excess: m.abs - bound,
                        message: format!(
                            "sampled loop: {} {} mode: {}: |z| = {:.9} is not < {:.9}",
                            m.dof,
                            m.kind.as_str(),
                            criterion.failed(),
                            m.abs,
                            if criterion == Criterion::Stable {
                                1.0
                            } else {
                                lim
                            }
                        ),
                    });
                }
            }
            Err(e) => {
                stable = false;
                meets_margin = false;
                failures.push(Failure {
                    criterion: Criterion::Stable,
                    dof: String::new(),
                    mode: ModeKind::Uncontrolled,
                    sampled: true,
                    excess: f64::INFINITY,
                    message: format!("sampled loop: not evaluated, so not shown stable: {e}"),
                });
            }
        }
    }
    let pass = failures.is_empty();
    Ok(Analysis {
        controller: cl.law.name().to_string(),
        state_names: cl.state_names(),
        thruster_names: cl.setup.thruster_names.clone(),
        trim,
        a,
        eigenvalues: ev,
        modes,
        clusters: groups,
        spectral_abscissa: abscissa,
        abscissa_mode,
        controlled_abscissa: controlled,
        uncontrolled_abscissa: unc,
        stable,
        meets_margin,
        matches_design: matches,
        discrete,
        pass,
        failures,
        warnings,
    })
}

impl Analysis {
    /// max |λ − λ_designed| over the controlled modes (0 when there is none).
    pub fn max_design_error(&self) -> f64 {
        self.modes
            .iter()
            .filter(|m| m.kind.is_controlled())
            .map(|m| m.error)
            .fold(0.0, f64::max)
    }
}

/// The bound on |z| of a judged mode of the sampled loop: exp(−margin·dt) for a controlled
/// mode, exp(−margin_uncontrolled·dt) for the others.
fn discrete_limit(kind: ModeKind, criteria: &Criteria, dt: f64) -> f64 {
    let m = if kind.is_controlled() {
        criteria.margin
    } else {
        criteria.margin_uncontrolled
    };
    (-m * dt).exp()
}

/// The one-step map's eigenvalues at the trim, matched to exp(λ_designed dt) (memory entries
/// to 0, a one-step delay). The free integrators (the eigenvalue 1) are proven from the
/// columns of Φ − I ([`judged`]); every other eigenvalue is judged.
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
    let candidates: Vec<usize> = designed
        .iter()
        .filter(|p| p.kind == ModeKind::FreeIntegrator)
        .filter_map(|p| cl.setup.state_names.iter().position(|n| *n == p.dof))
        .collect();
    let free = judged::free_integrators(&judged::minus_identity(&phi), &candidates);
    let ev = eigenvalues(&judged::reduced(&phi, &free))?;
    let mut dd: Vec<DesignedPole> = designed
        .iter()
        .filter(|p| {
            p.kind != ModeKind::FreeIntegrator
                || !free.iter().any(|&f| cl.setup.state_names[f] == p.dof)
        })
        .map(|p| {
            let (re, im) = cexp(p.re, p.im, dt);
            DesignedPole {
                re,
                im,
                // A free position not proven free in Φ is judged as uncontrolled.
                kind: if p.kind == ModeKind::FreeIntegrator {
                    ModeKind::Uncontrolled
                } else {
                    p.kind
                },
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
    let mut modes: Vec<DiscreteMode> = match_modes(&ev, &dd)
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
    for &f in &free {
        modes.push(DiscreteMode {
            re: 1.0,
            im: 0.0,
            abs: 1.0,
            designed_re: 1.0,
            designed_im: 0.0,
            kind: ModeKind::FreeIntegrator,
            dof: cl.setup.state_names[f].clone(),
            error: 0.0,
        });
    }
    let judged = || modes.iter().filter(|m| m.kind != ModeKind::FreeIntegrator);
    let rho = judged().map(|m| m.abs).fold(0.0, f64::max);
    let rho_c = judged()
        .filter(|m| m.kind.is_controlled())
        .map(|m| m.abs)
        .fold(0.0, f64::max);
    let stable = judged().all(|m| m.abs < 1.0);
    let meets_margin = judged().all(|m| m.abs < discrete_limit(m.kind, criteria, dt));
    Ok(DiscreteView {
        dt,
        modes,
        spectral_radius: rho,
        controlled_spectral_radius: rho_c,
        stable,
        meets_margin,
        jacobian: phi,
    })
}
