//! Writing output files safely: under a name derived from free text without leaving the
//! output folder, and atomically (to a temporary sibling, renamed once complete), so that a
//! full disk or a failed writer never leaves a truncated file under the final name.

use std::io;
use std::path::{Path, PathBuf};

/// A file name stem made from free text (a scenario's or a run's name): letters, digits,
/// `-` and `_` kept, anything else (a `/`, a `.`, a drive letter) made `_`, so that it never
/// names a folder, leaves the one it is joined to, or has an extension of its own for another
/// to replace; `fallback` when nothing is left.
pub fn safe_stem(name: &str, fallback: &str) -> String {
    let mut stem: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() || "-_".contains(c) { c } else { '_' }).collect();
    stem.truncate(200);
    if stem.chars().all(|c| c == '_') { fallback.to_owned() } else { stem }
}

/// `stem` with `.ext` appended (not replacing anything after a dot in it).
pub fn with_ext(stem: &Path, ext: &str) -> PathBuf {
    let mut name = stem.as_os_str().to_owned();
    name.push(".");
    name.push(ext);
    PathBuf::from(name)
}

/// Claims a temporary sibling of `path` for [`write_atomic`]: same folder and extension (some
/// writers choose the format by it), a hidden name short enough for any final name the file
/// system takes, created exclusively (so a file or symlink already there is never written
/// through; the next name is tried).
fn claim_partial(path: &Path) -> io::Result<PathBuf> {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let stem: String =
        path.file_stem().map(|s| s.to_string_lossy().chars().take(32).collect()).unwrap_or_default();
    let ext: String = path.extension().map(|e| format!(".{}", e.to_string_lossy())).unwrap_or_default();
    let mut last = io::Error::from(io::ErrorKind::AlreadyExists);
    for _ in 0..100 {
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let partial = path.with_file_name(format!(".{stem}.partial-{}-{n}{ext}", std::process::id()));
        match std::fs::OpenOptions::new().write(true).create_new(true).open(&partial) {
            Ok(_) => return Ok(partial),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last = e,
            Err(e) => return Err(e),
        }
    }
    Err(last)
}

/// Runs `write` on a temporary sibling of `path`, then renames it to `path` (`io_error`
/// says what a failed claim of the sibling or a failed rename is). If either fails the
/// temporary file is removed and `path` is left as it was.
pub fn write_atomic<E>(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), E>,
    io_error: impl FnOnce(io::Error) -> E,
) -> Result<(), E> {
    if let Err(e) = refuse_special(path) {
        return Err(io_error(e));
    }
    let partial = match claim_partial(path) {
        Ok(p) => p,
        Err(e) => return Err(io_error(e)),
    };
    match write(&partial) {
        Ok(()) => std::fs::rename(&partial, path).map_err(|e| {
            let _ = std::fs::remove_file(&partial);
            io_error(e)
        }),
        Err(e) => {
            let _ = std::fs::remove_file(&partial);
            Err(e)
        }
    }
}

/// An error if `path` is there and is neither a regular file, a folder (an output folder, or
/// a rename that fails) nor a symlink (which the rename replaces, leaving its target alone):
/// a device, a FIFO or a socket. The rename
/// would replace the node itself (run as root, `--out /dev/null` replaced the machine's
/// `/dev/null` with a regular file).
pub fn refuse_special(path: &Path) -> io::Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if !(m.file_type().is_file() || m.file_type().is_symlink() || m.is_dir()) => {
            Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "not a regular file (a device, a FIFO or a socket): give a new or regular file",
            ))
        }
        _ => Ok(()),
    }
}

/// `text` to `path`, atomically.
pub fn write_text(path: &Path, text: &str) -> io::Result<()> {
    write_atomic(path, |p| std::fs::write(p, text), |e| e)
}

/// An output that would overwrite one of `inputs` (the same file, by any path to it).
pub fn overwrites_input<'a>(output: &Path, inputs: impl IntoIterator<Item = &'a Path>) -> Option<PathBuf> {
    let target = canonical(output)?;
    let node = file_id(output);
    inputs
        .into_iter()
        .find(|i| canonical(i).is_some_and(|c| c == target) || node.is_some_and(|n| file_id(i) == Some(n)))
        .map(Path::to_path_buf)
}

