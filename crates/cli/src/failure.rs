//! How the command fails: one sentence on stderr and an exit code that says whose fault it is.

use std::fmt;

/// Exit code for usage and configuration errors (as clap uses for bad flags).
pub const EXIT_USAGE: u8 = 2;
/// Exit code for data errors: a file that cannot be read or makes no sense.
pub const EXIT_DATA: u8 = 1;

/// An error with the exit code it should end the process with.
#[derive(Debug)]
pub struct Failure {
    /// [`EXIT_USAGE`] or [`EXIT_DATA`].
    pub code: u8,
    /// What went wrong, with its context.
    pub error: anyhow::Error,
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // `{:#}` prints the context chain on one line: "outer: inner".
        write!(f, "{:#}", self.error)
    }
}

/// Tags a result's error as a usage/configuration or a data error.
pub trait Classify<T> {
    /// A usage or configuration error (exit 2).
    fn usage(self) -> Result<T, Failure>;
    /// A data error (exit 1).
    fn data(self) -> Result<T, Failure>;
}

impl<T, E: Into<anyhow::Error>> Classify<T> for Result<T, E> {
    fn usage(self) -> Result<T, Failure> {
        self.map_err(|e| Failure { code: EXIT_USAGE, error: e.into() })
    }

    fn data(self) -> Result<T, Failure> {
        self.map_err(|e| Failure { code: EXIT_DATA, error: e.into() })
    }
}

/// A usage error from a message.
pub fn usage_error(message: impl fmt::Display) -> Failure {
    Failure { code: EXIT_USAGE, error: anyhow::anyhow!("{message}") }
}

/// Refuses an output file that is one of the command's inputs (by any path to it).
pub fn refuse_overwrite(
    output: &std::path::Path,
    flag: &str,
    inputs: &[&std::path::Path],
) -> Result<(), Failure> {
    if let Err(e) = lqri_files::refuse_special(output) {
        return Err(usage_error(format!("{flag} {}: {e}", output.display())));
    }
    match lqri_files::overwrites_input(output, inputs.iter().copied()) {
        Some(input) => Err(usage_error(format!(
            "{flag} {} would write over the input {}: give another file",
            output.display(),
            input.display()
        ))),
        None => Ok(()),
    }
}

/// Refuses an output inside a rosbag2 folder among the log arguments `specs`: a file added to
/// a bag being read is not the bag's.
pub fn refuse_inside_bag<'a>(
    output: &std::path::Path,
    flag: &str,
    specs: impl IntoIterator<Item = &'a str>,
) -> Result<(), Failure> {
    match lqri_logs::inputs::inside_bag(output, specs) {
        Some(bag) => Err(usage_error(format!(
            "{flag} {}: inside the rosbag2 folder {} that is read; give a file outside it",
            output.display(),
            bag.display()
        ))),
        None => Ok(()),
    }
}

/// An `--mcap` output must be named `*.mcap`: then it can never land on one of the command's
/// other outputs (CSV, SVG, PNG, Markdown) or take a name a reader would not recognise.
/// Nor may it be a folder, the `--out` folder above all (checked before any work is done).
pub fn require_mcap_name(path: &std::path::Path, out_dir: &std::path::Path) -> Result<(), Failure> {
    if !path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mcap")) {
        return Err(usage_error(format!("--mcap {}: give a file named *.mcap", path.display())));
    }
    if lqri_files::overwrites_input(path, [out_dir]).is_some() {
        return Err(usage_error(format!(
            "--mcap {}: is also the --out folder; give a file name, e.g. {}",
            path.display(),
            out_dir.join("run.mcap").display()
        )));
    }
    if path.is_dir() || path.as_os_str().to_string_lossy().ends_with('/') {
        return Err(usage_error(format!("--mcap {}: is a folder; give a file name", path.display())));
    }
    require_folder_for(path, "--mcap")?;
    // The MCAP file goes in a folder that is there already, or in `--out`, which is made.
    let made = |parent: &std::path::Path| lqri_files::overwrites_input(parent, [out_dir]).is_some();
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        // The --out folder is checked as such.
        Some(parent) if made(parent) => Ok(()),
        Some(parent) if !parent.is_dir() => Err(usage_error(format!(
            "--mcap {}: the folder {} does not exist",
            path.display(),
            parent.display()
        ))),
        // A folder that is there may still refuse the file (read-only, /proc): tried now, not
        // after the run.
        parent => require_output_folder(
            parent.unwrap_or(std::path::Path::new(".")),
            &format!("--mcap {}", path.display()),
        ),
    }
}

