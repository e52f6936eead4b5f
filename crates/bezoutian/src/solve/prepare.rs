//! Before elimination: equations and unknowns balanced by powers of two, and linear equations
//! solved directly (their pivot unknowns substituted into the other equations).

use crate::coeff::Coeff;
use crate::error::BezoutianError;
use crate::lu::Lu;
use crate::multi::MultiPoly;
use num_complex::Complex64;

/// `x_k = 2^{var_exp[k]} y_k` and equation `i` multiplied by `2^{eq_exp[i]}`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Balance {
    pub(crate) var_exp: Vec<i32>,
    pub(crate) eq_exp: Vec<i32>,
}

impl Balance {
    /// The variable scales `2^{var_exp}`.
    pub(crate) fn scales(&self) -> Vec<f64> {
        self.var_exp.iter().map(|&e| 2f64.powi(e)).collect()
    }
}

/// Scaling exponents that make the coefficients of the balanced system as close to 1 as
/// possible in the least-squares sense (Meintjes and Morgan's scaling): over every term
/// `c x^e` of equation `i`, minimise `sum (log2|c| + b_i + e·a)^2 + λ (|a|^2 + |b|^2)`,
/// then round `a, b` to integers so that the scaling is exact in floating point. `λ = 1e-3`
/// only fixes the unknowns the terms do not determine (a variable in no equation).
pub(crate) fn balance(polys: &[MultiPoly<f64>]) -> Balance {
    let n = polys.first().map_or(0, |p| p.nvars());
    let m = polys.len();
    let size = n + m;
    // normal equations N z = r for z = (a, b)
    let mut nm = vec![0.0f64; size * size];
    let mut rhs = vec![0.0f64; size];
    for (i, p) in polys.iter().enumerate() {
        for (e, c) in p.terms() {
            let l = c.abs().log2();
            // row: (e_0 .. e_{n-1}, 0.., 1 at n + i, ..)
            let mut idx: Vec<(usize, f64)> = e
                .iter()
                .enumerate()
                .filter(|&(_, &k)| k > 0)
                .map(|(v, &k)| (v, f64::from(k)))
                .collect();
            idx.push((n + i, 1.0));
            for &(a, wa) in &idx {
                rhs[a] -= wa * l;
                for &(b, wb) in &idx {
                    nm[a * size + b] += wa * wb;
                }
            }
        }
    }
    for d in 0..size {
        nm[d * size + d] += 1e-3;
    }
    let lu = Lu::new(
        nm.iter().map(|&x| Complex64::new(x, 0.0)).collect(),
        size,
        0.0,
    );
    let rc: Vec<Complex64> = rhs.iter().map(|&x| Complex64::new(x, 0.0)).collect();
    let z = lu
        .solve(&rc)
        .unwrap_or_else(|| vec![Complex64::new(0.0, 0.0); size]);
    let round = |x: f64| -> i32 {
        if x.is_finite() {
            x.round().clamp(-900.0, 900.0) as i32
        } else {
            0
        }
    };
    Balance {
        var_exp: z[..n].iter().map(|v| round(v.re)).collect(),
        eq_exp: z[n..].iter().map(|v| round(v.re)).collect(),
    }
}

/// The balanced system `2^{b_i} f_i(2^a y)`, each equation then divided by the power of two
/// nearest its largest coefficient (so the balanced system is the given one exactly, up to
/// powers of two: not a single coefficient is rounded).
pub(crate) fn apply_balance(polys: &[MultiPoly<f64>], b: &Balance) -> Vec<MultiPoly<f64>> {
    polys
        .iter()
        .zip(&b.eq_exp)
        .map(|(p, &be)| {
            let mut q = MultiPoly::zero(p.nvars());
            for (e, c) in p.terms() {
                let shift: i32 = e
                    .iter()
                    .zip(&b.var_exp)
                    .map(|(&k, &a)| k as i32 * a)
                    .sum::<i32>()
                    + be;
                q.add_term(e.clone(), c * 2f64.powi(shift));
            }
            let s = q.max_coeff();
            if s > 0.0 {
                let e = -s.log2().round() as i32;
                q.map(|c| c * 2f64.powi(e))
            } else {
                q
            }
        })
        .collect()
}

