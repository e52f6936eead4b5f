//! docs/tutorial.md, run as written: its set-up block (`cp` of a data file, `printf … >>` of a
//! stroke) is replayed in a fresh directory, then every `$ gough-calib …` line, in order, must
//! exit 0 and print, as its first line, the first output line the tutorial shows under it. (Only
//! first lines are compared: the rest holds figures that the last digit of a platform's libm may
//! move; the first names the files, the robot and the command's subject.)

mod support;

use std::path::Path;

use support::{gough_calib_in, stderr, stdout};

/// One step of the tutorial.
#[derive(Debug, PartialEq)]
enum Step {
    /// `cp SRC DST`, SRC relative to the workspace root.
    Copy(String, String),
    /// `printf 'TEXT' >> FILE`, TEXT with its `\n` escapes expanded.
    Append(String, String),
    /// A `gough-calib` command and the first line of output the tutorial shows.
    Run(Vec<String>, String),
}

fn steps(doc: &str) -> Vec<Step> {
    let lines: Vec<&str> = doc.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        if let Some(rest) = l.strip_prefix("cp ") {
            let w: Vec<&str> = rest.split_whitespace().collect();
            assert_eq!(w.len(), 2, "cp SRC DST: {l}");
            out.push(Step::Copy(w[0].into(), w[1].into()));
        } else if let Some(rest) = l.strip_prefix("printf '") {
            let (text, file) = rest.split_once("' >> ").expect("printf 'TEXT' >> FILE");
            out.push(Step::Append(text.replace("\\n", "\n"), file.trim().into()));
        } else if let Some(rest) = l.strip_prefix("$ gough-calib ") {
            let args = rest.split_whitespace().map(String::from).collect();
            let first = lines.get(i + 1).copied().unwrap_or_default().to_string();
            out.push(Step::Run(args, first));
        }
    }
    out
}

#[test]
fn the_tutorial_runs_as_written() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let doc = std::fs::read_to_string(root.join("docs/tutorial.md")).expect("docs/tutorial.md");
    let steps = steps(&doc);
    let runs = steps.iter().filter(|s| matches!(s, Step::Run(..))).count();
    assert!(runs >= 10, "{steps:?}");
    let dir = tempfile::tempdir().unwrap();
    for step in &steps {
        match step {
            Step::Copy(src, dst) => {
                std::fs::copy(root.join(src), dir.path().join(dst)).unwrap();
            }
            Step::Append(text, file) => {
                let path = dir.path().join(file);
                let mut t = std::fs::read_to_string(&path).unwrap();
                t.push_str(text);
                std::fs::write(&path, t).unwrap();
            }
            Step::Run(args, first) => {
                let a: Vec<&str> = args.iter().map(String::as_str).collect();
                let o = gough_calib_in(dir.path(), &a);
                assert!(
                    o.status.success(),
                    "`gough-calib {}` exited {:?}: {}",
                    a.join(" "),
                    o.status.code(),
                    stderr(&o)
                );
                let text = stdout(&o);
                let got = text.lines().next().unwrap_or_default();
                assert_eq!(got, first, "`gough-calib {}`", a.join(" "));
            }
        }
    }
}

#[test]
fn the_tutorial_parser_reads_set_up_and_commands() {
    let doc = "```sh\ncp data/x.toml n.toml\nprintf '\\n[limits]\\n' >> n.toml\n```\n```\n$ gough-calib plan --nominal n.toml\nexperiment plan\nmore\n```\n";
    assert_eq!(
        steps(doc),
        vec![
            Step::Copy("data/x.toml".into(), "n.toml".into()),
            Step::Append("\n[limits]\n".into(), "n.toml".into()),
            Step::Run(
                vec!["plan".into(), "--nominal".into(), "n.toml".into()],
                "experiment plan".into()
            ),
        ]
    );
}
