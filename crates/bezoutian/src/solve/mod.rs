//! Square polynomial systems: balanced, their linear equations solved directly, split into
//! blocks, each block by the Dixon matrix of a random linear form (u-resultant) and its
//! linear pencil, every candidate root certified (α-test) or its multiplicity read from the
//! local dual space.

mod blocks;
mod certify;
mod level;
mod prepare;

use crate::dixon::WorkBudget;
use crate::error::BezoutianError;
use crate::eval::System;
use crate::multi::MultiPoly;
use crate::pencil::QzRoute;
use crate::roots::RootOptions;
use certify::{Local, alpha_test, local_structure};
use level::{Ctx, LevelFailure, LevelPoints, Point, Rng, Stats, dist, norm, solve_square};
use num_complex::Complex64;
use prepare::{Affine, Balance, Reduced};

/// Options of [`solve_system`]. Every tolerance is relative and dimensionless: it applies in
/// the balanced coordinates (unknowns scaled by powers of two so that the coefficients are as
/// close to 1 as possible, see [`solve_system`]), so the results do not depend on the units of
/// the unknowns.
///
/// ```
/// use bezoutian::{SolveOptions, WorkBudget};
/// let o = SolveOptions::default()
///     .with_seed(7)
///     .with_budget(WorkBudget::default().with_max_pencil_size(300));
/// assert_eq!(o.seed, 7);
/// assert_eq!(o.budget.max_pencil_size, 300);
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct SolveOptions {
    /// Options of the univariate root finder (one-unknown blocks and the last level of the
    /// fall-back sub-solves); its `cluster_tol` also groups the pencil's eigenvalues.
    pub roots: RootOptions,
    /// Numerical rank tolerance of the Dixon matrix: after equilibration (rows, then
    /// columns scaled to unit max-norm) a column is independent when its component
    /// orthogonal to the chosen ones exceeds `rank_tol` times the largest column norm.
    /// Default `1e-10` (well above the `~1e-15` rounding of the entries, well below the
    /// conditioning of small systems).
    pub rank_tol: f64,
    /// Generalized eigenvalues `α/β` with `|β| <= infinite_tol |α|` are infinite. Their
    /// vectors are still read: a point that checks is kept. Default `1e-12`.
    pub infinite_tol: f64,
    /// Every eigenpair of the pencil must have a backward error at most this
    /// ([`crate::PencilOptions::residual_tol`]). Default `1e-9`.
    pub pencil_residual_tol: f64,
    /// A finite eigenvalue with `|β| <= near_infinite_tol |α|` (in the equilibrated pencil)
    /// whose eigenvector gives no root is a perturbed eigenvalue at infinity and dropped
    /// without a sub-solve. Default `1e-6`: a double eigenvalue at infinity perturbed by
    /// rounding comes out near `|α/β| ~ 1e8`, simple finite roots of balanced systems at
    /// `|α/β| < 1e3`.
    pub near_infinite_tol: f64,
    /// A point read from an eigenvector, or found by a sub-solve, is a candidate when its
    /// backward error `|f(p)| / sum |c| prod max(1, |p_k|)^{e_k}` on every equation is at
    /// most this. Default `1e-6`: points read from eigenvectors of simple roots come out at
    /// `1e-12..1e-15`, spurious eigenvalues at `1e-3..1`, and a double root read at
    /// `sqrt(eps)` still passes. Candidates are then certified or tested (see
    /// [`solve_system`]), never accepted on this residual alone.
    pub accept_tol: f64,
    /// A cluster of close eigenvalues is a candidate multiple root when the mean of the points
    /// read from its eigenvectors has backward error at most this. Default `1e-10`: the
    /// mean of an `m`-fold cluster is accurate to rounding level (the first `m - 1`
    /// perturbation orders cancel over the cluster), while the midpoint of two distinct
    /// roots a relative distance `δ` apart has an error about `δ²`. Its members are still
    /// certified one by one first: close simple roots are kept apart.
    pub cluster_residual_tol: f64,
    /// Singular values of the Macaulay matrices below `multiplicity_tol` times the largest
    /// are zero when the multiplicity of a root that the α-test did not certify is read from
    /// its dual space. Default `1e-6`: such a root is computed to about `sqrt(eps) ≈ 1e-8`
    /// (Newton converges only linearly there), which the singular values that vanish at the
    /// exact root reflect; a genuinely non-zero one of a balanced system is far above.
    pub multiplicity_tol: f64,
    /// Roots closer than `resolution * max(1, |x|)` are one root, even when the α-test
    /// certifies two simple roots there. Default `1e-7`: a multiple root is only determined to
    /// about `sqrt(eps)` in double precision, and rounding the coefficients (a decimal such as
    /// 0.1 has no exact `f64`) splits an exact double root into two simple roots, real or a
    /// conjugate pair, some `1e-8` apart; simple roots `1e-6` apart or more are kept apart.
    pub resolution: f64,
    /// Final points whose backward error after polishing exceeds this are dropped.
    /// Default `1e-8`.
    pub final_tol: f64,
    /// Points of a sub-solve closer than `merge_tol * max(1, |p|)` are one point. Default
    /// `1e-5` (a triple root perturbed by rounding spreads ~6e-6).
    pub merge_tol: f64,
    /// Realness of a root the α-test does not decide (multiple roots, see
    /// [`solve_system`]): every `|Im x_i| <= real_tol * max(1, |x|)` + cluster radius.
    /// Default `1e-8`.
    pub real_tol: f64,
    /// Newton iterations on the balanced system (steps accepted only if they reduce the
    /// residual). Default 8.
    pub newton_iterations: usize,
    /// Seed of the deterministic random choices (linear form, changes of variables,
    /// sample points, combinations).
    pub seed: u64,
    /// Number of attempts when the Kapur–Saxena–Yang condition fails: the first in the
    /// given coordinates (keeps their sparsity), the others after a random orthogonal
    /// change of variables. Default 3.
    pub attempts: usize,
    /// `true` (default): the eliminating linear form `u + c·x` has random coefficients and
    /// retries change variables randomly. `false`: the form is `u + x_n` (the last
    /// variable, as given) and there is a single attempt.
    pub random_linear_form: bool,
    /// `true` (default): equations and unknowns are balanced by powers of two before
    /// elimination ([`solve_system`]). `false` only for comparisons.
    pub balance: bool,
    /// Work limits ([`WorkBudget`]).
    pub budget: WorkBudget,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            roots: RootOptions::default(),
            rank_tol: 1e-10,
            infinite_tol: 1e-12,
            near_infinite_tol: 1e-6,
            pencil_residual_tol: 1e-9,
            accept_tol: 1e-6,
            cluster_residual_tol: 1e-10,
            multiplicity_tol: 1e-6,
            resolution: 1e-7,
            final_tol: 1e-8,
            merge_tol: 1e-5,
            real_tol: 1e-8,
            newton_iterations: 8,
            seed: 0x5eed_b0e2,
            attempts: 3,
            random_linear_form: true,
            balance: true,
            budget: WorkBudget::default(),
        }
    }
}

