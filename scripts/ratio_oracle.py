#!/usr/bin/env python3
"""Independent numpy computation of the high-frequency content ratio (SPEC section 5).

Shares no code with the Rust implementation: numpy reads the CSV, numpy.fft.rfft gives the
spectrum, and the threshold is applied on numpy.fft.rfftfreq's bins.

    python3 scripts/ratio_oracle.py FILE [--signal az[,ax..]] [--weights ..] [--fs HZ]
        [--window-s 1.0] [--f-threshold-hz 5] [--remove-mean] [--hann]

prints the same JSON object as `lqri analyze --json` (fs_hz, window_samples, windows,
rejected_samples, timing). Windows are defined by time as lqri_core::grid states: stamps
sorted, repeated stamps dropped, a slot every period from the first stamp; each sample takes
the next slot unless stamped a period or more off it (late: the slots between are missing,
interpolated linearly; early: surplus, dropped); a step over the longest gap (0.1 s) drops
its window and starts the grid again; a window with over a tenth of its slots missing is
skipped. Windows holding a non-finite sample are left out; every non-finite sample is counted.
"""
import argparse
import json
import math
import sys

import numpy as np


def round_half_away(x):
    """Rust's f64::round for x >= 0 (Python's round() rounds halves to even)."""
    f = math.floor(x)
    return f + 1 if x - f >= 0.5 else f


def slots_of(ts, n, period):
    """Each sample's slot (None for surplus) and the windows a surplus non-finite sample
    spoils: the next free slot is taken by a sample stamped less than a period from it; one a
    period or more late takes the slot nearest its stamp; one a period or more early is
    surplus."""
    slots, last = [0], 0
    for t in ts[1:]:
        x = (t - ts[0]) / period
        nxt = last + 1
        if x <= nxt - 1.0 + 1e-6:
            slots.append(None)
            continue
        last = nxt if x < nxt + 1.0 - 1e-6 else max(int(round_half_away(x)), nxt + 1)
        slots.append(last)
    return slots


def lay_segment(ts, x_all, n, period, max_missing, base, windows, counts, hann, remove_mean,
                weights, high):
    """The windows of one stretch between breaks; returns (last slot, windows ended)."""
    slots = slots_of(ts, n, period)
    kept = [(s, i) for i, s in enumerate(slots) if s is not None]
    last_slot = kept[-1][0]
    vals = np.full((x_all.shape[0], last_slot + 1), np.nan)
    missing = np.zeros(last_slot + 1, dtype=bool)
    for (a, i), (b, j) in zip(kept, kept[1:]):
        for s in range(a + 1, b):
            f = (s - a) / (b - a)
            vals[:, s] = x_all[:, i] + (x_all[:, j] - x_all[:, i]) * f
            missing[s] = True
    for s, i in kept:
        vals[:, s] = x_all[:, i]
    spoiled = set()
    last = 0
    for i, s in enumerate(slots):
        if s is None:
            counts["surplus_samples"] += 1
            if not np.isfinite(x_all[:, i]).all():
                spoiled.add((last + 1) // n)
        else:
            last = s
    stamp_of = {s: ts[i] for s, i in kept}
    ended = (last_slot + 1) // n
    taper = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n) if hann else np.ones(n)
    for w in range(ended):
        seg = vals[:, w * n:(w + 1) * n]
        lost = int(missing[w * n:(w + 1) * n].sum())
        if lost > max_missing:
            counts["short_windows"] += 1
            continue
        if w in spoiled or not np.isfinite(seg).all():
            continue
        alpha = np.zeros(n // 2 + 1)
        for x, beta in zip(seg, weights):
            if remove_mean:
                x = x - x.mean()
            alpha += beta * np.abs(np.fft.rfft(x * taper)) ** 2
        total = alpha.sum()
        r = alpha[high].sum() / total if total > 0 else 0.0
        counts["resampled_windows"] += lost > 0
        start = stamp_of.get(w * n, ts[0] + (w * n) * period)
        windows.append({"window": base + w, "t_start_s": float(start), "r": float(r)})
    return last_slot, ended


def ratio_windows(t, signals, weights, fs=None, window_s=1.0, f_th=5.0, remove_mean=False, hann=False):
    t = np.asarray(t, dtype=float)
    measured = fs is None
    if fs is None:
        # The median step between the sorted, distinct finite stamps.
        ts = np.unique(t[np.isfinite(t)])
        fs = 1.0 / np.median(np.diff(ts))
    n = int(round(fs * window_s))
    freqs = np.fft.rfftfreq(n, d=1.0 / fs)
    high = freqs >= f_th * (1 - 1e-6)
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
    period = 1.0 / fs
    # The longest step bridged (0.1 s, at most a tenth of the window, at least 1.5 periods)
    # and the most slots a window may miss.
    ws = n / fs if measured else window_s
    gap = max(min(0.1, 0.1 * ws), 1.5 / fs)
    max_missing = math.floor(0.1 * n + 1e-9)
    windows = []
    counts = {"resampled_windows": 0, "skipped_windows": 0, "short_windows": 0, "surplus_samples": 0}
    breaks = np.nonzero(np.diff(ts) > gap)[0] + 1
    bounds = list(zip(np.r_[0, breaks], np.r_[breaks, len(ts)]))
    base = 0
    for seg, (s, e) in enumerate(bounds):
        count = lay_segment(ts[s:e], x_all[:, s:e], n, period, max_missing, base, windows, counts,
                            hann, remove_mean, weights, high)
        if seg + 1 < len(bounds):
            # The grid starts again at the next segment; its first window is numbered by its
            # time from the first stamp, at least one past the window the break dropped.
            last_slot, ended = count
            dropped = last_slot + 1 > ended * n
            open_ = base + ended
            nxt = max(int(math.floor((ts[e] - ts[0]) / (n / fs))), open_ + int(dropped))
            counts["skipped_windows"] += nxt - open_
            base = nxt
    timing = {
        "out_of_order": out_of_order,
        "duplicates": duplicates,
        "gaps": int(len(breaks)),
        **counts,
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
