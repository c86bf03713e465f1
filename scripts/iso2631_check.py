"""Cross-checks `lqri analyze --measure iso2631` against scipy: each window's a_w on real
Husky runs (the BorealTC excerpts in the repository), computed here from ISO 2631-1 Annex A's
transfer functions, built as polynomials and evaluated with scipy.signal.freqs, and numpy's
FFT of the same samples; the log's VDV, MTVV, peak and crest factor from the windows'
weighted signals (numpy's inverse FFT); and `--vector-sum` over ax, ay, az (Wd, Wd, Wk with the health factors)
window by window. Also ISO 8041's reference value of Wd at 100 rad/s (0.1261).

Usage: python3 scripts/iso2631_check.py --lqri target/release/lqri [IMU.csv ...]
"""
import argparse
import json
import math
import os
import subprocess
import sys

import numpy as np
from scipy import signal

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
LOGS = [
    "crates/logs/tests/fixtures/borealtc/sandy_loam_imu_06_excerpt.csv",
    "crates/replay/data/borealtc/ASPHALT_01_imu.csv",
    "crates/replay/data/borealtc/ICE_12_imu.csv",
    "crates/replay/data/borealtc/SNOW_20_imu.csv",
]
Q = 1 / math.sqrt(2)
# (f1, Q1, f2, Q2, f3, f4, Q4, f5, Q5, f6, Q6): ISO 8041's table of the weightings.
WK = (0.4, Q, 100.0, Q, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91)
WD = (0.4, Q, 100.0, Q, 2.0, 2.0, 0.63, None, None, None, None)

results = {"passed": 0, "failed": 0}


def report(ok, text):
    results["passed" if ok else "failed"] += 1
    print(f"{'ok  ' if ok else 'FAIL'} {text}", flush=True)


def weighting(params):
    """W(s) as numerator and denominator polynomials (highest power first)."""
    f1, q1, f2, q2, f3, f4, q4, f5, q5, f6, q6 = params
    w1, w2, w3, w4 = (2 * math.pi * f for f in (f1, f2, f3, f4))
    num, den = [1.0, 0.0, 0.0], [1.0, w1 / q1, w1 * w1]                    # high pass
    num, den = np.polymul(num, [w2 * w2]), np.polymul(den, [1.0, w2 / q2, w2 * w2])  # low pass
    num, den = np.polymul(num, [1 / w3, 1.0]), np.polymul(den, [1 / (w4 * w4), 1 / (q4 * w4), 1.0])
    if f5 is not None:
        w5, w6 = 2 * math.pi * f5, 2 * math.pi * f6
        num, den = np.polymul(num, [1.0, w5 / q5, w5 * w5]), np.polymul(den, [1.0, w6 / q6, w6 * w6])
    return num, den


def magnitude(params, f_hz):
    num, den = weighting(params)
    _, h = signal.freqs(num, den, worN=2 * math.pi * np.asarray(f_hz, dtype=float))
    return np.abs(h)


def weighted_of(window, fs, params):
    """The window's weighted signal: its content taken as periodic, weighted with its phase
    (0 at DC, |W| at an even window's Nyquist bin, where a real signal's spectrum is real)."""
    n = len(window)
    x = np.fft.rfft(window - window.mean())
    f = np.fft.rfftfreq(n, 1 / fs)
    num, den = weighting(params)
    _, h = signal.freqs(num, den, worN=2 * math.pi * f)
    h[0] = 0.0
    if n % 2 == 0:
        h[-1] = abs(h[-1])
    return np.fft.irfft(x * h, n)


def exposure(segments, fs):
    """VDV, MTVV (1 s running r.m.s., started over at each segment), peak and crest factor."""
    a = np.concatenate(segments)
    vdv = float(np.sum(a**4) / fs) ** 0.25
    n = int(round(fs))
    mtvv = None
    for seg in segments:
        if len(seg) < n:
            continue
        sq = np.concatenate([[0.0], np.cumsum(seg**2)])
        running = np.sqrt((sq[n:] - sq[:-n]) / n)
        mtvv = float(running.max()) if mtvv is None else max(mtvv, float(running.max()))
    rms = float(np.sqrt(np.mean(a**2)))
    peak = float(np.max(np.abs(a)))
    return vdv, mtvv, peak, peak / rms


def aw_of(window, fs, params):
    n = len(window)
    x = np.fft.rfft(window - window.mean())
    one_sided = np.full(len(x), 2.0)
    one_sided[0] = 1.0
    if n % 2 == 0:
        one_sided[-1] = 1.0
    power = one_sided * np.abs(x) ** 2 / n**2
    w = magnitude(params, np.fft.rfftfreq(n, 1 / fs))
    return math.sqrt(float(np.sum(w**2 * power)))


