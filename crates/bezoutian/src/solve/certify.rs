//! What a candidate point is: a certified simple root (Smale's α-test), a multiple root
//! whose multiplicity is read from the local dual space (Macaulay matrices), or a point of a
//! positive-dimensional component (the dual space keeps growing).
//!
//! **α-test.** At `x`, with `β = ‖J(x)⁻¹ f(x)‖` (the Newton step, with `f` in double-double
//! and its error bound carried through `|J⁻¹|`) and
//! `γ = max_{k >= 2} ‖J(x)⁻¹ Dᵏf(x) / k!‖^{1/(k-1)}`, Smale's α-theorem says: if
//! `α = β γ < (13 - 3√17)/4 ≈ 0.158`, Newton's method from `x` converges quadratically to a
//! root `ζ` with `‖x - ζ‖ <= 2β`, and `ζ` is simple. Here `‖J⁻¹ Dᵏf / k!‖` is bounded by
//! `sum_{|a| = k} ‖J⁻¹ t_a‖` over the Taylor coefficients `t_a` of `f` at `x` (every
//! multilinear monomial is at most 1 on unit vectors), so the computed `γ` is an upper bound
//! and the test errs on the side of "not certified". Accepted below [`ALPHA_CERTIFIED`]
//! (a margin for the rounding of `J⁻¹`). Two certified points are distinct roots when their
//! balls `‖x - ζ‖ <= 2β` are disjoint. A multiple root is never certified (at distance `δ`
//! from an `m`-fold root `α -> (m-1)/m·…`, about `1/4` for a double root), so two simple roots
//! `d` apart are told apart whenever `eps / d² ≲ 0.1`, i.e. down to `d ~ 1e-7` relative.
//!
//! **Dual space.** At an isolated root of multiplicity `μ` the functionals `∂^β` vanishing on
//! every `(x - x̂)^a f_i` span a space whose dimension `h_k` over orders `|β| <= k` grows and
//! then stays at `μ` (Dayton and Zeng); on a positive-dimensional component it grows for ever.
//! `h_k` is the nullity of the Macaulay matrix `S_k` (rows `(x - x̂)^a f_i`, `|a| <= k - 1`,
//! columns `|β| <= k`, entries the Taylor coefficients `t_{i, β - a}` at `x̂`), computed from
//! its singular values with a relative tolerance ([`super::SolveOptions::multiplicity_tol`]).

use crate::eval::System;
use crate::lu::Lu;
use num_complex::Complex64;

/// A point is certified below this `α` (Smale's bound `0.1577`, with a margin for rounding).
pub(crate) const ALPHA_CERTIFIED: f64 = 0.1;

/// The α-test figures at a point.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Alpha {
    pub(crate) beta: f64,
    pub(crate) gamma: f64,
}

impl Alpha {
    pub(crate) fn certified(&self) -> bool {
        self.beta.is_finite() && self.gamma.is_finite() && self.beta * self.gamma < ALPHA_CERTIFIED
    }
    /// Radius of the ball around the point that holds its root.
    pub(crate) fn radius(&self) -> f64 {
        2.0 * self.beta
    }
}

