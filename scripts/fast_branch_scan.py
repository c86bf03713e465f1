#!/usr/bin/env python3
"""The scale-free law with its fast way down, on exact power-law ground r = r0·(V/v*)^s'.

A direct transcription of the law (docs/REGULATOR.md, "With the fast way down"; the fast way
down fires on two windows in a row beyond 2·r0 whose mean is beyond the ground's own scatter,
crates/core/src/regulator/scatter.rs, or on one beyond 8·r0): for each
ground slope s', 200 start speeds spread log-evenly over [0.06, 4.9] m/s with v* = 0.8 m/s,
the robot at the limit every window. It prints how many starts end in a limit cycle and the
most windows a settling start needs to stay within 1 % of v*. The law's start gains (its n-th
window at least 1/(n+1)) are in; `--without-start-gains` leaves them out. Standard library
only.
"""

import math

G, S, V_MIN, V_LIM, V_STAR = 0.25, 2.0, 0.05, 5.0, 0.8
RATIO_RANGE, FAST_DOWN_RATIO, FAST_DOWN_CAP, FAST_DOWN_SIGMAS = 1e3, 2.0, 8.0, 2.0
SCATTER_WINDOWS, MAD_TO_SIGMA = 9, 0.6744897501960817 * math.sqrt(2)


def scatter(recent: list[float]) -> float:
    """The median absolute difference of the last windows' ln(r/r0), as a standard deviation."""
    if len(recent) < 4:
        return 0.0
    d = sorted(abs(b - a) for a, b in zip(recent, recent[1:]))
    n = len(d)
    return 0.5 * (d[n // 2] + d[(n - 1) // 2]) / MAD_TO_SIGMA


def trajectory(slope_ground: float, v0: float, windows: int = 2000, start_gains: bool = True) -> list[float]:
    ln_v, out, recent = math.log(v0), [], []
    for n in range(windows):
        ratio = (math.exp(ln_v) / V_STAR) ** slope_ground
        ratio = min(max(ratio, 1.0 / RATIO_RANGE), RATIO_RANGE)
        y, sigma, cap = math.log(ratio), scatter(recent), math.log(FAST_DOWN_CAP)
        pair = min(math.log(FAST_DOWN_RATIO) + FAST_DOWN_SIGMAS * sigma / math.sqrt(2), cap)
        beyond = math.log(FAST_DOWN_RATIO)
        fast = y > cap or (y > beyond and recent and recent[-1] > beyond and 0.5 * (y + recent[-1]) > pair)
        recent = (recent + [y])[-SCATTER_WINDOWS:]
        # The start's gains: the n-th window moves at least 1/(n+1) of the way.
        first = 1.0 / (n + 1) if start_gains else 0.0
        gain = max(G, 1.0) if fast else max(G, first)
        ln_v = min(max(ln_v - (gain / S) * y, math.log(V_MIN)), math.log(V_LIM))
        out.append(math.exp(ln_v))
    return out


def main() -> None:
    import sys

    start_gains = "--without-start-gains" not in sys.argv
    starts = [math.exp(math.log(0.06) + i * (math.log(4.9) - math.log(0.06)) / 199) for i in range(200)]
    for slope_ground in [2, 5.5, 8, 9, 9.5, 10, 10.1, 10.5, 11, 12, 14, 15, 15.5, 15.9, 16.5, 17]:
        cycling, slowest = 0, 0
        for v0 in starts:
            v = trajectory(slope_ground, v0, start_gains=start_gains)
            tail = v[-200:]
            last_off = max((i + 1 for i, x in enumerate(v) if abs(x / V_STAR - 1) >= 0.01), default=0)
            if max(tail) / min(tail) > 1 + 1e-6 or last_off >= len(v) - 10:
                cycling += 1
            else:
                slowest = max(slowest, last_off)
        print(f"s' = {slope_ground:5}: {cycling:3} of 200 starts cycle; the slowest settles in {slowest} windows")


if __name__ == "__main__":
    main()
