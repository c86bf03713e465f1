//! `lqri terrain curve`, `predict` and `fit`: output contracts and errors.

use super::{lqri, ok_json, tmp};

#[test]
fn terrain_curve_json() {
    let v = ok_json(&lqri(&[
        "terrain",
        "curve",
        "--terrain",
        "mulch",
        "--vehicle",
        "jackal",
        "--duration-s",
        "20",
        "--json",
    ]));
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 39);
    assert_eq!(points[0]["speed_mps"], 0.1);
    assert_eq!(points.last().unwrap()["speed_mps"], 2.0);
    let oracle = v["oracle_speed_mps"].as_f64().unwrap();
    assert!((0.2..1.0).contains(&oracle), "{oracle}");
    let out = lqri(&["terrain", "curve", "--terrain", "lava", "--vehicle", "jackal"]);
    assert_eq!(out.status.code(), Some(2));
    let dir = tmp("surface");
    let file = dir.join("surface.toml");
    std::fs::write(&file, "name = \"mine\"\nroughness = { class = \"C\" }\n").unwrap();
    let v = ok_json(&lqri(&[
        "terrain",
        "curve",
        "--terrain",
        file.to_str().unwrap(),
        "--vehicle",
        "jackal",
        "--duration-s",
        "10",
        "--json",
    ]));
    assert_eq!(v["points"].as_array().unwrap().len(), 39);
}

