//! Pose accuracy: where a robot really goes when a model of it commands a pose.
//!
//! Over a grid of platform poses within the leg strokes ([`candidate_grid`]), each pose is
//! commanded through the model's inverse kinematics; the true robot receives those commands and
//! goes where its own geometry takes it ([`reach`]: tracking Newton from the commanded pose, the
//! full solve as a fall-back). The error is the distance between commanded and reached pose:
//!
//! ```text
//! commands   c = L_model(X)            (or readings  q = L_model(X) − ρ_model)
//! reached    X' = FK_truth(c)          (or FK_truth(q + ρ_true)), nearest X
//! error      |p' − p| (mm),  ∠(R'ᵀR) (degrees)
//! ```
//!
//! **Commands.** When both the model and the truth carry leg-sensor offsets, the controller sends
//! readings `q = L_model − ρ_model` and the true lengths are `q + ρ_true` ([`Commands::Readings`]);
//! otherwise lengths are commanded as such (absolute length sensors, [`Commands::Lengths`]).
//!
//! **Frames.** Self-calibration determines the shape of a robot, not where its base frame is.
//! Each model is therefore first put in the truth's frames by rigid alignment ([`align`],
//! [`platform_model::kabsch`]): its base points onto the truth's base points, its platform points
//! onto the truth's platform points. The residuals of these alignments are reported: they are
//! shape errors, not frame errors.
//!
//! ```
//! use forward_kinematics::accuracy::{AccuracyOptions, Commands, evaluate};
//! let truth = platform_model::builtin("nategh-agheli-2009-measured")?;
//! let nominal = platform_model::builtin("nategh-agheli-2009")?;
//! let r = evaluate(&truth, &[truth.clone(), nominal], &AccuracyOptions::default())?;
//! // the truth as its own model is exact; the design geometry misses by centimetres
//! assert!(r.models[0].position().max < 1e-9);
//! assert!(r.models[1].position().rms > 10.0);
//! assert_eq!(r.models[1].commands, Commands::Readings);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use nalgebra::{Unit, Vector3};
use platform_model::{Geometry, ModelError, Pose, rodrigues};
use serde::Serialize;

use crate::error::FkError;
use crate::newton::{TrackOptions, platform_radius, track};
use crate::solve::{SolveOptions, solve_all};

/// The grid of commanded poses around the truth's home pose: positions on a `side × side` square
/// of half-width `half_width` × the platform radius, at three heights (home and ± `height` × the
/// platform radius), each with the home orientation and tilted by +`tilt_deg` about the
/// platform's x axis and −`tilt_deg` about its y axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Positions per side of the square (at least 2).
    pub side: usize,
    /// Half-width of the square, as a fraction of the platform radius.
    pub half_width: f64,
    /// Height offsets, as a fraction of the platform radius.
    pub height: f64,
    /// Tilt of the tilted poses (degrees).
    pub tilt_deg: f64,
}

impl Default for Grid {
    /// 7 × 7 positions within ±0.5 platform radius, ±0.25 radius up and down, ±5° tilts: 441
    /// poses, about the workspace a machine tool calibrates for.
    fn default() -> Self {
        Grid {
            side: 7,
            half_width: 0.5,
            height: 0.25,
            tilt_deg: 5.0,
        }
    }
}

/// Options of [`evaluate`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AccuracyOptions {
    /// The commanded poses.
    pub grid: Grid,
    /// The tracking Newton that finds where the truth goes.
    pub track: TrackOptions,
    /// The full solve when tracking fails.
    pub solve: SolveOptions,
}

/// How the controller talks to the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Commands {
    /// Sensor readings (both robots have offsets).
    Readings,
    /// Leg lengths.
    Lengths,
}