/// Smale's `β` and (an upper bound of) `γ` at `x`; `None` when the Jacobian is singular.
pub(crate) fn alpha_test(sys: &System, x: &[Complex64]) -> Option<Alpha> {
    let n = sys.nvars();
    if n == 0 || sys.len() != n {
        return None;
    }
    let (f, round) = sys.values_with_rounding(x);
    let (_, jac) = sys.value_jacobian(x);
    let lu = Lu::new(jac, n, 0.0);
    let step = lu.solve(&f)?;
    // the values' error bounds through |J⁻¹| componentwise
    let mut spread = vec![0.0f64; n];
    for j in 0..n {
        let mut e = vec![Complex64::new(0.0, 0.0); n];
        e[j] = Complex64::new(1.0, 0.0);
        let col = lu.solve(&e)?;
        for (s, c) in spread.iter_mut().zip(&col) {
            *s += c.norm() * round[j];
        }
    }
    let beta = step.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt()
        + spread.iter().map(|s| s * s).sum::<f64>().sqrt();
    let d = sys.max_degree();
    let taylor = sys.taylor(x, d);
    let mut gamma = 0.0f64;
    for (k, terms) in taylor.iter().enumerate().skip(2) {
        let s: f64 = terms
            .iter()
            .map(|(_, t)| {
                lu.solve(t).map_or(f64::INFINITY, |v| {
                    v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt()
                })
            })
            .sum();
        if s > 0.0 {
            gamma = gamma.max(s.powf(1.0 / (k as f64 - 1.0)));
        }
    }
    Some(Alpha { beta, gamma })
}

/// The local structure at a point ([`local_structure`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Local {
    /// An isolated root of this multiplicity.
    Isolated(usize),
    /// The dual space still grows at the largest order tried: a point of a
    /// positive-dimensional component (or a multiplicity beyond what was asked).
    NotIsolated,
}

/// Exponent vectors of total degree `<= k` in `n` unknowns, graded.
fn monomials_upto(n: usize, k: u32) -> Vec<Vec<u32>> {
    let mut out = vec![vec![0; n]];
    let mut last = vec![vec![0; n]];
    for _ in 0..k {
        let mut next: Vec<Vec<u32>> = Vec::new();
        for m in &last {
            // extend only at or after the last non-zero position: each monomial once
            let start = m.iter().rposition(|&e| e > 0).unwrap_or(0);
            for v in start..n {
                let mut e = m.clone();
                e[v] += 1;
                next.push(e);
            }
        }
        out.extend(next.iter().cloned());
        last = next;
    }
    out
}

/// Columns of the Macaulay matrices beyond this are not built (the answer is then
/// [`Local::NotIsolated`]: a multiplicity that large is refused rather than guessed).
const MAX_DUAL_COLUMNS: usize = 3000;

