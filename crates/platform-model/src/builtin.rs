//! Built-in robots: published geometries and a parametric symmetric hexapod.

use nalgebra::{Matrix3, Vector3};

use crate::error::ModelError;
use crate::files::ParseOptions;
use crate::files::robot::parse_robot;
use crate::geometry::Geometry;
use crate::pose::Pose;

/// A built-in robot: its name, where its numbers come from, and its robot file.
#[derive(Debug, Clone, Copy)]
pub struct Builtin {
    /// Name used with `builtin:NAME`.
    pub name: &'static str,
    /// One line on what it is and where the numbers come from.
    pub description: &'static str,
    /// The embedded robot file (TOML).
    pub toml: &'static str,
}

/// The built-in robots.
///
/// Source of both geometries: M. J. Nategh and M. M. Agheli, "A total solution to kinematic
/// calibration of hexapod machine tools with a minimum number of measurement configurations and
/// superior accuracies", Int. J. of Machine Tools and Manufacture, 2009 (tables of nominal and
/// identified values).
pub const BUILTINS: &[Builtin] = &[
    Builtin {
        name: "nategh-agheli-2009",
        description: "hexapod machine tool, nominal (design) geometry; all joints coplanar (Nategh & Agheli, IJMTM 2009)",
        toml: include_str!("../data/nategh-agheli-2009-nominal.toml"),
    },
    Builtin {
        name: "nategh-agheli-2009-measured",
        description: "the same machine, joint positions identified by the source (up to ~5 mm from nominal): use as the true robot",
        toml: include_str!("../data/nategh-agheli-2009-measured.toml"),
    },
];

/// The list of the built-in robots as `robots --json` prints it (docs/formats.md).
#[derive(Debug, Clone, serde::Serialize)]
pub struct BuiltinList {
    /// One entry per built-in robot, in [`BUILTINS`] order.
    pub robots: Vec<BuiltinEntry>,
}

/// One built-in robot of a [`BuiltinList`].
#[derive(Debug, Clone, serde::Serialize)]
pub struct BuiltinEntry {
    /// Its name.
    pub name: &'static str,
    /// `builtin:NAME`, usable wherever a robot file is expected.
    pub spec: String,
    /// What it is.
    pub description: &'static str,
}

impl BuiltinList {
    /// Every built-in robot.
    ///
    /// ```
    /// let list = platform_model::BuiltinList::all();
    /// assert_eq!(list.robots[0].spec, "builtin:nategh-agheli-2009");
    /// ```
    pub fn all() -> Self {
        BuiltinList {
            robots: BUILTINS
                .iter()
                .map(|b| BuiltinEntry {
                    name: b.name,
                    spec: format!("builtin:{}", b.name),
                    description: b.description,
                })
                .collect(),
        }
    }
}

/// Loads a built-in robot by name.
///
/// ```
/// let g = platform_model::builtin("nategh-agheli-2009").unwrap();
/// approx::assert_relative_eq!(g.home_lengths()[0], 604.8652, epsilon = 1e-3);
/// assert!(platform_model::builtin("no-such-robot").is_err());
/// ```
pub fn builtin(name: &str) -> Result<Geometry, ModelError> {
    match BUILTINS.iter().find(|b| b.name == name) {
        Some(b) => parse_robot(b.toml, &ParseOptions::default()).map(|p| p.value),
        None => Err(ModelError::UnknownBuiltin {
            name: name.to_string(),
            known: BUILTINS
                .iter()
                .map(|b| b.name)
                .collect::<Vec<_>>()
                .join(", "),
        }),
    }
}

/// A parametric symmetric hexapod, for tests and studies.
///
/// Base joints in pairs centred at 0°, 120°, 240° (pair separation `base_separation_deg`), platform
/// joints in pairs centred at 60°, 180°, 300° (separation `platform_separation_deg`); leg i joins
/// neighbouring pairs as in the usual 6-6 design. Home: platform level at `home_height` above the base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SymmetricHexapod {
    /// Radius of the base joint circle (mm).
    pub base_radius: f64,
    /// Radius of the platform joint circle (mm).
    pub platform_radius: f64,
    /// Angular separation of the two joints of a base pair (degrees).
    pub base_separation_deg: f64,
    /// Angular separation of the two joints of a platform pair (degrees).
    pub platform_separation_deg: f64,
    /// Height of the platform above the base at home (mm).
    pub home_height: f64,
}

