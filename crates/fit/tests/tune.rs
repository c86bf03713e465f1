//! `tune`'s reading of logs whose columns come in another order or with other companions
//! (`time,ax,ay,az,…` or `time,wx,wy,wz,ax,ay,az`; wheel files with `velR` before `velL`).
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use std::path::{Path, PathBuf};

use lqri_fit::load_run;
use lqri_fit::tune::{LogWindows, Target, tune};

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../logs/tests/fixtures/borealtc");

/// The set point at `speed_mps` on the first group.
fn at(speed_mps: f64) -> Target<'static> {
    Target { speed_mps, r0: None, group: None, measure: lqri_core::Measure::Ratio }
}

/// `text` written as `name` in this test run's folder.
fn write_temp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lqri-fit-tune-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// `source` rewritten with its columns in `order` (by name) into `name` under a fresh folder.
fn reordered(source: &Path, order: &[&str], name: &str) -> PathBuf {
    let text = std::fs::read_to_string(source).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at: Vec<usize> = order.iter().map(|c| header.iter().position(|h| h == c).unwrap()).collect();
    let mut out = order.join(",") + "\n";
    for line in lines {
        let fields: Vec<&str> = line.split(',').collect();
        out += &(at.iter().map(|&i| fields[i]).collect::<Vec<_>>().join(",") + "\n");
    }
    write_temp(name, &out)
}

#[test]
fn column_order_does_not_change_the_windows() {
    let imu = Path::new(FIXTURES).join("sandy_loam_imu_06_excerpt.csv");
    let wheels = Path::new(FIXTURES).join("sandy_loam_pro_06_excerpt.csv");
    let spec = |a: &Path, b: &Path| format!("{},{}", a.display(), b.display());
    let original = LogWindows::of(&load_run(&spec(&imu, &wheels)).unwrap(), "g").unwrap();
    let imu2 = reordered(&imu, &["time", "ax", "ay", "az", "wx", "wy", "wz"], "imu.csv");
    let wheels2 = reordered(&wheels, &["velR", "time", "velL", "curR", "curL"], "wheels.csv");
    let other = LogWindows::of(&load_run(&spec(&imu2, &wheels2)).unwrap(), "g").unwrap();
    assert!(!original.steady.is_empty());
    assert_eq!(original.steady, other.steady);
    assert_eq!(original.left_out, other.left_out);
    assert_eq!(original.fs_hz, 100.0);
    // One speed only: the level is fitted, the slope is the default, and r0 is the fit at the
    // target speed.
    let t = tune(&[original], &at(0.55)).unwrap();
    assert_eq!(t.slope_source, lqri_fit::tune::SlopeSource::Default);
    let g = &t.groups[0];
    assert!((g.fit.ratio_at(0.55) - t.r0).abs() < 1e-15);
    assert_eq!(t.gravity, lqri_core::Gravity::Included);
}

/// `source` with `f` applied to its `az` column, into `name`.
fn with_az(source: &Path, f: fn(f64) -> f64, name: &str) -> PathBuf {
    with_column(source, "az", |_, a| f(a), name)
}

/// `source` with `f(row, value)` applied to its `column`, into `name`.
fn with_column(source: &Path, column: &str, f: impl Fn(usize, f64) -> f64, name: &str) -> PathBuf {
    let text = std::fs::read_to_string(source).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let at = header.split(',').position(|h| h == column).unwrap();
    let mut out = format!("{header}\n");
    for (row, line) in lines.enumerate() {
        let mut fields: Vec<String> = line.split(',').map(str::to_owned).collect();
        fields[at] = format!("{}", f(row, fields[at].parse().unwrap()));
        out += &(fields.join(",") + "\n");
    }
    write_temp(name, &out)
}

