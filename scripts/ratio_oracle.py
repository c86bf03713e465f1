#!/usr/bin/env python3
"""Independent numpy computation of the high-frequency content ratio (SPEC section 5).

Shares no code with the Rust implementation: numpy reads the CSV, numpy.fft.rfft gives the
spectrum, and the threshold is applied on numpy.fft.rfftfreq's bins.

    python3 scripts/ratio_oracle.py FILE [--signal az[,ax..]] [--weights ..] [--fs HZ]
        [--window-s 1.0] [--f-threshold-hz 5] [--remove-mean] [--hann]

prints the same JSON object as `lqri analyze --json` (fs_hz, window_samples, windows,
rejected_samples, timing). Windows are defined by time as the README states: stamps sorted,
repeated stamps dropped, windows on the grid t0 + j/fs, resampled by linear interpolation
when the stamps are off it by more than 1 % of a period, skipped when a grid point falls in
a gap of more than 1.5 periods. Windows holding a non-finite sample are left out; every
non-finite sample is counted.
"""
import argparse
import json
import sys

import numpy as np


def ratio_windows(t, signals, weights, fs=None, window_s=1.0, f_th=5.0, remove_mean=False, hann=False):
    t = np.asarray(t, dtype=float)
    if fs is None:
        # The median step between the sorted, distinct finite stamps.
        ts = np.unique(t[np.isfinite(t)])
        fs = 1.0 / np.median(np.diff(ts))
    n = int(round(fs * window_s))
    freqs = np.fft.rfftfreq(n, d=1.0 / fs)
    high = freqs >= f_th * (1 - 1e-6)
    taper = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n) if hann else np.ones(n)
    # Stamps: drop non-finite ones, sort (stably), keep the first of equal stamps.
    # A stamp where a double cannot resolve 1 % of a period is dropped, as a non-finite one is.
    largest = 0.01 / fs / (4 * np.finfo(float).eps)
    idx = np.nonzero(np.isfinite(t) & (np.abs(t) <= largest))[0]
    bad_stamps = len(t) - len(idx)
    out_of_order = int((np.diff(t[idx]) < 0).sum())
    idx = idx[np.argsort(t[idx], kind="stable")]
    keep = np.r_[True, np.diff(t[idx]) != 0]
    duplicates = int((~keep).sum())
    idx = idx[keep]
    ts = t[idx]
    x_all = np.array([np.asarray(s, dtype=float)[idx] for s in signals])
    rejected = bad_stamps + int((~np.isfinite(x_all)).any(axis=0).sum())
    period, tol = 1.0 / fs, 0.01 / fs
    windows, resampled, skipped = [], 0, 0
    k = 0
    # The grid starts again at the first sample after an empty stretch.
    origin, origin_k = (ts[0] if len(ts) else 0.0), 0
    while len(ts):
        grid = origin + ((k - origin_k) * n + np.arange(n)) * period
        k += 1
        if grid[-1] > ts[-1] + tol:
            break
        first = int(np.searchsorted(ts, grid[0] - tol, side="left"))
        if first < len(ts) and ts[first] > grid[-1] + tol:
            # An empty window inside a gap: on to the window of the next sample at once.
            nxt = max(k, int(np.floor((ts[first] - ts[0]) / (n * period))))
            skipped += nxt - (k - 1)
            k = nxt
            origin, origin_k = ts[first], nxt
            continue
        if first + n <= len(ts) and np.all(np.abs(ts[first:first + n] - grid) <= tol):
            seg, start = x_all[:, first:first + n], ts[first]
        else:
            # Resample by linear interpolation; a grid point inside a gap skips the window.
            j = np.searchsorted(ts, grid + tol, side="right") - 1
            jc = np.clip(j, 0, len(ts) - 1)
            jn = np.clip(j + 1, 0, len(ts) - 1)
            on = (j >= 0) & (np.abs(ts[jc] - grid) <= tol)
            inside = (j >= 0) & (j + 1 < len(ts)) & (ts[jn] - ts[jc] <= 1.5 * period)
            if not (on | inside).all():
                skipped += 1
                continue
            resampled += 1
            seg = np.array([np.where(on, x[jc], np.interp(grid, ts, x)) for x in x_all])
            start = grid[0]
        if not np.isfinite(seg).all():
            continue
        alpha = np.zeros(n // 2 + 1)
        for x, beta in zip(seg, weights):
            if remove_mean:
                x = x - x.mean()
            alpha += beta * np.abs(np.fft.rfft(x * taper)) ** 2
        total = alpha.sum()
        r = alpha[high].sum() / total if total > 0 else 0.0
        windows.append({"window": k - 1, "t_start_s": float(start), "r": float(r)})
    steps = np.diff(ts)
    timing = {
        "out_of_order": out_of_order,
        "duplicates": duplicates,
        "gaps": int((steps > 1.5 * period).sum()),
        "resampled_windows": resampled,
        "skipped_windows": skipped,
    }
    return {"fs_hz": float(fs), "window_samples": n, "windows": windows, "rejected_samples": rejected,
            "timing": timing}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("file")
    p.add_argument("--signal", default="az")
    p.add_argument("--weights")
    p.add_argument("--time-column", default="time")
    p.add_argument("--fs", type=float)
    p.add_argument("--window-s", type=float, default=1.0)
    p.add_argument("--f-threshold-hz", type=float, default=5.0)
    p.add_argument("--remove-mean", action="store_true")
    p.add_argument("--hann", action="store_true")
    a = p.parse_args()
    data = np.genfromtxt(a.file, delimiter=",", names=True)
    names = a.signal.split(",")
    weights = [float(w) for w in a.weights.split(",")] if a.weights else [1.0 / len(names)] * len(names)
    out = ratio_windows(
        data[a.time_column], [data[c] for c in names], weights, a.fs, a.window_s, a.f_threshold_hz,
        a.remove_mean, a.hann,
    )
    json.dump(out, sys.stdout)
    print()


if __name__ == "__main__":
    main()
