//! Every command shown in a `console` block of the README and `docs/` runs here, and its
//! shown output is checked, so a page cannot drift from what the program does.
//!
//! A block's lines starting with `$ ` are commands, run by `sh` in a scratch folder that
//! links the repository's top-level entries (so `crates/…` paths work, and outputs land in
//! the scratch folder), with the `lqri` under test first on `PATH`, stderr merged into
//! stdout. The lines after a command are its output, matched line by line with runs of
//! spaces taken as one: a line `...` stands for any number of lines, and `...` inside a line
//! for any text. The whole output must match, first line to last. A command whose last shown
//! line is an error (`lqri: …`) must fail, every other must succeed. `lqri node` and
//! `lqri sim-robot` run until stopped: they get [`RUNS_UNTIL_STOPPED_S`] seconds, then
//! SIGINT, as Ctrl-C (a node with `--exit-on-arrival` must stop by itself). A command ending in `&` runs in the background until its block ends.
//!
//! Commands in `sh` blocks are templates on a user's own files (a robot's recording): each
//! `lqri` line there is checked to parse, with `--help` appended.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How long `lqri node` and `lqri sim-robot` run before SIGINT, s.
const RUNS_UNTIL_STOPPED_S: u64 = 5;
/// Longest any other command may take, s.
const TIMEOUT_S: u64 = 600;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[derive(Debug)]
struct Shown {
    file: String,
    line: usize,
    command: String,
    output: Vec<String>,
}

/// The `console` blocks' commands, and the `sh` blocks' `lqri` lines.
fn commands(file: &str, text: &str) -> (Vec<Vec<Shown>>, Vec<(usize, String)>) {
    let (mut blocks, mut templates) = (Vec::new(), Vec::new());
    let mut kind: Option<&str> = None;
    let mut block: Vec<Shown> = Vec::new();
    let mut pending = String::new();
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        if let Some(tag) = trimmed.strip_prefix("```") {
            match kind {
                None => {
                    kind = Some(if tag == "console" {
                        "console"
                    } else if tag == "sh" {
                        "sh"
                    } else {
                        "other"
                    })
                }
                Some(_) => {
                    if !block.is_empty() {
                        blocks.push(std::mem::take(&mut block));
                    }
                    kind = None;
                }
            }
            continue;
        }
        match kind {
            Some("console") => match line.strip_prefix("$ ") {
                Some(cmd) => block.push(Shown {
                    file: file.to_owned(),
                    line: i + 1,
                    command: cmd.to_owned(),
                    output: Vec::new(),
                }),
                None => {
                    if let Some(last) = block.last_mut() {
                        last.output.push(line.to_owned());
                    }
                }
            },
            Some("sh") => {
                let code = line.split(" #").next().unwrap_or("").trim_end();
                if let Some(rest) = code.strip_suffix('\\') {
                    pending.push_str(rest);
                    continue;
                }
                pending.push_str(code);
                let full = std::mem::take(&mut pending);
                let full = full.trim();
                let cmd = match full.strip_prefix("cargo run --release -- ") {
                    Some(rest) => format!("lqri {rest}"),
                    None => full.to_owned(),
                };
                if cmd.starts_with("lqri ") {
                    templates.push((i + 1, cmd));
                }
            }
            _ => {}
        }
    }
    (blocks, templates)
}