/// Why an accuracy evaluation failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AccuracyError {
    /// A model's base or platform points lie on one line: no rigid alignment is determined.
    #[error("{points} points are collinear: no alignment")]
    Collinear {
        /// The model.
        model: String,
        /// `"base"` or `"platform"`.
        points: &'static str,
    },
    /// The aligned model is not a valid geometry (e.g. its offsets).
    #[error("{source}")]
    Model {
        /// The model.
        model: String,
        /// What is wrong with it.
        source: ModelError,
    },
    /// No pose of the grid is within the strokes of the truth and of every model's commands.
    #[error("no grid pose is within the leg strokes")]
    NoGridPose,
    /// The truth has no real pose for the commands a model computes at a grid pose.
    #[error("the true robot has no pose for the commands of {model} at a grid pose")]
    Unreachable {
        /// The model.
        model: String,
        /// Index of the grid pose.
        pose: usize,
    },
}

/// The candidate grid around the truth's home pose, before the stroke filter ([`Grid`]): the
/// heights in the order home, lower, upper; at each, the home orientation and the two tilts; at
/// each, the square row by row.
///
/// ```
/// use forward_kinematics::accuracy::{Grid, candidate_grid};
/// let truth = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
/// let grid = candidate_grid(&truth, &Grid::default());
/// assert_eq!(grid.len(), 3 * 3 * 7 * 7);
/// // the centre of the first square is the home pose
/// assert!(grid[24].distance(truth.home(), 1.0) < 1e-12);
/// ```
pub fn candidate_grid(truth: &Geometry, grid: &Grid) -> Vec<Pose> {
    let r = platform_radius(truth);
    let home = *truth.home();
    let tilts = [
        None,
        Some((Vector3::x_axis(), grid.tilt_deg)),
        Some((Vector3::y_axis(), -grid.tilt_deg)),
    ];
    let s = |k: usize| (2.0 * k as f64 / (grid.side - 1) as f64 - 1.0) * grid.half_width * r;
    let mut poses = Vec::with_capacity(9 * grid.side * grid.side);
    for dz in [0.0, -grid.height * r, grid.height * r] {
        for tilt in tilts {
            let rotation = match tilt {
                Some((axis, deg)) => {
                    rodrigues(
                        &Unit::new_unchecked(home.rotation * axis.into_inner()),
                        deg.to_radians(),
                    ) * home.rotation
                }
                None => home.rotation,
            };
            for i in 0..grid.side {
                for j in 0..grid.side {
                    let position = home.position
                        + home.rotation * Vector3::new(s(i), s(j), 0.0)
                        + Vector3::new(0.0, 0.0, dz);
                    poses.push(Pose::new(rotation, position));
                }
            }
        }
    }
    poses
}

/// A model put in the truth's base and platform frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Alignment {
    /// The model, its base points in the truth's base frame, its platform points in the truth's
    /// platform frame, with the truth's home pose (and the model's own offsets).
    pub model: Geometry,
    /// RMS residual of the base-point alignment (mm).
    pub base_rms_mm: f64,
    /// RMS residual of the platform-point alignment (mm).
    pub platform_rms_mm: f64,
}

/// `model` expressed in the truth's base and platform frames (Kabsch, all six points each), and
/// the two RMS alignment residuals.
///
/// ```
/// use forward_kinematics::accuracy::align;
/// let truth = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
/// let a = align(&truth, &truth).unwrap();
/// assert!(a.base_rms_mm < 1e-9 && a.platform_rms_mm < 1e-9);
/// ```
pub fn align(model: &Geometry, truth: &Geometry) -> Result<Alignment, AccuracyError> {
    let collinear = |points| AccuracyError::Collinear {
        model: model.name().to_string(),
        points,
    };
    let fb = platform_model::kabsch(model.base(), truth.base()).ok_or_else(|| collinear("base"))?;
    let fp = platform_model::kabsch(model.platform(), truth.platform())
        .ok_or_else(|| collinear("platform"))?;
    let base: [Vector3<f64>; 6] = std::array::from_fn(|i| fb.apply(&model.base()[i]));
    let platform: [Vector3<f64>; 6] = std::array::from_fn(|i| fp.apply(&model.platform()[i]));
    let rms = |a: &[Vector3<f64>; 6], b: &[Vector3<f64>; 6]| {
        ((0..6).map(|i| (a[i] - b[i]).norm_squared()).sum::<f64>() / 6.0).sqrt()
    };
    let invalid = |source| AccuracyError::Model {
        model: model.name().to_string(),
        source,
    };
    let g = Geometry::new(model.name(), base, platform, *truth.home()).map_err(invalid)?;
    let g = match model.offsets() {
        Some(o) => g.with_offsets(o).map_err(invalid)?,
        None => g,
    };
    Ok(Alignment {
        base_rms_mm: rms(&base, truth.base()),
        platform_rms_mm: rms(&platform, truth.platform()),
        model: g,
    })
}

