"""Writes the built-in recorded ground of `lqri experiment replay`: from a BorealTC folder (one
sub-folder per terrain, runs as imu_XX.csv and pro_XX.csv), the stretches of each run where the
Husky drives straight, as two files per run: `TERRAIN_XX_imu.csv` (time,ax,ay,az: the vector sum
needs the horizontal axes too) and `TERRAIN_XX_pro.csv` (time,velL,velR: the wheel speeds), rows
copied from the source in order, the accelerations rounded to 1e-6 m/s² (below the resolution of
the IMU's float32 samples at 1 g).

Which windows are steady is decided by lqri itself when it reads them; this only leaves out what
no steady window can be in: turning in place and standing. The run is cut into 1 s windows from
its first stamp (the grid lqri lays), and a window is kept whole when it or a neighbour is
straight driving by a looser rule than lqri's (every wheel row in it under 0.15 rad/s of yaw and
over 0.1 m/s): what lqri keeps is inside, on the same grid.

Usage: python3 scripts/replay_excerpt.py BOREALTC_FOLDER OUT_FOLDER
"""
import csv
import os
import sys

TRACK_M = 0.555  # BorealTC's Husky (crates/logs/src/speed.rs)
MARGIN_S = 1.5
WINDOW_S = 1.0
MAX_YAW_RADPS = 0.15
MIN_SPEED_MPS = 0.1


def rows(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        return header, [[float(x) for x in row] for row in r]


def straight_windows(imu_t, pro):
    """Per 1 s window from the first stamp: whether every wheel row in it is straight and moving."""
    t0 = imu_t[0]
    count = int((imu_t[-1] - t0) // WINDOW_S) + 1
    ok = [None] * count
    for t, vl, vr in ((r[0], r[3], r[4]) for r in pro):
        k = int((t - t0) // WINDOW_S)
        if 0 <= k < count:
            good = abs((vr - vl) / TRACK_M) <= MAX_YAW_RADPS and (vl + vr) / 2 >= MIN_SPEED_MPS
            ok[k] = good if ok[k] is None else (ok[k] and good)
    return [bool(x) for x in ok]


def main():
    src, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    for terrain in sorted(os.listdir(src)):
        folder = os.path.join(src, terrain)
        if not os.path.isdir(folder):
            continue
        for name in sorted(os.listdir(folder)):
            if not name.startswith("imu_"):
                continue
            run = name[4:-4]
            ih, imu = rows(os.path.join(folder, name))
            ph, pro = rows(os.path.join(folder, f"pro_{run}.csv"))
            axes = [ih.index(c) for c in ("ax", "ay", "az")]
            t0 = imu[0][0]
            good = straight_windows([r[0] for r in imu], pro)
            near = [any(good[max(0, k - 1):k + 2]) for k in range(len(good))]
            keep = [(row[0], [row[c] for c in axes]) for row in imu if near[int((row[0] - t0) // WINDOW_S)]]
            if not keep:
                continue
            lo, hi = keep[0][0] - MARGIN_S, keep[-1][0] + MARGIN_S
            stem = os.path.join(out, f"{terrain}_{run}")
            with open(f"{stem}_imu.csv", "w") as f:
                f.write("time,ax,ay,az\n")
                for t, a in keep:
                    f.write(f"{t!r}," + ",".join(f"{x:.6f}" for x in a) + "\n")
            with open(f"{stem}_pro.csv", "w") as f:
                f.write("time,velL,velR\n")
                cols = [ph.index(c) for c in ("time", "velL", "velR")]
                for row in pro:
                    if lo <= row[0] <= hi:
                        f.write(",".join(repr(row[c]) for c in cols) + "\n")
            print(f"{terrain} {run}: {len(keep)} IMU rows of {len(imu)}")


if __name__ == "__main__":
    main()