#[test]
fn an_imu_that_never_changes_gives_no_window_to_fit() {
    // A constant az reads r at the FFT's rounding, not 0: it was fitted, and r0 = 8e-14 written.
    let imu = Path::new(FIXTURES).join("sandy_loam_imu_06_excerpt.csv");
    let wheels = Path::new(FIXTURES).join("sandy_loam_pro_06_excerpt.csv");
    let live =
        LogWindows::of(&load_run(&format!("{},{}", imu.display(), wheels.display())).unwrap(), "g").unwrap();
    let still_file = with_az(&imu, |_| 9.81, "still.csv");
    let still =
        LogWindows::of(&load_run(&format!("{},{}", still_file.display(), wheels.display())).unwrap(), "g")
            .unwrap();
    assert!(still.steady.is_empty(), "{:?}", still.steady);
    assert_eq!(still.left_out.no_vibration, live.steady.len() + live.left_out.no_vibration);
}

#[test]
fn gravity_removed_is_put_back_and_other_scales_are_refused() {
    let imu = Path::new(FIXTURES).join("sandy_loam_imu_06_excerpt.csv");
    let wheels = Path::new(FIXTURES).join("sandy_loam_pro_06_excerpt.csv");
    let spec = |a: &Path| format!("{},{}", a.display(), wheels.display());
    let included = LogWindows::of(&load_run(&spec(&imu)).unwrap(), "g").unwrap();
    let removed_file = with_az(&imu, |a| a - lqri_core::config::STANDARD_GRAVITY_MPS2, "removed.csv");
    let removed = LogWindows::of(&load_run(&spec(&removed_file)).unwrap(), "g").unwrap();
    // The node adds g back to a gravity-removed IMU: the ratios it sees are the original's.
    assert_eq!(included.steady.len(), removed.steady.len());
    for (a, b) in included.steady.iter().zip(&removed.steady) {
        assert!((a.1 - b.1).abs() <= 1e-9 * a.1, "{a:?} {b:?}");
    }
    let t = tune(&[removed], &at(0.55)).unwrap();
    assert_eq!(t.gravity, lqri_core::Gravity::Removed);
    // In g, or upside down: neither +g nor 0.
    for (f, name) in [((|a| a / 9.80665) as fn(f64) -> f64, "in_g.csv"), (|a: f64| -a, "down.csv")] {
        let e = LogWindows::of(&load_run(&spec(&with_az(&imu, f, name))).unwrap(), "g").unwrap_err();
        assert!(e.to_string().contains("mean vertical acceleration"), "{e}");
    }
}

#[test]
fn the_vector_sum_is_the_root_sum_of_squares_of_each_axis_weighted_on_its_own() {
    let imu = Path::new(FIXTURES).join("sandy_loam_imu_06_excerpt.csv");
    let wheels = Path::new(FIXTURES).join("sandy_loam_pro_06_excerpt.csv");
    let log = lqri_fit::load_run_xyz(&format!("{},{}", imu.display(), wheels.display())).unwrap();
    let k = [1.4, 1.4, 1.0];
    let (summed, _) = lqri_fit::observe::observe_summed(&log.az, &log.track, None, Some(k)).unwrap();
    // The oracle: each axis alone through analyze's meter, Wd on x and y, Wk on z.
    let axis = |column: &str, w| {
        let c = lqri_logs::read_csv_file(&imu, "time", &[column]).unwrap();
        lqri_logs::analyze_weighted(&c, &[1.0], &lqri_core::RatioConfig::default(), None, w).unwrap().windows
    };
    let (x, y, z) = (
        axis("ax", lqri_core::comfort::WD),
        axis("ay", lqri_core::comfort::WD),
        axis("az", lqri_core::comfort::WK),
    );
    assert!(summed.len() >= 10, "{} windows", summed.len());
    for w in &summed {
        let at = |ws: &[lqri_logs::WindowRatio]| {
            ws.iter().find(|o| o.t_start_s == w.t_start_s).and_then(|o| o.aw_mps2).unwrap()
        };
        let want = ((k[0] * at(&x)).powi(2) + (k[1] * at(&y)).powi(2) + (k[2] * at(&z)).powi(2)).sqrt();
        let got = w.aw_mps2.unwrap();
        assert!((got - want).abs() <= 1e-12 * want, "{got} against {want} at {} s", w.t_start_s);
    }
    // What tune fits: the steady windows' totals, above each one's vertical a_w alone.
    let total = LogWindows::of_vector_sum(&log, "g", k).unwrap();
    let vertical = LogWindows::of_measure(
        &load_run(&format!("{},{}", imu.display(), wheels.display())).unwrap(),
        "g",
        lqri_core::Measure::Iso2631,
    )
    .unwrap();
    assert_eq!(total.steady.len(), vertical.steady.len());
    assert!(total.steady.iter().zip(&vertical.steady).all(|(t, v)| t.0 == v.0 && t.1 > v.1));
    // Gravity removed by the driver is put back on z alone; the totals do not change.
    let removed = with_az(&imu, |a| a - lqri_core::config::STANDARD_GRAVITY_MPS2, "removed_xyz.csv");
    let log = lqri_fit::load_run_xyz(&format!("{},{}", removed.display(), wheels.display())).unwrap();
    let again = LogWindows::of_vector_sum(&log, "g", k).unwrap();
    assert_eq!(again.steady.len(), total.steady.len());
    for (a, b) in again.steady.iter().zip(&total.steady) {
        assert!((a.1 - b.1).abs() <= 1e-9 * b.1, "{a:?} {b:?}");
    }
    // A log with the vertical alone has no vector sum.
    let e = LogWindows::of_vector_sum(
        &load_run(&format!("{},{}", imu.display(), wheels.display())).unwrap(),
        "g",
        k,
    )
    .unwrap_err();
    assert!(e.to_string().contains("x, y and z"), "{e}");
}