impl Default for SymmetricHexapod {
    /// 300/150 mm radii (the hexapod of the conditioning figures in method.md), 20°/30° pair
    /// separations, 500 mm home height.
    fn default() -> Self {
        SymmetricHexapod {
            base_radius: 300.0,
            platform_radius: 150.0,
            base_separation_deg: 20.0,
            platform_separation_deg: 30.0,
            home_height: 500.0,
        }
    }
}

impl SymmetricHexapod {
    /// Base and platform points (base and platform frames), leg by leg.
    pub fn points(&self) -> ([Vector3<f64>; 6], [Vector3<f64>; 6]) {
        let base = std::array::from_fn(|i| {
            let half = if i % 2 == 1 { 0.5 } else { -0.5 };
            let ang = (120.0 * (i / 2) as f64 + half * self.base_separation_deg).to_radians();
            Vector3::new(
                self.base_radius * ang.cos(),
                self.base_radius * ang.sin(),
                0.0,
            )
        });
        let platform = std::array::from_fn(|i| {
            let half = if i % 2 == 1 { -0.5 } else { 0.5 };
            let ang = (120.0 * i.div_ceil(2) as f64 - 60.0 + half * self.platform_separation_deg)
                .to_radians();
            Vector3::new(
                self.platform_radius * ang.cos(),
                self.platform_radius * ang.sin(),
                0.0,
            )
        });
        (base, platform)
    }

    /// The validated geometry.
    ///
    /// ```
    /// let g = platform_model::SymmetricHexapod::default().build().unwrap();
    /// let l = g.home_lengths();
    /// for x in l { approx::assert_relative_eq!(x, l[0], epsilon = 1e-9); } // symmetric: equal legs
    /// ```
    pub fn build(&self) -> Result<Geometry, ModelError> {
        let (base, platform) = self.points();
        Geometry::new(
            format!(
                "symmetric-{}-{}-{}-{}-{}",
                self.base_radius,
                self.platform_radius,
                self.base_separation_deg,
                self.platform_separation_deg,
                self.home_height
            ),
            base,
            platform,
            Pose::new(
                Matrix3::identity(),
                Vector3::new(0.0, 0.0, self.home_height),
            ),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_load_and_differ_by_a_few_mm() {
        let nominal = builtin("nategh-agheli-2009").unwrap();
        let measured = builtin("nategh-agheli-2009-measured").unwrap();
        assert_eq!(measured.name(), "nategh-agheli-2009-measured");
        let mut max = 0.0f64;
        for i in 0..6 {
            max = max.max((nominal.base()[i] - measured.base()[i]).norm());
            max = max.max((nominal.platform()[i] - measured.platform()[i]).norm());
        }
        assert!(max > 1.0 && max < 8.0, "max deviation {max}");
        for l in nominal.home_lengths() {
            assert!((l - 604.8652).abs() < 1e-3, "{l}");
        }
        // the published offsets (offsets.md §1): nominal 604.8652 mm on every leg
        assert_eq!(nominal.offsets(), Some([604.8652; 6]));
        assert_eq!(
            measured.offsets(),
            Some([604.4299, 607.2473, 600.4441, 605.9031, 604.5251, 600.0616])
        );
        // the nominal home pose is at zero reading on every leg
        for q in nominal.readings(&nominal.home_lengths()).unwrap() {
            assert!(q.abs() < 1e-3, "{q}");
        }
    }

    #[test]
    fn unknown_builtin_lists_known_names() {
        let err = builtin("left-hand").unwrap_err().to_string();
        assert!(err.contains("nategh-agheli-2009-measured"), "{err}");
    }
}