fn borealtc(name: &str) -> String {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../logs/tests/fixtures/borealtc")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn terrain_predict_prints_the_contract_for_presets_and_files() {
    let out = lqri(&[
        "terrain",
        "predict",
        "--terrain",
        "asphalt",
        "--vehicle",
        "husky",
        "--speed",
        "0.5",
        "--json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["speed_mps"], 0.5);
    let r = v["r_median"].as_f64().unwrap();
    assert!(r > 0.0 && r < 1.0, "{v}");
    // The same surface from a file gives the same number.
    let dir = tmp("predict");
    let file = dir.join("mine.toml");
    std::fs::write(
        &file,
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../sim/presets/asphalt.toml")).unwrap(),
    )
    .unwrap();
    let out = lqri(&[
        "terrain",
        "predict",
        "--terrain",
        file.to_str().unwrap(),
        "--vehicle",
        "husky",
        "--speed",
        "0.5",
        "--json",
    ]);
    let w: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(w["r_median"], v["r_median"]);
}

#[test]
fn terrain_fit_writes_a_surface_every_command_takes() {
    let dir = tmp("fit");
    let out_file = dir.join("loam.toml");
    let run = format!(
        "{},{}",
        borealtc("sandy_loam_imu_06_excerpt.csv"),
        borealtc("sandy_loam_pro_06_excerpt.csv")
    );
    let out = lqri(&[
        "terrain",
        "fit",
        "--vehicle",
        "husky",
        &run,
        "--duration-s",
        "10",
        "--out",
        out_file.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("borealtc/sandy_loam_imu_06_excerpt.csv"), "{table}");
    let text = std::fs::read_to_string(&out_file).unwrap();
    assert!(text.contains("name = \"loam\"") && text.contains("lug_relief_m"), "{text}");
    let out = lqri(&[
        "terrain",
        "predict",
        "--terrain",
        out_file.to_str().unwrap(),
        "--vehicle",
        "husky",
        "--speed",
        "0.551",
        "--duration-s",
        "10",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // One group fitted with two parameters: the fit reproduces it.
    let r = v["r_median"].as_f64().unwrap();
    assert!((r / 0.0107).ln().abs() < 1.5f64.ln(), "{v}");
    let out = lqri(&[
        "terrain",
        "curve",
        "--terrain",
        out_file.to_str().unwrap(),
        "--vehicle",
        "husky",
        "--duration-s",
        "5",
        "--json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn terrain_fit_and_predict_refuse_bad_input_clearly() {
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["terrain", "predict", "--terrain", "asphalt", "--speed", "0", "--vehicle", "husky"], "--speed"),
        (
            vec!["terrain", "predict", "--terrain", "asphalt", "--speed", "1.5", "--vehicle", "husky"],
            "the vehicle's top speed",
        ),
        (
            vec!["terrain", "predict", "--terrain", "tarmac", "--speed", "0.5", "--vehicle", "husky"],
            "asphalt",
        ),
        (
            vec![
                "terrain",
                "predict",
                "--terrain",
                "asphalt",
                "--speed",
                "0.5",
                "--duration-s",
                "1",
                "--vehicle",
                "husky",
            ],
            "--duration-s",
        ),
        (vec!["terrain", "fit", "a.csv,b.csv,c.csv", "--vehicle", "husky"], "expected IMU.csv,WHEELS.csv"),
        (vec!["terrain", "fit", "nowhere_imu.csv,nowhere_pro.csv", "--vehicle", "husky"], "nowhere_imu.csv"),
    ];
    for (args, needle) in cases {
        let out = lqri(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && !err.contains("panicked"), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn a_surface_above_r0_at_every_speed_has_no_oracle_speed() {
    // It used to print the slowest speed tried, 0.100 m/s, as the oracle speed.
    let out = lqri(&[
        "terrain",
        "curve",
        "--terrain",
        "iso-h",
        "--vehicle",
        "jackal",
        "--r0",
        "0.001",
        "--duration-s",
        "5",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("no speed meets r0 = 0.001"), "{text}");
    let v = ok_json(&lqri(&[
        "terrain",
        "curve",
        "--terrain",
        "iso-h",
        "--vehicle",
        "jackal",
        "--r0",
        "0.001",
        "--duration-s",
        "5",
        "--json",
    ]));
    assert!(v["oracle_speed_mps"].is_null(), "{v}");
}

#[test]
fn a_curve_of_a_w_takes_its_set_point_in_m_s2_or_as_a_class_and_says_so() {
    let curve = |extra: &[&str]| {
        let mut args =
            vec!["terrain", "curve", "--terrain", "asphalt", "--vehicle", "husky", "--measure", "iso2631"];
        args.extend_from_slice(&["--duration-s", "5"]);
        args.extend_from_slice(extra);
        lqri(&args)
    };
    // The benchmark's default set point, not the ratio's 0.1 read as m/s².
    let text = String::from_utf8(curve(&[]).stdout).unwrap();
    assert!(text.contains("oracle speed (median a_w = r0 = 0.5 m/s²)"), "{text}");
    let text = String::from_utf8(curve(&["--r0", "Fairly-Uncomfortable"]).stdout).unwrap();
    assert!(text.contains("r0 = 0.8 m/s²"), "{text}");
    for (bad, says) in [("-1", "[0.01, 10] m/s²"), ("sore", "--r0 sore: neither a number nor a class")] {
        let out = curve(&["--r0", bad]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.code() == Some(2) && err.contains(says), "{bad}: {err}");
    }
}

#[test]
fn a_curve_of_the_vector_sum_is_at_least_the_vertical_at_every_speed() {
    // The same seed drives the same ground: each window's total adds x and y to the same z, so
    // no median can fall below the vertical's.
    let curve = |extra: &[&str]| {
        let mut args = vec!["terrain", "curve", "--terrain", "sandy-loam", "--vehicle", "husky"];
        args.extend_from_slice(&["--measure", "iso2631", "--duration-s", "5", "--json"]);
        args.extend_from_slice(extra);
        ok_json(&lqri(&args))
    };
    let (vertical, total) = (curve(&[]), curve(&["--vector-sum"]));
    assert!(vertical.get("aw_factors").is_none(), "{vertical}");
    assert_eq!(total["aw_factors"], serde_json::json!([1.0, 1.0, 1.0]));
    let (z, sum) = (vertical["points"].as_array().unwrap(), total["points"].as_array().unwrap());
    assert_eq!(z.len(), sum.len());
    let mut more = 0;
    for (p, q) in z.iter().zip(sum) {
        let (a, b) = (p["r_median"].as_f64().unwrap(), q["r_median"].as_f64().unwrap());
        assert!(b >= a * (1.0 - 1e-12), "{p} {q}");
        more += usize::from(b > 1.01 * a);
    }
    // The simulated roll shows on sandy loam at its slowest speeds (46 % at 0.1 m/s on seed 1).
    assert!(more >= 1, "{total}");
    // A sum of a_w only, and three factors in range.
    let asphalt = |extra: &[&str]| {
        let mut args = vec!["terrain", "curve", "--terrain", "asphalt", "--vehicle", "husky"];
        args.extend_from_slice(extra);
        lqri(&args)
    };
    let out = asphalt(&["--vector-sum"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("it needs --measure iso2631"));
    let out = asphalt(&["--measure", "iso2631", "--vector-sum", "1,1,9"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("k_z"), "{}", String::from_utf8_lossy(&out.stderr));
    // The text says what the simulated horizontal axes lack.
    let out = asphalt(&["--measure", "iso2631", "--vector-sum", "--duration-s", "5"]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("none of the push and scrub of a real robot"));
}

#[test]
fn a_benchmark_whose_oracles_sit_at_a_limit_says_so() {
    // 10 m/s² is met at no Husky speed: every oracle is the top speed, and the runs then pass
    // the bars at +0.0 % by holding it. The table marks them, the sensible set point does not.
    let table = |a: &str| {
        let out = lqri(&[
            "experiment",
            "benchmark",
            "--vehicle",
            "husky",
            "--measure",
            "iso2631",
            "--target-aw-mps2",
            a,
            "--seeds",
            "1",
            "--out",
            std::env::temp_dir().join("lqri-pinned").to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let pinned = table("10");
    assert!(
        pinned.contains("1.000*") && pinned.contains("some oracles are at the floor or the top speed"),
        "{pinned}"
    );
    let sensible = table("0.5");
    assert!(!sensible.contains('*') && !sensible.contains("some oracles"), "{sensible}");
}