/// `p` divided by its largest coefficient modulus.
pub(crate) fn normalise<T: Coeff>(p: &MultiPoly<T>) -> MultiPoly<T> {
    let s = p.max_coeff();
    if s > 0.0 {
        p.scale(&T::from_f64(1.0 / s))
    } else {
        p.clone()
    }
}

/// Each original unknown as an affine function of the remaining ones:
/// `y_k = offset_k + sum_j coef_kj z_j` (`z` the unknowns left after the linear equations).
#[derive(Clone, Debug)]
pub(crate) struct Affine {
    pub(crate) offset: Vec<f64>,
    /// Row-major `n x free.len()`.
    pub(crate) coef: Vec<f64>,
    /// Original indices of the remaining unknowns.
    pub(crate) free: Vec<usize>,
}

impl Affine {
    pub(crate) fn identity(n: usize) -> Self {
        let mut coef = vec![0.0; n * n];
        for k in 0..n {
            coef[k * n + k] = 1.0;
        }
        Affine {
            offset: vec![0.0; n],
            coef,
            free: (0..n).collect(),
        }
    }
    /// The full point `y` of the remaining unknowns' values `z`.
    pub(crate) fn lift(&self, z: &[Complex64]) -> Vec<Complex64> {
        let m = self.free.len();
        (0..self.offset.len())
            .map(|k| {
                let mut v = Complex64::new(self.offset[k], 0.0);
                for j in 0..m {
                    v += z[j] * self.coef[k * m + j];
                }
                v
            })
            .collect()
    }
}

/// What the linear equations leave.
#[derive(Clone, Debug)]
pub(crate) enum Reduced {
    /// A system in the remaining unknowns (possibly none: a unique solution `affine.offset`),
    /// `dependent` equations found linearly dependent on the others (then fewer equations
    /// than unknowns).
    System {
        polys: Vec<MultiPoly<f64>>,
        affine: Affine,
        dependent: usize,
    },
    /// The linear equations are inconsistent.
    InconsistentLinear,
    /// An equation became a non-zero constant.
    ConstantEquation,
}

/// What the linear equations of a system say before anything is substituted.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Linear {
    /// They contradict each other.
    Inconsistent,
    /// An equation is a non-zero constant.
    Constant,
    /// Every equation is linear (solve directly).
    All,
    /// Some are not; `dependent`: linear equations that are combinations of the others.
    Mixed { dependent: Vec<usize> },
}

/// Rank and consistency of the linear equations among `polys` ([`Linear`]).
pub(crate) fn linear_analysis(polys: &[MultiPoly<f64>]) -> Linear {
    if polys.iter().any(|p| p.total_degree() == Some(0)) {
        return Linear::Constant;
    }
    let lin: Vec<usize> = (0..polys.len())
        .filter(|&i| polys[i].total_degree() == Some(1))
        .collect();
    if lin.len() == polys.len() {
        return Linear::All;
    }
    let nv = polys.first().map_or(0, |p| p.nvars());
    let k = lin.len();
    let mut a = vec![0.0; k * nv];
    let mut b = vec![0.0; k];
    for (r, &i) in lin.iter().enumerate() {
        for (e, &c) in polys[i].terms() {
            match e.iter().position(|&d| d == 1) {
                Some(v) => a[r * nv + v] = c,
                None => b[r] = c,
            }
        }
    }
    let el = eliminate(&a, &b, k, nv);
    if el.inconsistent {
        return Linear::Inconsistent;
    }
    Linear::Mixed {
        dependent: (0..k)
            .filter(|r| !el.pivot_rows.contains(r))
            .map(|r| lin[r])
            .collect(),
    }
}