/// The device and inode of an existing file: a hard link of an input has another path but
/// the same node.
fn file_id(path: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

/// The canonical form of `path`, also when it, or folders on the way to it, do not exist
/// yet: its longest existing start is canonicalised (symlinks resolved) and the rest, which
/// cannot hold symlinks, is resolved by its names (`o/../x` is `x` even before `o` exists).
fn canonical(path: &Path) -> Option<PathBuf> {
    if let Ok(c) = path.canonicalize() {
        return Some(c);
    }
    let absolute =
        if path.is_absolute() { path.to_path_buf() } else { std::env::current_dir().ok()?.join(path) };
    let (mut base, rest) = absolute
        .ancestors()
        .skip(1)
        .find_map(|start| Some((start.canonicalize().ok()?, absolute.strip_prefix(start).ok()?)))?;
    for part in rest.components() {
        match part {
            std::path::Component::ParentDir => {
                base.pop();
            }
            std::path::Component::CurDir => {}
            other => base.push(other.as_os_str()),
        }
    }
    Some(base)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stems_stay_in_their_folder() {
        assert_eq!(safe_stem("../evil", "run"), "___evil");
        assert_eq!(safe_stem("/etc/passwd", "run"), "_etc_passwd");
        assert_eq!(safe_stem("", "run"), "run");
        assert_eq!(safe_stem("..", "run"), "run");
        assert_eq!(safe_stem("concrete-closed-loop", "run"), "concrete-closed-loop");
        assert_eq!(safe_stem("a b\\c:d", "run"), "a_b_c_d");
        // Dots are not kept: "run.v1" and "run.v2" must not both become run.csv.
        assert_eq!(safe_stem("run.v1", "run"), "run_v1");
        assert_eq!(with_ext(Path::new("o/run_v1"), "csv"), Path::new("o/run_v1.csv"));
        let dir = Path::new("out");
        for name in ["../evil", "/abs", "..", "", "x/../../y"] {
            let p = dir.join(format!("{}.csv", safe_stem(name, "run")));
            assert_eq!(p.parent(), Some(dir), "{name}");
        }
    }

    #[test]
    fn a_failed_writer_leaves_no_file_under_the_final_name() {
        let dir = std::env::temp_dir().join(format!("lqri-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("series.csv");
        let _ = std::fs::remove_file(&path);
        // The writer gets half way, then the disk is full.
        let r: io::Result<()> = write_atomic(
            &path,
            |p| {
                std::fs::write(p, "t_s,r\n0,0.1\n")?;
                Err(io::Error::new(io::ErrorKind::StorageFull, "No space left on device"))
            },
            |e| e,
        );
        assert_eq!(r.unwrap_err().kind(), io::ErrorKind::StorageFull);
        assert!(!path.exists());
        assert!(std::fs::read_dir(&dir).unwrap().next().is_none(), "the partial file is removed");
        // An old complete file survives a failed rewrite; a good write replaces it.
        write_text(&path, "old\n").unwrap();
        let r: io::Result<()> = write_atomic(
            &path,
            |p| {
                std::fs::write(p, "new, half")?;
                Err(io::Error::other("writer failed"))
            },
            |e| e,
        );
        assert!(r.is_err());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old\n");
        write_text(&path, "new\n").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new\n");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    }

    #[test]
    fn a_long_final_name_still_writes() {
        let dir = std::env::temp_dir().join(format!("lqri-files-long-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // 251 bytes: the file system takes it; the temporary name used to be 20 bytes longer.
        let path = dir.join(format!("{}.svg", "r".repeat(247)));
        write_text(&path, "<svg/>").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "<svg/>");
    }

    #[test]
    fn an_output_over_an_input_is_found_by_any_path() {
        let dir = std::env::temp_dir().join(format!("lqri-files-in-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let input = dir.join("s.toml");
        std::fs::write(&input, "x").unwrap();
        let other = dir.join("sub").join("..").join("s.toml");
        assert_eq!(overwrites_input(&other, [input.as_path()]), Some(input.clone()));
        // Through a folder that does not exist yet (the command would create it).
        let via_new = dir.join("not-yet").join("..").join("s.toml");
        assert_eq!(overwrites_input(&via_new, [input.as_path()]), Some(input.clone()));
        assert_eq!(overwrites_input(&dir.join("new.mcap"), [input.as_path()]), None);
    }
}