macro_rules! setters {
    ($($(#[$doc:meta])* $name:ident: $field:ident: $ty:ty;)*) => {
        impl SolveOptions {
            $(
                $(#[$doc])*
                #[must_use]
                pub fn $name(mut self, v: $ty) -> Self {
                    self.$field = v;
                    self
                }
            )*
        }
    };
}

setters! {
    /// Sets [`SolveOptions::roots`].
    with_roots: roots: RootOptions;
    /// Sets [`SolveOptions::rank_tol`].
    with_rank_tol: rank_tol: f64;
    /// Sets [`SolveOptions::infinite_tol`].
    with_infinite_tol: infinite_tol: f64;
    /// Sets [`SolveOptions::pencil_residual_tol`].
    with_pencil_residual_tol: pencil_residual_tol: f64;
    /// Sets [`SolveOptions::near_infinite_tol`].
    with_near_infinite_tol: near_infinite_tol: f64;
    /// Sets [`SolveOptions::accept_tol`].
    with_accept_tol: accept_tol: f64;
    /// Sets [`SolveOptions::cluster_residual_tol`].
    with_cluster_residual_tol: cluster_residual_tol: f64;
    /// Sets [`SolveOptions::multiplicity_tol`].
    with_multiplicity_tol: multiplicity_tol: f64;
    /// Sets [`SolveOptions::resolution`].
    with_resolution: resolution: f64;
    /// Sets [`SolveOptions::final_tol`].
    with_final_tol: final_tol: f64;
    /// Sets [`SolveOptions::merge_tol`].
    with_merge_tol: merge_tol: f64;
    /// Sets [`SolveOptions::real_tol`].
    with_real_tol: real_tol: f64;
    /// Sets [`SolveOptions::newton_iterations`].
    with_newton_iterations: newton_iterations: usize;
    /// Sets [`SolveOptions::seed`].
    with_seed: seed: u64;
    /// Sets [`SolveOptions::attempts`].
    with_attempts: attempts: usize;
    /// Sets [`SolveOptions::random_linear_form`].
    with_random_linear_form: random_linear_form: bool;
    /// Sets [`SolveOptions::balance`].
    with_balance: balance: bool;
    /// Sets [`SolveOptions::budget`].
    with_budget: budget: WorkBudget;
}

/// One isolated solution of a square system.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct SystemRoot {
    /// Coordinates (for a multiple root the cluster mean, polished); imaginary parts set to
    /// 0 when real.
    pub coords: Vec<Complex64>,
    /// Largest backward error `|f_i(p)| / sum |c| prod max(s_k, |p_k|)^{e_k}` over the
    /// equations, each equation scaled to unit largest coefficient, `s_k` the balancing scale
    /// of unknown `k` ([`SolveReport::variable_scales`]; 1 for a system that needs none).
    pub residual: f64,
    /// Multiplicity: 1 for a root certified simple by the α-test, otherwise the dimension of
    /// its local dual space.
    pub multiplicity: usize,
    /// For a simple root certified by Smale's α-test: a radius (max-norm, in the given
    /// units) of a ball around `coords` that holds the exact root, to which Newton's method
    /// converges quadratically. `None` for a multiple root.
    pub error_bound: Option<f64>,
    /// Tolerance used for the realness decision (`0.0` when the α-test certified the root
    /// real, `inf` when it certified it non-real).
    pub real_tolerance: f64,
    /// The root is real (see [`solve_system`] for the rule).
    pub is_real: bool,
}

/// Why a system has no solution ([`Solutions::None`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum NoSolution {
    /// The linear equations contradict each other (parallel hyperplanes: they meet only at
    /// infinity).
    InconsistentLinear,
    /// An equation is, or becomes once the linear equations are solved, a non-zero constant.
    ConstantEquation,
    /// No finite solution: the u-resultant pencil has no finite eigenvalue that belongs to a
    /// root (every solution of the homogenized system lies at infinity).
    AtInfinity,
}

impl std::fmt::Display for NoSolution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NoSolution::InconsistentLinear => write!(f, "the linear equations are inconsistent"),
            NoSolution::ConstantEquation => {
                write!(f, "an equation reduces to a non-zero constant")
            }
            NoSolution::AtInfinity => write!(f, "no finite solution (all solutions at infinity)"),
        }
    }
}

/// What a square system's solution set is.
///
/// ```
/// use bezoutian::{parse_system_with, solve_system, Coeff, NoSolution, SolveOptions, Solutions};
/// let solve = |text: &str| {
///     let p = parse_system_with(&["x", "y"], text).unwrap();
///     let p: Vec<_> = p.iter().map(|q| q.map(f64::from_rational)).collect();
///     solve_system(&p, &SolveOptions::default()).unwrap()
/// };
/// // two concentric circles
/// assert_eq!(solve("x^2 + y^2 - 1\nx^2 + y^2 - 4"), Solutions::None(NoSolution::AtInfinity));
/// // the line x = 0 and the point (1, 2)
/// let s = solve("x*(x - 1)\nx*(y - 2)");
/// assert!(s.is_positive_dimensional());
/// assert_eq!(s.roots().len(), 1);
/// assert!((s.roots()[0].coords[1].re - 2.0).abs() < 1e-12);
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Solutions {
    /// No solution (no finite one).
    None(NoSolution),
    /// Finitely many solutions: every one, with its multiplicity (multiplicities add up to
    /// the number of solutions counted as an algebraist would, e.g. Singular's `vdim`).
    Isolated(Vec<SystemRoot>),
    /// The solution set has a component of positive dimension; `isolated` are the isolated
    /// solutions (possibly none), every one, with multiplicity.
    PositiveDimensional {
        /// The isolated solutions.
        isolated: Vec<SystemRoot>,
    },
}

