//! [`Scalar`]: the number type the control-law math is generic over, so the same code runs
//! on `f64` (simulation, fast path) and on forward-mode dual numbers [`Dual`] (exact
//! Jacobians of the closed loop for linearization).

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real number type: `f64` or a dual number carrying derivatives.
pub trait Scalar:
    Copy
    + Debug
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// A constant (zero derivative).
    fn cst(v: f64) -> Self;
    /// The value part.
    fn value(self) -> f64;
    /// sin x (derivative cos x · ẋ).
    fn sin(self) -> Self;
    /// cos x (derivative −sin x · ẋ).
    fn cos(self) -> Self;
    /// √x (derivative 1/(2√x); infinite at 0).
    fn sqrt(self) -> Self;
    /// |x| (derivative sign(x); 0 at x = 0).
    fn abs(self) -> Self;
    /// Zero.
    fn zero() -> Self {
        Self::cst(0.0)
    }
    /// One.
    fn one() -> Self {
        Self::cst(1.0)
    }
}

impl Scalar for f64 {
    #[inline]
    fn cst(v: f64) -> Self {
        v
    }
    #[inline]
    fn value(self) -> f64 {
        self
    }
    #[inline]
    fn sin(self) -> Self {
        crate::math::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        crate::math::cos(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        crate::math::sqrt(self)
    }
    #[inline]
    fn abs(self) -> Self {
        f64::abs(self)
    }
}

/// Forward-mode dual number with `N` directional derivatives: represents v + Σ d_i ε_i with
/// ε_i ε_j = 0, so f(Dual) carries f(v) and ∇f · d.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const N: usize> {
    /// Value.
    pub v: f64,
    /// Derivatives with respect to the N seed directions.
    pub d: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// A constant.
    pub fn constant(v: f64) -> Self {
        Dual { v, d: [0.0; N] }
    }
    /// The `i`-th independent variable with value `v` (seed ∂/∂x_i = 1).
    pub fn variable(v: f64, i: usize) -> Self {
        let mut d = [0.0; N];
        if i < N {
            d[i] = 1.0;
        }
        Dual { v, d }
    }
    #[inline]
    fn chain(self, v: f64, dv: f64) -> Self {
        let mut d = self.d;
        for x in d.iter_mut() {
            *x *= dv;
        }
        Dual { v, d }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline]
    fn add(mut self, o: Self) -> Self {
        self.v += o.v;
        for (a, b) in self.d.iter_mut().zip(o.d) {
            *a += b;
        }
        self
    }
}
impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline]
    fn sub(mut self, o: Self) -> Self {
        self.v -= o.v;
        for (a, b) in self.d.iter_mut().zip(o.d) {
            *a -= b;
        }
        self
    }
}
impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let mut d = [0.0; N];
        for (i, x) in d.iter_mut().enumerate() {
            *x = self.d[i] * o.v + self.v * o.d[i];
        }
        Dual { v: self.v * o.v, d }
    }
}
impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        let v = self.v / o.v;
        let mut d = [0.0; N];
        for (i, x) in d.iter_mut().enumerate() {
            *x = (self.d[i] - v * o.d[i]) / o.v;
        }
        Dual { v, d }
    }
}
impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        self.chain(-self.v, -1.0)
    }
}
impl<const N: usize> Add<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn add(mut self, o: f64) -> Self {
        self.v += o;
        self
    }
}
impl<const N: usize> Sub<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn sub(mut self, o: f64) -> Self {
        self.v -= o;
        self
    }
}
impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, o: f64) -> Self {
        self.chain(self.v * o, o)
    }
}
impl<const N: usize> Div<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn div(self, o: f64) -> Self {
        self.chain(self.v / o, 1.0 / o)
    }
}
impl<const N: usize> AddAssign for Dual<N> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<const N: usize> SubAssign for Dual<N> {
    #[inline]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}
impl<const N: usize> MulAssign for Dual<N> {
    #[inline]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}

impl<const N: usize> Scalar for Dual<N> {
    #[inline]
    fn cst(v: f64) -> Self {
        Dual::constant(v)
    }
    #[inline]
    fn value(self) -> f64 {
        self.v
    }
    #[inline]
    fn sin(self) -> Self {
        self.chain(crate::math::sin(self.v), crate::math::cos(self.v))
    }
    #[inline]
    fn cos(self) -> Self {
        self.chain(crate::math::cos(self.v), -crate::math::sin(self.v))
    }
    #[inline]
    fn sqrt(self) -> Self {
        let s = crate::math::sqrt(self.v);
        self.chain(s, 0.5 / s)
    }
    #[inline]
    fn abs(self) -> Self {
        let sg = if self.v > 0.0 {
            1.0
        } else if self.v < 0.0 {
            -1.0
        } else {
            0.0
        };
        self.chain(self.v.abs(), sg)
    }
}

/// `$body` with `$d`, `$c` bound to the sizes nd and nC of a law (nC of the nd DOFs
/// controlled): on `f64` as compile-time constants, one arm per shape 1 ≤ nC ≤ nd ≤ 6 (21
/// arms, and one for any other pair), so that the tiny loops over DOFs, which are run-time
/// sized and cost more in loop control than in arithmetic, unroll in a body marked
/// `#[inline(always)]`. Every arm runs the same body: the operations and their order are
/// those of the run-time loop. On a wider scalar (dual numbers) the body runs once with the
/// run-time sizes: their arithmetic is what they cost, and 21 unrolled copies per dual
/// width would be code without gain. `by_size!` is the same for one size n ≤ 6.
#[macro_export]
macro_rules! by_shape {
    ($s:ty, $nd:expr, $nc:expr, |$d:ident, $c:ident| $body:expr) => {{
        let (nd_, nc_): (usize, usize) = ($nd, $nc);
        if core::mem::size_of::<$s>() > core::mem::size_of::<f64>() {
            let ($d, $c) = (nd_, nc_);
            $body
        } else {
            $crate::by_shape!(@arms (nd_, nc_), |$d, $c| $body;
                1: 1; 2: 1 2; 3: 1 2 3; 4: 1 2 3 4; 5: 1 2 3 4 5; 6: 1 2 3 4 5 6;)
        }
    }};
    (@arms $pair:expr, |$d:ident, $c:ident| $body:expr; $($nd:literal: $($nc:literal)+;)+) => {
        match $pair {
            $($(($nd, $nc) => {
                let ($d, $c): (usize, usize) = ($nd, $nc);
                $body
            })+)+
            ($d, $c) => $body,
        }
    };
}
pub(crate) use crate::by_shape;

/// `by_shape!` for one size: `$body` with `$n` bound to `$size` as a compile-time
/// constant on `f64` (one arm per n in 1..=6, or per n of the list after `;`, and one for
/// any other n), with the run-time size on a wider scalar.
#[macro_export]
macro_rules! by_size {
    ($s:ty, $size:expr, |$n:ident| $body:expr) => {
        $crate::by_size!($s, $size, |$n| $body; 1 2 3 4 5 6)
    };
    ($s:ty, $size:expr, |$n:ident| $body:expr; $($k:literal)+) => {{
        let n_: usize = $size;
        if core::mem::size_of::<$s>() > core::mem::size_of::<f64>() {
            let $n = n_;
            $body
        } else {
            match n_ {
                $($k => {
                    let $n: usize = $k;
                    $body
                })+
                $n => $body,
            }
        }
    }};
}
#[allow(unused_imports)]
pub(crate) use crate::by_size;

/// Solve the small dense system A x = b in place by Gaussian elimination with partial
/// pivoting (pivot chosen on the value part), generic over [`Scalar`], no allocation.
/// `a` is row-major n×n (n ≤ `MAXN`), `b` has n entries and receives x.
/// Returns `false` when a pivot is exactly zero or not finite (singular system).
/// Equal bit for bit to [`Lu::factor`] then [`Lu::solve`] (it is that, without the copy).
pub fn solve_in_place<S: Scalar, const MAXN: usize>(
    n: usize,
    a: &mut [[S; MAXN]; MAXN],
    b: &mut [S; MAXN],
) -> bool {
    // On f64 the loops unroll for n ≤ 6 (by_size!): the same operations in the same order.
    by_size!(S, n, |n| {
        let mut piv = [0; MAXN];
        if !factor_in_place(n, a, &mut piv) {
            return false;
        }
        solve_factored(n, a, &piv, b);
        true
    })
}

/// A small dense n×n matrix A factored once by the elimination of [`solve_in_place`], to
/// solve A x = b for several right-hand sides: each [`Lu::solve`] repeats exactly the
/// operations `solve_in_place` applies to b (same pivots, same multipliers, same order), so
/// its x is equal bit for bit to `solve_in_place` on a fresh copy of A. Filled and factored
/// in place ([`Lu::matrix_mut`], [`Lu::factor`]): no copy of the matrix.
#[derive(Clone, Copy, Debug)]
pub struct Lu<S, const MAXN: usize> {
    n: usize,
    /// A before [`Lu::factor`]; after it U on and above the diagonal and, below it, the
    /// multiplier f = a_rc / a_cc of elimination step c for the row then at position r.
    a: [[S; MAXN]; MAXN],
    /// The row swapped into position c at step c.
    piv: [usize; MAXN],
}

impl<S: Scalar, const MAXN: usize> Lu<S, MAXN> {
    /// A zero matrix, not factored.
    #[inline]
    pub fn new() -> Self {
        Lu {
            n: 0,
            a: [[S::zero(); MAXN]; MAXN],
            piv: [0; MAXN],
        }
    }