/// How [`reach`] found the pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReachedBy {
    /// Tracking Newton from the start pose, in this many iterations.
    Tracking {
        /// Newton iterations.
        iterations: usize,
    },
    /// Every assembly mode solved, the real one nearest the start taken (tracking failed).
    NearestMode,
}

/// Where a robot went.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reached {
    /// The pose.
    pub pose: Pose,
    /// How it was found.
    pub by: ReachedBy,
    /// The largest `|ℓᵢ(pose) − Lᵢ|` (mm).
    pub residual_mm: f64,
}

/// Why [`reach`] found no pose.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ReachError {
    /// Tracking failed and so did the full solve.
    #[error(transparent)]
    Fk(#[from] FkError),
    /// Every assembly mode is complex: no pose of this robot has these lengths.
    #[error("no real assembly mode for these lengths ({complex} complex ones)")]
    NoRealMode {
        /// The complex modes.
        complex: usize,
    },
}

/// Where `robot` goes with leg lengths `lengths` when it starts from (or is commanded to)
/// `start`: tracking Newton from `start`; when it fails (too far, near a singularity), the real
/// assembly mode nearest `start` ([`crate::Assembly::nearest_real`], rotation angles weighed by
/// `size` mm).
///
/// ```
/// use forward_kinematics::accuracy::{ReachedBy, reach};
/// use forward_kinematics::{SolveOptions, TrackOptions};
/// let g = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
/// let target = g.home().rotated_about(&g.home().position, &nalgebra::Vector3::x_axis(), 0.05);
/// let r = reach(&g, &g.leg_lengths(&target), g.home(), 100.0, &TrackOptions::default(),
///     &SolveOptions::default()).unwrap();
/// assert!(matches!(r.by, ReachedBy::Tracking { .. }));
/// assert!(r.pose.distance(&target, 100.0) < 1e-9 && r.residual_mm < 1e-9);
/// ```
pub fn reach(
    robot: &Geometry,
    lengths: &[f64; 6],
    start: &Pose,
    size: f64,
    track_options: &TrackOptions,
    solve_options: &SolveOptions,
) -> Result<Reached, ReachError> {
    let (pose, by) = match track(robot, lengths, start, track_options) {
        Ok(t) => (
            t.pose,
            ReachedBy::Tracking {
                iterations: t.iterations,
            },
        ),
        Err(_) => {
            let all = solve_all(robot, lengths, solve_options)?;
            let pose = all
                .nearest_real(start, size)
                .ok_or(ReachError::NoRealMode {
                    complex: all.solutions.len(),
                })?;
            (pose, ReachedBy::NearestMode)
        }
    };
    let residual_mm = robot
        .leg_lengths(&pose)
        .iter()
        .zip(lengths)
        .map(|(l, t)| (l - t).abs())
        .fold(0.0, f64::max);
    Ok(Reached {
        pose,
        by,
        residual_mm,
    })
}

/// The error at one commanded pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseError {
    /// Distance between the commanded and the reached platform-frame origin (mm).
    pub position_mm: f64,
    /// Rotation angle between the commanded and the reached orientation (degrees).
    pub orientation_deg: f64,
}

/// RMS and largest value of an error over the grid. (Fields in alphabetical order: the JSON of
/// every release.)
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    /// Largest.
    pub max: f64,
    /// Root mean square.
    pub rms: f64,
}