impl Solutions {
    /// The isolated roots (empty for [`Solutions::None`]).
    pub fn roots(&self) -> &[SystemRoot] {
        match self {
            Solutions::None(_) => &[],
            Solutions::Isolated(r) | Solutions::PositiveDimensional { isolated: r } => r,
        }
    }
    /// The isolated roots, owned.
    pub fn into_roots(self) -> Vec<SystemRoot> {
        match self {
            Solutions::None(_) => Vec::new(),
            Solutions::Isolated(r) | Solutions::PositiveDimensional { isolated: r } => r,
        }
    }
    /// `true` when a component of positive dimension exists.
    pub fn is_positive_dimensional(&self) -> bool {
        matches!(self, Solutions::PositiveDimensional { .. })
    }
    /// Isolated roots counted with multiplicity.
    pub fn count(&self) -> usize {
        self.roots().iter().map(|r| r.multiplicity).sum()
    }
}

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Termination {
    /// Every finite eigenvalue of the pencils gave its root from its eigenvector.
    AllFromEigenvectors,
    /// Some eigenvalues (clusters whose eigenvectors disagree, degenerate or spurious
    /// eigenvalues) were resolved by a sub-solve on their hyperplane.
    WithSubSolves,
    /// The linear equations decided everything (no elimination ran).
    Linear,
    /// The Dixon matrix failed the Kapur–Saxena–Yang condition in every attempt; the roots
    /// are the limits of those of a randomly perturbed system (see [`solve_system`]).
    Perturbed,
}

/// What [`solve_system_report`] did: the outcome and the figures of the run.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct SolveReport {
    /// The outcome (see [`solve_system`]).
    pub solutions: Solutions,
    /// Size of the first Dixon matrix (rows, columns); `(0, 0)` if none was built.
    pub dixon_size: (usize, usize),
    /// Its numerical rank (= pencil size).
    pub rank: usize,
    /// Finite eigenvalues of that pencil.
    pub finite_eigenvalues: usize,
    /// Finite eigenvalues whose root was read from the eigenvector (with clusters).
    pub from_eigenvectors: usize,
    /// Sub-solves run in all (fall-back, at every level).
    pub sub_solves: usize,
    /// Finite eigenvalues of that pencil recognised as spurious (an extraneous factor of the
    /// chosen minor: the full Dixon rows keep their rank there).
    pub spurious: usize,
    /// Largest eigenpair backward error of that pencil.
    pub worst_pencil_residual: f64,
    /// The faer route that passed for it ([`QzRoute`]); `None` if no pencil was solved.
    pub qz_route: Option<QzRoute>,
    /// Attempt that succeeded (0: given coordinates).
    pub attempt: usize,
    /// The balancing scales of the unknowns (`x_k = s_k y_k`, powers of two).
    pub variable_scales: Vec<f64>,
    /// Unknowns found from linear equations (substituted before elimination).
    pub linear_eliminated: usize,
    /// Blocks of the block-triangular structure solved one after the other.
    pub blocks: usize,
    /// How the solve ended.
    pub termination: Termination,
}

/// Every isolated solution of `n` polynomials in `n` unknowns, or the statement that there
/// is none, or that a component of positive dimension exists (with the isolated ones).
///
/// Method (docs/bezoutian.md):
///
/// 1. **Balance.** Unknowns and equations are scaled by powers of two chosen by least
///    squares on the logarithms of the coefficients (Meintjes–Morgan), so roots of any
///    magnitude (`1e-4`, `1e6`) are handled as roots of size 1 are.
/// 2. **Linear equations** are solved directly (complete pivoting) and substituted; a
///    linear system needs nothing else. Inconsistent linear equations, or an equation that
///    becomes a non-zero constant, give [`Solutions::None`]; dependent ones leave more
///    unknowns than equations, decided by a random linear slice (points: positive dimension;
///    none: no solution).
/// 3. **Blocks.** The block-triangular structure (Dulmage–Mendelsohn) is solved block by
///    block, earlier values substituted.
/// 4. **u-resultant.** Each block: add `u + c·x = 0` with random `c` and eliminate all of
///    `x` at once: the Dixon matrix is linear in `u`, `D(u) = D_0 + u D_1`. A maximal-rank
///    square submatrix (Kapur–Saxena–Yang; columns of the monomials `1, x_1, .., x_n` first)
///    is a linear pencil whose finite eigenvalues are the values `u = -c·p` at the
///    solutions, and whose eigenvectors are the monomial vectors `(p^γ)`: the coordinates
///    are ratios of their entries. Every eigenpair is checked by its residual
///    ([`generalized_eigen_checked`](crate::generalized_eigen_checked)); an eigenvalue whose
///    vector does not give a point is solved again on its hyperplane `c·x = -u` (a system in
///    one unknown fewer: the fall-back). A pencil with no finite eigenvalue means no finite
///    solution.
/// 5. **Certification.** Every point is polished by Newton on the balanced system and put to
///    Smale's α-test: a certified point is a simple root, with an error bound, distinct from
///    every other certified root whose ball it does not meet (so roots `1e-5` apart stay two
///    roots). A point the test does not certify (a cluster of eigenvalues, a singular
///    Jacobian) gets the multiplicity of its local dual space (Macaulay matrices,
///    [`SolveOptions::multiplicity_tol`]); when that space keeps growing the point lies on a
///    positive-dimensional component, which a random hyperplane section confirms:
///    [`Solutions::PositiveDimensional`] with the isolated roots.
/// 6. **Realness.** A certified root `p` of a real system is real when the α-test also
///    certifies `Re p` with a ball that reaches `p` (Newton from a real point stays real and
///    the root in the ball is unique), non-real when `|Im p|` exceeds its ball; otherwise
///    (multiple roots) real when `|Im p_i| <= real_tol max(1, |p|)` plus the cluster radius.
///
/// If the Kapur–Saxena–Yang condition fails in every attempt, the system is perturbed by a
/// random `1e-6` times polynomials of the same supports plus constants, solved, and each
/// point polished on the original equations and classified as above
/// ([`Termination::Perturbed`]): the isolated roots of a system are limits of the roots of
/// such perturbations.
///
/// ```
/// use bezoutian::{solve_system, MultiPoly, SolveOptions};
/// // x^2 + y^2 - 5 = 0, x y - 2 = 0 : (±1, ±2), (±2, ±1)
/// let f = MultiPoly::from_terms(2, vec![(vec![2, 0], 1.0), (vec![0, 2], 1.0), (vec![0, 0], -5.0)]).unwrap();
/// let g = MultiPoly::from_terms(2, vec![(vec![1, 1], 1.0), (vec![0, 0], -2.0)]).unwrap();
/// let s = solve_system(&[f, g], &SolveOptions::default()).unwrap();
/// assert_eq!(s.roots().len(), 4);
/// assert!(s.roots().iter().all(|r| r.is_real && r.multiplicity == 1 && r.residual < 1e-14));
/// assert!(s.roots().iter().all(|r| r.error_bound.is_some_and(|e| e < 1e-12)));
/// ```
///
/// # Errors
/// [`BezoutianError::WorkBudgetExceeded`] when a step would exceed
/// [`SolveOptions::budget`], [`BezoutianError::PencilResidual`] if no QZ route passes the
/// eigenpair check, [`BezoutianError::Unverified`] when the roots found do not account for
/// the pencil's eigenvalues on every attempt, [`BezoutianError::DimensionMismatch`] /
/// [`BezoutianError::ZeroPolynomial`] / [`BezoutianError::NonFinite`] for malformed input.
pub fn solve_system(
    polys: &[MultiPoly<f64>],
    opts: &SolveOptions,
) -> Result<Solutions, BezoutianError> {
    solve_system_report(polys, opts).map(|r| r.solutions)
}

