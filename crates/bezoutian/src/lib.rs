//! # bezoutian — polynomial elimination by Bézoutians and Dixon matrices
//!
//! ## The maths
//!
//! **Bézoutian.** For `f, g` polynomials in `y` of degree `≤ n` whose coefficients are
//! polynomials in a *hidden* variable `x`, the Cayley quotient
//! `(f(y) g(z) - f(z) g(y)) / (y - z) = Σ_{i,j<n} B_ij(x) y^i z^j`
//! defines the symmetric `n x n` Bézout matrix `B(x)` ([`cayley_bezout_matrix`]). At a
//! common root `(x₀, y₀)` the numerator vanishes for every `z`, so
//! `(1, y₀, …, y₀^{n-1}) B(x₀) = 0`: `det B(x)` is (up to sign and a constant) the
//! resultant `Res_y(f, g)` — the same polynomial as the Sylvester determinant
//! ([`sylvester_matrix`]) in a matrix half the size — and the kernel of `B(x₀)` gives `y₀`.
//!
//! **Dixon matrix.** For `n + 1` polynomials `f_0..f_n` in `x_1..x_n` (and parameters),
//! let row `k` of the `(n+1) x (n+1)` cancellation matrix be the `f_i` with
//! `x_1..x_k` replaced by new variables `α_1..α_k`. Its determinant vanishes when
//! `x = α`, so `δ(x, α) = det / Π (x_k - α_k)` is a polynomial, the Dixon polynomial
//! (computed here by divided differences, never by division). Writing
//! `δ = X(x)ᵀ D A(α)` with monomial vectors `X, A` gives the Dixon matrix `D`
//! ([`dixon_matrix`]); at a common root `p`, `X(p)ᵀ D = 0` and `D A(p) = 0`. For one
//! eliminated variable `D` is the Bézout matrix. `D` is usually rectangular or
//! rank-deficient; Kapur, Saxena and Yang showed that when the row of the monomial `1`
//! is linearly independent of the others, the determinant of any maximal-rank square
//! submatrix is a multiple of the resultant (the *projection operator*)
//! ([`dixon_resultant_exact`], [`dixon_resultant_numeric`]).
//!
//! **Systems: the u-resultant pencil.** To solve `n` equations in `n` unknowns, add the
//! equation `u + c·x = 0` with random `c` and eliminate all of `x`: the Dixon matrix is
//! linear in `u`, `D(u) = D_0 + u D_1`, and a maximal-rank square submatrix (columns of
//! `1, x_1, .., x_n` first) is a linear pencil whose finite eigenvalues are the values
//! `u = -c·p` at the solutions and whose eigenvectors are their monomial vectors `(p^γ)`:
//! the coordinates are ratios of eigenvector entries. Every eigenpair is checked by its
//! residual ([`generalized_eigen_checked`], which also works around faer 0.24's QZ defects,
//! see docs/bezoutian.md), every point on the equations; an eigenvalue whose vector gives
//! no root is solved again on its hyperplane `c·x = -u` (the fall-back), then Newton
//! polishing on the original equations ([`solve_system`], [`solve_system_report`]). The
//! Dixon polynomial is expanded on packed sparse exponents after degree bounds of every
//! variable are known, so a [`WorkBudget`] refuses a hopeless system before building it.
//!
//! Around the pencil ([`solve_system`] states every step): the system is balanced first
//! (unknowns and equations scaled by powers of two, so roots of size `1e-6` or `1e6` are
//! solved as roots of size 1 are), linear equations are solved directly and substituted, and
//! a block-triangular system is solved block by block. Every point is certified by Smale's
//! α-test (a simple root with an error bound, kept apart from every other certified root) or
//! given the multiplicity of its local dual space. The outcome is a [`Solutions`]: the
//! isolated points, or none (with the reason: inconsistent linear equations, or no finite
//! eigenvalue — every solution at infinity), or a positive-dimensional component (a local
//! dual space that keeps growing, confirmed by a random hyperplane section) with the
//! isolated points beside it — never made-up roots.
//!
//! **Exact determinants** of polynomial matrices over the rationals are multi-modular:
//! the determinant modulo 62-bit primes at sample points of the hidden variable
//! (interpolated), the primes combined by the Chinese remainder theorem until a Hadamard
//! bound is passed ([`PolyMatrix::<BigRational>::det`]); [`resultant`] eliminates one
//! variable of multivariate polynomials (Kronecker substitution of the others).
//!
//! **Elimination templates: the action matrix.** For a *family* of systems solved again and
//! again (the forward kinematics of a hexapod), an [`EliminationTemplate`] fixes once which
//! products `m·f_i` to stack, a monomial basis `B` and an action variable `x_k`; each instance
//! then costs one sparse LU of the products (eliminated and reducible columns) and one
//! `|B|×|B|` eigenproblem: `A b(p) = x_k(p) b(p)` at every root `p`, because every row of the
//! template vanishes there (module `template`). Eigenpairs beyond the roots are spurious and
//! left for the caller to remove by substitution.
//!
//! ## Example
//!
//! ```
//! use bezoutian::{cayley_bezout_matrix, univariate_roots, RootOptions, UniPoly};
//! // f = y^2 + x^2 - 2, g = y - x (coefficients in x, ascending powers of y)
//! let f = [UniPoly::new(vec![-2.0, 0.0, 1.0]), UniPoly::zero(), UniPoly::constant(1.0)];
//! let g = [UniPoly::new(vec![0.0, -1.0]), UniPoly::constant(1.0)];
//! let b = cayley_bezout_matrix(&f, &g);
//! let r = b.det(); // ± (2 x^2 - 2)
//! let roots = univariate_roots(&r, &RootOptions::default()).unwrap();
//! let xs: Vec<f64> = roots.iter().map(|r| r.value.re).collect();
//! assert!((xs[0] + 1.0).abs() < 1e-14 && (xs[1] - 1.0).abs() < 1e-14);
//! // back-substitution: (1, y) B(x) = 0 at the root x = 1, y = 1
//! let m = b.eval(&1.0); // row-major 2x2
//! assert!((m[0] + m[2]).abs() < 1e-14 && (m[1] + m[3]).abs() < 1e-14);
//! ```
//!
//! ## Dependencies and why
//!
//! - `faer`: eigenvalues of companion matrices, QZ (with eigenvectors) for the pencils,
//!   SVD for eigenvector repair, column-pivoted QR for the numerical rank in
//!   [`dixon_resultant_numeric`], the supernodal sparse LU and the eigensolver of
//!   [`EliminationTemplate`] (feature `sparse-linalg`).
//! - `num-complex`: complex roots and coordinates (`Complex64`, also faer's complex type).
//! - `num-rational`, `num-bigint`: exact `BigRational` coefficients (exact resultants,
//!   exact parsing of decimals).
//! - `num-traits`: `Zero`/`One` for the coefficient trait.
//! - `num-integer`: `mod_floor` of big integers (residues modulo a prime, multi-modular
//!   determinants).
//! - `thiserror`: the typed [`BezoutianError`].
//!
//! ## Tolerances
//!
//! Every numerical decision has a stated relative tolerance with its reason, see the
//! fields of [`RootOptions`] and [`SolveOptions`] and the docs of
//! [`PolyMatrix::<f64>::det`] and [`dixon_resultant_numeric`].
#![deny(missing_docs)]

