//! The tables `lqri experiment replay` prints: the runs per terrain and speed, and the plant's
//! leave-one-out check with its verdict.

use lqri_core::error::fixed;
use lqri_experiments::benchmark::{BenchRun, PATH_M};
use lqri_experiments::replay::Replay;
use lqri_replay::validate::{BAR_SHARE, WITHIN_FACTOR};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    lqri_core::stats::quantile_sorted(&v, 0.5)
}

/// Both tables and the verdict.
pub fn table(r: &Replay) -> String {
    let mut out = format!(
        "replay: the {} law on real recorded ground (Husky robot defaults, V0 = {} m/s), {} runs of {} m\n\n",
        r.regulator.as_str(),
        fixed(r.v0_mps, 3),
        r.runs.len(),
        PATH_M
    );
    out += &format!(
        "{:<14} {:>9} {:>10} {:>5} {:>8} {:>10} {:>10} {:>11} {:>12}\n",
        "terrain", "at m/s", "r0", "runs", "reached", "time ±10%", "exceed ok", "time diff", "exceed diff"
    );
    for sp in &r.set_points {
        let runs: Vec<&BenchRun> = r
            .runs
            .iter()
            .filter(|x| x.run.terrain == sp.terrain && x.at_speed_mps == sp.at_speed_mps)
            .map(|x| &x.run)
            .collect();
        let count = |f: fn(&BenchRun) -> bool| runs.iter().filter(|x| f(x)).count();
        let time = median(runs.iter().filter_map(|x| x.time_difference()).collect());
        let exceed = median(runs.iter().map(|x| x.exceed_fraction - x.oracle_exceed_fraction).collect());
        out += &format!(
            "{:<14} {:>9.3}{} {:>10} {:>5} {:>8} {:>10} {:>10} {:>+10.1}% {:>+9.1} pt\n",
            sp.terrain,
            sp.at_speed_mps,
            if sp.inside { " " } else { "*" },
            fixed(sp.r0, 6),
            runs.len(),
            count(|x| x.reached),
            count(BenchRun::time_ok),
            count(BenchRun::exceed_ok),
            100.0 * time,
            100.0 * exceed
        );
    }
    let symbol = r.measure.symbol();
    out += &match r.set_point {
        None => format!(
            "\nr0: the plant's median {symbol} at that speed, so the oracle drives it; *: beyond the recorded\n"
        ),
        Some(_) => format!(
            "\nr0: the {}, the same on every terrain; at m/s: the speed at which the plant's median\n\
             {symbol} is r0, the oracle's; *: beyond the recorded\n",
            crate::cmd::benchmark::set_point_text(r.measure, r.set_points.first().map_or(f64::NAN, |s| s.r0))
        ),
    };
    out += "speeds (the plant extrapolates). time ±10%: travel time within 10 % of the oracle's;\n\
            exceed ok: share of windows above 1.2·r0 at most the oracle's + 10 points; diffs are\n\
            medians, closed loop − oracle.\n";
    if let Some([kx, ky, kz]) = r.aw_factors {
        out += &format!(
            "a_w: ISO 2631-1's vector sum over the recordings' x, y and z (Wd, Wd, Wk), factors {kx}, {ky}, {kz};\n\
             x and y scaled with z by the total's curve.\n"
        );
    }
    out += "\n";
    out + &validation(r)
}

fn validation(r: &Replay) -> String {
    let v = &r.validation;
    let (of, sd) = if v.measure == "iso2631" {
        ("median a_w, m/s²", "ln a_w sd p/r")
    } else {
        ("median r", "ln r sd p/r")
    };
    let mut out = format!(
        "the plant, each recorded speed left out and predicted from the rest of its terrain ({of}):\n"
    );
    out += &format!(
        "{:<14} {:>7} {:>7} {:>7} {:>13} {:>6} {:>10} {:>10} {:>7} {:>13}\n",
        "terrain", "m/s", "windows", "from", "how", "slope", "predicted", "recorded", "factor", sd
    );
    for h in &v.held_out {
        out += &format!(
            "{:<14} {:>7.3} {:>7} {:>7.3} {:>13} {:>6.2} {:>10} {:>10} {:>6.2}{} {:>6.2}/{:.2}\n",
            h.terrain,
            h.speed_mps,
            h.windows,
            h.from_speed_mps,
            if h.interpolated { "interpolated" } else { "extrapolated" },
            h.slope_beyond,
            fixed(h.predicted_r_median, 6),
            fixed(h.recorded_r_median, 6),
            h.factor,
            if h.within { " " } else { "!" },
            h.predicted_ln_r_sd,
            h.recorded_ln_r_sd
        );
    }
    let within = v.held_out.iter().filter(|h| h.within).count();
    out += &format!(
        "\n{within} of {} held-out speeds within ×{WITHIN_FACTOR} ({:.0} %; the plant's bar is {:.0} %): ",
        v.held_out.len() + v.unpredictable,
        100.0 * v.share_within,
        100.0 * BAR_SHARE
    );
    if v.unpredictable > 0 {
        out += &format!(
            "({} of them could not be predicted: the rest of their terrain was one speed, and no other terrain had two.) ",
            v.unpredictable
        );
    }
    out += if v.passes {
        "the plant passes its own bar.\n"
    } else if v.held_out.is_empty() {
        "nothing could be held out and predicted: the plant is not validated, and the runs above\n\
         are not a claim about real ground.\n"
    } else {
        "the plant FAILS its own bar, so the runs above are\n\
         not claimed as the law's figures on real ground (docs/REPLAY.md says what it checks).\n"
    };
    out
}
