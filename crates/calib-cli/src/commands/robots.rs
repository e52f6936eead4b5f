//! `gough-calib robots`: the built-in robots, as a table or as JSON.

use std::io::Write;

use serde::Serialize;

use crate::args::RobotsArgs;
use crate::error::CliError;

#[derive(Debug, Serialize)]
struct RobotEntry {
    name: &'static str,
    spec: String,
    description: &'static str,
}

#[derive(Debug, Serialize)]
struct RobotList {
    robots: Vec<RobotEntry>,
}

/// Lists [`platform_model::BUILTINS`].
pub fn run(args: &RobotsArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let list = RobotList {
        robots: platform_model::BUILTINS
            .iter()
            .map(|b| RobotEntry {
                name: b.name,
                spec: format!("builtin:{}", b.name),
                description: b.description,
            })
            .collect(),
    };
    if args.json {
        let text = serde_json::to_string_pretty(&list).map_err(|e| CliError::Stdout(e.into()))?;
        writeln!(out, "{text}").map_err(CliError::Stdout)
    } else {
        let width = list.robots.iter().map(|r| r.spec.len()).max().unwrap_or(0);
        for r in &list.robots {
            writeln!(out, "{:width$}  {}", r.spec, r.description).map_err(CliError::Stdout)?;
        }
        Ok(())
    }
}