#[test]
fn a_measure_that_falls_with_speed_keeps_the_default_slope_and_says_so() {
    // One group over 0.3-0.6 m/s whose measure halves as the speed doubles (a slope of −1).
    let log = |speed: f64, value: f64| LogWindows {
        name: format!("at {speed}"),
        label: "g".into(),
        steady: (0..12).map(|i| (speed, value * (1.0 + 0.01 * f64::from(i % 3)))).collect(),
        left_out: lqri_fit::tune::LeftOut::default(),
        windows: 12,
        set_aside_samples: 0,
        rejected_speed_samples: 0,
        reordered_stamps: 0,
        beyond_range_samples: 0,
        fs_hz: 100.0,
        mean_az_mps2: 9.8,
    };
    let t = tune(&[log(0.3, 0.02), log(0.6, 0.01)], &at(0.5)).unwrap();
    assert_eq!(t.slope_source, lqri_fit::tune::SlopeSource::NotRising);
    assert_eq!(t.slope, lqri_core::regulator::DEFAULT_SLOPE);
    assert!((t.not_rising_slope.unwrap() + 1.0).abs() < 0.05, "{:?}", t.not_rising_slope);
    assert!(t.slope_fit.is_none());
}

#[test]
fn the_vector_sum_refuses_a_dead_or_vertical_horizontal_axis_and_drops_readings_beyond_range() {
    let imu = Path::new(FIXTURES).join("sandy_loam_imu_06_excerpt.csv");
    let wheels = Path::new(FIXTURES).join("sandy_loam_pro_06_excerpt.csv");
    let of = |imu: &Path| {
        let log = lqri_fit::load_run_xyz(&format!("{},{}", imu.display(), wheels.display())).unwrap();
        LogWindows::of_vector_sum(&log, "g", [1.0; 3])
    };
    let good = of(&imu).unwrap();
    assert_eq!(good.beyond_range_samples, 0);
    // A driver that publishes 0 on y: the total would be the vertical's with no word.
    let e = of(&with_column(&imu, "ay", |_, _| 0.0, "dead_ay.csv")).unwrap_err();
    assert!(e.to_string().contains("`ay` is 0.000 in every sample"), "{e}");
    // Gravity on x (an IMU mounted on its side, or the columns out of order).
    let e = of(&with_column(&imu, "ax", |_, a| a + 9.8, "x_up.csv")).unwrap_err();
    assert!(e.to_string().contains("gravity is on a horizontal axis"), "{e}");
    // One reading of 1000 m/s² on x in a window: the node drops that window, so does the fit.
    let spiked = with_column(&imu, "ax", |row, a| if row == 250 { 1000.0 } else { a }, "spike.csv");
    let w = of(&spiked).unwrap();
    assert_eq!(w.beyond_range_samples, 1);
    assert_eq!(w.left_out.non_finite_imu, good.left_out.non_finite_imu + 1);
    assert_eq!(w.windows_in_all(), good.windows_in_all());
}

