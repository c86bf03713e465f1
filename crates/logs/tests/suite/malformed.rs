//! Malformed CSV input: each gets a clear error naming the file and line, never a panic.

use lqri_core::ratio::RatioConfig;
use lqri_logs::{LogError, analyze, read_csv};
use lqri_testing::assert_close;
use proptest::prelude::*;

fn read(text: &[u8]) -> Result<lqri_logs::CsvColumns, LogError> {
    read_csv(text, "log.csv", "time", &["az"])
}

#[test]
fn empty_file() {
    let e = read(b"").unwrap_err();
    assert!(matches!(e, LogError::Empty { .. }), "{e:?}");
    assert!(e.to_string().starts_with("log.csv: empty file"));
}

#[test]
fn header_only() {
    assert!(matches!(read(b"time,az\n").unwrap_err(), LogError::NoRows { .. }));
}

#[test]
fn a_file_cut_short_is_refused_at_its_last_line() {
    // A log cut while it was written: its last number, 9.81, reads as 9 (a probe's
    // `head -c` of a real log went through `analyze` and `tune` with exit 0).
    let e = read(b"time,az\n0,9.8\n0.01,9").unwrap_err();
    assert!(matches!(e, LogError::CutShort { line: 3, .. }), "{e:?}");
    assert!(e.to_string().starts_with("log.csv line 3: the last line has no line end"), "{e}");
    // Every line end ends a last line: LF, CRLF and a lone CR.
    for end in ["\n", "\r\n", "\r"] {
        let text = format!("time,az{end}0,9.8{end}0.01,9.81{end}");
        assert_eq!(read(text.as_bytes()).unwrap().len(), 2, "{end:?}");
    }
}

#[test]
fn missing_column_lists_the_header() {
    let e = read(b"time,ax\n0,1\n").unwrap_err().to_string();
    assert_eq!(e, "log.csv: no column `az` in the header (columns: time, ax)");
}

#[test]
fn a_duplicated_column_name_is_refused_not_guessed() {
    // `ax` renamed `az`: taking the first `az` silently gave r 0.58 instead of 0.004.
    let e = read(b"time,az,ay,az\n0,0.1,0,9.8\n").unwrap_err();
    assert!(matches!(e, LogError::AmbiguousColumn { count: 2, .. }), "{e:?}");
    assert!(e.to_string().contains("column `az` appears 2 times"), "{e}");
    // A duplicated column nobody asks for is harmless.
    assert!(read(b"time,az,ay,ay\n0,9.8,0,0\n0.01,9.8,0,0\n").is_ok());
    assert!(matches!(
        read_csv(&b"time,time,az\n0,0,9.8\n"[..], "log.csv", "time", &["az"]).unwrap_err(),
        LogError::AmbiguousColumn { .. }
    ));
}