/// The multiplicity structure at `x` from the dual spaces of orders `0..=max_order` (see the
/// module docs), with singular values below `tol` times the largest counted as zero.
pub(crate) fn local_structure(sys: &System, x: &[Complex64], max_order: u32, tol: f64) -> Local {
    let n = sys.nvars();
    let taylor = sys.taylor(x, max_order);
    let (f0, _) = sys.values_with_rounding(x);
    let m = sys.len();
    // t[i][a] for every multi-index a of order <= max_order
    let coef = |i: usize, a: &[u32]| -> Complex64 {
        let k: u32 = a.iter().sum();
        if k == 0 {
            return f0[i];
        }
        taylor[k as usize]
            .iter()
            .find(|(e, _)| e.as_slice() == a)
            .map_or(Complex64::new(0.0, 0.0), |(_, t)| t[i])
    };
    let mut prev: Option<usize> = None;
    for k in 0..=max_order {
        let cols = monomials_upto(n, k);
        if cols.len() > MAX_DUAL_COLUMNS {
            return Local::NotIsolated;
        }
        let shifts = monomials_upto(n, k.saturating_sub(1));
        let rows: Vec<(usize, &Vec<u32>)> = (0..m)
            .flat_map(|i| shifts.iter().map(move |a| (i, a)))
            .collect();
        let mat = faer::Mat::<Complex64>::from_fn(rows.len(), cols.len(), |r, c| {
            let (i, a) = rows[r];
            let b = &cols[c];
            if a.iter().zip(b).all(|(x, y)| x <= y) {
                let d: Vec<u32> = b.iter().zip(a).map(|(y, x)| y - x).collect();
                coef(i, &d)
            } else {
                Complex64::new(0.0, 0.0)
            }
        });
        let sv = match mat.singular_values() {
            Ok(s) => s,
            Err(_) => return Local::NotIsolated,
        };
        let top = sv.iter().copied().fold(0.0, f64::max);
        let rank = sv.iter().filter(|&&s| top > 0.0 && s > tol * top).count();
        let nullity = cols.len() - rank;
        if k >= 1 && prev == Some(nullity) {
            return Local::Isolated(nullity);
        }
        prev = Some(nullity);
    }
    Local::NotIsolated
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multi::MultiPoly;
    fn sys(n: usize, ps: &[&[(&[u32], f64)]]) -> System {
        let polys: Vec<MultiPoly<f64>> = ps
            .iter()
            .map(|t| {
                MultiPoly::from_terms(n, t.iter().map(|(e, c)| (e.to_vec(), *c)).collect()).unwrap()
            })
            .collect();
        System::new(&polys)
    }
    fn c(v: &[f64]) -> Vec<Complex64> {
        v.iter().map(|&x| Complex64::new(x, 0.0)).collect()
    }
    #[test]
    fn alpha_certifies_close_simple_roots_and_not_a_double_one() {
        // (x - 1)(x - 1 - 1e-5) = x^2 - (2 + 1e-5) x + (1 + 1e-5), y - x
        let s = sys(
            2,
            &[
                &[
                    (&[2, 0], 1.0),
                    (&[1, 0], -(2.0 + 1e-5)),
                    (&[0, 0], 1.0 + 1e-5),
                ],
                &[(&[0, 1], 1.0), (&[1, 0], -1.0)],
            ],
        );
        let a = alpha_test(&s, &c(&[1.0, 1.0])).unwrap();
        assert!(a.certified() && a.radius() < 1e-8, "{a:?}");
        let b = alpha_test(&s, &c(&[1.0 + 1e-5, 1.0 + 1e-5])).unwrap();
        assert!(b.certified() && (1e-5 > a.radius() + b.radius()));
        // a double root: (x - 1)^2, y - x, read 1e-8 off
        let d = sys(
            2,
            &[
                &[(&[2, 0], 1.0), (&[1, 0], -2.0), (&[0, 0], 1.0)],
                &[(&[0, 1], 1.0), (&[1, 0], -1.0)],
            ],
        );
        let a = alpha_test(&d, &c(&[1.0 + 1e-8, 1.0 + 1e-8])).unwrap();
        assert!(!a.certified(), "{a:?}");
    }
    #[test]
    fn dual_space_multiplicities() {
        // x^2 = 0, y^2 = 0 mixed: the origin 4-fold
        let s = sys(
            2,
            &[
                &[(&[2, 0], 1.0), (&[1, 1], 1.0)],
                &[(&[0, 2], 1.0), (&[1, 1], -2.0)],
            ],
        );
        assert_eq!(
            local_structure(&s, &c(&[0.0, 0.0]), 5, 1e-8),
            Local::Isolated(4)
        );
        // a simple root
        let t = sys(2, &[&[(&[1, 0], 1.0), (&[0, 0], -1.0)], &[(&[0, 1], 1.0)]]);
        assert_eq!(
            local_structure(&t, &c(&[1.0, 0.0]), 3, 1e-8),
            Local::Isolated(1)
        );
        // x (x - 1), x (y - 2) at (0, 5): on the line x = 0
        let l = sys(
            2,
            &[
                &[(&[2, 0], 1.0), (&[1, 0], -1.0)],
                &[(&[1, 1], 1.0), (&[1, 0], -2.0)],
            ],
        );
        assert_eq!(
            local_structure(&l, &c(&[0.0, 5.0]), 3, 1e-8),
            Local::NotIsolated
        );
        assert_eq!(
            local_structure(&l, &c(&[1.0, 2.0]), 3, 1e-8),
            Local::Isolated(1)
        );
        assert_eq!(monomials_upto(2, 2).len(), 6);
        assert_eq!(monomials_upto(3, 3).len(), 20);
    }
}