/// An `--out` folder, checked before any work so that a run is not lost to its output path:
/// refused when it is a file, when a file stands where one of its parents should be, or when
/// it cannot be made or written to. Nothing is left behind by the check: the folders it made
/// itself (and only those) are removed again, and the command makes them when it writes.
pub fn require_out_folder(dir: &std::path::Path) -> Result<(), Failure> {
    require_output_folder(dir, &format!("--out {}", dir.display()))
}

/// The folder a command writes to when no `--out` is given, checked as [`require_out_folder`]
/// checks one that is.
pub fn require_default_out_folder(dir: &std::path::Path) -> Result<(), Failure> {
    require_output_folder(dir, &format!("{} (the default output folder; --out gives another)", dir.display()))
}

fn require_output_folder(dir: &std::path::Path, label: &str) -> Result<(), Failure> {
    if dir.exists() && !dir.is_dir() {
        return Err(usage_error(format!("{label}: not a folder")));
    }
    require_folder_for(dir, "--out")?;
    let mut made = Vec::new();
    let result = probe_folder(dir, label, &mut made);
    // Deepest first; a folder that is not empty is not removed (remove_dir refuses it).
    for folder in made.iter().rev() {
        let _ = std::fs::remove_dir(folder);
    }
    result
}

/// Makes `dir` one level at a time, recording in `made` each folder this call created (a
/// path through `..` or a link can name a folder that exists, which must not be recorded),
/// then writes a new file there and removes it.
fn probe_folder(
    dir: &std::path::Path,
    label: &str,
    made: &mut Vec<std::path::PathBuf>,
) -> Result<(), Failure> {
    let mut path = std::path::PathBuf::new();
    for part in dir.components() {
        path.push(part);
        match std::fs::create_dir(&path) {
            Ok(()) => made.push(path.clone()),
            Err(_) if path.is_dir() => {}
            Err(e) => return Err(usage_error(format!("{label}: cannot create: {}", in_the_way(&path, &e)))),
        }
    }
    // A folder that exists may still refuse files (read-only, another user's). The probe is a
    // new file: an existing one of that name (or a link) is neither opened nor removed.
    for attempt in 0..16 {
        let probe = dir.join(format!(".lqri-write-check-{}-{attempt}", std::process::id()));
        match std::fs::OpenOptions::new().write(true).create_new(true).open(&probe) {
            Ok(file) => {
                drop(file);
                let _ = std::fs::remove_file(&probe);
                return Ok(());
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(usage_error(format!("{label}: cannot write there: {e}"))),
        }
    }
    Err(usage_error(format!("{label}: cannot write there: its probe files already exist")))
}

/// Why a folder could not be made at `path`: a link to nothing or a file in its place is named
/// as such ("File exists" alone sends the user looking for a folder that is not there).
fn in_the_way(path: &std::path::Path, e: &std::io::Error) -> String {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => match std::fs::read_link(path) {
            Ok(to) => format!("{} is a link to {}, which is not a folder", path.display(), to.display()),
            Err(_) => format!("{} is a link that does not lead to a folder", path.display()),
        },
        Ok(m) if !m.is_dir() => format!("{} is a file, not a folder", path.display()),
        _ => e.to_string(),
    }
}

/// Refuses `path` when a file stands where one of its parent folders should be.
pub fn require_folder_for(path: &std::path::Path, flag: &str) -> Result<(), Failure> {
    if let Err(e) = lqri_files::refuse_special(path) {
        return Err(usage_error(format!("{flag} {}: {e}", path.display())));
    }
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
    match parent.and_then(|p| p.ancestors().find(|a| a.exists() && !a.as_os_str().is_empty())) {
        Some(existing) if !existing.is_dir() => Err(usage_error(format!(
            "{flag} {}: {} is a file, not a folder",
            path.display(),
            existing.display()
        ))),
        _ => Ok(()),
    }
}

/// The longest line [`note`] writes whole, characters.
pub const NOTE_MAX_CHARS: usize = 4000;

/// One line on stderr. A stderr that cannot be written (`2>/dev/full`) loses the line but does
/// not change the exit code (`eprintln!` would panic, exit 101).
///
/// Control characters (from a file name, a label, a log's cell) are written as escapes, and a
/// line longer than [`NOTE_MAX_CHARS`] is cut in the middle (a value some error still echoes
/// whole cannot fill a terminal).
pub fn note(line: &str) {
    use std::io::Write;
    let line = lqri_core::error::excerpt(line, NOTE_MAX_CHARS);
    let _ = writeln!(std::io::stderr().lock(), "{}", lqri_core::error::terminal_safe(&line));
}
