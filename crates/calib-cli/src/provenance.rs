//! What `calibrate -o` records in the robot file it writes (`[provenance]`, formats.md): the
//! input files with their SHA-256, the tool and its version, the date, the command and σ.
//!
//! The inputs are hashed before the calibration reads them and again after it ran: a file that
//! changed in between refuses the output (exit 2), so that a hash always names the bytes the
//! calibration used. The date is the current time in UTC, or `SOURCE_DATE_EPOCH` (seconds since
//! 1970-01-01T00:00:00Z) when that is set, as reproducible builds use it: the file is then the
//! same on every run.

use std::path::{Path, PathBuf};

use platform_model::{MAX_RFC3339_SECONDS, Provenance, ProvenanceInput, rfc3339_utc, sha256_hex};

use crate::args::CalibrateArgs;
use crate::error::CliError;
use crate::input::RobotSpec;

/// The environment variable that fixes the date of a provenance.
pub const SOURCE_DATE_EPOCH: &str = "SOURCE_DATE_EPOCH";

/// The date to record: `SOURCE_DATE_EPOCH` if set (a usage error, exit 2, if it is not a whole
/// number of seconds within the years 1970..9999), else now, in RFC 3339 UTC.
pub fn date(source_date_epoch: Option<&str>) -> Result<String, CliError> {
    let seconds = match source_date_epoch {
        Some(text) => text
            .trim()
            .parse::<u64>()
            .ok()
            .filter(|s| *s <= MAX_RFC3339_SECONDS)
            .ok_or_else(|| {
                CliError::Usage(format!(
                    "{SOURCE_DATE_EPOCH} must be a whole number of seconds since \
                     1970-01-01T00:00:00Z, at most {MAX_RFC3339_SECONDS}, got `{text}`"
                ))
            })?,
        None => std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs()),
    };
    rfc3339_utc(seconds).ok_or_else(|| CliError::Usage(format!("no date for {seconds} s")))
}

/// The command line of a calibration, written out in full: every flag that changes the result,
/// with its value as parsed, and `-o`; `--json` and `--show` (which change only the report) are
/// left out.
pub fn calibrate_command(args: &CalibrateArgs) -> Vec<String> {
    let mut c: Vec<String> = ["gough-calib", "calibrate", "--nominal", &args.nominal]
        .map(String::from)
        .to_vec();
    c.push("--measurements".into());
    c.push(args.measurements.display().to_string());
    let mut flag = |name: &str, value: String| {
        c.push(name.into());
        c.push(value);
    };
    if let Some(s) = args.sigma {
        flag("--sigma", format!("{s:?}"));
    }
    if let Some(a) = args.noise_amplitude {
        flag("--noise-amplitude", format!("{a:?}"));
    }
    flag("--clamp-tolerance", format!("{:?}", args.clamp_tolerance));
    flag("--max-std", format!("{:?}", args.max_std));
    flag("--nominal-error", format!("{:?}", args.nominal_error));
    if args.reject_outliers {
        c.push("--reject-outliers".into());
    }
    if let Some(o) = &args.output {
        c.push("-o".into());
        c.push(o.display().to_string());
    }
    c
}

/// The provenance of a calibration, gathered before it runs ([`Plan::gather`]) and completed
/// with its σ after ([`Pending::finish`]).
#[derive(Debug, Clone)]
pub struct Pending {
    date: String,
    command: Vec<String>,
    inputs: Vec<ProvenanceInput>,
    /// The files behind `inputs` (`None` for a built-in), to hash again at the end.
    files: Vec<Option<PathBuf>>,
}

fn read_bytes(path: &Path) -> Result<Vec<u8>, CliError> {
    std::fs::read(path).map_err(|e| {
        let shown = path.display().to_string();
        CliError::input(
            &shown,
            platform_model::ModelError::Io {
                path: shown.clone(),
                message: e.to_string(),
            },
        )
    })
}

/// What a provenance will say before any input is read: the date (a bad `SOURCE_DATE_EPOCH` is
/// a usage error found with the other flags), the command, and which inputs to hash.
#[derive(Debug, Clone)]
pub struct Plan {
    date: String,
    command: Vec<String>,
    nominal: String,
    measurements: PathBuf,
}