#[test]
fn a_log_padded_with_zeros_is_refused_not_held_in_memory() {
    // A logger that crashed leaves its file padded with NULs: one "line" of gigabytes, which
    // the CSV reader tried to hold whole (an abort on a 3 GiB file).
    let dir = std::env::temp_dir().join(format!("lqri-pad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("padded.csv");
    let mut bytes = b"time,az\n0,9.8\n0.01,9.8\n".to_vec();
    bytes.resize(bytes.len() + 3 * (1 << 20), 0);
    std::fs::write(&path, &bytes).unwrap();
    let e = lqri_logs::read_csv_file(&path, "time", &["az"]).unwrap_err().to_string();
    assert!(e.contains("padded.csv") && e.contains("not a CSV log"), "{e}");
}

#[test]
fn a_rate_measured_from_absurd_stamps_is_the_files_fault() {
    // Steps of 1e300 s gave "--window-s = 1 is out of range", exit 2, as if a flag were wrong.
    let text: String =
        std::iter::once("time,az\n".to_owned()).chain((0..10).map(|i| format!("{}e300,9.8\n", i))).collect();
    let columns = read(text.as_bytes()).unwrap();
    let e = analyze(&columns, &[1.0], &RatioConfig::default(), None).unwrap_err();
    assert!(matches!(e, LogError::Timing { .. }) && !e.is_config(), "{e:?}");
    assert!(e.to_string().contains("1e-300 Hz"), "{e}");
}

#[test]
fn text_in_a_number_field_names_line_and_column() {
    let e = read(b"time,az\n0.0,9.8\n0.01,abc\n").unwrap_err().to_string();
    assert_eq!(e, "log.csv line 3, column `az`: `abc` is not a number");
    let e = read(b"time,az\n0.0,9.8\n,9.8\n").unwrap_err().to_string();
    assert_eq!(e, "log.csv line 3, column `time`: `` is not a number");
}

#[test]
fn control_bytes_in_a_cell_are_shown_escaped_not_sent_to_the_terminal() {
    let e = read(b"time,az\n0,9.8\n0.01,\x1b[31mred\x07\n").unwrap_err().to_string();
    assert!(e.contains("line 3") && e.contains(r"\u{1b}[31mred\u{7}"), "{e}");
    assert!(!e.chars().any(char::is_control), "{e:?}");
}

#[test]
fn crlf_line_ends_name_the_same_lines() {
    // The CSV reader's own count lags a line on CRLF files (rust-csv issue #395).
    let e = read(b"time,az\r\n0.0,9.8\r\n0.01,abc\r\n").unwrap_err().to_string();
    assert_eq!(e, "log.csv line 3, column `az`: `abc` is not a number");
    let e = read(b"time,az\r\n0,abc\r\n").unwrap_err().to_string();
    assert!(e.contains("line 2,"), "{e}");
    let e = read(b"time,az\r\n0.0,9.8\r\n0.01\r\n").unwrap_err().to_string();
    assert_eq!(e, "log.csv line 3: expected 2 fields as in the header, found 1");
    // A lone CR ends a line too.
    let e = read(b"time,az\r0,9.8\r0.01,abc\r").unwrap_err().to_string();
    assert!(e.contains("line 3,"), "{e}");
    // Blank lines count, in either line end.
    let e = read(b"time,az\r\n\r\n0.0,9.8\r\n\r\n0.01,abc\r\n").unwrap_err().to_string();
    assert!(e.contains("line 5,"), "{e}");
    let e = read(b"time,az\n\n0.0,9.8\n\n0.01,abc\n").unwrap_err().to_string();
    assert!(e.contains("line 5,"), "{e}");
}

#[test]
fn ragged_row_names_line() {
    let e = read(b"time,az\n0.0,9.8\n0.01\n").unwrap_err().to_string();
    assert_eq!(e, "log.csv line 3: expected 2 fields as in the header, found 1");
}

#[test]
fn binary_garbage() {
    let garbage: Vec<u8> = (0..4096u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8).collect();
    let e = read(&garbage).unwrap_err();
    assert!(!e.to_string().is_empty());
}

#[test]
fn non_finite_samples_are_rejected_and_counted() {
    let mut text = String::from("time,az\n");
    for i in 0..250 {
        let az = if i == 42 { "nan".to_owned() } else { format!("{}", 9.81 + (i as f64).sin()) };
        text += &format!("{},{az}\n", i as f64 * 0.01);
    }
    let cols = read(text.as_bytes()).unwrap();
    let a = analyze(&cols, &[1.0], &RatioConfig::default(), None).unwrap();
    assert_eq!(a.window_samples, 100);
    assert_eq!((a.windows.len(), a.rejected_samples, a.discarded_windows), (1, 1, 1));
    assert_close!(a.windows[0].t_start_s, 1.0, 1e-12);
}

#[test]
fn time_that_does_not_advance() {
    let cols = read(b"time,az\n1,9.8\n1,9.8\n1,9.8\n").unwrap();
    let e = analyze(&cols, &[1.0], &RatioConfig::default(), None).unwrap_err().to_string();
    assert!(e.contains("sampling rate"), "{e}");
}

proptest! {
    // LQRI_FUZZ_CASES and LQRI_FUZZ_SEED run it longer or elsewhere (see the README).
        #![proptest_config(ProptestConfig { cases: fuzz_cases(2000), rng_seed: fuzz_seed(3), ..ProptestConfig::default() })]

    /// Arbitrary bytes never panic; an error always names the file.
    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        if let Err(e) = read(&bytes) {
            prop_assert!(e.to_string().starts_with("log.csv"));
        }
    }

    /// Mutations of a valid log never panic, and analysis of what parses never panics.
    #[test]
    fn mutated_logs_never_panic(flips in proptest::collection::vec((0usize..2000, any::<u8>()), 0..8)) {
        let mut text: Vec<u8> = String::from("time,wx,az\n").into_bytes();
        for i in 0..120 {
            text.extend(format!("{},{},{}\n", i as f64 * 0.01, 0.1, 9.81 + (i as f64).cos()).bytes());
        }
        for (pos, b) in flips {
            let n = text.len();
            text[pos % n] = b;
        }
        if let Ok(cols) = read_csv(&text[..], "log.csv", "time", &["az"]) {
            let _ = analyze(&cols, &[1.0], &RatioConfig::default(), None);
        }
    }
}

/// Cases of a fuzz test: `LQRI_FUZZ_CASES`, or `default`.
fn fuzz_cases(default: u32) -> u32 {
    std::env::var("LQRI_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// Seed of a fuzz test: `LQRI_FUZZ_SEED`, or `default` (fixed, so that CI is repeatable).
fn fuzz_seed(default: u64) -> proptest::test_runner::RngSeed {
    proptest::test_runner::RngSeed::Fixed(
        std::env::var("LQRI_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(default),
    )
}

#[test]
fn wheel_speeds_no_ground_robot_gives_are_refused_by_their_median() {
    let wheels = |scale: f64| {
        let mut text = String::from("time,curL,curR,velL,velR\n");
        for i in 0..50 {
            let v = scale * (0.5 + 0.01 * f64::from(i % 3));
            text.push_str(&format!("{},1.0,1.0,{v},{v}\n", f64::from(i) * 0.05));
        }
        text
    };
    let track = lqri_logs::read_wheels_csv(wheels(1.0).as_bytes(), "pro.csv").unwrap();
    assert_eq!(track.len(), 50);
    // In mm/s: 500 "m/s".
    let e = lqri_logs::read_wheels_csv(wheels(1000.0).as_bytes(), "pro.csv").unwrap_err().to_string();
    assert!(e.starts_with("pro.csv: median speed 510") && e.contains("must be in m/s"), "{e}");
    // One glitch among sane samples is not the file's unit.
    let mut glitch = wheels(1.0);
    glitch.push_str("2.5,1.0,1.0,900.0,900.0\n");
    assert_eq!(lqri_logs::read_wheels_csv(glitch.as_bytes(), "pro.csv").unwrap().len(), 51);
}

#[test]
fn stamps_a_double_cannot_place_on_a_grid_are_refused_not_read_as_no_window() {
    let log = |start: f64, step: f64| {
        let text: String = std::iter::once("time,az\n".to_owned())
            .chain(
                (0..300)
                    .map(|i| format!("{},{}\n", start + step * f64::from(i), 9.8 + 0.1 * f64::from(i % 7))),
            )
            .collect();
        analyze(&read(text.as_bytes()).unwrap(), &[1.0], &RatioConfig::default(), None)
    };
    assert!(log(0.0, 0.01).is_ok());
    // 1.2e11 s at 100 Hz: every stamp beyond the bound the grid drops them at. 1e15 s: its
    // steps round to 0.125 s, which had read as an 8 Hz log ("f_threshold_hz = 5 is out of range").
    for start in [1.2e11, 1e15] {
        let e = log(start, 0.01).unwrap_err();
        assert!(matches!(e, LogError::Timing { .. }) && !e.is_config(), "{e:?}");
        assert!(e.to_string().contains("give the stamps from the log's start"), "{e}");
    }
    // Nanoseconds: a rate under any IMU's, said as the stamps' unit, with no rate to give.
    let e = log(1.7e18, 1e7).unwrap_err().to_string();
    assert!(e.contains("stamps must be in seconds") && !e.contains("give the sampling rate"), "{e}");
}

#[test]
fn a_threshold_at_a_measured_rates_nyquist_frequency_is_refused_as_a_setting() {
    // Stamps 0.01·i measure a rate a hair off 100 Hz, whichever way it rounds.
    let text: String = std::iter::once("time,az\n".to_owned())
        .chain(
            (0..300).map(|i| format!("{},{}\n", 0.01 * f64::from(i) + 1700.0, 9.8 + 0.1 * f64::from(i % 7))),
        )
        .collect();
    let columns = read(text.as_bytes()).unwrap();
    let at = |f: f64| {
        analyze(&columns, &[1.0], &RatioConfig { f_threshold_hz: f, ..RatioConfig::default() }, None)
    };
    let e = at(50.0).unwrap_err();
    assert!(e.is_config() && e.to_string().contains("(0, 50) Hz"), "{e}");
    assert!(at(49.9).is_ok());
}