def check_log(lqri, rel):
    path = os.path.join(ROOT, rel)
    out = subprocess.run([lqri, "analyze", path, "--measure", "iso2631", "--json"], capture_output=True, text=True)
    if out.returncode != 0:
        report(False, f"{rel}: lqri failed: {out.stderr.strip()}")
        return
    got = json.loads(out.stdout)
    data = np.genfromtxt(path, delimiter=",", names=True)
    t, az = data["time"], data["az"]
    fs, n = got["fs_hz"], got["window_samples"]
    worst, compared = 0.0, 0
    segments, last = [], None
    for w in got["windows"]:
        i = int(np.searchsorted(t, w["t_start_s"] - 0.25 / fs))
        window = az[i:i + n]
        # A window the grid resampled is not the log's samples as they are: not compared.
        if len(window) != n or abs(t[i] - w["t_start_s"]) > 1e-9 or abs(t[i + n - 1] - t[i] - (n - 1) / fs) > 1e-6:
            continue
        want = aw_of(window, fs, WK)
        worst = max(worst, abs(w["aw_mps2"] / want - 1))
        compared += 1
        weighted = weighted_of(window, fs, WK)
        if last is not None and w["window"] == last + 1:
            segments[-1] = np.concatenate([segments[-1], weighted])
        else:
            segments.append(weighted)
        last = w["window"]
    report(compared >= 10 and worst < 1e-9,
           f"{rel}: a_w of {compared} of {len(got['windows'])} windows against scipy, worst relative difference {worst:.2e}")
    if compared == len(got["windows"]):
        vdv, mtvv, peak, crest = exposure(segments, fs)
        c = got["comfort"]
        diff = max(abs(c["vdv_ms175"] / vdv - 1), abs(c["mtvv_mps2"] / mtvv - 1),
                   abs(c["peak_mps2"] / peak - 1), abs(c["crest_factor"] / crest - 1))
        report(diff < 1e-9, f"{rel}: VDV {vdv:.4f} m/s^1.75, MTVV {mtvv:.4f}, peak {peak:.4f} m/s², "
                            f"crest {crest:.2f} against scipy, worst relative difference {diff:.2e}")
    rms = math.sqrt(sum(w["aw_mps2"] ** 2 for w in got["windows"]) / len(got["windows"]))
    report(abs(got["comfort"]["aw_mps2"] / rms - 1) < 1e-12,
           f"{rel}: the log's a_w {got['comfort']['aw_mps2']:.4f} m/s² is the r.m.s. of its windows'")


def check_vector_sum(lqri, rel):
    """`--vector-sum 1.4,1.4,1` over ax, ay, az: each window's total against scipy's
    √((1.4·a_wx)² + (1.4·a_wy)² + a_wz²), Wd on x and y, Wk on z."""
    path = os.path.join(ROOT, rel)
    with open(path) as f:
        header = f.readline().strip().split(",")
    if not {"ax", "ay", "az"} <= set(header):
        print(f"     {rel}: no ax, ay columns: no vector sum to check")
        return
    out = subprocess.run([lqri, "analyze", path, "--measure", "iso2631", "--vector-sum", "1.4,1.4,1",
                          "--signal", "ax,ay,az", "--json"], capture_output=True, text=True)
    if out.returncode != 0:
        report(False, f"{rel}: lqri --vector-sum failed: {out.stderr.strip()}")
        return
    got = json.loads(out.stdout)
    data = np.genfromtxt(path, delimiter=",", names=True)
    t = data["time"]
    fs, n = got["fs_hz"], got["window_samples"]
    worst, compared = 0.0, 0
    for w in got["windows"]:
        i = int(np.searchsorted(t, w["t_start_s"] - 0.25 / fs))
        if i + n > len(t) or abs(t[i] - w["t_start_s"]) > 1e-9 or abs(t[i + n - 1] - t[i] - (n - 1) / fs) > 1e-6:
            continue
        x, y, z = (data[c][i:i + n] for c in ("ax", "ay", "az"))
        want = math.sqrt((1.4 * aw_of(x, fs, WD)) ** 2 + (1.4 * aw_of(y, fs, WD)) ** 2 + aw_of(z, fs, WK) ** 2)
        worst = max(worst, abs(w["aw_mps2"] / want - 1))
        compared += 1
    report(compared >= 10 and worst < 1e-9,
           f"{rel}: the vector sum of {compared} of {len(got['windows'])} windows against scipy, "
           f"worst relative difference {worst:.2e}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lqri", required=True)
    parser.add_argument("logs", nargs="*", help="IMU CSV logs (time, az) [default: the repository's BorealTC excerpts]")
    args = parser.parse_args()
    wd = float(magnitude(WD, [100 / (2 * math.pi)])[0])
    report(abs(wd - 0.1261) < 5e-5, f"scipy's Wd at 100 rad/s is {wd:.5f} (ISO 8041: 0.1261)")
    for rel in args.logs or LOGS:
        check_log(args.lqri, rel)
    for rel in args.logs or LOGS:
        check_vector_sum(args.lqri, rel)
    print(f"iso2631_check: {results['passed']} passed, {results['failed']} failed")
    return 0 if results["failed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
