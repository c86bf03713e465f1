"""Where a real Husky's horizontal vibration comes from, on the shared BorealTC runs: per run,
the median over its 1 s windows at speed of the Wd-weighted a_w of x and y (ISO 2631-1, as
`lqri analyze --measure iso2631` weighs them), beside the part that gravity's share through
the body's tilt would give (g times the roll and pitch angles the gyro shows, integrated over
the window with its straight-line trend taken off, so that a gyro's bias or a slow lean over
the window does not count as vibration) and the part the turn gives (v times the yaw rate). docs/COMFORT.md ("The vector sum on the simulator") quotes
these figures, the share of x's weighted power below 5 Hz, and the strongest lines of x and y
beside the lug frequency.

Usage: python3 scripts/horizontal_sources.py --data DIR   (DIR holds ASPHALT/imu_01.csv ...)
"""
import argparse
import os

import numpy as np

from iso2631_check import WD, aw_of, magnitude

G = 9.80665
# The Husky's lug pitch (crates/sim/src/vehicle.rs: the lines of BorealTC's runs).
LUG_PITCH_M = 0.058
RUNS = ["ASPHALT/01", "ASPHALT/04", "ICE/03", "SNOW/20", "SANDY_LOAM/05", "SANDY_LOAM/06"]


def load(data, run):
    terrain, number = run.split("/")
    imu = np.genfromtxt(os.path.join(data, terrain, f"imu_{number}.csv"), delimiter=",", names=True)
    wheels = np.genfromtxt(os.path.join(data, terrain, f"pro_{number}.csv"), delimiter=",", names=True)
    speed = np.interp(imu["time"], wheels["time"], (wheels["velL"] + wheels["velR"]) / 2)
    return imu, speed


def low_share(windows, fs, below_hz):
    """Share of the windows' Wd-weighted power below `below_hz`."""
    freqs = np.fft.rfftfreq(len(windows[0]), 1 / fs)
    weight = magnitude(WD, np.maximum(freqs, 1e-3)) ** 2
    weight[0] = 0.0
    power = np.zeros(len(freqs))
    for w in windows:
        power += np.abs(np.fft.rfft(w - w.mean())) ** 2 * weight
    return power[freqs < below_hz].sum() / power.sum()


def strongest_lines(windows, fs, count=4):
    """The frequencies of the `count` strongest bins of the windows' mean power spectrum (the
    mean removed, unweighted), above 3 Hz: where the lugs show."""
    freqs = np.fft.rfftfreq(len(windows[0]), 1 / fs)
    power = sum(np.abs(np.fft.rfft(w - w.mean())) ** 2 for w in windows)
    above = np.flatnonzero(freqs > 3.0)
    top = above[np.argsort(power[above])[::-1][:count]]
    return sorted(float(freqs[i]) for i in top)


def tilt_of(rate, fs):
    """g times the angle a window's rate integrates to, its straight-line trend taken off."""
    angle = np.cumsum(rate) / fs
    t = np.arange(len(angle))
    return G * (angle - np.polyval(np.polyfit(t, angle, 1), t))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True)
    args = parser.parse_args()
    fs = 100.0
    n = int(fs)
    print("run            axis  a_w m/s2  tilt m/s2 (share)  turn m/s2 (share)")
    for run in RUNS:
        imu, speed = load(args.data, run)
        rows = {"y": ([], [], []), "x": ([], [], [])}
        moving = {"x": [], "y": []}
        for i in range(0, len(imu) - n, n):
            window = slice(i, i + n)
            if np.median(np.abs(speed[window])) < 0.15:
                continue  # standing or turning in place
            moving["x"].append(imu["ax"][window])
            moving["y"].append(imu["ay"][window])
            turn = speed[window] * imu["wz"][window]
            for axis, acc, rate in (("y", "ay", "wx"), ("x", "ax", "wy")):
                tilt = tilt_of(imu[rate][window], fs)
                measured, tilted, turned = rows[axis]
                measured.append(aw_of(imu[acc][window], fs, WD))
                tilted.append(aw_of(tilt, fs, WD))
                turned.append(aw_of(turn, fs, WD) if axis == "y" else 0.0)
        for axis, (measured, tilted, turned) in rows.items():
            a, t, v = np.median(measured), np.median(tilted), np.median(turned)
            print(f"{run:14s} {axis}     {a:.3f}     {t:.3f} ({t / a:5.1%})    {v:.3f} ({v / a:5.1%})")
        print(f"{run:14s} x's weighted power below 5 Hz: {low_share(moving['x'], fs, 5.0):.0%}")
        lug_hz = np.median(np.abs(speed[np.abs(speed) > 0.15])) / LUG_PITCH_M
        for axis in ("x", "y"):
            lines = ", ".join(f"{f:.0f}" for f in strongest_lines(moving[axis], fs))
            print(f"{run:14s} {axis}'s strongest lines above 3 Hz: {lines} Hz (lug frequency {lug_hz:.1f} Hz)")


if __name__ == "__main__":
    main()