fn squash(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// One shown line against one printed line.
fn line_matches(shown: &str, printed: &str) -> bool {
    let (shown, printed) = (squash(shown), squash(printed));
    let parts: Vec<&str> = shown.split("...").map(str::trim).collect();
    let Some((last, init)) = parts.split_last() else { return printed.is_empty() };
    let mut rest = printed.as_str();
    for (k, part) in init.iter().enumerate() {
        if part.is_empty() {
            continue;
        }
        match rest.find(part) {
            Some(at) if k > 0 || at == 0 => rest = &rest[at + part.len()..],
            _ => return false,
        }
    }
    // The last part ends the line (unless the shown line ends in `...`), and starts it too
    // when it is the only part.
    match (parts.len(), last.is_empty()) {
        (1, _) => printed == *last,
        (_, true) => true,
        _ => rest.trim_end().ends_with(last),
    }
}

/// The shown output against the printed, `...` lines matching any run of lines.
fn output_matches(shown: &[String], printed: &[&str]) -> bool {
    match shown.split_first() {
        None => printed.is_empty(),
        Some((first, rest)) if first.trim() == "..." => {
            (0..=printed.len()).any(|skip| output_matches(rest, &printed[skip..]))
        }
        Some((first, rest)) => printed
            .split_first()
            .is_some_and(|(p, more)| line_matches(first, p) && output_matches(rest, more)),
    }
}

/// A scratch folder with the repository's top-level entries linked into it.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lqri-docs-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for entry in std::fs::read_dir(repo()).unwrap() {
        let entry = entry.unwrap();
        let n = entry.file_name();
        if [".git", "target", "out"].iter().any(|s| n == *s) {
            continue;
        }
        std::os::unix::fs::symlink(entry.path(), dir.join(&n)).unwrap();
    }
    dir
}

fn shell(dir: &Path, script: &str) -> Command {
    let bin = Path::new(env!("CARGO_BIN_EXE_lqri")).parent().unwrap().to_owned();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    let mut c = Command::new("sh");
    c.arg("-c").arg(format!("exec 2>&1; {script}")).current_dir(dir).env("PATH", path);
    c.env_remove("ROS_DOMAIN_ID").stdin(Stdio::null()).stdout(Stdio::piped());
    c
}

fn runs_until_stopped(command: &str) -> bool {
    let words: Vec<&str> = command.split_whitespace().filter(|w| !w.contains('=')).collect();
    // A node told to exit on arrival must end by itself: it gets the ordinary timeout.
    matches!(words.as_slice(), ["lqri", "node" | "sim-robot", ..])
        && !command.contains("--print-config")
        && !command.contains("--exit-on-arrival")
}

fn interrupt(child: &Child) {
    let _ = Command::new("kill").arg("-INT").arg(child.id().to_string()).status();
}

