#!/usr/bin/env python3
"""Fits the five BorealTC surface presets and checks them by leaving one run out.

    python3 scripts/borealtc_fit.py --lqri target/release/lqri --data DIR [--write]

DIR is the BorealTC subset (ASPHALT/, FLOORING/, ICE/, SANDY_LOAM/, SNOW/ with imu_XX.csv and
pro_XX.csv). With --write, the fitted surfaces go to crates/sim/presets/<name>.toml, where the
simulator's presets are read from. Prints, per run and speed group, the measured median r,
the r of the preset fitted to all runs, and the r predicted by a fit without that run.
Needs only the Python standard library.
"""
import argparse
import glob
import json
import os
import subprocess
import sys

TERRAINS = {"ASPHALT": "asphalt", "FLOORING": "flooring", "ICE": "ice", "SANDY_LOAM": "sandy-loam", "SNOW": "snow"}


def lqri(binary, *args):
    out = subprocess.run([binary, *args], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"lqri {' '.join(args)} failed: {out.stderr}")
    return out.stdout


def fit(binary, runs, name, out=None, duration="90"):
    args = ["terrain", "fit", "--vehicle", "husky", "--name", name, "--duration-s", duration, "--json", *runs]
    if out:
        args += ["--out", out]
    return json.loads(lqri(binary, *args))


def predict(binary, terrain, speed, duration="90"):
    return json.loads(lqri(binary, "terrain", "predict", "--vehicle", "husky", "--terrain", terrain,
                           "--speed", f"{speed:.4f}", "--duration-s", duration, "--json"))["r_median"]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--lqri", required=True)
    p.add_argument("--data", required=True)
    p.add_argument("--write", action="store_true")
    p.add_argument("--duration-s", default="90")
    a = p.parse_args()
    presets = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "crates", "sim", "presets")
    rows = []
    for folder, name in TERRAINS.items():
        runs = []
        for imu in sorted(glob.glob(os.path.join(a.data, folder, "imu_*.csv"))):
            runs.append(f"{imu},{imu.replace('imu_', 'pro_')}")
        out = os.path.join(presets, f"{name}.toml") if a.write else None
        full = fit(a.lqri, runs, name, out, a.duration_s)
        s = full["surface"]
        print(f"{name}: G_d(n0) = {s['roughness']['gd_n0_m3']:.3e} m^3, lug relief {s['lug_relief_m']:.3e} m, "
              f"cost {full['cost']:.3f}", flush=True)
        for left_out in runs:
            mine = [g for g in full["groups"] if g["run"] == left_out]
            if not mine:
                continue
            others = [r for r in runs if r != left_out]
            loo_file = None
            if others:
                try:
                    loo = fit(a.lqri, others, name, None, a.duration_s)
                except SystemExit:
                    loo = None
                if loo:
                    loo_file = os.path.join(presets, f".loo-{name}.toml")
                    with open(loo_file, "w") as f:
                        f.write(toml_of(loo["surface"]))
            for g in mine:
                loo_r = predict(a.lqri, loo_file, g["speed_mps"], a.duration_s) if loo_file else None
                rows.append((name, os.path.basename(left_out.split(",")[0]), g["speed_mps"], g["windows"],
                             g["r_measured"], g["r_fitted"], loo_r))
            if loo_file:
                os.remove(loo_file)
    print()
    print(f"{'terrain':<11} {'run':<11} {'speed':>6} {'win':>4} {'r_meas':>9} {'r_fit':>9} {'fit/m':>6} "
          f"{'r_loo':>9} {'loo/m':>6}")
    for name, run, v, n, rm, rf, rl in rows:
        loo = f"{rl:>9.5f} {rl / rm:>6.2f}" if rl is not None else f"{'-':>9} {'-':>6}"
        print(f"{name:<11} {run:<11} {v:>6.3f} {n:>4} {rm:>9.5f} {rf:>9.5f} {rf / rm:>6.2f} {loo}")


def toml_of(surface):
    r = surface["roughness"]
    return (f'name = "{surface["name"]}"\nlug_relief_m = {surface["lug_relief_m"]!r}\n'
            f'[roughness]\ngd_n0_m3 = {r["gd_n0_m3"]!r}\nwaviness = {r["waviness"]!r}\n')


if __name__ == "__main__":
    main()
