#!/usr/bin/env python3
"""The measurements behind the simulator's `husky` preset, from the BorealTC logs.

    python3 scripts/husky_calibration.py --data DIR

DIR is the BorealTC subset (ASPHALT/, FLOORING/, ICE/, SANDY_LOAM/, SNOW/). Prints
1. the IMU at rest: mean and standard deviation of az over every 1 s window in which both
   wheels are still (|vel| < 5 mm/s), and the ratio r there;
2. the lug lines: in steady straight 2 s windows (Hann), the strongest peaks of the az
   spectrum per run and speed, and their spacing in cycles per metre of wheel travel;
3. the same frequencies as different harmonics on ICE at 0.39 and 0.79 m/s, whose powers
   give the body's response at 13.5 Hz against 6.75 and 27 Hz;
4. the fastest change of wheel speed in the wheel files.
Needs numpy.
"""
import argparse
import glob
import os

import numpy as np


def load(path):
    return np.loadtxt(path, delimiter=",", skiprows=1)


def runs(data):
    for imu in sorted(glob.glob(os.path.join(data, "*", "imu_*.csv"))):
        yield os.path.relpath(imu, data), load(imu), load(imu.replace("imu_", "pro_"))


def at_rest(data):
    print("1. IMU at rest (both wheels below 5 mm/s for the whole second)")
    stds = []
    for name, imu, pro in runs(data):
        t = imu[:, 0]
        moving = np.maximum(np.interp(t, pro[:, 0], np.abs(pro[:, 3])), np.interp(t, pro[:, 0], np.abs(pro[:, 4])))
        for k in range(len(t) // 100):
            sl = slice(k * 100, (k + 1) * 100)
            if moving[sl].max() < 0.005:
                az = imu[sl, 6]
                alpha = np.abs(np.fft.rfft(az)) ** 2
                r = alpha[5:].sum() / alpha.sum()
                print(f"   {name} second {k}: mean {az.mean():.4f}, std {az.std():.4f} m/s^2, r {r:.1e}")
                stds.append(az.std())
    print(f"   median std {np.median(stds):.4f} m/s^2 over {len(stds)} seconds (includes seconds just after a stop)")


def steady_spectra(imu, pro, window=200):
    t, az = imu[:, 0], imu[:, 6]
    v = 0.5 * (np.interp(t, pro[:, 0], pro[:, 3]) + np.interp(t, pro[:, 0], pro[:, 4]))
    turn = np.abs(np.interp(t, pro[:, 0], pro[:, 4]) - np.interp(t, pro[:, 0], pro[:, 3]))
    groups = {}
    for k in range(len(t) // window):
        sl = slice(k * window, (k + 1) * window)
        if turn[sl].max() > 0.05 or np.ptp(v[sl]) > 0.05 or abs(v[sl].mean()) < 0.1:
            continue
        a = (az[sl] - az[sl].mean()) * np.hanning(window)
        groups.setdefault(round(abs(v[sl].mean()), 2), []).append(np.abs(np.fft.rfft(a)) ** 2 / window)
    freqs = np.fft.rfftfreq(window, 0.01)
    return {v: (np.mean(s, axis=0), len(s)) for v, s in groups.items() if len(s) >= 3}, freqs


def lug_lines(data):
    print("2. Lines of the az spectrum in steady straight driving (2 s Hann windows)")
    spacing = []
    for name, imu, pro in runs(data):
        spectra, freqs = steady_spectra(imu, pro)
        for v, (p, n) in sorted(spectra.items()):
            peaks = [i for i in range(2, len(p) - 1) if p[i] > p[i - 1] and p[i] >= p[i + 1]]
            top = sorted(sorted(peaks, key=lambda i: -p[i])[:4])
            text = ", ".join(f"{freqs[i]:.1f} Hz" for i in top)
            print(f"   {name} at {v:.2f} m/s ({n} windows): {text}")
            if "SANDY" not in name:
                # The fundamental: the f0 whose first four multiples (folded about the 50 Hz
                # Nyquist) collect the most power, searched over 2–20 Hz.
                def comb(f0):
                    total = 0.0
                    for k in range(1, 5):
                        f = k * f0 % 100.0
                        f = 100.0 - f if f > 50.0 else f
                        total += p[int(round(f / (freqs[1] - freqs[0])))]
                    return total
                grid = np.arange(2.0, 20.0, 0.01)
                f0 = grid[int(np.argmax([comb(f) for f in grid]))]
                print(f"      comb fundamental {f0:.2f} Hz: {f0 / v:.1f} cycles per metre rolled")
                spacing.append(f0 / v)
    spacing = np.array([s for s in spacing if np.isfinite(s)])
    print(f"   line spacing per metre of travel: median {np.median(spacing):.1f} /m "
          f"(lug pitch {1000 / np.median(spacing):.0f} mm)")


def ice_harmonics(data):
    print("3. ICE: the same frequencies as harmonics 2 and 4 at 0.39 m/s, 1 and 2 at 0.79 m/s")
    power = {}
    for name, imu, pro in runs(data):
        if not name.startswith("ICE"):
            continue
        spectra, freqs = steady_spectra(imu, pro)
        for v, (p, _) in spectra.items():
            for f in (6.75, 13.5, 20.25, 27.0):
                i = int(np.argmin(np.abs(freqs - f)))
                power[(round(v, 1), f)] = p[max(i - 1, 0):i + 2].max()
    slow, fast = 0.4, 0.8
    a1_a2 = np.sqrt(power[(fast, 13.5)] / power[(slow, 13.5)])
    a2_a4 = np.sqrt(power[(fast, 27.0)] / power[(slow, 27.0)])
    print(f"   amplitude ratios of the hub's harmonics: A1/A2 = {a1_a2:.2f}, A2/A4 = {a2_a4:.2f}")
    # Acceleration of harmonic k at f: (2 pi f)^2 A_k |H(f)|. At 0.39 m/s harmonics 1 and 2
    # sit at 6.75 and 13.5 Hz, at 0.79 m/s at 13.5 and 27 Hz: a factor 2 in f, 4 in f^2.
    h = np.sqrt(power[(slow, 13.5)] / power[(slow, 6.75)]) * a1_a2 / 4.0
    h27 = np.sqrt(power[(fast, 27.0)] / power[(fast, 13.5)]) * a1_a2 / 4.0
    print(f"   body response |H(13.5 Hz)| / |H(6.75 Hz)| = {h:.2f}, |H(27 Hz)| / |H(13.5 Hz)| = {h27:.2f}")


def wheel_acceleration(data):
    print("4. Wheel speed changes")
    worst = 0.0
    for name, _, pro in runs(data):
        v = 0.5 * (pro[:, 3] + pro[:, 4])
        a = np.abs(np.diff(v) / np.diff(pro[:, 0]))
        worst = max(worst, a.max())
    print(f"   fastest change {worst:.2f} m/s^2 over the files' {np.median(np.diff(pro[:, 0])):.3f} s steps")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--data", required=True)
    a = p.parse_args()
    at_rest(a.data)
    lug_lines(a.data)
    ice_harmonics(a.data)
    wheel_acceleration(a.data)


if __name__ == "__main__":
    main()