/// Waits for `child` up to `limit`, interrupting it then if `stop` (else failing).
fn finish(mut child: Child, limit: Duration, stop: bool) -> Result<(bool, String), String> {
    use std::io::Read;
    let mut out = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > limit {
            if stop {
                interrupt(&child);
                break child.wait().unwrap();
            }
            let _ = child.kill();
            return Err(format!("still running after {} s", limit.as_secs()));
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Ok((status.success(), reader.join().unwrap()))
}

fn run_file(doc: &str) {
    let text = std::fs::read_to_string(repo().join(doc)).unwrap();
    let (blocks, templates) = commands(doc, &text);
    let dir = scratch(&doc.replace('/', "-"));
    let mut failures = Vec::new();
    for block in &blocks {
        let mut background = Vec::new();
        for shown in block {
            let at = format!("{}:{}: $ {}", shown.file, shown.line, shown.command);
            if let Some(cmd) = shown.command.strip_suffix('&') {
                let env =
                    if cmd.split_whitespace().next().is_some_and(|w| w.contains('=')) { "env " } else { "" };
                background.push(shell(&dir, &format!("exec {env}{}", cmd.trim())).spawn().unwrap());
                std::thread::sleep(Duration::from_secs(1));
                continue;
            }
            let stop = runs_until_stopped(&shown.command);
            // `exec` so that the signal reaches lqri itself (through `env` when the command
            // starts with variable assignments).
            let env = if shown.command.split_whitespace().next().is_some_and(|w| w.contains('=')) {
                "env "
            } else {
                ""
            };
            let script = if stop { format!("exec {env}{}", shown.command) } else { shown.command.clone() };
            let limit = Duration::from_secs(if stop { RUNS_UNTIL_STOPPED_S } else { TIMEOUT_S });
            match finish(shell(&dir, &script).spawn().unwrap(), limit, stop) {
                Err(e) => failures.push(format!("{at}\n  {e}")),
                Ok((ok, printed)) => {
                    let lines: Vec<&str> = printed.lines().collect();
                    let wants_error = shown
                        .output
                        .iter()
                        .rev()
                        .find(|l| l.trim() != "...")
                        .is_some_and(|l| l.starts_with("lqri: "));
                    if ok == wants_error {
                        failures.push(format!(
                            "{at}\n  exit {}, expected {}\n{printed}",
                            if ok { "success" } else { "failure" },
                            if wants_error { "failure" } else { "success" }
                        ));
                    }
                    if !output_matches(&shown.output, &lines) {
                        failures.push(format!(
                            "{at}\n  shown:\n{}\n  printed:\n{printed}",
                            shown.output.join("\n")
                        ));
                    }
                }
            }
        }
        for child in background {
            interrupt(&child);
            let _ = finish(child, Duration::from_secs(10), true);
        }
    }
    for (line, cmd) in &templates {
        let (clap_part, _) = cmd.split_once(" --ros-args").unwrap_or((cmd, ""));
        let parse = format!("{clap_part} --help > /dev/null");
        match finish(shell(&dir, &parse).spawn().unwrap(), Duration::from_secs(30), false) {
            Ok((true, _)) => {}
            Ok((false, printed)) => {
                failures.push(format!("{doc}:{line}: {cmd}\n  does not parse:\n{printed}"))
            }
            Err(e) => failures.push(format!("{doc}:{line}: {cmd}\n  {e}")),
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        failures.is_empty(),
        "{} of the commands in {doc} do not do what it shows:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

#[test]
fn the_matcher_reads_ellipses_as_the_docs_use_them() {
    assert!(line_matches("oracle speed: ... m/s", "oracle speed:  0.615 m/s"));
    assert!(line_matches("{\"a\":1,...}", "{\"a\":1,\"b\":{\"c\":2}}"));
    assert!(!line_matches("{\"a\":1,...}", "{\"a\":1,\"b\":2"));
    assert!(!line_matches("oracle speed: 0.615 m/s", "oracle speed: 0.616 m/s"));
    assert!(!line_matches("tail", "head tail"));
    let printed = ["a", "b", "c", "d"];
    let shown = |v: &[&str]| v.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>();
    assert!(output_matches(&shown(&["a", "...", "d"]), &printed));
    assert!(output_matches(&shown(&["...", "c", "..."]), &printed));
    assert!(!output_matches(&shown(&["a", "c", "..."]), &printed));
    assert!(!output_matches(&shown(&["a", "b"]), &printed));
}

#[test]
fn readme() {
    run_file("README.md");
}

#[test]
fn commands_page() {
    run_file("docs/COMMANDS.md");
}

#[test]
fn experiments_page() {
    run_file("docs/EXPERIMENTS.md");
}

#[test]
fn ros2_page() {
    run_file("docs/ROS2.md");
}

#[test]
fn other_pages() {
    for doc in [
        "docs/COMFORT.md",
        "docs/REGULATOR.md",
        "docs/REGULATOR_TRIALS.md",
        "docs/REPLAY.md",
        "docs/SAFETY.md",
        "docs/SIMULATOR.md",
        "docs/LIBRARY.md",
        "docs/ARCHITECTURE.md",
    ] {
        run_file(doc);
    }
}

#[test]
fn every_page_is_checked() {
    let mut pages: Vec<String> = std::fs::read_dir(repo().join("docs"))
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".md"))
        .collect();
    pages.sort();
    let checked = [
        "ARCHITECTURE.md",
        "COMFORT.md",
        "COMMANDS.md",
        "EXPERIMENTS.md",
        "LIBRARY.md",
        "REGULATOR.md",
        "REGULATOR_TRIALS.md",
        "REPLAY.md",
        "ROS2.md",
        "SAFETY.md",
        "SIMULATOR.md",
        "SPEC.md",
    ];
    // SPEC.md is the specification: formulas, no commands.
    assert_eq!(pages, checked, "a page was added or removed: list it in a test above");
    let spec = std::fs::read_to_string(repo().join("docs/SPEC.md")).unwrap();
    assert!(!spec.contains("```console"), "SPEC.md has commands now: check it above");
}