/// A coefficient of an expanded substitution is rounding debris, and dropped, when it is at
/// most this times the sum of the moduli of the products that formed it: each product is
/// rounded at `eps`, and a few dozen of them meet in a coefficient.
const CANCELLATION: f64 = 256.0 * f64::EPSILON;

/// Gaussian elimination with complete pivoting on the linear equations: a pivot below
/// `LINEAR_RANK_TOL` times the largest coefficient of the (normalised) linear block ends it.
const LINEAR_RANK_TOL: f64 = 1e-11;

/// Solves every linear equation of `polys` (in the balanced unknowns) for a pivot unknown and
/// substitutes it into the others, repeatedly (a substitution can make another equation
/// linear). Coefficients that cancel to rounding level are dropped ([`CANCELLATION`]); an
/// equation that vanishes is dependent, one that becomes a non-zero constant makes the system
/// inconsistent.
pub(crate) fn eliminate_linear(polys: &[MultiPoly<f64>]) -> Result<Reduced, BezoutianError> {
    let n = polys.first().map_or(0, |p| p.nvars());
    let mut affine = Affine::identity(n);
    let mut eqs: Vec<MultiPoly<f64>> = polys.to_vec();
    let mut dependent = 0;
    loop {
        let nv = affine.free.len();
        // constants
        let mut kept = Vec::new();
        for p in eqs {
            match p.total_degree() {
                None => dependent += 1,
                Some(0) => return Ok(Reduced::ConstantEquation),
                Some(_) => kept.push(p),
            }
        }
        eqs = kept;
        let (lin, rest): (Vec<MultiPoly<f64>>, Vec<MultiPoly<f64>>) =
            eqs.into_iter().partition(|p| p.total_degree() == Some(1));
        if lin.is_empty() {
            eqs = rest;
            break;
        }
        // [A | b] of the linear block (A y + b = 0), rows normalised
        let k = lin.len();
        let mut a = vec![0.0; k * nv];
        let mut b = vec![0.0; k];
        for (i, p) in lin.iter().enumerate() {
            for (e, &c) in p.terms() {
                match e.iter().position(|&d| d == 1) {
                    Some(v) => a[i * nv + v] = c,
                    None => b[i] = c,
                }
            }
        }
        let Elimination {
            pivots,
            expr,
            inconsistent,
            rank,
            ..
        } = eliminate(&a, &b, k, nv);
        if inconsistent {
            return Ok(Reduced::InconsistentLinear);
        }
        dependent += k - rank;
        // the new free unknowns: the non-pivot ones
        let free_pos: Vec<usize> = (0..nv).filter(|v| !pivots.contains(v)).collect();
        let nf = free_pos.len();
        // substitutes of the current unknowns in the new ones
        let subs: Vec<MultiPoly<f64>> = (0..nv)
            .map(|v| match pivots.iter().position(|&p| p == v) {
                Some(r) => {
                    let (off, coefs) = &expr[r];
                    let mut t: Vec<(Vec<u32>, f64)> = vec![(vec![0; nf], *off)];
                    for (j, &fv) in free_pos.iter().enumerate() {
                        let c = coefs[fv];
                        if c != 0.0 {
                            let mut e = vec![0; nf];
                            e[j] = 1;
                            t.push((e, c));
                        }
                    }
                    MultiPoly::from_terms(nf, t)
                }
                None => {
                    let j = free_pos.iter().position(|&f| f == v).unwrap_or(0);
                    MultiPoly::var(nf, j)
                }
            })
            .collect::<Result<_, _>>()?;
        eqs = rest
            .iter()
            .map(|p| substitute_clean(p, &subs))
            .collect::<Result<_, _>>()?;
        // compose the affine map: y = off + C z_old, z_old = S(z_new)
        let mut off = affine.offset.clone();
        let mut coef = vec![0.0; n * nf];
        for kk in 0..n {
            for v in 0..nv {
                let c = affine.coef[kk * nv + v];
                if c == 0.0 {
                    continue;
                }
                for (e, &sc) in subs[v].terms() {
                    match e.iter().position(|&d| d == 1) {
                        Some(j) => coef[kk * nf + j] += c * sc,
                        None => off[kk] += c * sc,
                    }
                }
            }
        }
        affine = Affine {
            offset: off,
            coef,
            free: free_pos.iter().map(|&v| affine.free[v]).collect(),
        };
        if nf == 0 {
            // every remaining equation is now a constant
            for p in &eqs {
                if !p.is_zero() {
                    return Ok(Reduced::ConstantEquation);
                }
                dependent += 1;
            }
            eqs.clear();
            break;
        }
    }
    Ok(Reduced::System {
        polys: eqs.iter().map(normalise).collect(),
        affine,
        dependent,
    })
}

