//! Elimination templates: all roots of a square system from one sparse linear elimination and
//! one small eigenproblem (the *action-matrix* method).
//!
//! ## The maths
//!
//! Let `f₁..f_s` be polynomials in `x₁..x_n` with finitely many common roots. A template is a
//! list of products `m·f_i` (monomial times equation) written as the rows of a matrix `M` whose
//! columns are monomials, split in three groups: `M = [M_E | M_R | M_B]`. `B` is a set of
//! monomials (the *basis*, containing `1` and every `x_j`), `R = x_k·B \ B` the monomials that
//! multiplication by the *action variable* `x_k` takes out of `B`, and `E` everything else.
//! Every row vanishes at every root `p`, so with the monomial vectors `e(p), r(p), b(p)`:
//!
//! ```text
//! M_E e(p) + M_R r(p) + M_B b(p) = 0.
//! ```
//!
//! If `[M_E | M_R]` has full column rank (the template *reduces* `R`), then
//! `r(p) = −T b(p)` with `T` the `R` rows of `[M_E | M_R]⁺ M_B`, and the `|B|×|B|` *action
//! matrix* `A` — row `β` is the unit vector of `x_k β` when `x_k β ∈ B`, or row `x_k β` of `−T`
//! when `x_k β ∈ R` — satisfies
//!
//! ```text
//! A b(p) = x_k(p) b(p)
//! ```
//!
//! for **every** root `p`, whatever else the template contains: each row of `A` is a
//! combination of the equations, which vanish at `p`. So the roots are among the eigenpairs of
//! `A`, and a root's coordinates are the ratios `b_{x_j} / b_1` of its eigenvector. When `|B|`
//! exceeds the number of roots, the extra eigenpairs are *spurious*: they satisfy no equation,
//! and [`TemplateRoot::residual`] (the backward error of the original equations at the
//! candidate) tells them apart. Nothing here depends on how the template was found; the
//! crate's tests plant roots in random systems and recover them, and `forward-kinematics` ships
//! templates for the Gough–Stewart platform (found offline by elimination over a prime field,
//! its `tools/template.py`).
//!
//! ## Numerics
//!
//! The rows are normalised to unit 2-norm. A square `[M_E | M_R]` (after
//! [`EliminationTemplate::with_redundant`]) is factored by faer's supernodal sparse LU with
//! partial pivoting (the symbolic analysis — a fill-reducing column order — once per template,
//! the numeric workspaces pooled across solves). Only the `R` rows of the solution are needed,
//! so `T` is computed through the transpose: `Z` solves `[M_E | M_R]ᵀ Z = E_R` (the unit vectors
//! of the `R` columns, `|R|` right-hand sides instead of `|B|`), then `T = Zᵀ M_B`. A template
//! with more rows than columns is reduced by dense Householder QR (least squares on a system
//! consistent at the roots). A probe measures the digits lost: `z` solves `Mᵀ z = Mᵀ x` (`M z =
//! M x` for the QR route) for a fixed `x`, and `‖z − x‖ / ‖x‖ ≈ κ ε`
//! ([`TemplateSolve::elimination_error`], refused above
//! [`TemplateOptions::max_elimination_error`]). The action matrix is balanced (Parlett–Reinsch)
//! before faer's eigensolver; each eigenpair is checked by its backward error
//! `‖A v − λ v‖ / (‖A‖_F ‖v‖)`, and when one misses [`TemplateOptions::residual_tol`] the
//! checked QZ of [`crate::generalized_eigen_checked`] on `(A, I)` is used instead. A root's
//! coordinates are read as `v[x_j β] / v[β]` over the basis pair with the largest `|v[β]|`: a
//! root far from the origin has an eigenvector dominated by its high-degree entries, and
//! `v[x_j] / v[1]` would lose its digits.
//!
//! ## Polishing
//!
//! The candidates carry the eigenvector's rounding, amplified by the elimination's condition
//! (typically 1e-10..1e-7 relative). [`TemplateOptions::newton_steps`] Newton steps on the
//! *original* equations (square systems: as many equations as unknowns) remove it; a step is
//! kept only when it lowers the backward error, so a candidate never gets worse (a spurious
//! one stays spurious). [`TemplateRoot::residual`] is that backward error,
//! `max_i |f_i(x)| / Σ_t |c_t| Π_k max(1, |x_k|)^{e_k}`, at the returned point: about `ε` at a
//! root, of order one at a spurious candidate.

use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::solvers::SolveLstsq;
use faer::sparse::linalg::lu::{NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, Mat, Par};
use num_complex::Complex64;

use crate::error::BezoutianError;
use crate::eval::System;
use crate::multi::MultiPoly;
use crate::pencil::{PencilOptions, generalized_eigen_checked};

/// Tolerances and polishing of [`EliminationTemplate::solve`].
///
/// Built from [`Default`] and the setters (the struct may gain fields):
///
/// ```
/// let opts = bezoutian::TemplateOptions::default().newton_steps(2).residual_tol(1e-10);
/// assert_eq!(opts.newton_steps, 2);
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct TemplateOptions {
    /// Every eigenpair of the action matrix must have backward error
    /// `‖A v − λ v‖ / (‖A‖_F ‖v‖) <= residual_tol`. Default `1e-9`, as
    /// [`PencilOptions::residual_tol`]: backward-stable eigensolvers give `O(n ε)`.
    pub residual_tol: f64,
    /// The elimination is refused when its probe error (see [`TemplateSolve::elimination_error`])
    /// exceeds this. Default `1e-3`: the candidates then keep at most three digits, too few for
    /// Newton to be sure of converging to the root they stand for (a non-generic instance for
    /// which the template does not reduce `R`, e.g. a coefficient that vanishes).
    pub max_elimination_error: f64,
    /// Newton steps on the original equations applied to each candidate (square systems only;
    /// a step is kept only if it lowers the backward error). Default `1`: from the candidates'
    /// usual 1e-10..1e-7 relative error one step reaches rounding level. `0` returns the
    /// eigenvectors' reading unchanged (a caller that refines in coordinates of its own).
    pub newton_steps: usize,
    /// Whether to compute [`TemplateRoot::residual`] for every candidate. Default `true`;
    /// a caller that judges candidates by equations of its own can save the evaluations.
    pub residuals: bool,
}

impl Default for TemplateOptions {
    fn default() -> Self {
        TemplateOptions {
            residual_tol: 1e-9,
            max_elimination_error: 1e-3,
            newton_steps: 1,
            residuals: true,
        }
    }
}