/// The accuracy of one model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelAccuracy {
    /// The model's name.
    pub name: String,
    /// Readings or lengths.
    pub commands: Commands,
    /// RMS residual of the base-point alignment onto the truth (mm).
    pub base_alignment_rms_mm: f64,
    /// RMS residual of the platform-point alignment onto the truth (mm).
    pub platform_alignment_rms_mm: f64,
    /// Per grid pose.
    pub errors: Vec<PoseError>,
    /// Poses where the tracking Newton failed and the full solve was used.
    pub fallbacks: usize,
}

impl ModelAccuracy {
    fn spread(&self, f: impl Fn(&PoseError) -> f64) -> Spread {
        let n = self.errors.len().max(1) as f64;
        Spread {
            rms: (self.errors.iter().map(|e| f(e).powi(2)).sum::<f64>() / n).sqrt(),
            max: self.errors.iter().map(f).fold(0.0, f64::max),
        }
    }
    /// Position error (mm).
    pub fn position(&self) -> Spread {
        self.spread(|e| e.position_mm)
    }
    /// Orientation error (degrees).
    pub fn orientation(&self) -> Spread {
        self.spread(|e| e.orientation_deg)
    }
}

/// The result of [`evaluate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Accuracy {
    /// The commanded poses (truth frames) that the truth and every model's commands keep within
    /// the strokes, in [`candidate_grid`] order.
    pub grid: Vec<Pose>,
    /// One entry per model, in the order given; `errors[k]` is at `grid[k]`.
    pub models: Vec<ModelAccuracy>,
}

impl Accuracy {
    /// The grid poses at the home height and orientation of `home`, each with its x–y offset
    /// from home in the platform's axes (mm): the plane a map shows.
    pub fn home_plane(&self, home: &Pose) -> Vec<(usize, [f64; 2])> {
        (0..self.grid.len())
            .filter(|&k| {
                let p = &self.grid[k];
                (p.position - home.position)
                    .dot(&(home.rotation * Vector3::z()))
                    .abs()
                    < 1e-9
                    && p.angle_to(home) < 1e-12
            })
            .map(|k| {
                let c = home.rotation.transpose() * (self.grid[k].position - home.position);
                (k, [c.x, c.y])
            })
            .collect()
    }
}

fn within(stroke: Option<[f64; 2]>, l: &[f64; 6]) -> bool {
    stroke.is_none_or(|[lo, hi]| l.iter().all(|x| *x >= lo && *x <= hi))
}

/// How `model` commands `truth`.
fn commands(model: &Geometry, truth: &Geometry) -> Commands {
    match (model.offsets(), truth.offsets()) {
        (Some(_), Some(_)) => Commands::Readings,
        _ => Commands::Lengths,
    }
}

/// The true lengths that the commands computed with `model` at `pose` produce.
fn true_lengths(model: &Geometry, truth: &Geometry, pose: &Pose) -> [f64; 6] {
    let l = model.leg_lengths(pose);
    match (model.readings(&l), truth.offsets()) {
        (Some(q), Some(_)) => truth.lengths_from_readings(&q).unwrap_or(l),
        _ => l,
    }
}

/// Evaluates every model on the grid of poses reachable (within the truth's strokes) by the truth
/// and commanded within the strokes by every model.
pub fn evaluate(
    truth: &Geometry,
    models: &[Geometry],
    opts: &AccuracyOptions,
) -> Result<Accuracy, AccuracyError> {
    let aligned: Vec<Alignment> = models
        .iter()
        .map(|m| align(m, truth))
        .collect::<Result<_, _>>()?;
    let stroke = truth.stroke();
    let grid: Vec<Pose> = candidate_grid(truth, &opts.grid)
        .into_iter()
        .filter(|p| {
            within(stroke, &truth.leg_lengths(p))
                && aligned
                    .iter()
                    .all(|a| within(stroke, &true_lengths(&a.model, truth, p)))
        })
        .collect();
    if grid.is_empty() {
        return Err(AccuracyError::NoGridPose);
    }
    let models = aligned
        .iter()
        .map(|a| model_accuracy(a, truth, &grid, opts))
        .collect::<Result<_, _>>()?;
    Ok(Accuracy { grid, models })
}

