//! SVG plots with `plotters`: an image on white ([`svg`]), a chart with its caption and axis
//! areas ([`chart`]), the fonts and colours the plots share.

use std::error::Error;

use plotters::coord::Shift;
use plotters::coord::ranged1d::AsRangedCoord;
use plotters::prelude::*;

/// Why a plot could not be drawn (plotters' errors, boxed).
pub(crate) type PlotError = Box<dyn Error>;

/// The drawing area of an SVG image.
pub(crate) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// The font of every label.
pub(crate) const FONT: &str = "sans-serif";

/// An SVG image of `size` pixels on white, painted by `draw`.
pub(crate) fn svg(
    size: (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> Result<(), PlotError>,
) -> Result<String, PlotError> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    Ok(text)
}

/// The frame of a chart on `area`: its caption (font size `caption_size`), margin, and the
/// widths of the x- and y-label areas, over the ranges `x` and `y`.
pub(crate) struct Frame<'t> {
    /// The caption.
    pub caption: &'t str,
    /// Its font size.
    pub caption_size: u32,
    /// The margin around the chart (pixels).
    pub margin: u32,
    /// Height of the x-label area and width of the y-label area (pixels).
    pub label_areas: (u32, u32),
}

/// A chart on an SVG area over the coordinates `X` × `Y`.
pub(crate) type Chart<'a, 'b, X, Y> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<<X as AsRangedCoord>::CoordDescType, <Y as AsRangedCoord>::CoordDescType>,
>;

/// A chart on `area` in the [`Frame`] given, over the ranges `x` and `y`.
pub(crate) fn chart<'a, 'b, X: AsRangedCoord, Y: AsRangedCoord>(
    area: &'a Area<'b>,
    frame: &Frame<'_>,
    x: X,
    y: Y,
) -> Result<Chart<'a, 'b, X, Y>, PlotError> {
    Ok(ChartBuilder::on(area)
        .caption(frame.caption, (FONT, frame.caption_size))
        .margin(frame.margin)
        .x_label_area_size(frame.label_areas.0)
        .y_label_area_size(frame.label_areas.1)
        .build_cartesian_2d(x, y)?)
}