impl TemplateOptions {
    /// Sets [`TemplateOptions::residual_tol`].
    pub fn residual_tol(mut self, tol: f64) -> Self {
        self.residual_tol = tol;
        self
    }
    /// Sets [`TemplateOptions::max_elimination_error`].
    pub fn max_elimination_error(mut self, limit: f64) -> Self {
        self.max_elimination_error = limit;
        self
    }
    /// Sets [`TemplateOptions::newton_steps`].
    pub fn newton_steps(mut self, steps: usize) -> Self {
        self.newton_steps = steps;
        self
    }
    /// Sets [`TemplateOptions::residuals`].
    pub fn residuals(mut self, on: bool) -> Self {
        self.residuals = on;
        self
    }
}

/// A template: which products `m·f_i` to stack, and the basis of the action matrix.
///
/// Built once from the monomial supports of the equations; [`EliminationTemplate::solve`]
/// then takes the coefficients of one instance.
#[derive(Clone, Debug)]
pub struct EliminationTemplate {
    nvars: usize,
    action: usize,
    supports: Vec<Vec<Vec<u32>>>,
    /// Per row: its equation and, per term of that equation, the column.
    rows: Vec<(usize, Vec<usize>)>,
    n_elim: usize,
    n_red: usize,
    /// The eliminated monomials, by column.
    elim: Vec<Vec<u32>>,
    basis: Vec<Vec<u32>>,
    /// Per basis monomial `β`: `Ok(j)` when `x_k β` is basis monomial `j`, `Err(r)` when it
    /// is reducible monomial `r`.
    image: Vec<Result<usize, usize>>,
    one: usize,
    coords: Vec<usize>,
    /// Per variable `j`: the basis pairs `(β, x_j β)`.
    shifts: Vec<Vec<(usize, usize)>>,
    sparse: std::sync::Arc<OnceLock<Result<SparseElim, String>>>,
}

/// One eigenpair of the action matrix read as a point.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct TemplateRoot {
    /// `x_j = v[x_j β] / v[β]`, j = 1..n, over the basis pair of largest `|v[β]|`, then
    /// polished by [`TemplateOptions::newton_steps`] Newton steps.
    pub point: Vec<Complex64>,
    /// The eigenvalue (the value of the action variable; equals `point[action]` at a root).
    pub eigenvalue: Complex64,
    /// Backward error of the eigenpair.
    pub eigen_residual: f64,
    /// Backward error of the original equations at `point` (see the module documentation):
    /// about `ε` at a root, of order one at a spurious candidate. `None` when
    /// [`TemplateOptions::residuals`] is off.
    pub residual: Option<f64>,
}

/// The eigenpairs of one solve, and how well conditioned its elimination was.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct TemplateSolve {
    /// One candidate per eigenpair; the roots of the system are among them.
    pub candidates: Vec<TemplateRoot>,
    /// Relative error `‖z − x‖ / ‖x‖` of the elimination on a probe: `z` solves
    /// `[M_E | M_R]ᵀ z = [M_E | M_R]ᵀ x` (or `[M_E | M_R] z = [M_E | M_R] x` for a template
    /// with more rows than columns) for a fixed pseudo-random `x`. About `κ ε`, with `κ` the
    /// condition number of `[M_E | M_R]`: how many digits the candidates lost.
    pub elimination_error: f64,
    /// Whether faer's eigensolver failed its check and the QZ fall-back was used.
    pub used_qz: bool,
}

fn template_error(reason: String) -> BezoutianError {
    BezoutianError::Template { reason }
}

fn times_var(m: &[u32], k: usize) -> Vec<u32> {
    let mut e = m.to_vec();
    e[k] += 1;
    e
}

/// A template column, before the columns are numbered.
#[derive(Clone, Copy)]
enum Col {
    Elim(usize),
    Red(usize),
    Basis(usize),
}

/// The basis and what the action does to it: the index of every basis monomial, where `1` and
/// each variable are, the pairs `(β, x_j β)` inside the basis, and for each `β` where `x_k β`
/// goes (a basis monomial, or a reducible monomial of `R = x_k B \ B`, numbered in the order
/// of `B`).
struct BasisMap {
    index: HashMap<Vec<u32>, usize>,
    one: usize,
    coords: Vec<usize>,
    shifts: Vec<Vec<(usize, usize)>>,
    image: Vec<Result<usize, usize>>,
    reducible: HashMap<Vec<u32>, usize>,
}