mod coeff;
mod dixon;
mod error;
mod eval;
mod lu;
mod matrix;
mod modp;
mod multi;
mod packed;
mod parse;
mod pencil;
mod real_roots;
mod resultant;
mod roots;
mod solve;
mod template;
mod uni;

// The README's example is compiled as a doc-test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctest;

/// The `faer` this crate is built with (its matrices are the input of
/// [`generalized_eigen_checked`] and [`polynomial_eigen_checked`]).
pub use faer;
/// The complex numbers of roots and coordinates.
pub use num_complex::{self, Complex64};
/// Exact rational coefficients.
pub use num_rational::{self, BigRational};

pub use coeff::{Coeff, rational_from_f64};
pub use dixon::{
    DixonMatrix, DixonResultant, WorkBudget, dixon_matrix, dixon_matrix_with_budget,
    dixon_resultant_exact, dixon_resultant_numeric,
};
pub use error::{BezoutianError, BudgetStage, ParseErrorKind, ResidualCheck, VanishingCause};
pub use matrix::{PolyDet, PolyMatrix};
pub use multi::{DisplayWith, MultiPoly};
pub use parse::{parse_system, parse_system_with};
pub use pencil::{
    Eigenpair, PencilEigen, PencilOptions, PencilScalar, PolyEigen, PolyEigenpair, QzRoute,
    generalized_eigen_checked, polynomial_eigen_checked,
};
pub use resultant::{cayley_bezout_matrix, resultant, sylvester_matrix};
pub use roots::{
    Root, RootMethod, RootOptions, companion_eigenvalues, complex_roots, univariate_roots,
};
pub use solve::{
    NoSolution, Solutions, SolveOptions, SolveReport, SystemRoot, Termination, solve_system,
    solve_system_report,
};
pub use template::{EliminationTemplate, TemplateOptions, TemplateRoot, TemplateSolve};
pub use uni::UniPoly;