    /// The matrix to fill (row-major; its leading n×n block is what [`Lu::factor`] factors).
    #[inline]
    pub fn matrix_mut(&mut self) -> &mut [[S; MAXN]; MAXN] {
        &mut self.a
    }

    /// Factor the leading n×n block (n ≤ MAXN) in place; `false` when a pivot is exactly zero
    /// or not finite (singular, as [`solve_in_place`] returns `false`).
    #[inline]
    pub fn factor(&mut self, n: usize) -> bool {
        self.n = n;
        by_size!(S, n, |n| factor_in_place(n, &mut self.a, &mut self.piv))
    }

    /// x for A x = `b` (n entries), in place (after a successful [`Lu::factor`]).
    #[inline]
    pub fn solve(&self, b: &mut [S; MAXN]) {
        by_size!(S, self.n, |n| solve_factored(n, &self.a, &self.piv, b))
    }
}

impl<S: Scalar, const MAXN: usize> Default for Lu<S, MAXN> {
    fn default() -> Self {
        Self::new()
    }
}

/// The elimination of [`solve_in_place`] on `a` alone: at step c the row of the largest
/// |value| in column c (rows c..n) is swapped into row c (columns c..n; `piv[c]` records it),
/// and every row r > c gets row c times f = a_rc / a_cc subtracted (f kept at a_rc; a zero f
/// skips the row). `false` when a pivot is exactly zero or not finite.
#[inline(always)]
fn factor_in_place<S: Scalar, const MAXN: usize>(
    n: usize,
    a: &mut [[S; MAXN]; MAXN],
    piv: &mut [usize; MAXN],
) -> bool {
    let n = n.min(MAXN); // n ≤ MAXN by contract; lets the index checks go
    for col in 0..n {
        let mut p = col;
        let mut best = a[col][col].value().abs();
        for r in col + 1..n {
            let v = a[r][col].value().abs();
            if v > best {
                best = v;
                p = r;
            }
        }
        if best.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) || !best.is_finite() {
            return false;
        }
        piv[col] = p;
        if p != col {
            // Columns before `col` hold the earlier steps' multipliers of these positions.
            for c in col..n {
                let t = a[p][c];
                a[p][c] = a[col][c];
                a[col][c] = t;
            }
        }
        let pv = a[col][col];
        for r in col + 1..n {
            let f = a[r][col] / pv;
            a[r][col] = f;
            if is_zero(f) {
                continue;
            }
            for c in col + 1..n {
                let t = a[col][c];
                a[r][c] -= f * t;
            }
        }
    }
    true
}

/// A multiplier that the elimination skips (exactly zero, derivatives included).
#[inline]
fn is_zero<S: Scalar>(f: S) -> bool {
    f.value() == 0.0 && f == S::zero()
}

/// The operations of the elimination on b (swaps and row updates in step order), then the
/// back substitution x_r = (b_r − Σ_{c>r} u_rc x_c) / u_rr.
#[inline(always)]
fn solve_factored<S: Scalar, const MAXN: usize>(
    n: usize,
    a: &[[S; MAXN]; MAXN],
    piv: &[usize; MAXN],
    b: &mut [S; MAXN],
) {
    let n = n.min(MAXN);
    for col in 0..n {
        if piv[col] != col {
            b.swap(piv[col], col);
        }
        for r in col + 1..n {
            let f = a[r][col];
            if is_zero(f) {
                continue;
            }
            let t = b[col];
            b[r] -= f * t;
        }
    }
    for r in (0..n).rev() {
        let mut s = b[r];
        for c in r + 1..n {
            s -= a[r][c] * b[c];
        }
        b[r] = s / a[r][r];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f<S: Scalar>(x: S, y: S) -> S {
        (x * y).sin() + (x / (y + 3.0)).sqrt() * x.cos() - (x - y).abs() * 2.0 + -y * y / 4.0
    }

    #[test]
    fn dual_matches_finite_differences() {
        for &(x0, y0) in &[(0.3, 0.7), (1.2, -0.4), (2.0, 1.5)] {
            let x = Dual::<2>::variable(x0, 0);
            let y = Dual::<2>::variable(y0, 1);
            let r = f(x, y);
            assert!((r.v - f(x0, y0)).abs() < 1e-15);
            let h = 1e-6;
            let fx = (f(x0 + h, y0) - f(x0 - h, y0)) / (2.0 * h);
            let fy = (f(x0, y0 + h) - f(x0, y0 - h)) / (2.0 * h);
            assert!((r.d[0] - fx).abs() < 1e-8, "{} vs {}", r.d[0], fx);
            assert!((r.d[1] - fy).abs() < 1e-8, "{} vs {}", r.d[1], fy);
        }
    }

    #[test]
    fn solve_matches_known_solution_and_derivative() {
        // A(p) x = b with A = [[2+p, 1], [1, 3]], b = [1, 2]: x(p) and dx/dp by FD.
        let sol = |p: f64| {
            let mut a = [[2.0 + p, 1.0], [1.0, 3.0]];
            let mut b = [1.0, 2.0];
            assert!(solve_in_place(2, &mut a, &mut b));
            b
        };
        let p = Dual::<1>::variable(0.5, 0);
        let one = Dual::<1>::cst(1.0);
        let mut a = [[p + 2.0, one], [one, Dual::cst(3.0)]];
        let mut b = [one, Dual::cst(2.0)];
        assert!(solve_in_place(2, &mut a, &mut b));
        let x = sol(0.5);
        let h = 1e-6;
        let (xp, xm) = (sol(0.5 + h), sol(0.5 - h));
        for i in 0..2 {
            assert!((b[i].v - x[i]).abs() < 1e-14);
            assert!((b[i].d[0] - (xp[i] - xm[i]) / (2.0 * h)).abs() < 1e-8);
        }
        // 2.5 x0 + x1 = 1, x0 + 3 x1 = 2  →  x0 = 1/6.5, x1 = 0.5/... check residual
        assert!((2.5 * x[0] + x[1] - 1.0).abs() < 1e-14);
        assert!((x[0] + 3.0 * x[1] - 2.0).abs() < 1e-14);
    }

    #[test]
    fn singular_is_reported() {
        let mut a = [[1.0, 2.0], [2.0, 4.0]];
        let mut b = [1.0, 1.0];
        assert!(!solve_in_place(2, &mut a, &mut b));
    }

    /// One factorization, several right-hand sides: A⁻¹ column by column of a 3×3 matrix that
    /// needs a row swap (A = [[0, 2, 1], [1, 1, 0], [2, 0, 3]], det = −8; its inverse by
    /// cofactors), and each solve equal bit for bit to `solve_in_place` on a fresh copy.
    #[test]
    fn lu_solves_several_right_hand_sides_like_solve_in_place() {
        let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [2.0, 0.0, 3.0]];
        // adj(A)/det: cofactor matrix transposed, det = 0·3 − 2·3 + 1·(−2) = −8.
        let inv = [
            [3.0 / -8.0, -6.0 / -8.0, -1.0 / -8.0],
            [-3.0 / -8.0, -2.0 / -8.0, 1.0 / -8.0],
            [-2.0 / -8.0, 4.0 / -8.0, -2.0 / -8.0],
        ];
        let mut lu = Lu::new();
        *lu.matrix_mut() = a;
        assert!(lu.factor(3));
        for j in 0..3 {
            let mut e = [0.0; 3];
            e[j] = 1.0;
            let mut x = e;
            lu.solve(&mut x);
            let (mut a2, mut y) = (a, e);
            assert!(solve_in_place(3, &mut a2, &mut y));
            for i in 0..3 {
                assert!(
                    (x[i] - inv[i][j]).abs() < 1e-15,
                    "{i}{j}: {} vs {}",
                    x[i],
                    inv[i][j]
                );
                assert_eq!(x[i].to_bits(), y[i].to_bits());
            }
        }
        let mut singular = Lu::new();
        *singular.matrix_mut() = [[1.0, 2.0], [2.0, 4.0]];
        assert!(!singular.factor(2));
    }

    proptest::proptest! {
        /// `solve_in_place` and [`Lu`], unrolled on `f64` for each n ≤ 6, are the run-time
        /// elimination bit for bit: the same as each other and as the value part of the
        /// dual-number solve (whose loops are not unrolled), for any n, including rows that
        /// need swaps and singular systems.
        #[test]
        fn unrolled_solves_are_the_run_time_elimination(
            n in 1usize..=6,
            vals in proptest::collection::vec(-2.0f64..2.0, 42),
            zero_pivot in proptest::prelude::any::<bool>(),
        ) {
            let mut a = [[0.0; 6]; 6];
            for r in 0..6 {
                for c in 0..6 {
                    a[r][c] = vals[r * 6 + c];
                }
            }
            if zero_pivot {
                a[0][0] = 0.0; // a swap at the first step
            }
            let mut b = [0.0; 6];
            b.copy_from_slice(&vals[36..42]);
            let (mut a1, mut x1) = (a, b);
            let ok1 = solve_in_place(n, &mut a1, &mut x1);
            let mut lu = Lu::new();
            *lu.matrix_mut() = a;
            let ok2 = lu.factor(n);
            let mut x2 = b;
            if ok2 {
                lu.solve(&mut x2);
            }
            let mut ad = [[Dual::<1>::cst(0.0); 6]; 6];
            let mut xd = [Dual::<1>::cst(0.0); 6];
            for r in 0..6 {
                for c in 0..6 {
                    ad[r][c] = Dual::cst(a[r][c]);
                }
                xd[r] = Dual::variable(b[r], 0);
            }
            let ok3 = solve_in_place(n, &mut ad, &mut xd);
            proptest::prop_assert_eq!(ok1, ok2);
            proptest::prop_assert_eq!(ok1, ok3);
            if ok1 {
                for r in 0..n {
                    proptest::prop_assert_eq!(x1[r].to_bits(), x2[r].to_bits());
                    proptest::prop_assert_eq!(x1[r].to_bits(), xd[r].v.to_bits());
                }
            }
        }
    }
}
