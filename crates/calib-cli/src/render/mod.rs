//! What every renderer shares: the JSON of a report ([`json`]) and SVG plots ([`plot`]). The
//! text renderers are in their commands' modules, one function per section of the report.

pub(crate) mod plot;

use std::io::{self, Write};

use serde::Serialize;

/// Writes a report as pretty JSON with a final newline (in one write: standard output is line
/// buffered, and a calibration's JSON has tens of thousands of lines).
pub(crate) fn json<T: Serialize>(out: &mut dyn Write, report: &T) -> io::Result<()> {
    // serialising the report types cannot fail: every map key is a string and every value a
    // plain number, string, list or struct (non-finite floats become null)
    let mut text = serde_json::to_string_pretty(report).map_err(io::Error::other)?;
    text.push('\n');
    out.write_all(text.as_bytes())
}
