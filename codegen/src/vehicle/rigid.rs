//! Mass, Coriolis–centripetal, damping and restoring terms (Fossen 2011, Ch. 3–4 and 6),
//! body frame about the origin CO, SI units.

use super::params::SymbolicData;
use crate::expr::{Graph, Id};
use model_spec::CoriolisModel;

/// S(a) b = a × b.
fn cross(g: &mut Graph, a: &[Id; 3], b: &[Id; 3]) -> [Id; 3] {
    let mut out = [a[0]; 3];
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let l = g.mul(a[j], b[k]);
        let r = g.mul(a[k], b[j]);
        out[i] = g.sub(l, r);
    }
    out
}

/// M_RB = [[m I, −m S(r_g)], [m S(r_g), I_o]] (Fossen Eq. 3.44).
pub fn rigid_body_mass(g: &mut Graph, d: &SymbolicData) -> [[Id; 6]; 6] {
    let zero = g.constant(0.0);
    let mut m = [[zero; 6]; 6];
    let [xg, yg, zg] = d.r_g;
    let nz = g.neg(zg);
    let ny = g.neg(yg);
    let nx = g.neg(xg);
    // S(r_g) = [[0, −z_g, y_g], [z_g, 0, −x_g], [−y_g, x_g, 0]]
    let s = [[zero, nz, yg], [zg, zero, nx], [ny, xg, zero]];
    for i in 0..3 {
        m[i][i] = d.mass;
        for j in 0..3 {
            let ms = g.mul(d.mass, s[i][j]);
            m[i][j + 3] = g.neg(ms);
            m[i + 3][j] = ms;
            m[i + 3][j + 3] = d.inertia[i][j];
        }
    }
    m
}

/// M_A = −[added-mass derivatives]; with `diagonal_only` the off-diagonal entries are 0.
pub fn added_mass(g: &mut Graph, d: &SymbolicData, diagonal_only: bool) -> [[Id; 6]; 6] {
    let zero = g.constant(0.0);
    let mut m = [[zero; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            if diagonal_only && i != j {
                continue;
            }
            m[i][j] = g.neg(d.added_mass[i][j]);
        }
    }
    m
}

/// Sum of two 6×6 matrices.
pub fn add6(g: &mut Graph, a: &[[Id; 6]; 6], b: &[[Id; 6]; 6]) -> [[Id; 6]; 6] {
    let mut out = *a;
    for i in 0..6 {
        for j in 0..6 {
            out[i][j] = g.add(a[i][j], b[i][j]);
        }
    }
    out
}

/// C(ν)ν from the Kirchhoff form (Fossen Thm 3.2) for M = M_RB + M_A:
/// with [p₁; p₂] = M ν, C(ν)ν = [ν₂ × p₁; ν₁ × p₁ + ν₂ × p₂] (ν₁ linear, ν₂ angular velocity).
/// The rigid-body part equals Fossen's C_RB(ν)ν; the added-mass part is Fossen's C_A(ν)ν
/// (Eq. 6.43). For `CoriolisModel::PaperEq5` the added-mass matrix is diagonal only, which in
/// surge–heave–pitch reproduces the paper's Eq. 5 (no −Z_q̇ q² surge and +Z_q̇ u q pitch terms).
pub fn coriolis_force(
    g: &mut Graph,
    d: &SymbolicData,
    model: CoriolisModel,
    nu: &[Id; 6],
) -> [Id; 6] {
    let mrb = rigid_body_mass(g, d);
    let ma = added_mass(g, d, model == CoriolisModel::PaperEq5);
    let m = add6(g, &mrb, &ma);
    let mut p = [nu[0]; 6];
    for (i, row) in m.iter().enumerate() {
        p[i] = g.dot(row, nu);
    }
    let nu1 = [nu[0], nu[1], nu[2]];
    let nu2 = [nu[3], nu[4], nu[5]];
    let p1 = [p[0], p[1], p[2]];
    let p2 = [p[3], p[4], p[5]];
    let f = cross(g, &nu2, &p1);
    let a = cross(g, &nu1, &p1);
    let b = cross(g, &nu2, &p2);
    let mut out = [f[0], f[1], f[2], f[0], f[0], f[0]];
    for i in 0..3 {
        out[i + 3] = g.add(a[i], b[i]);
    }
    out
}

