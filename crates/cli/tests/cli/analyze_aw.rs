//! `lqri analyze --measure iso2631` over three axes (`--vector-sum`), and a configuration whose
//! measure is not the one the flags analyse.

use super::*;

#[test]
fn analyze_vector_sum_totals_three_axes_and_names_its_flag() {
    let f = fixture();
    let vertical = stdout_json(&lqri(&["analyze", s(&f), "--measure", "iso2631", "--json"]));
    let summed = stdout_json(&lqri(&[
        "analyze",
        s(&f),
        "--measure",
        "iso2631",
        "--vector-sum",
        "1.4,1.4,1",
        "--signal",
        "ax,ay,az",
        "--json",
    ]));
    let aw = |v: &serde_json::Value| -> Vec<f64> {
        v["windows"].as_array().unwrap().iter().map(|w| w["aw_mps2"].as_f64().unwrap()).collect()
    };
    // The total is at least the vertical's, window by window (scipy checks the values in CI).
    let (z, total) = (aw(&vertical), aw(&summed));
    assert_eq!(z.len(), total.len());
    assert!(z.iter().zip(&total).all(|(z, t)| t >= z), "{z:?} {total:?}");
    assert_eq!(summed["comfort"]["aw_factors"], serde_json::json!([1.4, 1.4, 1.0]));
    // The dose stays the vertical's.
    assert_eq!(summed["comfort"]["vdv_ms175"], vertical["comfort"]["vdv_ms175"]);
    // Its figure says what it is of.
    let svg = std::env::temp_dir().join(format!("lqri-plot-vector-sum-{}.svg", std::process::id()));
    lqri(&[
        "analyze",
        s(&f),
        "--measure",
        "iso2631",
        "--vector-sum",
        "--signal",
        "ax,ay,az",
        "--plot",
        s(&svg),
    ]);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("vector sum"));
    for (args, says) in [
        (vec!["--measure", "iso2631", "--vector-sum", "1,1", "--signal", "ax,ay,az"], "three factors"),
        (vec!["--measure", "iso2631", "--vector-sum", "1,5,1", "--signal", "ax,ay,az"], "--vector-sum = 5"),
        (vec!["--measure", "iso2631", "--vector-sum", "--signal", "az"], "--signal az names 1"),
        (vec!["--vector-sum", "--signal", "ax,ay,az"], "needs --measure iso2631"),
        (vec!["--measure", "iso2631", "--vector-sum", "--signal", "ax,ax,az"], "names ax twice"),
    ] {
        let mut all = vec!["analyze", s(&f)];
        all.extend(args);
        let (code, err) = failure(&all);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(says), "{err}");
    }
    // A bare --vector-sum before the log takes it for its factors, and says so.
    let (code, err) =
        failure(&["analyze", "--measure", "iso2631", "--signal", "ax,ay,az", "--vector-sum", s(&f)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("took") && err.contains("it is a file"), "{err}");
}

#[test]
fn a_configuration_that_regulates_a_w_is_said_when_the_flags_analyse_another_measure() {
    let config =
        temp("regulates_aw.toml", b"[ratio]\nmeasure = \"iso2631\"\nfs_hz = 100.0\n[regulator]\nr0 = 0.5\n");
    let f = fixture();
    let said = |extra: &[&str]| {
        let mut all = vec!["analyze", s(&f), "--config", s(&config)];
        all.extend(extra);
        let out = lqri(&all);
        assert!(out.status.success(), "{out:?}");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    assert!(said(&[]).contains("--config regulates the vertical a_w: give --measure iso2631"));
    assert!(!said(&["--measure", "iso2631"]).contains("--config regulates"));
    let summed = said(&["--measure", "iso2631", "--signal", "ax,ay,az", "--vector-sum"]);
    assert!(summed.contains("leave out --vector-sum"), "{summed}");
}

#[test]
fn a_log_that_cannot_give_an_a_w_is_refused_by_its_column() {
    // 3 s at 100 Hz; the vertical as `az(i)` gives it.
    let log = |name: &str, az: &dyn Fn(f64) -> f64| {
        let mut text = String::from("time,ax,ay,az\n");
        for i in 0..300 {
            let t = i as f64 / 100.0;
            text.push_str(&format!("{t},{},{},{}\n", 0.1 * (7.0 * t).sin(), 0.1 * (9.0 * t).cos(), az(t)));
        }
        temp(name, text.as_bytes())
    };
    let stuck = log("aw_stuck.csv", &|_| 9.81);
    let in_g = log("aw_in_g.csv", &|t| 1.0 + 0.05 * (40.0 * t).sin());
    let fine = log("aw_fine.csv", &|t| 9.81 + 0.5 * (40.0 * t).sin());
    for (file, says) in
        [(&stuck, "`az` is 9.810 in every sample"), (&in_g, "mean vertical acceleration 1.000")]
    {
        let (code, err) = failure(&["analyze", s(file), "--measure", "iso2631"]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains(says) && err.contains("needs accelerations in m/s²"), "{err}");
        // r is a ratio: the same log is analysed by it.
        assert!(lqri(&["analyze", s(file)]).status.success());
    }
    assert!(lqri(&["analyze", s(&fine), "--measure", "iso2631"]).status.success());
    // The axes out of order put gravity on x, which Wd would weight.
    let (code, err) =
        failure(&["analyze", s(&fine), "--measure", "iso2631", "--vector-sum", "--signal", "az,ay,ax"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("gravity is on a horizontal axis"), "{err}");
    // An IMU mounted turned, gravity on x and z near 0: z passed for a gravity-removed
    // vertical, and Wk weighed a horizontal axis. It is refused by x's mean, as `tune` does.
    let mut text = String::from("time,ax,ay,az\n");
    for i in 0..300 {
        let t = i as f64 / 100.0;
        text.push_str(&format!("{t},{},0.01,{}\n", 9.81 + 0.5 * (40.0 * t).sin(), 0.1 * (7.0 * t).sin()));
    }
    let turned = temp("aw_turned.csv", text.as_bytes());
    let (code, err) = failure(&["analyze", s(&turned), "--measure", "iso2631"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("mean `ax` acceleration 9.8") && err.contains("gravity is on a horizontal axis"),
        "{err}"
    );
}

#[test]
fn the_ratio_is_named_r_or_ratio_by_every_command() {
    let f = fixture();
    let by = |name: &str| stdout_json(&lqri(&["analyze", s(&f), "--measure", name, "--json"]));
    assert_eq!(by("r"), by("ratio"));
    let by = |name: &str| stdout_json(&lqri(&["experiment", "replay", "--measure", name, "--json"]));
    assert_eq!(by("r")["measure"], "ratio");
    assert_eq!(by("r"), by("ratio"));
}