/// One aligned model commanding the truth at every grid pose.
fn model_accuracy(
    a: &Alignment,
    truth: &Geometry,
    grid: &[Pose],
    opts: &AccuracyOptions,
) -> Result<ModelAccuracy, AccuracyError> {
    let size = platform_radius(truth);
    let mut errors = Vec::with_capacity(grid.len());
    let mut fallbacks = 0;
    for (k, pose) in grid.iter().enumerate() {
        let l = true_lengths(&a.model, truth, pose);
        let got = reach(truth, &l, pose, size, &opts.track, &opts.solve).map_err(|_| {
            AccuracyError::Unreachable {
                model: a.model.name().to_string(),
                pose: k,
            }
        })?;
        fallbacks += usize::from(got.by == ReachedBy::NearestMode);
        errors.push(PoseError {
            position_mm: (got.pose.position - pose.position).norm(),
            orientation_deg: got.pose.angle_to(pose).to_degrees(),
        });
    }
    Ok(ModelAccuracy {
        name: a.model.name().to_string(),
        commands: commands(&a.model, truth),
        base_alignment_rms_mm: a.base_rms_mm,
        platform_alignment_rms_mm: a.platform_rms_mm,
        errors,
        fallbacks,
    })
}

/// The JSON of an evaluation (`accuracy --json`, docs/formats.md): keys in alphabetical order (the
/// order every release printed).
#[derive(Debug, Clone, Serialize)]
pub struct AccuracyReport<'a> {
    /// How the models were put in the truth's frames.
    pub frames: &'static str,
    /// One entry per model, in the order given.
    pub models: Vec<ModelAccuracyReport<'a>>,
    /// Number of commanded poses.
    pub poses: usize,
    /// The truth as named.
    pub truth: &'a str,
}

/// One model of an [`AccuracyReport`].
#[derive(Debug, Clone, Serialize)]
pub struct ModelAccuracyReport<'a> {
    /// RMS residuals of the alignments (mm).
    pub alignment_rms_mm: AlignmentReport,
    /// Readings or lengths.
    pub commands: Commands,
    /// Poses that needed the full solve.
    pub full_solve_fallbacks: usize,
    /// The model's name.
    pub model: &'a str,
    /// Orientation error (degrees).
    pub orientation_error_deg: Spread,
    /// Position error (mm).
    pub position_error_mm: Spread,
}

/// The RMS residuals of a model's alignments onto the truth (mm).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct AlignmentReport {
    /// Base points onto base points.
    pub base: f64,
    /// Platform points onto platform points.
    pub platform: f64,
}