struct Elimination {
    /// Pivot unknown of each independent row, in the order chosen.
    pivots: Vec<usize>,
    /// Each pivot unknown as `offset + sum_v coefs[v] y_v` over the non-pivot unknowns.
    expr: Vec<(f64, Vec<f64>)>,
    inconsistent: bool,
    rank: usize,
    /// The rows the pivots came from (the others are dependent).
    pivot_rows: Vec<usize>,
}

/// Reduced row echelon form of `[A | b]` (`k x nv`, `A y + b = 0`) by complete pivoting.
fn eliminate(a: &[f64], b: &[f64], k: usize, nv: usize) -> Elimination {
    let mut w: Vec<Vec<f64>> = (0..k)
        .map(|i| {
            let mut r: Vec<f64> = a[i * nv..(i + 1) * nv].to_vec();
            r.push(b[i]);
            let s = r[..nv]
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs()))
                .max(r[nv].abs());
            if s > 0.0 {
                r.iter_mut().for_each(|x| *x /= s);
            }
            r
        })
        .collect();
    let scale = w
        .iter()
        .flat_map(|r| r[..nv].iter())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let mut pivots: Vec<usize> = Vec::new();
    let mut pivot_rows: Vec<usize> = Vec::new();
    let mut used = vec![false; k];
    loop {
        let mut best: Option<(usize, usize, f64)> = None;
        for i in (0..k).filter(|&i| !used[i]) {
            for v in (0..nv).filter(|v| !pivots.contains(v)) {
                let x = w[i][v].abs();
                if best.is_none_or(|(_, _, bx)| x > bx) {
                    best = Some((i, v, x));
                }
            }
        }
        let Some((i, v, x)) = best else { break };
        if x <= LINEAR_RANK_TOL * scale || x == 0.0 {
            break;
        }
        used[i] = true;
        let piv = w[i][v];
        let row: Vec<f64> = w[i].iter().map(|y| y / piv).collect();
        w[i] = row.clone();
        for (r, wr) in w.iter_mut().enumerate() {
            if r == i {
                continue;
            }
            let f = wr[v];
            if f != 0.0 {
                for (x, y) in wr.iter_mut().zip(&row) {
                    *x -= f * y;
                }
            }
        }
        pivots.push(v);
        pivot_rows.push(i);
    }
    let rank = pivots.len();
    let inconsistent = (0..k)
        .filter(|&i| !used[i])
        .any(|i| w[i][nv].abs() > 1e3 * LINEAR_RANK_TOL);
    // pivot rows: y_p + sum_{v free} w[v] y_v + w[nv] = 0
    let mut expr = Vec::with_capacity(rank);
    for &i in pivot_rows.iter() {
        let coefs: Vec<f64> = (0..nv)
            .map(|v| if pivots.contains(&v) { 0.0 } else { -w[i][v] })
            .collect();
        expr.push((-w[i][nv], coefs));
    }
    Elimination {
        pivots,
        expr,
        inconsistent,
        rank,
        pivot_rows,
    }
}

