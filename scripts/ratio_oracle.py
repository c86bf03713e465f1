#!/usr/bin/env python3
"""Independent numpy computation of the high-frequency content ratio (SPEC section 5).

Shares no code with the Rust implementation: numpy reads the CSV, numpy.fft.rfft gives the
spectrum, and the threshold is applied on numpy.fft.rfftfreq's bins.

    python3 scripts/ratio_oracle.py FILE [--signal az[,ax..]] [--weights ..] [--fs HZ]
        [--window-s 1.0] [--f-threshold-hz 5] [--remove-mean] [--hann]

prints the same JSON object as `lqri analyze --json` (fs_hz, window_samples, windows,
rejected_samples). Windows holding a non-finite sample are left out; every non-finite
sample is counted.
"""
import argparse
import json
import sys

import numpy as np


def ratio_windows(t, signals, weights, fs=None, window_s=1.0, f_th=5.0, remove_mean=False, hann=False):
    if fs is None:
        dt = np.diff(t)
        dt = dt[np.isfinite(dt) & (dt > 0)]
        fs = 1.0 / np.median(dt)
    n = int(round(fs * window_s))
    freqs = np.fft.rfftfreq(n, d=1.0 / fs)
    high = freqs >= f_th * (1 - 1e-6)
    taper = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n) if hann else np.ones(n)
    windows = []
    everything = np.array(signals)
    # Every sample with a non-finite value or stamp is rejected, in a window or in the tail.
    rejected = int((~np.isfinite(everything).all(axis=0) | ~np.isfinite(t)).sum())
    for k in range(len(t) // n):
        sl = slice(k * n, (k + 1) * n)
        seg = np.array([s[sl] for s in signals])
        bad = ~np.isfinite(seg).all(axis=0) | ~np.isfinite(t[sl])
        if bad.any():
            continue
        alpha = np.zeros(n // 2 + 1)
        for x, beta in zip(seg, weights):
            if remove_mean:
                x = x - x.mean()
            alpha += beta * np.abs(np.fft.rfft(x * taper)) ** 2
        total = alpha.sum()
        r = alpha[high].sum() / total if total > 0 else 0.0
        windows.append({"t_start_s": float(t[k * n]), "r": float(r)})
    return {"fs_hz": float(fs), "window_samples": n, "windows": windows, "rejected_samples": rejected}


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
