//! Reading numeric columns of a CSV log with a header row (BorealTC's `imu_XX.csv` and
//! `pro_XX.csv` as they are).

use std::io::Read;

use crate::error::LogError;

/// The columns read from a CSV log, row-aligned.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvColumns {
    /// Name of the source (a file path), for messages.
    pub source: String,
    /// The time column, s. A cell that reads as NaN or infinity is kept as it is.
    pub time_s: Vec<f64>,
    /// The requested signal columns, in the order asked for.
    pub signals: Vec<Vec<f64>>,
    /// The signal columns' names.
    pub signal_names: Vec<String>,
}

impl CsvColumns {
    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// True when there are no data rows.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }
}

/// Reads `time_column` and `signal_columns` from CSV text with a header row.
///
/// Every row must have as many fields as the header, and every requested cell must be a
/// number; `nan`, `inf` and the like are numbers here (non-finite samples are rejected and
/// counted downstream, not here). Errors name `source` and the line.
pub fn read_csv<R: Read>(
    reader: R,
    source: &str,
    time_column: &str,
    signal_columns: &[&str],
) -> Result<CsvColumns, LogError> {
    read_csv_optional(reader, source, time_column, signal_columns, &[])
}

/// [`read_csv`], with the columns `optional` before the signals when the header has every one
/// of them once (else none of them): their cells are taken as numbers where they read as ones,
/// NaN where they do not, so a log is read once (a pipe too) whether or not it has them.
pub fn read_csv_optional<R: Read>(
    reader: R,
    source: &str,
    time_column: &str,
    signal_columns: &[&str],
    optional: &[&str],
) -> Result<CsvColumns, LogError> {
    // The reader's own line count lags by one on a file with CRLF line ends (it counts a line at
    // the `\n` it reads with the next record: rust-csv issue #395): lines are counted here, from
    // the bytes, and a record's line is found from its byte offset.
    let lines = std::rc::Rc::new(std::cell::RefCell::new(Lines::default()));
    let reader = Breaks { inner: reader, lines: std::rc::Rc::clone(&lines) };
    let line_of = |end: &csv::Position| lines.borrow_mut().ending_at(end.byte());
    let mut csv = csv::ReaderBuilder::new().has_headers(true).trim(csv::Trim::All).from_reader(reader);
    let header = match csv.byte_headers() {
        Ok(h) => h.clone(),
        Err(e) => return Err(csv_error(source, &e, Some(line_of(csv.position())))),
    };
    if header.len() <= 1 && header.iter().all(<[u8]>::is_empty) {
        return Err(LogError::Empty { file: source.to_owned() });
    }
    let names: Vec<String> = header.iter().map(|h| String::from_utf8_lossy(h).into_owned()).collect();
    let find = |col: &str| column_of(&names, col, source);
    let time_idx = find(time_column)?;
    let signal_idx: Vec<usize> = signal_columns.iter().map(|c| find(c)).collect::<Result<_, _>>()?;
    let extra: Vec<usize> = optional.iter().map(|c| find(c)).collect::<Result<_, _>>().unwrap_or_default();
    let extra_names: &[&str] = if extra.is_empty() { &[] } else { optional };
    let mut out = CsvColumns {
        source: source.to_owned(),
        time_s: Vec::new(),
        signals: vec![Vec::new(); extra.len() + signal_columns.len()],
        signal_names: extra_names.iter().chain(signal_columns).map(|s| (*s).to_owned()).collect(),
    };
    let mut record = csv::ByteRecord::new();
    let mut last_line = 0;
    loop {
        match csv.read_byte_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(csv_error(source, &e, Some(line_of(csv.position())))),
        }
        let line = line_of(csv.position());
        last_line = line;
        let cell = |idx: usize, name: &str| -> Result<f64, LogError> {
            let raw = record.get(idx).unwrap_or_default();
            let text = std::str::from_utf8(raw).map_err(|_| LogError::BadNumber {
                file: source.to_owned(),
                line,
                column: name.to_owned(),
                text: printable(&String::from_utf8_lossy(raw).chars().take(40).collect::<String>()),
            })?;
            text.parse::<f64>().map_err(|_| LogError::BadNumber {
                file: source.to_owned(),
                line,
                column: name.to_owned(),
                text: printable(&text.chars().take(40).collect::<String>()),
            })
        };
        out.time_s.push(cell(time_idx, time_column)?);
        let (extra_cols, signal_cols) = out.signals.split_at_mut(extra.len());
        for ((col, &idx), name) in extra_cols.iter_mut().zip(&extra).zip(extra_names) {
            col.push(cell(idx, name).unwrap_or(f64::NAN));
        }
        for ((col, &idx), name) in signal_cols.iter_mut().zip(&signal_idx).zip(signal_columns) {
            col.push(cell(idx, name)?);
        }
    }
    if out.time_s.is_empty() {
        return Err(LogError::NoRows { file: source.to_owned() });
    }
    // A logger writes a row and its line end together: a last row without one was cut (a
    // truncated `…,9.81` read as `…,9`), and a row of numbers cannot say so itself.
    if lines.borrow().ends_open() {
        return Err(LogError::CutShort { file: source.to_owned(), line: last_line });
    }
    Ok(out)
}