impl Plan {
    /// Fixes the date and the command of `calibrate`; reads no file.
    pub fn new(args: &CalibrateArgs, source_date_epoch: Option<&str>) -> Result<Plan, CliError> {
        Ok(Plan {
            date: date(source_date_epoch)?,
            command: calibrate_command(args),
            nominal: args.nominal.clone(),
            measurements: args.measurements.clone(),
        })
    }

    /// Hashes the inputs, before the calibration reads them.
    pub fn gather(&self) -> Result<Pending, CliError> {
        let nominal = RobotSpec::new(&self.nominal);
        let mut inputs = Vec::new();
        let mut files = Vec::new();
        match nominal.path() {
            None => {
                inputs.push(ProvenanceInput::builtin("nominal", &self.nominal));
                files.push(None);
            }
            Some(p) => {
                inputs.push(ProvenanceInput::file(
                    "nominal",
                    &self.nominal,
                    &read_bytes(p)?,
                ));
                files.push(Some(p.to_path_buf()));
            }
        }
        let m = &self.measurements;
        inputs.push(ProvenanceInput::file(
            "measurements",
            m.display().to_string(),
            &read_bytes(m)?,
        ));
        files.push(Some(m.clone()));
        Ok(Pending {
            date: self.date.clone(),
            command: self.command.clone(),
            inputs,
            files,
        })
    }
}

impl Pending {
    /// The provenance, with the σ the calibration used; refused (exit 2) if an input file no
    /// longer has the bytes it had when gathered.
    pub fn finish(self, sigma_mm: f64, sigma_estimated: bool) -> Result<Provenance, CliError> {
        for (input, file) in self.inputs.iter().zip(&self.files) {
            if let Some(path) = file
                && input.sha256.as_deref() != Some(sha256_hex(&read_bytes(path)?).as_str())
            {
                return Err(CliError::Inconsistent {
                    path: input.path.clone(),
                    problem: "the file changed while it was being calibrated; nothing was \
                              written (run the calibration again)"
                        .into(),
                });
            }
        }
        Ok(Provenance {
            tool: "gough-calib".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            date: self.date,
            command: self.command,
            sigma_mm: Some(sigma_mm),
            sigma_estimated: Some(sigma_estimated),
            inputs: self.inputs,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn source_date_epoch_fixes_the_date_and_is_checked() {
        assert_eq!(date(Some("1767225600")).unwrap(), "2026-01-01T00:00:00Z");
        assert_eq!(date(Some("0")).unwrap(), "1970-01-01T00:00:00Z");
        for bad in ["-1", "1.5", "yesterday", "", "253402300800"] {
            let e = date(Some(bad)).unwrap_err();
            assert!(e.to_string().contains("SOURCE_DATE_EPOCH"), "{e}");
            assert_eq!(e.exit_code(), 2);
        }
        // now: a well-formed date after this code was written
        let now = date(None).unwrap();
        assert!(now.ends_with('Z') && now.as_str() > "2025", "{now}");
    }

    #[test]
    fn a_file_changed_during_the_calibration_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let m = dir.path().join("m.toml");
        std::fs::write(&m, "home = []\n").unwrap();
        let args = CalibrateArgs {
            nominal: "builtin:nategh-agheli-2009".into(),
            measurements: m.clone(),
            json: false,
            output: Some(dir.path().join("out.toml")),
            sigma: None,
            noise_amplitude: Some(0.001),
            clamp_tolerance: 0.01,
            show: 5,
            max_std: 25.0,
            nominal_error: 5.0,
            reject_outliers: true,
        };
        let p = Plan::new(&args, Some("0")).unwrap().gather().unwrap();
        let cmd = p.command.join(" ");
        assert!(
            cmd.starts_with("gough-calib calibrate --nominal builtin:nategh-agheli-2009 --measurements ")
                && cmd.contains(" --noise-amplitude 0.001 --clamp-tolerance 0.01 --max-std 25.0 --nominal-error 5.0 --reject-outliers -o "),
            "{cmd}"
        );
        let done = p.clone().finish(1e-3, false).unwrap();
        assert_eq!(done.inputs[0].sha256, None);
        assert_eq!(
            done.inputs[1].sha256.as_deref(),
            Some(sha256_hex(b"home = []\n").as_str())
        );
        std::fs::write(&m, "home = [1]\n").unwrap();
        let e = p.finish(1e-3, false).unwrap_err();
        assert!(
            e.to_string()
                .contains("changed while it was being calibrated"),
            "{e}"
        );
        assert_eq!(e.exit_code(), 2);
    }
}