/// D(ν)ν = −Σ_j (L_ij ν_j + Q_ij |ν_j| ν_j): the left-hand-side damping term of Eq. 3 with
/// SNAME derivatives L (linear) and Q (quadratic), so that negative derivatives damp
/// (docs/guide/model.md: Eq. 6 taken literally has the wrong sign).
pub fn damping_force(g: &mut Graph, d: &SymbolicData, nu: &[Id; 6]) -> [Id; 6] {
    let mut out = [nu[0]; 6];
    for i in 0..6 {
        let mut terms = Vec::new();
        for j in 0..6 {
            terms.push(g.mul(d.linear_damping[i][j], nu[j]));
            let a = g.abs(nu[j]);
            let aa = g.mul(a, nu[j]);
            terms.push(g.mul(d.quadratic_damping[i][j], aa));
        }
        let s = g.sum(&terms);
        out[i] = g.neg(s);
    }
    out
}

/// Restoring forces g(η) (Fossen Eq. 4.6), zyx Euler angles φ, θ:
/// g = [(W−B)sθ, −(W−B)cθ sφ, −(W−B)cθ cφ,
///      −(y_g W − y_b B)cθ cφ + (z_g W − z_b B)cθ sφ,
///       (z_g W − z_b B)sθ + (x_g W − x_b B)cθ cφ,
///      −(x_g W − x_b B)cθ sφ − (y_g W − y_b B)sθ].
/// In surge–heave–pitch this is the paper's Eq. 7.
pub fn restoring_force(g: &mut Graph, d: &SymbolicData, phi: Id, theta: Id) -> [Id; 6] {
    let (sphi, cphi) = (g.sin(phi), g.cos(phi));
    let (sth, cth) = (g.sin(theta), g.cos(theta));
    let wb = g.sub(d.weight, d.buoyancy);
    let moment = |g: &mut Graph, i: usize| {
        let a = g.mul(d.r_g[i], d.weight);
        let b = g.mul(d.r_b[i], d.buoyancy);
        g.sub(a, b)
    };
    let (mx, my, mz) = (moment(g, 0), moment(g, 1), moment(g, 2));
    let cth_sphi = g.mul(cth, sphi);
    let cth_cphi = g.mul(cth, cphi);
    let f0 = g.mul(wb, sth);
    let t = g.mul(wb, cth_sphi);
    let f1 = g.neg(t);
    let t = g.mul(wb, cth_cphi);
    let f2 = g.neg(t);
    let a = g.mul(my, cth_cphi);
    let b = g.mul(mz, cth_sphi);
    let f3 = g.sub(b, a);
    let a = g.mul(mz, sth);
    let b = g.mul(mx, cth_cphi);
    let f4 = g.add(a, b);
    let a = g.mul(mx, cth_sphi);
    let b = g.mul(my, sth);
    let s = g.add(a, b);
    let f5 = g.neg(s);
    [f0, f1, f2, f3, f4, f5]
}

/// Symbolic inverse of a symmetric positive definite matrix by Gauss–Jordan elimination
/// without pivoting (valid for SPD matrices: every leading principal minor is > 0; the spec
/// validation guarantees M is SPD). Entries that are structurally zero stay zero.
pub fn inverse_spd(g: &mut Graph, m: &[Vec<Id>]) -> Vec<Vec<Id>> {
    let n = m.len();
    let zero = g.constant(0.0);
    let one = g.constant(1.0);
    let mut a: Vec<Vec<Id>> = m.to_vec();
    let mut inv: Vec<Vec<Id>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { one } else { zero }).collect())
        .collect();
    for k in 0..n {
        let p = a[k][k];
        for j in 0..n {
            a[k][j] = g.div(a[k][j], p);
            inv[k][j] = g.div(inv[k][j], p);
        }
        for i in 0..n {
            if i == k || g.as_const(a[i][k]) == Some(0.0) {
                continue;
            }
            let f = a[i][k];
            for j in 0..n {
                let t = g.mul(f, a[k][j]);
                a[i][j] = g.sub(a[i][j], t);
                let t = g.mul(f, inv[k][j]);
                inv[i][j] = g.sub(inv[i][j], t);
            }
        }
    }
    inv
}