/// `p(subs)` with every coefficient that cancels to rounding level dropped
/// ([`CANCELLATION`], measured against the same composition of the moduli).
pub(crate) fn substitute_clean(
    p: &MultiPoly<f64>,
    subs: &[MultiPoly<f64>],
) -> Result<MultiPoly<f64>, BezoutianError> {
    let value = p.compose(subs)?;
    let abs_p = p.map(|c| c.abs());
    let abs_s: Vec<MultiPoly<f64>> = subs.iter().map(|s| s.map(|c| c.abs())).collect();
    let size = abs_p.compose(&abs_s)?;
    let mut out = MultiPoly::zero(value.nvars());
    for (e, c) in value.terms() {
        let m = size.coeff_of(e).copied().unwrap_or(0.0);
        if c.abs() > CANCELLATION * m {
            out.add_term(e.clone(), *c);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    fn poly(n: usize, t: &[(&[u32], f64)]) -> MultiPoly<f64> {
        MultiPoly::from_terms(n, t.iter().map(|(e, c)| (e.to_vec(), *c)).collect()).unwrap()
    }
    #[test]
    fn balancing_finds_the_scale_of_large_roots() {
        // 1e-12 x^2 + 1e-12 y^2 - 2: roots of size ~1.4e6 = 2^20.4
        let f = poly(2, &[(&[2, 0], 1e-12), (&[0, 2], 1e-12), (&[0, 0], -2.0)]);
        let g = poly(2, &[(&[2, 0], 1e-12), (&[0, 2], 4e-12), (&[0, 0], -5.0)]);
        let b = balance(&[f, g]);
        assert!(b.var_exp.iter().all(|&a| (19..=21).contains(&a)), "{b:?}");
    }
    #[test]
    fn linear_equations_are_solved_and_substituted() {
        // x + y - 2 = 0, x^2 - y - 1 = 0 -> one quadratic in one unknown
        let f = poly(2, &[(&[1, 0], 1.0), (&[0, 1], 1.0), (&[0, 0], -2.0)]);
        let g = poly(2, &[(&[2, 0], 1.0), (&[0, 1], -1.0), (&[0, 0], -1.0)]);
        let Reduced::System {
            polys,
            affine,
            dependent,
        } = eliminate_linear(&[f, g]).unwrap()
        else {
            panic!()
        };
        assert_eq!((polys.len(), affine.free.len(), dependent), (1, 1, 0));
        assert_eq!(polys[0].total_degree(), Some(2));
        // parallel lines
        let a = poly(2, &[(&[1, 0], 1.0), (&[0, 1], 2.0), (&[0, 0], -1.0)]);
        let b = poly(2, &[(&[1, 0], 2.0), (&[0, 1], 4.0), (&[0, 0], -3.0)]);
        assert!(matches!(
            eliminate_linear(&[a.clone(), b]).unwrap(),
            Reduced::InconsistentLinear
        ));
        // the same line twice: dependent, no unknown determined beyond one
        let Reduced::System {
            dependent, affine, ..
        } = eliminate_linear(&[a.clone(), a.scale(&2.0)]).unwrap()
        else {
            panic!()
        };
        assert_eq!((dependent, affine.free.len()), (1, 1));
        // x^2 - y^2 - 1 with x = y + 1: 2y, linear after substitution; then y = 0, x = 1
        let l = poly(2, &[(&[1, 0], 1.0), (&[0, 1], -1.0), (&[0, 0], -1.0)]);
        let h = poly(2, &[(&[2, 0], 1.0), (&[0, 2], -1.0), (&[0, 0], -1.0)]);
        let Reduced::System { polys, affine, .. } = eliminate_linear(&[l, h]).unwrap() else {
            panic!()
        };
        assert!(polys.is_empty() && affine.free.is_empty());
        let y = affine.lift(&[]);
        assert!(
            (y[0].re - 1.0).abs() < 1e-15 && y[1].re.abs() < 1e-15,
            "{y:?}"
        );
    }
}
