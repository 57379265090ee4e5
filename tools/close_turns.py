#!/usr/bin/env python3
"""Splits the turning rate of walkers close to a neighbour into persistent and passing pairs.

A diagnostic for the `turn_deg_nn_lt_0.5` band of `bench stats` (issue: close-range jitter):
is the synthetic walkers' extra turning at < 0.5 m from their nearest neighbour that of
companions walking side by side, or that of strangers passing close? Same rules as `bench
stats` (src/data/stats.rs): a turn is the angle between the two steps around a sample, taken
only where both steps are at least 0.5 m/s; the band is that of the sample's nearest neighbour
in the same frame. A close sample is "persistent" when its nearest neighbour is the same person
at the 5 recorded steps before and after it (both present), else "passing".

Usage, from the repository root (standard library only; each file is one recording of
`frame ped x y` rows, as every dataset here is written):
    python3 tools/close_turns.py LABEL DT_S FILE [FILE ...]
    python3 tools/close_turns.py univ 0.4 datasets/eth_ucy/raw/students001.txt datasets/eth_ucy/raw/students003.txt
    python3 tools/close_turns.py univ_like 0.4 datasets/synthetic/univ_like/splits/univ_like/test/univ_like.txt
"""

import collections
import math
import statistics
import sys

BAND_M = 0.5
MIN_SPEED_M_S = 0.5
HOLD_STEPS = 5


def load(path):
    frames = collections.defaultdict(dict)
    with open(path) as f:
        for line in f:
            t = line.split()
            if len(t) >= 4:
                frames[float(t[0])][float(t[1])] = (float(t[2]), float(t[3]))
    return frames


def nearest(frames):
    out = {}
    for f, people in frames.items():
        for i, (x, y) in people.items():
            best = (math.inf, None)
            for j, (u, v) in people.items():
                if j != i:
                    best = min(best, (math.hypot(x - u, y - v), j), key=lambda b: b[0])
            out[(f, i)] = best
    return out


def close_turns(frames, dt):
    fs = sorted(frames)
    step = min(b - a for a, b in zip(fs, fs[1:]))
    nn = nearest(frames)
    persistent, passing = [], []
    for f in fs:
        for i, b in frames[f].items():
            a = frames.get(f - step, {}).get(i)
            c = frames.get(f + step, {}).get(i)
            if a is None or c is None:
                continue
            d1 = (b[0] - a[0], b[1] - a[1])
            d2 = (c[0] - b[0], c[1] - b[1])
            if math.hypot(*d1) / dt < MIN_SPEED_M_S or math.hypot(*d2) / dt < MIN_SPEED_M_S:
                continue
            dist, j = nn[(f, i)]
            if dist >= BAND_M:
                continue
            cross = d1[0] * d2[1] - d1[1] * d2[0]
            turn = abs(math.degrees(math.atan2(cross, d1[0] * d2[0] + d1[1] * d2[1])))
            held = all(
                nn.get((f + k * step, i), (0, None))[1] == j
                for k in range(-HOLD_STEPS, HOLD_STEPS + 1)
            )
            (persistent if held else passing).append(turn)
    return persistent, passing


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    label, dt = sys.argv[1], float(sys.argv[2])
    persistent, passing = [], []
    for path in sys.argv[3:]:
        p, q = close_turns(load(path), dt)
        persistent += p
        passing += q
    med = lambda v: statistics.median(v) if v else float("nan")
    n = len(persistent) + len(passing)
    print(
        f"{label}: {n} walking samples within {BAND_M} m of their nearest neighbour, "
        f"median turn {med(persistent + passing):.2f} deg/step; "
        f"persistent pairs {len(persistent)} ({100 * len(persistent) / max(1, n):.0f} %), "
        f"median {med(persistent):.2f}; passing {len(passing)}, median {med(passing):.2f}"
    )


if __name__ == "__main__":
    main()