/// [`solve_system`] with the figures of the run ([`SolveReport`]).
///
/// ```
/// use bezoutian::{solve_system_report, MultiPoly, SolveOptions, Termination};
/// // x^2 - 1 = 0, y^2 - x - 3 = 0 (x = ±1, y = ±2 or ±√2)
/// let f = MultiPoly::from_terms(2, vec![(vec![2, 0], 1.0), (vec![0, 0], -1.0)]).unwrap();
/// let g = MultiPoly::from_terms(2, vec![(vec![0, 2], 1.0), (vec![1, 0], -1.0), (vec![0, 0], -3.0)]).unwrap();
/// let r = solve_system_report(&[f, g], &SolveOptions::default()).unwrap();
/// assert_eq!(r.solutions.roots().len(), 4);
/// assert_eq!(r.blocks, 2); // x first, then y
/// assert_eq!(r.termination, Termination::AllFromEigenvectors);
/// ```
///
/// # Errors
/// As [`solve_system`].
pub fn solve_system_report(
    polys: &[MultiPoly<f64>],
    opts: &SolveOptions,
) -> Result<SolveReport, BezoutianError> {
    check_input(polys)?;
    let mut last = None;
    for retry in 0..opts.attempts.max(1) {
        let seed = opts.seed.wrapping_add(0x9E37_79B9 * retry as u64);
        match Run::new(polys, opts, seed).solve() {
            Err(e @ BezoutianError::Unverified { .. }) => last = Some(e),
            other => return other,
        }
    }
    Err(last.unwrap_or(BezoutianError::Unverified {
        found: 0,
        expected: 0,
    }))
}

/// Validates a square system with finite coefficients.
fn check_input(polys: &[MultiPoly<f64>]) -> Result<(), BezoutianError> {
    let n = polys.first().map_or(0, |p| p.nvars());
    if polys.is_empty() {
        return Err(BezoutianError::ZeroPolynomial {
            what: "polynomial system",
        });
    }
    if polys.len() != n {
        return Err(BezoutianError::DimensionMismatch {
            what: "number of polynomials of a square system (= number of variables)",
            expected: n,
            found: polys.len(),
        });
    }
    if let Some(p) = polys.iter().find(|p| p.nvars() != n) {
        return Err(BezoutianError::DimensionMismatch {
            what: "variable count of the polynomials",
            expected: n,
            found: p.nvars(),
        });
    }
    if polys.iter().any(|p| p.is_zero()) {
        return Err(BezoutianError::ZeroPolynomial {
            what: "an equation of the system",
        });
    }
    if polys.iter().any(|p| p.terms().any(|(_, c)| !c.is_finite())) {
        return Err(BezoutianError::NonFinite {
            what: "system coefficients",
        });
    }
    Ok(())
}

/// A classified root in balanced coordinates.
#[derive(Clone, Debug)]
struct Found {
    y: Vec<Complex64>,
    multiplicity: usize,
    /// Ball radius (Euclidean, balanced coordinates) of a certified simple root.
    radius: Option<f64>,
    /// Realness certified by the α-test (`Some`), or to be decided by tolerance.
    real: Option<bool>,
    /// Cluster radius (for the tolerance rule).
    spread: f64,
}

/// Evidence gathered while classifying.
#[derive(Default, Debug)]
struct Evidence {
    /// Points whose dual space keeps growing.
    not_isolated: usize,
    /// Eigenvalue counts that disagree with the multiplicities found.
    mismatch: Option<(usize, usize)>,
}

/// One attempt at a system: the named steps of [`solve_system_report`] over a private state.
struct Run<'a> {
    polys: &'a [MultiPoly<f64>],
    ctx: Ctx<'a>,
    balance: Balance,
    /// The balanced system (all unknowns).
    scaled: Vec<MultiPoly<f64>>,
    linear_eliminated: usize,
    blocks: usize,
    attempt: usize,
    termination: Termination,
    evidence: Evidence,
}

/// Points found for the reduced system, or why there are none.
enum Elimination {
    Points(Vec<Point>),
    NoFinite,
    /// The elimination failed (a zero or KSY-deficient Dixon matrix); `None`: not retried,
    /// the same system already failed.
    Failed(Option<LevelFailure>),
}

impl<'a> Run<'a> {
    fn new(polys: &'a [MultiPoly<f64>], opts: &'a SolveOptions, seed: u64) -> Self {
        let n = polys[0].nvars();
        let balance = if opts.balance {
            prepare::balance(polys)
        } else {
            Balance {
                var_exp: vec![0; n],
                eq_exp: vec![0; n],
            }
        };
        let scaled = prepare::apply_balance(polys, &balance);
        Run {
            polys,
            ctx: Ctx {
                opts,
                rng: Rng(seed),
                sub_solves: 0,
                stats: Stats::default(),
            },
            balance,
            scaled,
            linear_eliminated: 0,
            blocks: 0,
            attempt: 0,
            termination: Termination::AllFromEigenvectors,
            evidence: Evidence::default(),
        }
    }

    /// The whole solve; [`BezoutianError::Unverified`] asks for another seed.
    fn solve(&mut self) -> Result<SolveReport, BezoutianError> {
        let n = self.scaled.len();
        let dependent = match prepare::linear_analysis(&self.scaled) {
            prepare::Linear::Inconsistent => {
                return Ok(self.report(Solutions::None(NoSolution::InconsistentLinear)));
            }
            prepare::Linear::Constant => {
                return Ok(self.report(Solutions::None(NoSolution::ConstantEquation)));
            }
            prepare::Linear::All => return self.substituted(),
            prepare::Linear::Mixed { dependent } => dependent,
        };
        if !dependent.is_empty() {
            let kept: Vec<MultiPoly<f64>> = (0..n)
                .filter(|i| !dependent.contains(i))
                .map(|i| self.scaled[i].clone())
                .collect();
            return self.underdetermined(&kept);
        }
        let scaled = self.scaled.clone();
        match self.eliminate(&scaled)? {
            Elimination::Points(pts) => self.finish(&pts, &Affine::identity(n)),
            Elimination::NoFinite => Ok(self.report(Solutions::None(NoSolution::AtInfinity))),
            // the linear equations substituted, or else a perturbed system
            Elimination::Failed(_) => self.substituted(),
        }
    }