#[test]
fn a_vertical_log_whose_x_carries_gravity_is_refused_not_read_as_gravity_removed() {
    let imu = Path::new(FIXTURES).join("sandy_loam_imu_06_excerpt.csv");
    let wheels = Path::new(FIXTURES).join("sandy_loam_pro_06_excerpt.csv");
    let spec = |a: &Path| format!("{},{}", a.display(), wheels.display());
    // An IMU on its side: x up, z level (its mean about 0, which would pass for gravity removed).
    let text = std::fs::read_to_string(&imu).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (x, z) =
        (header.iter().position(|h| *h == "ax").unwrap(), header.iter().position(|h| *h == "az").unwrap());
    let mut out = header.join(",") + "\n";
    for line in lines {
        let mut cells: Vec<&str> = line.split(',').collect();
        cells.swap(x, z);
        out += &(cells.join(",") + "\n");
    }
    let e = load_run(&spec(&write_temp("x_up.csv", &out))).unwrap_err();
    assert!(e.to_string().contains("gravity is on a horizontal axis"), "{e}");
    // A log with the vertical alone is read as before.
    let z_only: String = text
        .lines()
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            format!("{},{}\n", c[0], c[z])
        })
        .collect();
    let run = load_run(&spec(&write_temp("z_only.csv", &z_only))).unwrap();
    assert_eq!(run.az.signals.len(), 1);
    assert_eq!(
        LogWindows::of(&run, "g").unwrap().steady,
        LogWindows::of(&load_run(&spec(&imu)).unwrap(), "g").unwrap().steady
    );
}

#[test]
fn a_reading_the_node_would_drop_on_x_drops_its_window_on_the_vertical_too() {
    let imu = Path::new(FIXTURES).join("sandy_loam_imu_06_excerpt.csv");
    let wheels = Path::new(FIXTURES).join("sandy_loam_pro_06_excerpt.csv");
    let spec = |a: &Path| format!("{},{}", a.display(), wheels.display());
    let good = LogWindows::of(&load_run(&spec(&imu)).unwrap(), "g").unwrap();
    // The node takes a reading with a NaN on any axis for no measurement, in vertical mode too.
    let nan_x = with_column(&imu, "ax", |row, a| if row == 250 { f64::NAN } else { a }, "nan_x.csv");
    let w = LogWindows::of(&load_run(&spec(&nan_x)).unwrap(), "g").unwrap();
    assert_eq!(w.left_out.non_finite_imu, good.left_out.non_finite_imu + 1);
}

#[test]
fn logs_at_different_imu_rates_are_refused_not_pooled() {
    let imu = Path::new(FIXTURES).join("sandy_loam_imu_06_excerpt.csv");
    let wheels = Path::new(FIXTURES).join("sandy_loam_pro_06_excerpt.csv");
    let text = std::fs::read_to_string(&imu).unwrap();
    // Every other sample: the same run at 50 Hz.
    let half: String =
        text.lines().enumerate().filter(|(i, _)| i % 2 == 0).map(|(_, l)| format!("{l}\n")).collect();
    let half = write_temp("imu_50hz.csv", &half);
    let of = |a: &Path| {
        LogWindows::of(&load_run(&format!("{},{}", a.display(), wheels.display())).unwrap(), "g").unwrap()
    };
    let e = tune(&[of(&imu), of(&half)], &at(0.55)).unwrap_err().to_string();
    assert!(e.contains("different IMU rates (100 Hz in") && e.contains("50 Hz in"), "{e}");
    assert!(tune(&[of(&imu), of(&imu)], &at(0.55)).is_ok());
}
