//! `gough-calib robots`: the built-in robots ([`platform_model::BUILTINS`]), as a table or as
//! JSON, or one of them exported as a robot file.

use std::io::{self, Write};
use std::path::PathBuf;

use platform_model::{BUILTINS, BuiltinList};

use super::{Command, OutputFile};
use crate::args::RobotsArgs;
use crate::error::CliError;
use crate::output;
use crate::render;

/// A checked `robots` invocation.
#[derive(Debug)]
pub(crate) struct Config {
    json: bool,
    /// The built-in to export, as given (`NAME` or `builtin:NAME`).
    export: Option<String>,
    output: Option<PathBuf>,
}

/// The list, or one robot's file.
#[derive(Debug)]
pub(crate) enum Report {
    /// Every built-in robot.
    List(BuiltinList),
    /// The robot file of the built-in named.
    Export {
        /// Its bare name.
        name: String,
        /// The robot file.
        text: String,
    },
}

impl Command for Config {
    type Args = RobotsArgs;
    type Report = Report;

    fn from_args(args: &RobotsArgs) -> Result<Self, CliError> {
        if let Some(path) = &args.output {
            output::ensure_not_input(path, &[])?;
        }
        Ok(Config {
            json: args.json,
            export: args.export.clone(),
            output: args.output.clone(),
        })
    }

    fn compute(&self) -> Result<Report, CliError> {
        let Some(name) = &self.export else {
            return Ok(Report::List(BuiltinList::all()));
        };
        let bare = name.strip_prefix("builtin:").unwrap_or(name);
        let g = platform_model::builtin(bare).map_err(|e| CliError::input(name, e))?;
        let description = BUILTINS
            .iter()
            .find(|b| b.name == bare)
            .map_or("", |b| b.description);
        let comment = format!(
            "built-in robot `builtin:{bare}` of gough-calib {}",
            env!("CARGO_PKG_VERSION")
        );
        Ok(Report::Export {
            name: bare.to_string(),
            text: platform_model::write_robot(&g, &[&comment, description], &[]),
        })
    }

    fn print(&self, r: &Report, out: &mut dyn Write) -> io::Result<()> {
        match r {
            Report::List(list) if self.json => render::json(out, list),
            Report::List(list) => {
                let width = list.robots.iter().map(|r| r.spec.len()).max().unwrap_or(0);
                for r in &list.robots {
                    writeln!(out, "{:width$}  {}", r.spec, r.description)?;
                }
                Ok(())
            }
            // to standard output unless -o names a file
            Report::Export { text, .. } if self.output.is_none() => out.write_all(text.as_bytes()),
            Report::Export { .. } => Ok(()),
        }
    }

    fn files(&self, r: &Report) -> Result<Vec<OutputFile>, CliError> {
        match (r, &self.output) {
            (Report::Export { name, text }, Some(path)) => Ok(vec![OutputFile {
                path: path.clone(),
                contents: text.clone().into_bytes(),
                note: Some(format!("wrote {} (builtin:{name})", path.display())),
            }]),
            _ => Ok(Vec::new()),
        }
    }
}