    /// The linear equations solved and substituted (a linear system needs nothing else),
    /// then the rest eliminated; a perturbed system if that fails too.
    fn substituted(&mut self) -> Result<SolveReport, BezoutianError> {
        let (reduced, affine, dependent) = match prepare::eliminate_linear(&self.scaled)? {
            Reduced::InconsistentLinear => {
                return Ok(self.report(Solutions::None(NoSolution::InconsistentLinear)));
            }
            Reduced::ConstantEquation => {
                return Ok(self.report(Solutions::None(NoSolution::ConstantEquation)));
            }
            Reduced::System {
                polys,
                affine,
                dependent,
            } => (polys, affine, dependent),
        };
        self.linear_eliminated = self.scaled.len() - affine.free.len();
        if dependent > 0 || reduced.len() < affine.free.len() {
            return self.underdetermined(&reduced);
        }
        if affine.free.is_empty() {
            self.termination = Termination::Linear;
            let pts = vec![Point::simple(Vec::new())];
            return self.finish(&pts, &affine);
        }
        let elim = if self.linear_eliminated > 0 {
            self.eliminate(&reduced)?
        } else {
            Elimination::Failed(None)
        };
        match elim {
            Elimination::Points(pts) => self.finish(&pts, &affine),
            Elimination::NoFinite => Ok(self.report(Solutions::None(NoSolution::AtInfinity))),
            Elimination::Failed(_) => {
                self.termination = Termination::Perturbed;
                let pts = self.perturbed(&reduced)?;
                self.finish(&pts, &affine)
            }
        }
    }

    /// Fewer equations than unknowns: no isolated solution; a random linear slice of the
    /// right codimension meets the solution set iff it is not empty.
    fn underdetermined(
        &mut self,
        reduced: &[MultiPoly<f64>],
    ) -> Result<SolveReport, BezoutianError> {
        let nv = reduced.first().map_or(0, |p| p.nvars());
        let mut sliced: Vec<MultiPoly<f64>> = reduced.to_vec();
        while sliced.len() < nv {
            let mut t: Vec<(Vec<u32>, f64)> = (0..nv)
                .map(|v| {
                    let mut e = vec![0; nv];
                    e[v] = 1;
                    (e, self.ctx.rng.next())
                })
                .collect();
            t.push((vec![0; nv], self.ctx.rng.next()));
            sliced.push(MultiPoly::from_terms(nv, t)?);
        }
        let outcome = if nv == 0 {
            Solutions::PositiveDimensional {
                isolated: Vec::new(),
            }
        } else {
            let sub =
                solve_system_report(&sliced, &self.ctx.opts.clone().with_seed(self.ctx.rng.0))?;
            match sub.solutions {
                Solutions::None(r) => Solutions::None(r),
                _ => Solutions::PositiveDimensional {
                    isolated: Vec::new(),
                },
            }
        };
        Ok(self.report(outcome))
    }

    /// The reduced square system by blocks, each by the u-resultant pencil.
    fn eliminate(&mut self, reduced: &[MultiPoly<f64>]) -> Result<Elimination, BezoutianError> {
        let blocks = blocks::blocks(reduced).filter(|b| b.len() > 1);
        let Some(blocks) = blocks else {
            return self.whole(reduced);
        };
        self.blocks = blocks.len();
        let nv = reduced[0].nvars();
        // branches: values of the unknowns solved so far, and their multiplicity
        let mut branches: Vec<(Vec<Option<Complex64>>, usize)> = vec![(vec![None; nv], 1)];
        let iterations = self.ctx.opts.newton_iterations;
        for block in &blocks {
            let mut next = Vec::new();
            for (known, mult) in &branches {
                let Some(sub) = substitute_known(reduced, &block.eqs, &block.vars, known)? else {
                    continue; // an equation became a non-zero constant: no solution here
                };
                if sub.len() < block.vars.len() {
                    // an equation vanished: over this branch the block is underdetermined, so
                    // every solution over it lies on a positive-dimensional component (Krull)
                    self.evidence.not_isolated += 1;
                    continue;
                }
                let lp = match solve_block(&sub, block.vars.len(), &mut self.ctx) {
                    Ok(lp) => lp,
                    Err(LevelFailure::Error(e)) => return Err(e),
                    Err(_) => {
                        // fall back to the whole system at once
                        return self.whole(reduced);
                    }
                };
                let bsys = System::new(&sub);
                for (coords, m) in lp
                    .points
                    .into_iter()
                    .flat_map(|p| block_branches(p, &bsys, iterations))
                {
                    let mut k = known.clone();
                    for (pos, &v) in block.vars.iter().enumerate() {
                        k[v] = Some(coords[pos]);
                    }
                    next.push((k, mult * m));
                }
            }
            branches = next;
        }
        if branches.is_empty() {
            return Ok(Elimination::NoFinite);
        }
        Ok(Elimination::Points(
            branches
                .into_iter()
                .map(|(k, m)| {
                    let coords: Vec<Complex64> =
                        k.into_iter().map(|z| z.unwrap_or_default()).collect();
                    Point {
                        members: vec![coords.clone()],
                        coords,
                        multiplicity: m,
                    }
                })
                .collect(),
        ))
    }

    /// The reduced system as one block.
    fn whole(&mut self, reduced: &[MultiPoly<f64>]) -> Result<Elimination, BezoutianError> {
        self.blocks = 1;
        match solve_square(reduced, &mut self.ctx) {
            Ok((lp, attempt)) => {
                self.attempt = attempt;
                Ok(self.points_or_none(lp))
            }
            Err(LevelFailure::Error(e)) => Err(e),
            Err(f) => Ok(Elimination::Failed(Some(f))),
        }
    }

    fn points_or_none(&mut self, lp: LevelPoints) -> Elimination {
        if self.ctx.sub_solves > 0 {
            self.termination = Termination::WithSubSolves;
        }
        if lp.points.is_empty() {
            Elimination::NoFinite
        } else {
            Elimination::Points(lp.points)
        }
    }

