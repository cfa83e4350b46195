//! Repeated designed roots, matched as clusters.
//!
//! Natural gains put several designed poles on one point (k_p = 1, k_d = 2: (s + 1)² per DOF;
//! with τ_d = 1 the α-filter's −1 makes it a triple root). A root of multiplicity m that is
//! defective (a Jordan chain) is ill-conditioned: a perturbation δ of the matrix moves its
//! eigenvalues by about δ^{1/m}, so comparing each computed eigenvalue with the designed value
//! at the tolerance of a simple root fails on rounding alone (an m = 3 root splits by ≈ 1e-5
//! from a 1e-15 rounding error). Two quantities are judged instead.
//!
//! - **The mean** of the m eigenvalues matched to the root. It is (1/m)·trace of A restricted
//!   to the cluster's invariant subspace, which is well conditioned whatever the Jordan
//!   structure (its perturbation is O(δ)). Required: |mean − λ_d| ≤ tol·(1 + |λ_d|), the same
//!   tolerance as a simple root.
//! - **The spread** max_i |λ_i − λ_d|, against the bound ρ_p = max(θ, θ^{1/p}),
//!   θ = δ · Σ_{k=0}^{p−1} ν^k, with ν = ‖A‖_F and δ = c·n·u·‖A‖_F (n the matrix size,
//!   u = 2⁻⁵³, c = 10). This is Henrici's bound (Henrici 1962; Golub & Van Loan, Matrix
//!   Computations, Thm. 7.2.3: for A = Q(D + N)Q* in Schur form, every eigenvalue μ of A + E
//!   has dist(μ, λ(A)) ≤ max(θ, θ^{1/p}), θ = ‖E‖₂ Σ_{k<p} ‖N‖₂^k, p the index of nilpotency
//!   of N), applied to the cluster: restricted to the root's invariant subspace N is nilpotent
//!   with index p, the size of the root's largest Jordan block; ‖N‖₂ ≤ ‖N‖_F ≤ ‖A‖_F because
//!   the Schur form is a unitary similarity; ‖E‖₂ ≤ δ covers the backward error of the Schur
//!   iteration (≈ n·u·‖A‖_F) and the rounding of the exact Jacobian, with the factor c.
//!   Every design decouples its controlled DOFs (each DOF's error dynamics are a loop of
//!   their own), and one DOF's loop is a minimal realization of its characteristic
//!   polynomial, so its root of multiplicity k is one Jordan block of size k: p is the root's
//!   largest multiplicity within one DOF (2 for (s + 1)² per DOF, whatever the number of
//!   DOFs that share it). Required: spread ≤ max(tol·(1 + |λ_d|), ρ_p). For p = 1 this is the
//!   simple-root test.
//!
//! The spread cannot tell a genuine split smaller than ρ_p from rounding (it is the resolution
//! at which eigenvalues can show a repeated root), so a design error that keeps the mean (a
//! wrong k_p of a double root: the roots' sum is −k_d) is seen only above ρ_p (≈ 1e-7 for a
//! double root of the testbed). Where ρ_p is at least half the distance from λ_d to the origin
//! or to the nearest other designed root, the bound would not tell the root from its
//! neighbours: the spread is then reported without a bound (`spread_limit` absent,
//! `spread_judged` false) and the mean alone is judged.
//!
//! Clusters are formed on the designed values (single linkage): two controlled designed poles
//! within r·(1 + |λ_d|) of each other are one root, with the resolution
//! r = min(tol, [`CLUSTER_RESOLUTION`]). A loose tolerance therefore never merges distinct
//! designed roots (−0.4 and −0.5 stay two roots at any tolerance).

use super::spectrum::{Mode, ModeKind};
use serde::Serialize;

/// The c of δ = c·n·u·‖A‖_F (module doc).
pub const BACKWARD_ERROR_FACTOR: f64 = 10.0;

/// The largest relative distance r at which two designed values are one repeated root (the
/// default design tolerance; a tighter tolerance tightens it, a looser one does not).
pub const CLUSTER_RESOLUTION: f64 = 1e-6;

/// One repeated designed root and how its matched eigenvalues compare.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cluster {
    /// The designed root λ_d (the mean of the clustered designed values).
    pub designed_re: f64,
    /// Im λ_d, rad/s.
    pub designed_im: f64,
    /// Number of designed poles at it (m).
    pub multiplicity: usize,
    /// The DOFs whose poles are in the cluster, e.g. `heave` or `heave+pitch`.
    pub dofs: String,
    /// The members' kind (`designed` when any member is a designed mode).
    #[serde(serialize_with = "super::spectrum::kind_name")]
    pub kind: ModeKind,
    /// p: the largest number of the cluster's poles that belong to one DOF (the size of its
    /// largest Jordan block, module doc).
    pub jordan_size: usize,
    /// Mean of the matched eigenvalues.
    pub mean_re: f64,
    /// Im of that mean, rad/s.
    pub mean_im: f64,
    /// |mean − λ_d| and its limit tol·(1 + |λ_d|).
    pub mean_error: f64,
    /// tol·(1 + |λ_d|).
    pub mean_limit: f64,
    /// max |λ_i − λ_d|.
    pub spread: f64,
    /// ρ_p of the module doc.
    pub spread_bound: f64,
    /// max(tol·(1 + |λ_d|), ρ_p) when the spread is judged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spread_limit: Option<f64>,
    /// Whether the spread is judged (false: ρ_p cannot tell λ_d from the origin or from the
    /// nearest other designed root, module doc).
    pub spread_judged: bool,
    /// Indices of the member modes in the analysis' mode list.
    #[serde(skip)]
    pub members: Vec<usize>,
}