impl BasisMap {
    fn new(nvars: usize, basis: &[Vec<u32>], action: usize) -> Result<Self, BezoutianError> {
        let mut index = HashMap::new();
        for (j, b) in basis.iter().enumerate() {
            if index.insert(b.clone(), j).is_some() {
                return Err(template_error(format!(
                    "basis monomial {b:?} is listed twice"
                )));
            }
        }
        let zero = vec![0u32; nvars];
        let one = *index
            .get(&zero)
            .ok_or_else(|| template_error("the basis lacks the monomial 1".into()))?;
        let coords = (0..nvars)
            .map(|j| {
                index.get(&times_var(&zero, j)).copied().ok_or_else(|| {
                    template_error(format!("the basis lacks the variable x{}", j + 1))
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let shifts = (0..nvars)
            .map(|j| {
                basis
                    .iter()
                    .enumerate()
                    .filter_map(|(b, m)| index.get(&times_var(m, j)).map(|&c| (b, c)))
                    .collect()
            })
            .collect();
        let mut reducible: HashMap<Vec<u32>, usize> = HashMap::new();
        let image = basis
            .iter()
            .map(|b| {
                let xb = times_var(b, action);
                match index.get(&xb) {
                    Some(&j) => Ok(j),
                    None => {
                        let n = reducible.len();
                        Err(*reducible.entry(xb).or_insert(n))
                    }
                }
            })
            .collect();
        Ok(BasisMap {
            index,
            one,
            coords,
            shifts,
            image,
            reducible,
        })
    }
}

/// Refuses malformed shapes: an action variable out of range, an exponent vector of the wrong
/// length, a row multiplying an equation that does not exist.
fn check_shapes(
    nvars: usize,
    supports: &[Vec<Vec<u32>>],
    rows: &[(usize, Vec<u32>)],
    basis: &[Vec<u32>],
    action: usize,
) -> Result<(), BezoutianError> {
    if action >= nvars {
        return Err(BezoutianError::BadVariable {
            index: action,
            detail: "action variable out of range",
        });
    }
    let bad_len = supports
        .iter()
        .flatten()
        .chain(rows.iter().map(|(_, m)| m))
        .chain(basis.iter())
        .find(|m| m.len() != nvars);
    if let Some(m) = bad_len {
        return Err(BezoutianError::DimensionMismatch {
            what: "template exponent vector",
            expected: nvars,
            found: m.len(),
        });
    }
    if let Some((i, _)) = rows.iter().find(|(i, _)| *i >= supports.len()) {
        return Err(template_error(format!(
            "a row multiplies equation {i}, but there are {} equations",
            supports.len()
        )));
    }
    Ok(())
}

/// A template row before the columns are numbered: the equation and where each term goes.
type NumberedRow = (usize, Vec<Col>);

/// The columns of every row's terms: basis and reducible monomials by the [`BasisMap`], every
/// other monomial an eliminated one, numbered in order of first appearance (returned by column).
/// Refused when a reducible monomial occurs in no row (the template could not reduce it).
fn number_columns(
    supports: &[Vec<Vec<u32>>],
    rows: &[(usize, Vec<u32>)],
    map: &BasisMap,
    action: usize,
) -> Result<(Vec<NumberedRow>, Vec<Vec<u32>>), BezoutianError> {
    let mut elim_index: HashMap<Vec<u32>, usize> = HashMap::new();
    let mut seen_red = vec![false; map.reducible.len()];
    let mut numbered = Vec::with_capacity(rows.len());
    for (i, m) in rows {
        let cols = supports[*i]
            .iter()
            .map(|e| {
                let mono: Vec<u32> = e.iter().zip(m).map(|(a, b)| a + b).collect();
                if let Some(&j) = map.index.get(&mono) {
                    Col::Basis(j)
                } else if let Some(&r) = map.reducible.get(&mono) {
                    seen_red[r] = true;
                    Col::Red(r)
                } else {
                    let n = elim_index.len();
                    Col::Elim(*elim_index.entry(mono).or_insert(n))
                }
            })
            .collect();
        numbered.push((*i, cols));
    }
    if let Some(r) = seen_red.iter().position(|s| !s) {
        let mono = map
            .reducible
            .iter()
            .find(|(_, v)| **v == r)
            .map(|(k, _)| k.clone())
            .unwrap_or_default();
        return Err(template_error(format!(
            "monomial {mono:?} = x{}·(basis) occurs in no row: the template cannot reduce it",
            action + 1
        )));
    }
    let mut elim = vec![Vec::new(); elim_index.len()];
    for (m, j) in elim_index {
        elim[j] = m;
    }
    Ok((numbered, elim))
}

impl EliminationTemplate {
    /// A template on `nvars` variables: `supports[i]` lists the monomials (exponent vectors) of
    /// equation `i`, `rows` the products `(i, m)` meaning `m·f_i`, `basis` the monomials `B`,
    /// `action` the index `k` of the action variable.
    ///
    /// Refused when an index or exponent vector is malformed, when `B` lacks `1` or a variable,
    /// or when a monomial of `R = x_k·B \ B` occurs in no row (it could not be reduced).
    ///
    /// ```
    /// use bezoutian::EliminationTemplate;
    /// // x² − 3x + 2 = 0 (one variable): rows f and x·f, basis {1, x}, action x
    /// let t = EliminationTemplate::new(
    ///     1,
    ///     vec![vec![vec![2], vec![1], vec![0]]],
    ///     vec![(0, vec![0])],
    ///     vec![vec![0], vec![1]],
    ///     0,
    /// )?;
    /// let s = t.solve(&[&[1.0, -3.0, 2.0]], &Default::default())?;
    /// let mut x: Vec<f64> = s.candidates.iter().map(|c| c.point[0].re).collect();
    /// x.sort_by(f64::total_cmp);
    /// approx::assert_abs_diff_eq!(x[0], 1.0, epsilon = 1e-12);
    /// approx::assert_abs_diff_eq!(x[1], 2.0, epsilon = 1e-12);
    /// // both candidates are roots: backward error at rounding level
    /// assert!(s.candidates.iter().all(|c| c.residual.unwrap() < 1e-15));
    /// # Ok::<(), bezoutian::BezoutianError>(())
    /// ```
    pub fn new(
        nvars: usize,
        supports: Vec<Vec<Vec<u32>>>,
        rows: Vec<(usize, Vec<u32>)>,
        basis: Vec<Vec<u32>>,
        action: usize,
    ) -> Result<Self, BezoutianError> {
        check_shapes(nvars, &supports, &rows, &basis, action)?;
        let map = BasisMap::new(nvars, &basis, action)?;
        let (numbered, elim) = number_columns(&supports, &rows, &map, action)?;
        let (n_elim, n_red) = (elim.len(), map.reducible.len());
        // columns: E, then R, then B
        let rows = numbered
            .into_iter()
            .map(|(i, cols)| {
                let cols = cols
                    .into_iter()
                    .map(|c| match c {
                        Col::Elim(j) => j,
                        Col::Red(r) => n_elim + r,
                        Col::Basis(j) => n_elim + n_red + j,
                    })
                    .collect();
                (i, cols)
            })
            .collect();
        Ok(EliminationTemplate {
            nvars,
            action,
            supports,
            rows,
            n_elim,
            n_red,
            elim,
            basis,
            image: map.image,
            one: map.one,
            coords: map.coords,
            shifts: map.shifts,
            sparse: Default::default(),
        })
    }

    /// The same template with the columns of the eliminated monomials `redundant` dropped.
    ///
    /// Valid when, for the instances to be solved, each dropped column is a linear combination
    /// of the kept eliminated columns (a generic property, checked once over a prime field by
    /// whoever made the template): then `M_E e + M_R r + M_B b = 0` holds with the kept
    /// columns and modified unknowns `e`, and `r` — all the action matrix needs — is unchanged.
    /// Templates often have such columns; dropping them makes `[M_E | M_R]` square.
    /// Refused when a monomial is not an eliminated one.
    pub fn with_redundant(mut self, redundant: &[Vec<u32>]) -> Result<Self, BezoutianError> {
        let index: HashMap<&Vec<u32>, usize> =
            self.elim.iter().enumerate().map(|(j, m)| (m, j)).collect();
        let mut drop = vec![false; self.n_elim];
        for m in redundant {
            match index.get(m) {
                Some(&j) => drop[j] = true,
                None => {
                    return Err(template_error(format!(
                        "redundant monomial {m:?} is not an eliminated monomial of the template"
                    )));
                }
            }
        }
        // new column numbers: kept E columns in order, then R, then B
        let mut map = Vec::with_capacity(self.n_elim);
        let mut next = 0;
        for d in &drop {
            map.push((!d).then(|| {
                next += 1;
                next - 1
            }));
        }
        let kept = next;
        let shift = self.n_elim - kept;
        for (_, cols) in &mut self.rows {
            for c in cols.iter_mut() {
                *c = if *c < self.n_elim {
                    map[*c].unwrap_or(usize::MAX)
                } else {
                    *c - shift
                };
            }
        }
        self.elim = self
            .elim
            .into_iter()
            .zip(&drop)
            .filter(|(_, d)| !**d)
            .map(|(m, _)| m)
            .collect();
        self.n_elim = kept;
        self.sparse = Default::default();
        if self.rows.len() < self.n_elim + self.n_red {
            return Err(template_error(format!(
                "{} rows cannot reduce {} eliminated and {} reducible monomials",
                self.rows.len(),
                self.n_elim,
                self.n_red
            )));
        }
        Ok(self)
    }

    /// `(rows, columns)` of the template matrix.
    pub fn shape(&self) -> (usize, usize) {
        (self.rows.len(), self.n_elim + self.n_red + self.basis.len())
    }

    /// `|B|`, the size of the action matrix (and the number of candidates of a solve).
    pub fn basis_size(&self) -> usize {
        self.basis.len()
    }

    /// The number of terms equation `i` must be given (the length of its support).
    pub fn terms(&self, i: usize) -> Option<usize> {
        self.supports.get(i).map(Vec::len)
    }

    /// Number of variables.
    pub fn nvars(&self) -> usize {
        self.nvars
    }

    /// Index of the action variable.
    pub fn action(&self) -> usize {
        self.action
    }

    /// The action matrix `A` of one instance (`coeffs[i][t]`: coefficient of term `t` of the
    /// support of equation `i`), and the probe error of its elimination
    /// ([`TemplateSolve::elimination_error`]).
    pub fn action_matrix(&self, coeffs: &[&[f64]]) -> Result<(Mat<f64>, f64), BezoutianError> {
        let scales = self.row_scales(coeffs)?;
        let (m, _) = self.shape();
        let left = self.n_elim + self.n_red;
        let (t, error) = if m == left {
            self.sparse()?.reduce(self, coeffs, &scales)?
        } else {
            self.reduce_dense(coeffs, &scales)
        };
        Ok((self.assemble(&t), error))
    }

    /// Checks the coefficients of one instance (counts, finite values, no zero equation) and
    /// returns each equation's row scale `1 / ‖f_i‖₂`.
    fn row_scales(&self, coeffs: &[&[f64]]) -> Result<Vec<f64>, BezoutianError> {
        if coeffs.len() != self.supports.len() {
            return Err(BezoutianError::DimensionMismatch {
                what: "template equations",
                expected: self.supports.len(),
                found: coeffs.len(),
            });
        }
        for (c, s) in coeffs.iter().zip(&self.supports) {
            if c.len() != s.len() {
                return Err(BezoutianError::DimensionMismatch {
                    what: "template equation terms",
                    expected: s.len(),
                    found: c.len(),
                });
            }
            if c.iter().any(|x| !x.is_finite()) {
                return Err(BezoutianError::NonFinite {
                    what: "template coefficients",
                });
            }
        }
        let norms: Vec<f64> = coeffs
            .iter()
            .map(|c| c.iter().map(|x| x * x).sum::<f64>().sqrt())
            .collect();
        if norms.contains(&0.0) {
            return Err(BezoutianError::ZeroPolynomial {
                what: "a template equation",
            });
        }
        let (m, _) = self.shape();
        if m < self.n_elim + self.n_red {
            return Err(template_error(format!(
                "{m} rows cannot reduce {} eliminated and {} reducible monomials (drop the \
                 redundant eliminated columns with `with_redundant`)",
                self.n_elim, self.n_red
            )));
        }
        Ok(norms.iter().map(|n| 1.0 / n).collect())
    }

    /// `T` (the `R` rows of `[M_E | M_R]⁺ M_B`, `|R| × |B|`) and the probe error, for a
    /// template with more rows than columns: dense Householder QR, least squares.
    fn reduce_dense(&self, coeffs: &[&[f64]], scales: &[f64]) -> (Mat<f64>, f64) {
        let (m, _) = self.shape();
        let left = self.n_elim + self.n_red;
        let nb = self.basis.len();
        let mut ml = Mat::<f64>::zeros(m, left);
        let mut mb = Mat::<f64>::zeros(m, nb);
        for (row, (i, cols)) in self.rows.iter().enumerate() {
            for (c, &col) in coeffs[*i].iter().zip(cols) {
                if col == usize::MAX {
                    continue;
                } else if col < left {
                    ml[(row, col)] += c * scales[*i];
                } else {
                    mb[(row, col - left)] += c * scales[*i];
                }
            }
        }
        let x = probe(left);
        let xm = Mat::<f64>::from_fn(left, 1, |i, _| x[i]);
        let mut z = &ml * &xm;
        let qr = ml.qr();
        qr.solve_lstsq_in_place(z.as_mut());
        qr.solve_lstsq_in_place(mb.as_mut());
        let t = mb.subrows(self.n_elim, self.n_red).to_owned();
        let error = probe_error(&x, (0..left).map(|i| z[(i, 0)]));
        (t, error)
    }

    /// The action matrix from `T`: row `β` is the unit vector of `x_k β` when it is a basis
    /// monomial, else row `x_k β` of `−T`.
    fn assemble(&self, t: &Mat<f64>) -> Mat<f64> {
        let nb = self.basis.len();
        let mut a = Mat::<f64>::zeros(nb, nb);
        for (beta, img) in self.image.iter().enumerate() {
            match *img {
                Ok(j) => a[(beta, j)] = 1.0,
                Err(r) => {
                    for j in 0..nb {
                        a[(beta, j)] = -t[(r, j)];
                    }
                }
            }
        }
        a
    }

    /// The sparse pattern of `[M_E | M_R]` and its symbolic LU (a fill-reducing column order),
    /// computed once.
    fn sparse(&self) -> Result<&SparseElim, BezoutianError> {
        self.sparse
            .get_or_init(|| SparseElim::new(self))
            .as_ref()
            .map_err(|e| template_error(format!("symbolic LU of the template: {e}")))
    }

    /// Every eigenpair of the action matrix of one instance, read as a point (and polished,
    /// see the module documentation). The roots of the system are among the candidates;
    /// [`TemplateRoot::residual`] tells the spurious ones.
    pub fn solve(
        &self,
        coeffs: &[&[f64]],
        opts: &TemplateOptions,
    ) -> Result<TemplateSolve, BezoutianError> {
        let (a, elimination_error) = self.action_matrix(coeffs)?;
        if elimination_error.is_nan() || elimination_error > opts.max_elimination_error {
            return Err(template_error(format!(
                "the elimination lost every digit (probe error {elimination_error:.1e} > \
                 {:.0e}): this instance is not generic for the template",
                opts.max_elimination_error
            )));
        }
        let (pairs, used_qz) = eigenpairs(&a, opts.residual_tol)?;
        let system = (opts.residuals || opts.newton_steps > 0)
            .then(|| self.system(coeffs))
            .transpose()?;
        let square = self.supports.len() == self.nvars;
        let candidates = pairs
            .into_iter()
            .map(|(lam, v, res)| {
                let mut point = self.read_point(&v);
                let residual = system.as_ref().map(|s| {
                    if square && opts.newton_steps > 0 {
                        s.newton(&mut point, opts.newton_steps)
                    } else {
                        s.residual(&point)
                    }
                });
                TemplateRoot {
                    point,
                    eigenvalue: lam,
                    eigen_residual: res,
                    residual: residual.filter(|_| opts.residuals),
                }
            })
            .collect();
        Ok(TemplateSolve {
            candidates,
            elimination_error,
            used_qz,
        })
    }

    /// The instance's equations as a flat system for residuals and Newton.
    fn system(&self, coeffs: &[&[f64]]) -> Result<System, BezoutianError> {
        let polys = self
            .supports
            .iter()
            .zip(coeffs)
            .map(|(s, c)| {
                MultiPoly::from_terms(
                    self.nvars,
                    s.iter().cloned().zip(c.iter().copied()).collect(),
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(System::new(&polys))
    }

    /// The coordinates of an eigenvector `v`: `x_j = v[x_j β] / v[β]` with the basis pair
    /// `(β, x_j β)` of largest `|v[β]|`. The eigenvector's error is about `ε ‖v‖` in every
    /// entry, so the ratio of two large entries keeps the most digits; `v[x_j]/v[1]` would lose
    /// them all for a root far from the origin, whose vector is dominated by high degrees.
    fn read_point(&self, v: &[Complex64]) -> Vec<Complex64> {
        (0..self.nvars)
            .map(|j| {
                let (b, xb) = self.shifts[j]
                    .iter()
                    .copied()
                    .max_by(|p, q| v[p.0].norm_sqr().total_cmp(&v[q.0].norm_sqr()))
                    .unwrap_or((self.one, self.coords[j]));
                v[xb] / v[b]
            })
            .collect()
    }
}

/// An eigenpair `(λ, v, backward error)`.
type Eigenpair = (Complex64, Vec<Complex64>, f64);

/// Eigenpairs `(λ, v, backward error)` of the action matrix: the eigenvectors of the balanced
/// `D⁻¹ A D` (faer), scaled back by `D`; when one misses `residual_tol` (or faer fails), the
/// checked QZ of `(A, I)` instead (the flag says so).
fn eigenpairs(a: &Mat<f64>, residual_tol: f64) -> Result<(Vec<Eigenpair>, bool), BezoutianError> {
    let nb = a.nrows();
    let norm_a = a.norm_l2();
    if !norm_a.is_finite() {
        return Err(template_error(
            "the action matrix is not finite: this instance is not generic for the template".into(),
        ));
    }
    let (ab, d) = balance(a);
    let pairs: Vec<Eigenpair> = match ab.eigen() {
        Ok(e) => {
            let s = e.S();
            let u = e.U();
            let vecs: Vec<Vec<Complex64>> = (0..nb)
                .map(|j| (0..nb).map(|i| u[(i, j)] * d[i]).collect())
                .collect();
            let res = action_residuals(a, s, &vecs, norm_a);
            vecs.into_iter()
                .zip(res)
                .enumerate()
                .map(|(j, (v, r))| (s[j], v, r))
                .collect()
        }
        Err(_) => Vec::new(),
    };
    let result = if pairs.len() == nb && pairs.iter().all(|p| p.2 <= residual_tol) {
        (pairs, false)
    } else {
        let id = Mat::<f64>::identity(nb, nb);
        let popts = PencilOptions {
            residual_tol,
            ..PencilOptions::default()
        };
        let e = generalized_eigen_checked(a.as_ref(), id.as_ref(), &popts)?;
        let pairs = e
            .pairs
            .into_iter()
            .filter_map(|p| {
                let lam = p.value()?;
                Some((lam, p.vector, p.residual))
            })
            .collect();
        (pairs, true)
    };
    // faer's kernels can leave the vector unit slowing later scalar code
    crate::pencil::settle_vector_unit();
    Ok(result)
}

/// The sparse elimination's fixed data: CSC pattern of `[M_E | M_R]`, where each row's terms
/// go (`slots[row][term]`, `usize::MAX` for basis columns), the basis entries of each row
/// (`(term, basis column)`), the symbolic LU (fill-reducing column order, supernodes), and a
/// pool of numeric workspaces reused across solves (their allocation was an eighth of a solve).
struct SparseElim {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    slots: Vec<Vec<usize>>,
    basis_terms: Vec<Vec<(usize, usize)>>,
    symbolic: SymbolicLu<usize>,
    scratch: StackReq,
    pool: Mutex<Vec<Work>>,
}

impl std::fmt::Debug for SparseElim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseElim")
            .field("columns", &(self.col_ptr.len() - 1))
            .field("nonzeros", &self.row_idx.len())
            .finish_non_exhaustive()
    }
}

/// One solve's storage: the numeric LU, its workspace, the values of `[M_E | M_R]` and the
/// right-hand sides of the transposed solve.
struct Work {
    numeric: NumericLu<usize, f64>,
    mem: MemBuffer,
    values: Vec<f64>,
    rhs: Mat<f64>,
}

impl SparseElim {
    fn new(t: &EliminationTemplate) -> Result<SparseElim, String> {
        let left = t.n_elim + t.n_red;
        let mut entries = Vec::new();
        let mut basis_terms: Vec<Vec<(usize, usize)>> = vec![Vec::new(); t.rows.len()];
        for (row, (_, cols)) in t.rows.iter().enumerate() {
            for (term, &col) in cols.iter().enumerate() {
                if col < left {
                    entries.push((col, row, term));
                } else if col != usize::MAX {
                    basis_terms[row].push((term, col - left));
                }
            }
        }
        entries.sort_unstable();
        let mut col_ptr = vec![0usize; left + 1];
        let mut row_idx = Vec::with_capacity(entries.len());
        let mut slots: Vec<Vec<usize>> = t
            .rows
            .iter()
            .map(|(_, c)| vec![usize::MAX; c.len()])
            .collect();
        for (k, &(col, row, term)) in entries.iter().enumerate() {
            col_ptr[col + 1] = k + 1;
            row_idx.push(row);
            slots[row][term] = k;
        }
        for c in 0..left {
            col_ptr[c + 1] = col_ptr[c + 1].max(col_ptr[c]);
        }
        let pattern =
            SymbolicSparseColMatRef::new_checked(t.rows.len(), left, &col_ptr, None, &row_idx);
        let symbolic =
            factorize_symbolic_lu(pattern, Default::default()).map_err(|e| format!("{e:?}"))?;
        let scratch = StackReq::any_of(&[
            symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_transpose_in_place_scratch::<f64>(t.n_red + 1, Par::Seq),
        ]);
        Ok(SparseElim {
            col_ptr,
            row_idx,
            slots,
            basis_terms,
            symbolic,
            scratch,
            pool: Mutex::new(Vec::new()),
        })
    }

    /// `T` and the probe error for a square template: the numeric LU of `[M_E | M_R]`, then
    /// one transposed solve with the `R` unit vectors and the probe as right-hand sides (see the
    /// module documentation), then `T = Zᵀ M_B`.
    fn reduce(
        &self,
        t: &EliminationTemplate,
        coeffs: &[&[f64]],
        scales: &[f64],
    ) -> Result<(Mat<f64>, f64), BezoutianError> {
        let left = t.n_elim + t.n_red;
        let mut work = self.take_work(left, t.n_red + 1);
        let Work {
            numeric,
            mem,
            values,
            rhs,
        } = &mut work;
        for (row, (i, _)) in t.rows.iter().enumerate() {
            for (c, &slot) in coeffs[*i].iter().zip(&self.slots[row]) {
                if slot != usize::MAX {
                    values[slot] = c * scales[*i];
                }
            }
        }
        let pattern = SymbolicSparseColMatRef::new_checked(
            t.rows.len(),
            left,
            &self.col_ptr,
            None,
            &self.row_idx,
        );
        let mat = SparseColMatRef::new(pattern, values);
        let lu = self
            .symbolic
            .factorize_numeric_lu(
                numeric,
                mat,
                Par::Seq,
                MemStack::new(mem),
                Default::default(),
            )
            .map_err(|e| {
                template_error(format!(
                    "the elimination is singular ({e:?}): this instance is not generic for the \
                     template"
                ))
            })?;
        // right-hand sides: the unit vectors of the R columns, then Mᵀ x for the probe
        let x = probe(left);
        rhs.fill(0.0);
        for r in 0..t.n_red {
            rhs[(t.n_elim + r, r)] = 1.0;
        }
        for c in 0..left {
            let dot: f64 = (self.col_ptr[c]..self.col_ptr[c + 1])
                .map(|k| values[k] * x[self.row_idx[k]])
                .sum();
            rhs[(c, t.n_red)] = dot;
        }
        lu.solve_transpose_in_place_with_conj(Conj::No, rhs.as_mut(), Par::Seq, MemStack::new(mem));
        let error = probe_error(&x, (0..left).map(|i| rhs[(i, t.n_red)]));
        // T = Zᵀ M_B, over the basis entries of each row
        let mut tm = Mat::<f64>::zeros(t.n_red, t.basis.len());
        for (row, (i, _)) in t.rows.iter().enumerate() {
            for &(term, j) in &self.basis_terms[row] {
                let v = coeffs[*i][term] * scales[*i];
                for r in 0..t.n_red {
                    tm[(r, j)] += rhs[(row, r)] * v;
                }
            }
        }
        if let Ok(mut p) = self.pool.lock() {
            p.push(work);
        }
        Ok((tm, error))
    }

    /// A workspace from the pool, or a new one.
    fn take_work(&self, left: usize, nrhs: usize) -> Work {
        self.pool
            .lock()
            .ok()
            .and_then(|mut p| p.pop())
            .unwrap_or_else(|| Work {
                numeric: NumericLu::new(),
                mem: MemBuffer::new(self.scratch),
                values: vec![0.0; self.row_idx.len()],
                rhs: Mat::zeros(left, nrhs),
            })
    }
}

/// Balancing (Parlett & Reinsch 1969, as LAPACK's `dgebal` without permutations): a diagonal
/// `D` of powers of two such that the off-diagonal row and column norms of `D⁻¹ A D` are
/// comparable. An action matrix mixes monomials of different degrees, so its entries span many
/// orders of magnitude; balancing does not change the eigenvalues and makes the computed
/// eigenvectors (`D` times those of the balanced matrix) far more accurate.
fn balance(a: &Mat<f64>) -> (Mat<f64>, Vec<f64>) {
    let n = a.nrows();
    let mut b = a.clone();
    let mut d = vec![1.0f64; n];
    for _sweep in 0..20 {
        let mut changed = false;
        for i in 0..n {
            let (mut c, mut r) = (0.0f64, 0.0f64);
            for k in 0..n {
                if k != i {
                    c += b[(k, i)].abs();
                    r += b[(i, k)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let mut f = 1.0f64;
            let s = c + r;
            let (mut c2, mut r2) = (c, r);
            while c2 < r2 / 2.0 {
                c2 *= 2.0;
                r2 /= 2.0;
                f *= 2.0;
            }
            while c2 >= r2 * 2.0 {
                c2 /= 2.0;
                r2 *= 2.0;
                f /= 2.0;
            }
            if c2 + r2 < 0.95 * s {
                changed = true;
                d[i] *= f;
                for k in 0..n {
                    b[(i, k)] /= f;
                    b[(k, i)] *= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
    (b, d)
}

/// A fixed pseudo-random probe vector with entries in [1, 2) (a Weyl sequence).
fn probe(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 1.0 + ((i as f64 + 1.0) * 0.618_033_988_749_895).fract())
        .collect()
}

/// `max |zᵢ − xᵢ| / max |xᵢ|`, infinite when an entry is not finite.
fn probe_error(x: &[f64], z: impl Iterator<Item = f64>) -> f64 {
    let mut d = 0.0f64;
    let mut nx = 0.0f64;
    for (xi, zi) in x.iter().zip(z) {
        let e = (zi - xi).abs();
        if !e.is_finite() {
            return f64::INFINITY;
        }
        d = d.max(e);
        nx = nx.max(xi.abs());
    }
    d / nx
}

/// Backward errors `‖A v − λ v‖ / (‖A‖_F ‖v‖)` of every pair at once: `A (Re V)` and `A (Im V)`
/// as two real products.
fn action_residuals(
    a: &Mat<f64>,
    lams: faer::diag::DiagRef<'_, Complex64>,
    vecs: &[Vec<Complex64>],
    norm_a: f64,
) -> Vec<f64> {
    let n = a.nrows();
    let k = vecs.len();
    let vr = Mat::<f64>::from_fn(n, k, |i, j| vecs[j][i].re);
    let vi = Mat::<f64>::from_fn(n, k, |i, j| vecs[j][i].im);
    let (ar, ai) = (a * &vr, a * &vi);
    (0..k)
        .map(|j| {
            let lam = lams[j];
            let (mut r2, mut v2) = (0.0, 0.0);
            for i in 0..n {
                let av = Complex64::new(ar[(i, j)], ai[(i, j)]);
                r2 += (av - lam * vecs[j][i]).norm_sqr();
                v2 += vecs[j][i].norm_sqr();
            }
            r2.sqrt() / (norm_a.max(f64::MIN_POSITIVE) * v2.sqrt().max(f64::MIN_POSITIVE))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::tests_support::*;
    use super::*;
    use proptest::prelude::*;

    fn eval(c: &[f64], x: Complex64, y: Complex64) -> Complex64 {
        c[0] * x * x + c[1] * x * y + c[2] * y * y + c[3] * x + c[4] * y + c[5]
    }

    #[test]
    fn a_template_with_more_rows_than_columns_solves_by_least_squares() {
        // the conic template with its first row twice: 7 × 6, the dense QR route
        let m = |a, b| vec![a, b];
        let mut rows = vec![(0, m(0, 0))];
        for i in 0..2 {
            rows.extend([(i, m(0, 0)), (i, m(1, 0)), (i, m(0, 1))]);
        }
        let tall = EliminationTemplate::new(
            2,
            vec![conic_support(), conic_support()],
            rows,
            vec![m(0, 0), m(1, 0), m(0, 1), m(1, 1)],
            0,
        )
        .unwrap();
        assert_eq!(tall.shape(), (7, 10));
        // two conics through (1, 2) and (−0.5, 0.3), generic otherwise
        let through = |c: [f64; 4]| -> Vec<f64> {
            let part = |x: f64, y: f64| c[0] * x * x + c[1] * x * y + c[2] * y * y + c[3] * x;
            let c4 = -(part(1.0, 2.0) - part(-0.5, 0.3)) / (2.0 - 0.3);
            let c5 = -part(1.0, 2.0) - c4 * 2.0;
            vec![c[0], c[1], c[2], c[3], c4, c5]
        };
        let f = through([1.0, 0.3, -0.4, 0.2]);
        let g = through([-0.6, 0.9, 0.5, -0.8]);
        let s = tall.solve(&[&f, &g], &TemplateOptions::default()).unwrap();
        let square = conics()
            .solve(&[&f, &g], &TemplateOptions::default())
            .unwrap();
        assert!(s.elimination_error < 1e-10, "{}", s.elimination_error);
        for (x, y) in [(1.0, 2.0), (-0.5, 0.3)] {
            let hit = s
                .candidates
                .iter()
                .any(|c| (c.point[0] - x).norm() + (c.point[1] - y).norm() < 1e-10);
            assert!(hit, "({x}, {y}) not found");
        }
        // the same four candidates as the square template's
        for c in &square.candidates {
            assert!(
                s.candidates
                    .iter()
                    .any(|d| (c.point[0] - d.point[0]).norm() < 1e-9)
            );
        }
    }

    /// Planted roots: each conic a pair of lines, `f = L₁ L₂`, `g = L₃ L₄`, the roots the four
    /// crossings `Lᵢ ∩ Lⱼ` (distinct `x`, so the action on `x` has simple eigenvalues), the two
    /// mixed so that no coefficient vanishes by design. The polished points are the roots to
    /// rounding and no worse than the unpolished ones; with the residuals off there are none.
    #[test]
    fn polishing_never_worsens_and_residuals_can_be_off() {
        type Line = (f64, f64, f64);
        let product = |(a, b, c): Line, (d, e, g): Line| {
            [
                a * d,
                a * e + d * b,
                b * e,
                a * g + d * c,
                b * g + e * c,
                c * g,
            ]
        };
        let cross = |(a, b, c): Line, (d, e, g): Line| {
            let det = a * e - d * b;
            ((b * g - e * c) / det, (c * d - g * a) / det)
        };
        let lines: [Line; 4] = [
            (-1.0, 1.0, -1.0),
            (2.0, 1.0, -3.0),
            (-3.0, 1.0, 1.0),
            (0.4, 1.0, -2.2),
        ];
        let (f0, g0) = (product(lines[0], lines[1]), product(lines[2], lines[3]));
        let f: Vec<f64> = (0..6).map(|t| f0[t] + 0.3 * g0[t]).collect();
        let g: Vec<f64> = (0..6).map(|t| g0[t] - 0.7 * f0[t]).collect();
        let t = conics();
        let raw = TemplateOptions::default().newton_steps(0);
        let unpolished = t.solve(&[&f, &g], &raw).unwrap();
        let polished = t.solve(&[&f, &g], &TemplateOptions::default()).unwrap();
        for (i, j) in [(0, 2), (0, 3), (1, 2), (1, 3)] {
            let (x, y) = cross(lines[i], lines[j]);
            let found = |s: &TemplateSolve| {
                s.candidates
                    .iter()
                    .find(|c| (c.point[0] - x).norm() + (c.point[1] - y).norm() < 1e-8)
                    .and_then(|c| c.residual)
            };
            let before = found(&unpolished).expect("planted root, unpolished");
            let after = found(&polished).expect("planted root, polished");
            assert!(
                after <= before && after < 1e-14,
                "({x}, {y}): {before} -> {after}"
            );
        }
        let off = t
            .solve(&[&f, &g], &TemplateOptions::default().residuals(false))
            .unwrap();
        assert!(off.candidates.iter().all(|c| c.residual.is_none()));
        assert_eq!(off.candidates.len(), 4);
    }

    #[test]
    fn shape_of_the_conic_template() {
        let t = conics();
        assert_eq!(t.shape(), (6, 10));
        assert_eq!(t.basis_size(), 4);
        assert_eq!(t.terms(0), Some(6));
    }

    #[test]
    fn malformed_templates_are_refused() {
        let m = |a, b| vec![a, b];
        let no_one = EliminationTemplate::new(
            2,
            vec![conic_support()],
            vec![(0, m(0, 0))],
            vec![m(1, 0), m(0, 1)],
            0,
        );
        assert!(matches!(no_one, Err(BezoutianError::Template { .. })));
        let bad_row = EliminationTemplate::new(
            2,
            vec![conic_support()],
            vec![(3, m(0, 0))],
            vec![m(0, 0), m(1, 0), m(0, 1)],
            0,
        );
        assert!(matches!(bad_row, Err(BezoutianError::Template { .. })));
        // x·xy = x²y occurs in no row of a template of f and g alone
        let unreduced = EliminationTemplate::new(
            2,
            vec![conic_support(), conic_support()],
            vec![(0, m(0, 0)), (1, m(0, 0))],
            vec![m(0, 0), m(1, 0), m(0, 1), m(1, 1)],
            0,
        );
        assert!(matches!(unreduced, Err(BezoutianError::Template { .. })));
        let bad_action = EliminationTemplate::new(2, vec![], vec![], vec![m(0, 0)], 2);
        assert!(matches!(
            bad_action,
            Err(BezoutianError::BadVariable { .. })
        ));
    }

    #[test]
    fn wrong_coefficient_counts_are_refused() {
        let t = conics();
        let f = [1.0, 0.0, 1.0, 0.0, 0.0, -1.0];
        assert!(matches!(
            t.solve(&[&f], &TemplateOptions::default()),
            Err(BezoutianError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            t.solve(&[&f, &f[..5]], &TemplateOptions::default()),
            Err(BezoutianError::DimensionMismatch { .. })
        ));
        let nan = [f64::NAN; 6];
        assert!(matches!(
            t.solve(&[&f, &nan], &TemplateOptions::default()),
            Err(BezoutianError::NonFinite { .. })
        ));
    }

    #[test]
    fn a_template_that_does_not_reduce_this_instance_is_refused() {
        // f = g: the 6 rows have rank 3, the elimination is singular
        let t = conics();
        let f = [1.0, 0.2, 1.0, 0.1, -0.3, -1.0];
        let e = t.solve(&[&f, &f], &TemplateOptions::default());
        assert!(matches!(e, Err(BezoutianError::Template { .. })), "{e:?}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Two random conics through two planted points: both are among the candidates, and
        /// every candidate is a common root (four roots, four candidates).
        #[test]
        fn planted_roots_of_two_conics_are_recovered(
            f in proptest::collection::vec(-1.0f64..1.0, 6),
            g in proptest::collection::vec(-1.0f64..1.0, 6),
            p in proptest::collection::vec(-2.0f64..2.0, 4),
        ) {
            // make both conics pass through (p0, p1) and (p2, p3): solve for the linear terms'
            // last two coefficients (c4 y + c5), a 2×2 system in (c4, c5)
            let plant = |c: &[f64]| -> Option<Vec<f64>> {
                let part = |x: f64, y: f64| c[0] * x * x + c[1] * x * y + c[2] * y * y + c[3] * x;
                let (x1, y1, x2, y2) = (p[0], p[1], p[2], p[3]);
                let det = y1 - y2;
                if det.abs() < 0.1 { return None; }
                let c4 = -(part(x1, y1) - part(x2, y2)) / det;
                let c5 = -part(x1, y1) - c4 * y1;
                Some(vec![c[0], c[1], c[2], c[3], c4, c5])
            };
            let (Some(f), Some(g)) = (plant(&f), plant(&g)) else { return Ok(()); };
            let t = conics();
            let s = match t.solve(&[&f, &g], &TemplateOptions::default()) {
                Ok(s) => s,
                // a near-singular elimination is refused, never answered wrongly
                Err(BezoutianError::Template { .. }) => return Ok(()),
                Err(e) => panic!("{e}"),
            };
            prop_assume!(s.elimination_error < 1e-8);
            prop_assert_eq!(s.candidates.len(), 4);
            let scale = f.iter().chain(&g).fold(0.0f64, |m, x| m.max(x.abs()));
            for c in &s.candidates {
                let (x, y) = (c.point[0], c.point[1]);
                let size = 1.0 + x.norm_sqr() + y.norm_sqr();
                prop_assert!(eval(&f, x, y).norm() < 1e-7 * scale * size);
                prop_assert!(eval(&g, x, y).norm() < 1e-7 * scale * size);
                prop_assert!((c.eigenvalue - x).norm() < 1e-7 * size.sqrt());
            }
            for (x0, y0) in [(p[0], p[1]), (p[2], p[3])] {
                let hit = s.candidates.iter().any(|c| {
                    (c.point[0] - x0).norm() + (c.point[1] - y0).norm() < 1e-6
                });
                prop_assert!(hit, "planted root ({x0}, {y0}) not found");
            }
        }
    }
}

#[cfg(test)]
mod tests_support {
    use super::*;

    /// Monomials of total degree ≤ 2 in (x, y).
    pub(super) fn conic_support() -> Vec<Vec<u32>> {
        vec![
            vec![2, 0],
            vec![1, 1],
            vec![0, 2],
            vec![1, 0],
            vec![0, 1],
            vec![0, 0],
        ]
    }

    /// Two conics: rows f, x f, y f, g, x g, y g; basis {1, x, y, xy}; action x.
    pub(super) fn conics() -> EliminationTemplate {
        let m = |a, b| vec![a, b];
        EliminationTemplate::new(
            2,
            vec![conic_support(), conic_support()],
            vec![
                (0, m(0, 0)),
                (0, m(1, 0)),
                (0, m(0, 1)),
                (1, m(0, 0)),
                (1, m(1, 0)),
                (1, m(0, 1)),
            ],
            vec![m(0, 0), m(1, 0), m(0, 1), m(1, 1)],
            0,
        )
        .expect("a valid template")
    }
}
