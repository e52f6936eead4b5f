//! The three elimination templates' data, generated once over the prime field 𝔽₃₀₀₁₁.
//!
//! The files of this module are written by the generator (python-flint, exact arithmetic); do
//! not edit them. From `crates/forward-kinematics`:
//!
//! ```text
//! pip install python-flint                      # 0.9.0 wrote the shipped files
//! python3 tools/template.py                     # general.rs          (485 rows, basis 50)
//! python3 tools/template.py --planar-platform   # planar_platform.rs  (477 rows, basis 53)
//! python3 tools/template.py --planar-both       # planar_both.rs      (423 rows, basis 53)
//! ```
//!
//! Each takes 2–3 minutes and rewrites its file byte for byte; `tools/README.md` says how the
//! templates are found (products of bidegree ≤ (4, 3), the basis by the fixpoint of Byröd et
//! al., every row that is not needed removed) and `src/elimination.rs` how they are used.
//!
//! Each file lists, for the six unknowns `(a, b, c, u, v, w)` (rotation quaternion `(1, a, b, c)`,
//! translation `(u, v, w)`): the monomials of the quadric `f₀` and of the cubics `f₁..f₅`, the
//! products `m·fᵢ` that are the template's rows, the basis of the action matrix, the eliminated
//! monomials whose columns are combinations of the others (dropped), and the action variable.

#[rustfmt::skip]
mod general;
#[rustfmt::skip]
mod planar_both;
#[rustfmt::skip]
mod planar_platform;

/// The [`Data`] of one generated module.
macro_rules! data_of {
    ($m:ident) => {
        Data {
            support_quadric: &$m::SUPPORT_QUADRIC,
            support_cubic: &$m::SUPPORT_CUBIC,
            rows: &$m::ROWS,
            basis: &$m::BASIS,
            redundant: &$m::REDUNDANT,
            action: $m::ACTION,
        }
    };
}

/// Which elimination template a solve used or tried (docs/forward-kinematics.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Template {
    /// A platform that is not planar (485 rows, basis 50).
    General,
    /// Coplanar platform points, base not planar (477 rows, basis 53): the general template's
    /// elimination is singular there.
    PlanarPlatform,
    /// Coplanar base and platform points, the common design (423 rows, basis 53): the
    /// planar-platform template is singular there in turn.
    PlanarBoth,
}

impl Template {
    /// Every template, in the order of [`Template::index`].
    #[cfg(test)]
    pub(crate) const ALL: [Template; 3] = [
        Template::General,
        Template::PlanarPlatform,
        Template::PlanarBoth,
    ];

    /// Position in [`Template::ALL`].
    pub(crate) fn index(self) -> usize {
        match self {
            Template::General => 0,
            Template::PlanarPlatform => 1,
            Template::PlanarBoth => 2,
        }
    }

    /// The generated data of this template.
    pub(crate) fn data(self) -> Data {
        match self {
            Template::General => data_of!(general),
            Template::PlanarPlatform => data_of!(planar_platform),
            Template::PlanarBoth => data_of!(planar_both),
        }
    }
}

impl std::fmt::Display for Template {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Template::General => "general template",
            Template::PlanarPlatform => "planar-platform template",
            Template::PlanarBoth => "planar base-and-platform template",
        })
    }
}

/// A template's data as `tools/template.py` writes it: exponent vectors of `(a, b, c, u, v, w)`.
pub(crate) struct Data {
    /// Monomials of `f₀ = u² + v² + w² − ℓ₁²`.
    pub support_quadric: &'static [[u8; 6]],
    /// Monomials of each cubic `fᵢ`, i = 1..5.
    pub support_cubic: &'static [[u8; 6]],
    /// The rows: products `m·fᵢ` as `(i, m)`.
    pub rows: &'static [(u8, [u8; 6])],
    /// Basis of the action matrix.
    pub basis: &'static [[u8; 6]],
    /// Eliminated monomials whose columns are combinations of the others (dropped).
    pub redundant: &'static [[u8; 6]],
    /// Index of the action variable in `(a, b, c, u, v, w)`.
    pub action: usize,
}