impl Cluster {
    /// Mean and (when judged) spread within their limits.
    pub fn ok(&self) -> bool {
        self.mean_error <= self.mean_limit && self.spread_limit.is_none_or(|l| self.spread <= l)
    }
}

/// ρ_p of the module doc (p = `m`) for an `n`×`n` matrix of Frobenius norm `a_frob`.
pub fn spread_bound(m: usize, n: usize, a_frob: f64) -> f64 {
    let nu = a_frob;
    let delta = BACKWARD_ERROR_FACTOR * n as f64 * f64::EPSILON / 2.0 * a_frob;
    let sum: f64 = (0..m).map(|k| nu.powi(k as i32)).sum();
    let theta = delta * sum;
    theta.max(theta.powf(1.0 / m as f64))
}

/// The repeated designed roots among the controlled modes of `modes` (clusters of two or
/// more), judged against `tol` for an `n`×`n` matrix of Frobenius norm `a_frob`.
pub fn clusters(modes: &[Mode], tol: f64, n: usize, a_frob: f64) -> Vec<Cluster> {
    let idx: Vec<usize> = (0..modes.len())
        .filter(|&i| modes[i].kind.is_controlled())
        .collect();
    // Single linkage on the designed values.
    let mut group: Vec<usize> = (0..idx.len()).collect();
    let close = |a: &Mode, b: &Mode| {
        let d = (a.designed_re - b.designed_re).hypot(a.designed_im - b.designed_im);
        d <= tol.min(CLUSTER_RESOLUTION) * (1.0 + a.designed_re.hypot(a.designed_im))
    };
    for i in 0..idx.len() {
        for j in 0..i {
            if close(&modes[idx[i]], &modes[idx[j]]) {
                let (gi, gj) = (group[i], group[j]);
                for g in group.iter_mut() {
                    if *g == gi {
                        *g = gj;
                    }
                }
            }
        }
    }
    let mut out = Vec::new();
    let mut seen: Vec<usize> = Vec::new();
    for &g in &group {
        if seen.contains(&g) {
            continue;
        }
        seen.push(g);
        let members: Vec<usize> = (0..idx.len())
            .filter(|&k| group[k] == g)
            .map(|k| idx[k])
            .collect();
        let m = members.len();
        if m < 2 {
            continue;
        }
        let mean =
            |f: fn(&Mode) -> f64| members.iter().map(|&i| f(&modes[i])).sum::<f64>() / m as f64;
        let (dre, dim) = (mean(|x| x.designed_re), mean(|x| x.designed_im));
        let (mre, mim) = (mean(|x| x.re), mean(|x| x.im));
        let lim = tol * (1.0 + dre.hypot(dim));
        let spread = members
            .iter()
            .map(|&i| (modes[i].re - dre).hypot(modes[i].im - dim))
            .fold(
                0.0,
                |a: f64, b| if b.is_nan() { f64::NAN } else { a.max(b) },
            );
        let mut dofs: Vec<&str> = Vec::new();
        for &i in &members {
            if !dofs.contains(&modes[i].dof.as_str()) {
                dofs.push(&modes[i].dof);
            }
        }
        let jordan_size = dofs
            .iter()
            .map(|d| members.iter().filter(|&&i| modes[i].dof == *d).count())
            .max()
            .unwrap_or(m);
        let kind = if members.iter().any(|&i| modes[i].kind == ModeKind::Designed) {
            ModeKind::Designed
        } else {
            modes[members[0]].kind
        };
        // The distance to the origin and to the nearest controlled designed value outside it.
        let room = idx
            .iter()
            .filter(|i| !members.contains(i))
            .map(|&i| (modes[i].designed_re - dre).hypot(modes[i].designed_im - dim))
            .fold(dre.hypot(dim), f64::min);
        let bound = spread_bound(jordan_size, n, a_frob);
        let judged = bound < 0.5 * room;
        out.push(Cluster {
            designed_re: dre,
            designed_im: dim,
            multiplicity: m,
            dofs: dofs.join("+"),
            kind,
            jordan_size,
            mean_re: mre,
            mean_im: mim,
            mean_error: (mre - dre).hypot(mim - dim),
            mean_limit: lim,
            spread,
            spread_bound: bound,
            spread_limit: judged.then(|| lim.max(bound)),
            spread_judged: judged,
            members,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::eigen::eigenvalues;
    use crate::stability::spectrum::{match_modes, DesignedPole, ModeKind};
    use nalgebra::DMatrix;

    fn designed(re: f64, m: usize) -> Vec<DesignedPole> {
        (0..m)
            .map(|_| DesignedPole {
                re,
                im: 0.0,
                kind: ModeKind::Designed,
                dof: "heave".into(),
            })
            .collect()
    }

    /// A 3×3 Jordan block at −1 with a 1e-15 corner perturbation: eigenvalues
    /// −1 + (1e-15)^{1/3} ω^k (|split| = 1e-5 exactly by hand), mean −1.
    #[test]
    fn perturbed_jordan_block_passes_as_a_cluster_not_one_by_one() {
        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 1.0, 0.0, 0.0, -1.0, 1.0, 1e-15, 0.0, -1.0]);
        let ev = eigenvalues(&a).unwrap();
        let modes = match_modes(&ev, &designed(-1.0, 3));
        // One by one they fail a 1e-6 tolerance: the split is (1e-15)^{1/3} = 1e-5.
        for m in &modes {
            assert!((m.error - 1e-5).abs() < 5e-7, "{m:?}");
        }
        let c = clusters(&modes, 1e-6, 3, a.norm());
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].multiplicity, 3);
        assert!(c[0].mean_error < 1e-12, "{:?}", c[0]);
        assert!(c[0].ok(), "{:?}", c[0]);
    }

    /// A genuine split of a double root (s² + 2s + 0.99 for a designed (s + 1)²: roots
    /// −1 ± 0.1) keeps the mean and fails the spread.
    #[test]
    fn genuine_split_fails_the_spread_bound() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -0.99, -2.0]);
        let ev = eigenvalues(&a).unwrap();
        let modes = match_modes(&ev, &designed(-1.0, 2));
        let c = clusters(&modes, 1e-6, 2, a.norm());
        assert_eq!(c.len(), 1);
        assert!(c[0].mean_error < 1e-14);
        assert!((c[0].spread - 0.1).abs() < 1e-12);
        // The limit is the tolerance 1e-6·(1 + 1) here (ρ₂ ≈ 1.4e-7 is below it).
        assert!(
            (c[0].spread_limit.unwrap() - 2e-6).abs() < 1e-18,
            "{:?}",
            c[0]
        );
        assert!(!c[0].ok());
    }

    #[test]
    fn bound_by_hand() {
        // m = 1: θ = δ; m = 2, ‖A‖_F = 1, n = 2: δ = 20u/2 = 10u, θ = 2δ, ρ = √(20u).
        let u = f64::EPSILON / 2.0;
        assert_eq!(spread_bound(1, 2, 1.0), 20.0 * u);
        assert!((spread_bound(2, 2, 1.0) - (40.0 * u).sqrt()).abs() < 1e-20);
        // Distinct designed values are no cluster.
        let m = match_modes(
            &[(-1.0, 0.0), (-2.0, 0.0)],
            &[designed(-1.0, 1), designed(-2.0, 1)].concat(),
        );
        assert!(clusters(&m, 1e-6, 2, 3.0).is_empty());
    }

    /// −0.4 and −0.5 are two roots at any tolerance (the clusters form at the resolution
    /// min(tol, 1e-6), not at tol): with tol 0.5 nothing is merged.
    #[test]
    fn a_loose_tolerance_does_not_merge_distinct_roots() {
        let d = [designed(-0.4, 1), designed(-0.5, 1)].concat();
        let m = match_modes(&[(-0.4, 0.0), (-0.5, 0.0)], &d);
        assert!(clusters(&m, 0.5, 2, 1.0).is_empty());
    }

    /// Six DOFs with a double root each at −1 (one ×12 cluster): p = 2, the multiplicity
    /// within one DOF, so the bound is ρ₂ = √θ, θ = δ(1 + ν) (by hand), not the ×12 root's
    /// θ^{1/12}, and it is judged (far below the distance 1 to the origin).
    #[test]
    fn the_spread_bound_uses_the_largest_jordan_block() {
        let dofs = ["surge", "sway", "heave", "roll", "pitch", "yaw"];
        let d: Vec<DesignedPole> = dofs
            .iter()
            .flat_map(|n| {
                (0..2).map(move |_| DesignedPole {
                    re: -1.0,
                    im: 0.0,
                    kind: ModeKind::Designed,
                    dof: n.to_string(),
                })
            })
            .collect();
        let ev: Vec<(f64, f64)> = (0..12).map(|_| (-1.0, 0.0)).collect();
        let m = match_modes(&ev, &d);
        let (n, frob) = (24, 50.0);
        let c = clusters(&m, 1e-6, n, frob);
        assert_eq!(c.len(), 1);
        assert_eq!((c[0].multiplicity, c[0].jordan_size), (12, 2));
        let delta = 10.0 * n as f64 * (f64::EPSILON / 2.0) * frob;
        let rho = (delta * (1.0 + frob)).sqrt();
        assert!(
            (c[0].spread_bound - rho).abs() < 1e-15 * rho.max(1.0),
            "{:?}",
            c[0]
        );
        assert!(c[0].spread_judged && c[0].spread_limit == Some(rho.max(2e-6)));
    }
}