    /// The fall-back when the Dixon matrix fails the KSY condition in every attempt: the
    /// roots of `f + 1e-6 r` (random `r` on the supports of `f` plus a constant), polished
    /// on `f` by Newton.
    fn perturbed(&mut self, reduced: &[MultiPoly<f64>]) -> Result<Vec<Point>, BezoutianError> {
        let nv = reduced[0].nvars();
        let eps = 1e-6;
        let pert: Vec<MultiPoly<f64>> = reduced
            .iter()
            .map(|p| {
                let mut q = p.clone();
                for (e, _) in p.terms() {
                    q.add_term(e.clone(), eps * self.ctx.rng.next());
                }
                q.add_term(vec![0; nv], eps * self.ctx.rng.next());
                q
            })
            .collect();
        let points = match self.eliminate(&pert)? {
            Elimination::Points(p) => p,
            Elimination::NoFinite => Vec::new(),
            Elimination::Failed(Some(f)) => return Err(f.into_error()),
            Elimination::Failed(None) => {
                return Err(BezoutianError::KsyConditionFailed {
                    rank: self.ctx.stats.rank,
                    rows: self.ctx.stats.dixon_size.0,
                    cols: self.ctx.stats.dixon_size.1,
                });
            }
        };
        let sys = System::new(reduced);
        Ok(points
            .into_iter()
            .flat_map(|p| p.members.into_iter())
            .map(|mut x| {
                sys.newton(&mut x, 4 * self.ctx.opts.newton_iterations);
                Point::simple(x)
            })
            .collect())
    }

    /// Classifies the points (lifted to every unknown), confirms a positive-dimensional
    /// component if the evidence asks, and reports.
    fn finish(&mut self, pts: &[Point], affine: &Affine) -> Result<SolveReport, BezoutianError> {
        let lifted: Vec<Point> = pts
            .iter()
            .map(|p| Point {
                coords: affine.lift(&p.coords),
                multiplicity: p.multiplicity,
                members: p.members.iter().map(|m| affine.lift(m)).collect(),
            })
            .collect();
        let sys = System::new(&self.scaled);
        let found = self.classify(&sys, lifted);
        if let Some((found_count, expected)) = self.evidence.mismatch {
            if self.evidence.not_isolated == 0 {
                return Err(BezoutianError::Unverified {
                    found: found_count,
                    expected,
                });
            }
        }
        let roots = self.roots(&sys, found);
        let positive = self.evidence.not_isolated > 0 || self.termination == Termination::Perturbed;
        let outcome = if positive && self.meets_random_hyperplane()? {
            Solutions::PositiveDimensional { isolated: roots }
        } else if roots.is_empty() {
            Solutions::None(NoSolution::AtInfinity)
        } else {
            Solutions::Isolated(roots)
        };
        Ok(self.report(outcome))
    }

    /// A random hyperplane meets every positive-dimensional component of the solution set
    /// and, generically, no isolated solution: `true` when the system restricted to one has a
    /// solution. The restriction (`n` equations in `n - 1` unknowns) is made square by `n - 1`
    /// random combinations, whose positive-dimensional components are components of the
    /// restriction (randomization keeps them; it only adds isolated points, which are checked
    /// on every restricted equation), and solved by the whole method, recursively.
    fn meets_random_hyperplane(&mut self) -> Result<bool, BezoutianError> {
        slice_meets(&self.scaled, self.ctx.opts, &mut self.ctx.rng)
    }

    /// Polishes every point, certifies simple roots, reads the multiplicity of the others
    /// from their dual space (see [`solve_system`]).
    fn classify(&mut self, sys: &System, pts: Vec<Point>) -> Vec<Found> {
        let opts = self.ctx.opts;
        let mut simple: Vec<(Vec<Complex64>, certify::Alpha)> = Vec::new();
        let mut pending: Vec<(Vec<Vec<Complex64>>, usize)> = Vec::new();
        let mut expected = 0;
        for p in pts {
            expected += p.multiplicity;
            let members = if p.members.is_empty() {
                vec![p.coords.clone()]
            } else {
                p.members.clone()
            };
            let mut polished: Vec<(Vec<Complex64>, Option<certify::Alpha>)> = Vec::new();
            for mut x in members {
                sys.newton(&mut x, opts.newton_iterations);
                let a = alpha_test(sys, &x).filter(|a| a.certified());
                polished.push((x, a));
            }
            // a point is split into simple roots only when every member is certified, their
            // balls pairwise disjoint, and there is one member per eigenvalue
            let apart = polished.len() == p.multiplicity
                && polished.iter().all(|(_, a)| a.is_some())
                && polished.iter().enumerate().all(|(i, (x, a))| {
                    polished[i + 1..].iter().all(|(y, b)| {
                        let (ra, rb) =
                            (a.map_or(0.0, |a| a.radius()), b.map_or(0.0, |b| b.radius()));
                        dist(x, y) > ra + rb
                    })
                });
            if apart {
                simple.extend(polished.into_iter().filter_map(|(x, a)| a.map(|a| (x, a))));
                continue;
            }
            // otherwise members near each other are one candidate multiple root
            let share = p.multiplicity.div_ceil(polished.len()).max(1);
            let each = polished.len() == p.multiplicity;
            for group in proximity_groups(&polished, opts.roots.cluster_tol) {
                match group.as_slice() {
                    [(x, Some(a))] if each => simple.push((x.clone(), *a)),
                    _ => {
                        let m = if each {
                            group.len()
                        } else {
                            share * group.len()
                        };
                        pending.push((group.into_iter().map(|(x, _)| x).collect(), m));
                    }
                }
            }
        }
        // certified roots: one per disjoint ball; two closer than the resolution are one
        // candidate multiple root
        let mut out: Vec<Found> = Vec::new();
        let mut close: Vec<Vec<Complex64>> = Vec::new();
        let mut duplicates = 0;
        for (x, a) in simple {
            let r = a.radius();
            if let Some(f) = out
                .iter_mut()
                .find(|f| f.radius.is_some_and(|fr| dist(&f.y, &x) <= fr + r))
            {
                duplicates += 1;
                if r < f.radius.unwrap_or(f64::INFINITY) {
                    f.y = x;
                    f.radius = Some(r);
                }
                continue;
            }
            out.push(Found {
                real: None,
                y: x,
                multiplicity: 1,
                radius: Some(r),
                spread: 0.0,
            });
        }
        let mut keep = vec![true; out.len()];
        for a in 0..out.len() {
            for b in a + 1..out.len() {
                let s = norm(&out[a].y).max(norm(&out[b].y)).max(1.0);
                if dist(&out[a].y, &out[b].y) <= opts.resolution * s {
                    keep[a] = false;
                    keep[b] = false;
                }
            }
        }
        let mut i = 0;
        out.retain(|f| {
            let k = keep[i];
            if !k {
                close.push(f.y.clone());
            }
            i += 1;
            k
        });
        for group in proximity_groups(
            &close.into_iter().map(|x| (x, None)).collect::<Vec<_>>(),
            opts.resolution,
        ) {
            let m = group.len();
            pending.push((group.into_iter().map(|(x, _)| x).collect(), m));
        }
        // uncertified points: merge groups that meet, drop those inside a certified ball
        let mut groups: Vec<(Vec<Vec<Complex64>>, usize)> = Vec::new();
        for (members, m) in pending {
            let mean = mean_point(&members);
            if out.iter().any(|f| {
                f.radius.is_some_and(|r| {
                    dist(&f.y, &mean) <= r.max(opts.merge_tol * norm(&mean).max(1.0))
                })
            }) {
                duplicates += m;
                continue;
            }
            match groups
                .iter_mut()
                .find(|(g, _)| dist(&mean_point(g), &mean) <= opts.merge_tol * norm(&mean).max(1.0))
            {
                Some(g) => {
                    g.0.extend(members);
                    g.1 += m;
                }
                None => groups.push((members, m)),
            }
        }
        for (members, m) in groups {
            let mut c = mean_point(&members);
            let spread = members.iter().map(|p| dist(p, &c)).fold(0.0, f64::max);
            sys.newton(&mut c, 2);
            if sys.residual(&c) > opts.final_tol {
                // eigenvalues that stood for roots gave no root: never dropped in silence
                // (another seed is tried, see `solve_system_report`)
                self.evidence.mismatch.get_or_insert((0, m));
                continue;
            }
            let order = (m as u32 + 1).max(2);
            match local_structure(sys, &c, order, opts.multiplicity_tol) {
                Local::Isolated(mu) => {
                    if mu != m {
                        self.evidence.mismatch.get_or_insert((mu, m));
                    }
                    out.push(Found {
                        y: c,
                        multiplicity: mu,
                        radius: None,
                        real: None,
                        spread,
                    });
                }
                Local::NotIsolated => self.evidence.not_isolated += 1,
            }
        }
        let _ = (duplicates, expected);
        // realness
        for f in out.iter_mut() {
            if let Some(r) = f.radius {
                f.real = certified_realness(sys, &f.y, r);
            }
        }
        out
    }

