//! Loading the controller configuration from a TOML file.

use std::path::Path;

use anyhow::Context;
use lqri_core::ControllerConfig;

use crate::failure::{Classify, Failure};

/// Largest configuration, scenario, surface or vehicle file read, bytes: far above any real
/// one (100 000 waypoints take about 2.5 MB), and refused before parsing, so a huge file
/// costs neither time nor memory.
pub const MAX_TEXT_BYTES: u64 = 4 << 20;

/// The text of a TOML or YAML input file, refused up front when larger than [`MAX_TEXT_BYTES`],
/// and refused when it is not a regular file or sets nothing.
pub fn read_text(path: &Path) -> Result<String, Failure> {
    use std::io::Read;
    let too_large = || {
        anyhow::anyhow!(
            "{}: too large for a configuration file (at most {} MiB)",
            path.display(),
            MAX_TEXT_BYTES >> 20
        )
    };
    // A FIFO would block the open until a writer comes; a device or a folder is no file.
    if let Ok(meta) = std::fs::metadata(path)
        && !meta.is_file()
    {
        let what = if meta.is_dir() { "a folder" } else { "not a regular file (a pipe or a device)" };
        return Err(anyhow::anyhow!("{}: {what}; give a configuration file", path.display())).usage();
    }
    // A file that cannot be read is a data error, whatever it holds (README, exit codes).
    let file =
        std::fs::File::open(path).with_context(|| format!("{}: cannot read", path.display())).data()?;
    if file.metadata().is_ok_and(|m| m.len() > MAX_TEXT_BYTES) {
        return Err(too_large()).usage();
    }
    // A pipe or a device has no size up front: read one byte past the limit at most.
    let mut bytes = Vec::new();
    file.take(MAX_TEXT_BYTES + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("{}: cannot read", path.display()))
        .data()?;
    if bytes.len() as u64 > MAX_TEXT_BYTES {
        return Err(too_large()).usage();
    }
    let text = String::from_utf8(bytes)
        .map_err(|_| anyhow::anyhow!("{}: not UTF-8 text", path.display()))
        .usage()?;
    // An empty file (a write cut by a full disk) used to load as the defaults, silently.
    if text.lines().all(|l| l.trim().is_empty() || l.trim_start().starts_with('#')) {
        return Err(anyhow::anyhow!(
            "{}: empty (no setting, only blank lines or comments); to run on the defaults give no file (`lqri config` prints them)",
            path.display()
        ))
        .usage();
    }
    Ok(text)
}

/// The TOML file `path` (a configuration, scenario, surface or vehicle) parsed as `T`: every
/// input file of the command line is read and its errors worded here.
pub fn parse_file<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, Failure> {
    parse_text(path, &read_text(path)?)
}

/// `text`, read from `path`, parsed as `T`.
pub fn parse_text<T: serde::de::DeserializeOwned>(path: &Path, text: &str) -> Result<T, Failure> {
    toml::from_str(text).map_err(|e| anyhow::anyhow!("{}{}", path.display(), one_line(&e, text))).usage()
}

/// The configuration in `path` (validated), or the defaults when there is none.
pub fn load(path: Option<&Path>) -> Result<ControllerConfig, Failure> {
    let Some(path) = path else {
        return Ok(ControllerConfig::default());
    };
    let config: ControllerConfig = parse_file(path)?;
    config.validate().with_context(|| format!("{}", path.display())).usage()?;
    Ok(config)
}

/// toml's messages quote the offending line over several lines; keep the position and the
/// reason on one.
pub fn one_line(e: &toml::de::Error, text: &str) -> String {
    let reason = plain_types(&e.message().trim().trim_end_matches('.').replace('\n', " "));
    match e.span() {
        Some(span) => {
            let before = text.get(..span.start).unwrap_or(text);
            let line = before.matches('\n').count() + 1;
            let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            format!(" line {line}, column {column}: {reason}")
        }
        None => format!(": {reason}"),
    }
}

/// serde's Rust type names in words a configuration's reader knows: `expected usize` says
/// "expected a whole number from 0", `expected struct ControllerConfig` "expected a table".
fn plain_types(reason: &str) -> String {
    let mut words: Vec<String> = Vec::new();
    let mut tokens = reason.split(' ').peekable();
    while let Some(t) = tokens.next() {
        let (core, tail) = t.split_at(t.trim_end_matches([',', ';', ')']).len());
        let plain = match core {
            "usize" | "u64" | "u32" | "u16" | "u8" => Some("a whole number from 0"),
            "isize" | "i128" | "i64" | "i32" | "i16" | "i8" => Some("a whole number"),
            "f64" | "f32" => Some("a number"),
            "struct" | "enum" if tokens.peek().is_some() => {
                let name = tokens.next().unwrap_or_default();
                let tail = &name[name.trim_end_matches([',', ';', ')']).len()..];
                words
                    .push(format!("{}{tail}", if core == "struct" { "a table" } else { "one of its names" }));
                continue;
            }
            _ => None,
        };
        words.push(match plain {
            Some(p) => format!("{p}{tail}"),
            None => t.to_owned(),
        });
    }
    words.join(" ")
}

#[cfg(test)]
mod tests {
    use super::plain_types;

    #[test]
    fn rust_type_names_become_words() {
        assert_eq!(
            plain_types("invalid type: string \"a\", expected usize"),
            "invalid type: string \"a\", expected a whole number from 0"
        );
        assert_eq!(plain_types("invalid type: map, expected f64"), "invalid type: map, expected a number");
        assert_eq!(
            plain_types("invalid type: integer `1`, expected struct ControllerConfig"),
            "invalid type: integer `1`, expected a table"
        );
        assert_eq!(
            plain_types("unknown field `x`, expected one of `a`, `b`"),
            "unknown field `x`, expected one of `a`, `b`"
        );
    }
}
