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
    // The reader's own line count lags by one on a file with CRLF line ends (it counts a line at
    // the `\n` it reads with the next record: rust-csv issue #395): lines are counted here, from
    // the bytes, and a record's line is found from its byte offset.
    let breaks = std::rc::Rc::new(std::cell::RefCell::new(Vec::new()));
    let reader = Breaks { inner: reader, offset: 0, at: std::rc::Rc::clone(&breaks) };
    let line_of = |end: &csv::Position| line_ending_at(&breaks.borrow(), end.byte());
    let mut csv = csv::ReaderBuilder::new().has_headers(true).trim(csv::Trim::All).from_reader(reader);
    let header = match csv.byte_headers() {
        Ok(h) => h.clone(),
        Err(e) => return Err(csv_error(source, &e, Some(line_of(csv.position())))),
    };
    if header.len() <= 1 && header.iter().all(<[u8]>::is_empty) {
        return Err(LogError::Empty { file: source.to_owned() });
    }
    let names: Vec<String> = header.iter().map(|h| String::from_utf8_lossy(h).into_owned()).collect();
    let find = |col: &str| {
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
    };
    let time_idx = find(time_column)?;
    let signal_idx: Vec<usize> = signal_columns.iter().map(|c| find(c)).collect::<Result<_, _>>()?;

    let mut out = CsvColumns {
        source: source.to_owned(),
        time_s: Vec::new(),
        signals: vec![Vec::new(); signal_columns.len()],
        signal_names: signal_columns.iter().map(|s| (*s).to_owned()).collect(),
    };
    let mut record = csv::ByteRecord::new();
    loop {
        match csv.read_byte_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(csv_error(source, &e, Some(line_of(csv.position())))),
        }
        let line = line_of(csv.position());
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
        for ((col, &idx), name) in out.signals.iter_mut().zip(&signal_idx).zip(signal_columns) {
            col.push(cell(idx, name)?);
        }
    }
    if out.time_s.is_empty() {
        return Err(LogError::NoRows { file: source.to_owned() });
    }
    Ok(out)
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

/// A reader that records the byte offset of every `\n` it passes.
struct Breaks<R> {
    inner: R,
    offset: u64,
    at: std::rc::Rc<std::cell::RefCell<Vec<u64>>>,
}

impl<R: Read> Read for Breaks<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        let mut at = self.at.borrow_mut();
        for (i, &b) in buf.get(..n).unwrap_or(&[]).iter().enumerate() {
            if b == b'\n' {
                at.push(self.offset + i as u64);
            }
        }
        self.offset += n as u64;
        Ok(n)
    }
}

/// The 1-based line of the record the reader has just read, from where it stopped, `end`: one
/// more than the line breaks before `end`, less its own when the reader took it (a `\n` line
/// end; of a CRLF it takes the `\r` alone). Blank lines before it are counted among the breaks.
fn line_ending_at(breaks: &[u64], end: u64) -> u64 {
    let before = breaks.partition_point(|&b| b < end) as u64;
    let own = end.checked_sub(1).is_some_and(|last| breaks.binary_search(&last).is_ok());
    1 + before - u64::from(own)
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