    /// The classified points as roots in the given units, sorted.
    fn roots(&self, sys: &System, found: Vec<Found>) -> Vec<SystemRoot> {
        let opts = self.ctx.opts;
        let scales = self.balance.scales();
        let smax = scales.iter().copied().fold(0.0, f64::max);
        let mut out: Vec<SystemRoot> = Vec::new();
        for f in found {
            let mut y = f.y;
            let (real_tolerance, is_real) = match f.real {
                Some(true) => (0.0, true),
                Some(false) => (f64::INFINITY, false),
                None => {
                    let t = opts.real_tol * norm(&y).max(1.0) + f.spread;
                    (t, y.iter().all(|z| z.im.abs() <= t))
                }
            };
            if is_real {
                for z in y.iter_mut() {
                    z.im = 0.0;
                }
            }
            let residual = sys.residual(&y);
            if residual > opts.final_tol {
                continue;
            }
            out.push(SystemRoot {
                coords: y.iter().zip(&scales).map(|(z, s)| z * s).collect(),
                residual,
                multiplicity: f.multiplicity,
                error_bound: f.radius.map(|r| r * smax),
                real_tolerance,
                is_real,
            });
        }
        out.sort_by(|a, b| {
            for (x, y) in a.coords.iter().zip(&b.coords) {
                let o = x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im));
                if o != std::cmp::Ordering::Equal {
                    return o;
                }
            }
            std::cmp::Ordering::Equal
        });
        let _ = self.polys;
        out
    }

    fn report(&self, solutions: Solutions) -> SolveReport {
        let s = &self.ctx.stats;
        SolveReport {
            solutions,
            dixon_size: s.dixon_size,
            rank: s.rank,
            finite_eigenvalues: s.finite,
            from_eigenvectors: s.from_eigenvectors,
            sub_solves: self.ctx.sub_solves,
            spurious: s.spurious,
            worst_pencil_residual: s.worst,
            qz_route: s.route,
            attempt: self.attempt,
            variable_scales: self.balance.scales(),
            linear_eliminated: self.linear_eliminated,
            blocks: self.blocks,
            termination: if self.termination == Termination::AllFromEigenvectors
                && self.ctx.sub_solves > 0
            {
                Termination::WithSubSolves
            } else {
                self.termination
            },
        }
    }
}

/// [`Run::meets_random_hyperplane`] for the system `g`.
fn slice_meets(
    g: &[MultiPoly<f64>],
    opts: &SolveOptions,
    rng: &mut Rng,
) -> Result<bool, BezoutianError> {
    let n = g.len();
    let nv = g.first().map_or(0, |p| p.nvars());
    if nv <= 1 {
        // a point of the line: every equation vanishes identically there
        return Ok(g.iter().all(|p| p.max_coeff() <= 1e-12));
    }
    // x_s = (u0 - sum_{j != s} c_j x_j) / c_s with c_s = 1
    let s = nv - 1;
    let subs: Vec<MultiPoly<f64>> = (0..nv)
        .map(|j| {
            if j == s {
                let mut t: Vec<(Vec<u32>, f64)> = (0..nv - 1)
                    .map(|o| {
                        let mut e = vec![0; nv - 1];
                        e[o] = 1;
                        (e, rng.next())
                    })
                    .collect();
                t.push((vec![0; nv - 1], rng.next()));
                MultiPoly::from_terms(nv - 1, t)
            } else {
                MultiPoly::var(nv - 1, j)
            }
        })
        .collect::<Result<_, _>>()?;
    let restricted: Vec<MultiPoly<f64>> = g
        .iter()
        .map(|p| prepare::substitute_clean(p, &subs).map(|q| prepare::normalise(&q)))
        .collect::<Result<_, _>>()?;
    let nonzero: Vec<MultiPoly<f64>> = restricted
        .iter()
        .filter(|p| !p.is_zero())
        .cloned()
        .collect();
    if nonzero.is_empty() {
        return Ok(true);
    }
    if nonzero.iter().any(|p| p.total_degree() == Some(0)) {
        return Ok(false);
    }
    let combos: Vec<MultiPoly<f64>> = (0..nv - 1)
        .map(|_| {
            nonzero.iter().fold(MultiPoly::zero(nv - 1), |acc, p| {
                &acc + &p.scale(&rng.next())
            })
        })
        .collect();
    if combos.iter().any(|p| p.is_zero()) {
        return Ok(true);
    }
    let sub_opts = opts.clone().with_seed(rng.0);
    let check = System::new(&nonzero);
    let _ = n;
    match solve_system_report(&combos, &sub_opts) {
        Ok(r) => Ok(match r.solutions {
            Solutions::None(_) => false,
            Solutions::PositiveDimensional { .. } => true,
            Solutions::Isolated(pts) => pts.iter().any(|p| {
                let y: Vec<Complex64> = p.coords.clone();
                check.residual(&y) <= opts.accept_tol
            }),
        }),
        Err(e @ BezoutianError::WorkBudgetExceeded { .. }) => Err(e),
        Err(_) => Ok(false),
    }
}