/// Where `col` is among the header's `names`: refused when it is not there, or there twice.
fn column_of(names: &[String], col: &str, source: &str) -> Result<usize, LogError> {
    let count = names.iter().filter(|n| *n == col).count();
    if count > 1 {
        return Err(LogError::AmbiguousColumn {
            file: source.to_owned(),
            column: col.to_owned(),
            count,
            available: printable(&names.join(", ")),
        });
    }
    names.iter().position(|n| n == col).ok_or_else(|| LogError::MissingColumn {
        file: source.to_owned(),
        column: col.to_owned(),
        available: printable(&names.join(", ")),
    })
}

/// The reader's error, at `line` (counted from the bytes: see [`read_csv`]).
fn csv_error(source: &str, e: &csv::Error, line: Option<u64>) -> LogError {
    let message = match e.kind() {
        csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
            format!("expected {expected_len} fields as in the header, found {len}")
        }
        csv::ErrorKind::Utf8 { .. } => "not valid UTF-8 text".to_owned(),
        csv::ErrorKind::Io(io) => format!("read failed: {io}"),
        _ => e.to_string(),
    };
    LogError::Csv { file: source.to_owned(), line, message }
}

/// Header text fit for a one-line message: control characters escaped, at most 200 characters.
fn printable(text: &str) -> String {
    // Only what a terminal would act on is escaped: a quote stays a quote.
    let mut out: String = lqri_core::error::one_line_safe(text).chars().take(200).collect();
    if out.chars().count() == 200 {
        out.push('…');
    }
    out
}

/// The line breaks a reader has passed: the offset of each `\r`, and of each `\n` not just
/// after a `\r` (CRLF, LF and a lone CR each end one line), those before the reader's last
/// position folded into a count (it only moves forward: memory stays a buffer's worth).
#[derive(Debug, Default)]
struct Lines {
    breaks: Vec<u64>,
    folded: u64,
    offset: u64,
    after_cr: bool,
    /// The last byte passed was not a line break (nor was there one).
    open: bool,
}

impl Lines {
    fn saw(&mut self, bytes: &[u8]) {
        for (i, &b) in bytes.iter().enumerate() {
            if b == b'\r' || (b == b'\n' && !self.after_cr) {
                self.breaks.push(self.offset + i as u64);
            }
            self.after_cr = b == b'\r';
        }
        if let Some(&last) = bytes.last() {
            self.open = last != b'\n' && last != b'\r';
        }
        self.offset += bytes.len() as u64;
    }

    /// The text ended without a line break after its last byte.
    fn ends_open(&self) -> bool {
        self.open
    }

    /// The 1-based line of the record the reader has just read, from where it stopped, `end`:
    /// one more than the breaks before `end`, less its own when the reader took it (it stops
    /// just past a record's `\n`, or past the `\r` of a CRLF or a lone CR). Blank lines before
    /// it are among the breaks; a record with a quoted line break is named by its last line.
    fn ending_at(&mut self, end: u64) -> u64 {
        let k = self.breaks.partition_point(|&b| b < end);
        let own = k > 0 && self.breaks.get(k - 1).is_some_and(|&b| b + 1 == end);
        let line = 1 + self.folded + k as u64 - u64::from(own);
        self.breaks.drain(..k);
        self.folded += k as u64;
        line
    }
}

/// A reader that tells [`Lines`] every byte it passes.
struct Breaks<R> {
    inner: R,
    lines: std::rc::Rc<std::cell::RefCell<Lines>>,
}

impl<R: Read> Read for Breaks<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.lines.borrow_mut().saw(buf.get(..n).unwrap_or(&[]));
        Ok(n)
    }
}

/// Longest line a CSV log may have, bytes: a row of numbers is a few hundred; a file padded
/// with zeros after a logger's crash is one line of gigabytes, which the CSV reader would try
/// to hold whole.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// A reader that fails once more than [`MAX_LINE_BYTES`] pass without a line break.
#[derive(Debug)]
pub struct LineLimit<R> {
    inner: R,
    since_newline: usize,
}

impl<R> LineLimit<R> {
    /// Limits `inner`.
    pub fn new(inner: R) -> Self {
        Self { inner, since_newline: 0 }
    }
}

impl<R: std::io::Read> std::io::Read for LineLimit<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in buf.get(..n).unwrap_or(&[]) {
            self.since_newline = if b == b'\n' { 0 } else { self.since_newline + 1 };
            if self.since_newline > MAX_LINE_BYTES {
                return Err(std::io::Error::other(format!(
                    "a line longer than {} MiB: not a CSV log (a file padded with zeros?)",
                    MAX_LINE_BYTES >> 20
                )));
            }
        }
        Ok(n)
    }
}