impl<'a> AccuracyReport<'a> {
    /// The report of `r` against the truth named `truth`.
    pub fn new(r: &'a Accuracy, truth: &'a str) -> Self {
        AccuracyReport {
            frames: "each model aligned to the truth by Kabsch: base points onto base points, platform points onto platform points",
            models: r
                .models
                .iter()
                .map(|m| ModelAccuracyReport {
                    alignment_rms_mm: AlignmentReport {
                        base: m.base_alignment_rms_mm,
                        platform: m.platform_alignment_rms_mm,
                    },
                    commands: m.commands,
                    full_solve_fallbacks: m.fallbacks,
                    model: &m.name,
                    orientation_error_deg: m.orientation(),
                    position_error_mm: m.position(),
                })
                .collect(),
            poses: r.grid.len(),
            truth,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use platform_model::builtin;

    fn truth() -> Geometry {
        builtin("nategh-agheli-2009-measured").unwrap()
    }

    #[test]
    fn the_truth_as_its_own_model_is_exact() {
        let truth = truth();
        let r = evaluate(
            &truth,
            std::slice::from_ref(&truth),
            &AccuracyOptions::default(),
        )
        .unwrap();
        let m = &r.models[0];
        assert_eq!(m.commands, Commands::Readings);
        assert!(
            m.position().max < 1e-9 && m.orientation().max < 1e-9,
            "{:?}",
            m.position()
        );
        assert!(m.base_alignment_rms_mm < 1e-9 && m.platform_alignment_rms_mm < 1e-9);
        assert_eq!(m.fallbacks, 0);
    }

    #[test]
    fn a_moved_base_frame_changes_nothing_after_alignment() {
        // the same robot described in another base frame: the alignment removes the frame, the
        // accuracy is exact
        let truth = truth();
        let r = rodrigues(&Vector3::z_axis(), 0.3);
        let t = Vector3::new(100.0, -40.0, 7.0);
        let base = truth.base().map(|a| r * a + t);
        let moved = Geometry::new("moved", base, *truth.platform(), *truth.home())
            .unwrap()
            .with_offsets(truth.offsets().unwrap())
            .unwrap();
        let rep = evaluate(&truth, &[moved], &AccuracyOptions::default()).unwrap();
        assert!(
            rep.models[0].position().max < 1e-8,
            "{:?}",
            rep.models[0].position()
        );
    }

    #[test]
    fn the_grid_keeps_only_poses_within_the_strokes() {
        let truth = truth();
        let l = truth.home_lengths();
        let (lo, hi) = l
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(*x), b.max(*x)));
        // a stroke just wide enough for home and a few millimetres more
        let narrow = truth.clone().with_stroke([lo - 3.0, hi + 3.0]).unwrap();
        let opts = AccuracyOptions::default();
        let all = evaluate(&truth, std::slice::from_ref(&truth), &opts)
            .unwrap()
            .grid
            .len();
        let kept = evaluate(&narrow, std::slice::from_ref(&narrow), &opts).unwrap();
        assert!(
            kept.grid.len() < all && !kept.grid.is_empty(),
            "{} of {all}",
            kept.grid.len()
        );
        for p in &kept.grid {
            assert!(
                narrow
                    .leg_lengths(p)
                    .iter()
                    .all(|x| *x >= lo - 3.0 && *x <= hi + 3.0)
            );
        }
        // a model whose offsets are 50 mm off commands every pose 50 mm out of that stroke: no
        // grid pose is left, a typed error
        let offsets = narrow.offsets().unwrap().map(|o| o + 50.0);
        let off = narrow.clone().with_offsets(offsets).unwrap();
        assert_eq!(
            evaluate(&narrow, &[off], &opts).map(|_| ()),
            Err(AccuracyError::NoGridPose)
        );
    }

    #[test]
    fn models_without_offsets_command_lengths() {
        let truth = truth();
        let plain =
            Geometry::new("plain", *truth.base(), *truth.platform(), *truth.home()).unwrap();
        let r = evaluate(&truth, &[plain], &AccuracyOptions::default()).unwrap();
        assert_eq!(r.models[0].commands, Commands::Lengths);
        // the same geometry commanding lengths is exact too
        assert!(r.models[0].position().max < 1e-9);
    }

    #[test]
    fn the_home_plane_is_the_home_square() {
        let truth = truth();
        let grid = Grid::default();
        let r = evaluate(
            &truth,
            std::slice::from_ref(&truth),
            &AccuracyOptions::default(),
        )
        .unwrap();
        let plane = r.home_plane(truth.home());
        assert_eq!(plane.len(), grid.side * grid.side);
        let half = grid.half_width * platform_radius(&truth);
        let corner = plane[0].1;
        assert!((corner[0] + half).abs() < 1e-9 && (corner[1] + half).abs() < 1e-9);
    }

    #[test]
    fn the_report_lists_the_models_in_order() {
        let truth = truth();
        let nominal = builtin("nategh-agheli-2009").unwrap();
        let r = evaluate(
            &truth,
            &[nominal, truth.clone()],
            &AccuracyOptions::default(),
        )
        .unwrap();
        let rep = AccuracyReport::new(&r, "the truth");
        assert_eq!(rep.poses, r.grid.len());
        assert_eq!(rep.models[0].model, "nategh-agheli-2009");
        assert_eq!(rep.models[1].position_error_mm, r.models[1].position());
    }
}