/// Realness of a certified root `y` (ball radius `r`) of a real system: real when the α-test
/// certifies `Re y` with a ball reaching `y` whose root is then the same unique root (Newton
/// from a real point stays real), non-real when `|Im y|` exceeds the ball.
fn certified_realness(sys: &System, y: &[Complex64], r: f64) -> Option<bool> {
    let im = y.iter().map(|z| z.im * z.im).sum::<f64>().sqrt();
    if im > r {
        return Some(false);
    }
    let re: Vec<Complex64> = y.iter().map(|z| Complex64::new(z.re, 0.0)).collect();
    let a = alpha_test(sys, &re)?;
    // the two balls meet and both roots lie well inside the uniqueness radius of the real one
    (a.certified() && im + r + a.radius() <= 0.05 / a.gamma.max(f64::MIN_POSITIVE)).then_some(true)
}

/// Members within `tol max(1, |x|)` of each other (single linkage), with their α-test.
#[allow(clippy::type_complexity)]
fn proximity_groups(
    members: &[(Vec<Complex64>, Option<certify::Alpha>)],
    tol: f64,
) -> Vec<Vec<(Vec<Complex64>, Option<certify::Alpha>)>> {
    let n = members.len();
    let mut label: Vec<usize> = (0..n).collect();
    for a in 0..n {
        for b in a + 1..n {
            let s = norm(&members[a].0).max(norm(&members[b].0)).max(1.0);
            if dist(&members[a].0, &members[b].0) <= tol * s {
                let (la, lb) = (label[a], label[b]);
                for l in label.iter_mut() {
                    if *l == lb {
                        *l = la;
                    }
                }
            }
        }
    }
    let mut seen: Vec<usize> = Vec::new();
    let mut out = Vec::new();
    for i in 0..n {
        if !seen.contains(&label[i]) {
            seen.push(label[i]);
            out.push(
                (0..n)
                    .filter(|&j| label[j] == label[i])
                    .map(|j| members[j].clone())
                    .collect(),
            );
        }
    }
    out
}

fn mean_point(members: &[Vec<Complex64>]) -> Vec<Complex64> {
    let k = members.first().map_or(0, |m| m.len());
    let n = members.len().max(1) as f64;
    (0..k)
        .map(|v| members.iter().map(|p| p[v]).sum::<Complex64>() / n)
        .collect()
}

/// The branches a block's point opens for the blocks after it: `(coordinates, multiplicity)`.
/// A point that stands for a cluster of eigenvalues with one member per eigenvalue (see
/// `level::resolve_clusters`) is split into its members when, as in the final
/// classification, every member polished on the block's equations is certified by the
/// α-test and their balls are pairwise disjoint: distinct roots whose values of the linear
/// form nearly coincide (a conjugate pair, say), whose mean is no root and must not be
/// substituted into the later blocks. Otherwise the point is one candidate multiple root.
fn block_branches(p: Point, sys: &System, iterations: usize) -> Vec<(Vec<Complex64>, usize)> {
    if p.members.len() < 2 || p.members.len() != p.multiplicity {
        return vec![(p.coords, p.multiplicity)];
    }
    let mut polished = Vec::with_capacity(p.members.len());
    for mut x in p.members.iter().cloned() {
        sys.newton(&mut x, iterations);
        match alpha_test(sys, &x).filter(|a| a.certified()) {
            Some(a) => polished.push((x, a.radius())),
            None => return vec![(p.coords, p.multiplicity)],
        }
    }
    let apart = polished
        .iter()
        .enumerate()
        .all(|(i, (x, ra))| polished[i + 1..].iter().all(|(y, rb)| dist(x, y) > ra + rb));
    if apart {
        polished.into_iter().map(|(x, _)| (x, 1)).collect()
    } else {
        vec![(p.coords, p.multiplicity)]
    }
}

/// The equations `eqs` of a block with the known unknowns substituted, as polynomials in the
/// block's unknowns `vars` (normalised); `None` when one becomes a non-zero constant.
fn substitute_known(
    reduced: &[MultiPoly<f64>],
    eqs: &[usize],
    vars: &[usize],
    known: &[Option<Complex64>],
) -> Result<Option<Vec<MultiPoly<Complex64>>>, BezoutianError> {
    let nb = vars.len();
    let mut out = Vec::with_capacity(eqs.len());
    for &i in eqs {
        let mut q = MultiPoly::<Complex64>::zero(nb);
        let mut size = 0.0f64;
        for (e, c) in reduced[i].terms() {
            let mut v = Complex64::new(*c, 0.0);
            let mut f = vec![0u32; nb];
            for (k, &d) in e.iter().enumerate() {
                if d == 0 {
                    continue;
                }
                match vars.iter().position(|&b| b == k) {
                    Some(pos) => f[pos] = d,
                    None => v *= known[k].unwrap_or_default().powu(d),
                }
            }
            size = size.max(v.norm());
            q.add_term(f, v);
        }
        // cancellation to rounding level
        let mut clean = MultiPoly::zero(nb);
        for (e, c) in q.terms() {
            if c.norm() > 1e-13 * size {
                clean.add_term(e.clone(), *c);
            }
        }
        match clean.total_degree() {
            None => {}
            Some(0) => return Ok(None),
            Some(_) => out.push(prepare::normalise(&clean)),
        }
    }
    if out.len() < nb {
        // an equation vanished identically: positive-dimensional over this branch
        return Ok(Some(out));
    }
    Ok(Some(out))
}

/// One block: real arithmetic when its coefficients are real.
fn solve_block(
    sub: &[MultiPoly<Complex64>],
    n: usize,
    ctx: &mut Ctx<'_>,
) -> Result<LevelPoints, LevelFailure> {
    if sub.len() < n {
        return Err(LevelFailure::Zero { rows: 0, cols: 0 });
    }
    if sub.iter().all(|p| p.terms().all(|(_, c)| c.im == 0.0)) {
        let real: Vec<MultiPoly<f64>> = sub.iter().map(|p| p.map(|c| c.re)).collect();
        return solve_square(&real, ctx).map(|r| r.0);
    }
    solve_square(sub, ctx).map(|r| r.0)
}
