//! The README's tour, run as written: every `gough-calib …` line of its code block, in order, in
//! one fresh directory (so each command finds the files the earlier ones wrote), must exit 0; the
//! files it names must then exist and be what they claim. (`cargo install` lines are the reader's
//! way of putting the binary on the PATH; here the binary under test stands in for it.)

mod support;

use std::path::Path;

use support::{gough_calib_in, ok, stderr};

/// The commands of the README's tour: the lines of the first code block after `## A tour` that
/// start with `gough-calib`, each cut at its trailing comment.
fn tour_commands(readme: &str) -> Vec<Vec<String>> {
    let start = readme.find("## A tour").expect("the README has a tour");
    let block = &readme[start..];
    let open = block.find("```sh").expect("the tour is a sh code block") + 5;
    let close = open + block[open..].find("```").expect("the block is closed");
    block[open..close]
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with("gough-calib "))
        .map(|l| {
            let command = l.split(" #").next().unwrap_or(l);
            command
                .split_whitespace()
                .skip(1)
                .map(str::to_string)
                .collect()
        })
        .collect()
}

#[test]
fn the_readme_tour_runs_as_written() {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md"))
            .expect("README.md at the workspace root");
    let commands = tour_commands(&readme);
    assert!(commands.len() >= 10, "{commands:?}");
    let dir = tempfile::tempdir().unwrap();
    for c in &commands {
        let args: Vec<&str> = c.iter().map(String::as_str).collect();
        let o = gough_calib_in(dir.path(), &args);
        assert!(
            o.status.success(),
            "`gough-calib {}` exited {:?}: {}",
            args.join(" "),
            o.status.code(),
            stderr(&o)
        );
    }
    // every file the tour writes is there
    for f in [
        "protocol.toml",
        "m.toml",
        "robot.toml",
        "full.toml",
        "readings.toml",
        "calibrated.toml",
        "hexapod.hal",
        "study.csv",
        "study.svg",
    ] {
        assert!(dir.path().join(f).is_file(), "{f} was not written");
    }
    // and the calibrated robots are robot files the tool reads back
    let compare = ok(&gough_calib_in(
        dir.path(),
        &[
            "compare",
            "--robot",
            "calibrated.toml",
            "--reference",
            "builtin:nategh-agheli-2009-measured",
        ],
    ));
    assert!(compare.contains("RMS"), "{compare}");
    // the export carries the calibrated geometry, six legs of genhexkins setp lines
    let hal = std::fs::read_to_string(dir.path().join("hexapod.hal")).unwrap();
    assert_eq!(
        hal.lines()
            .filter(|l| l.starts_with("setp genhexkins."))
            .count(),
        36,
        "{hal}"
    );
}

#[test]
fn the_tour_parser_reads_commands_and_drops_comments() {
    let readme = "x\n## A tour\n\n```sh\ncargo install --path crates/calib-cli   # install\ngough-calib robots                # list\n                                  # continued comment\ngough-calib plan --nominal builtin:a -o p.toml\n```\n```sh\ngough-calib never\n```\n";
    assert_eq!(
        tour_commands(readme),
        vec![
            vec!["robots".to_string()],
            vec!["plan", "--nominal", "builtin:a", "-o", "p.toml"]
                .into_iter()
                .map(String::from)
                .collect(),
        ]
    );
}
