#!/usr/bin/env python3
"""Which obstacles a model's predictions touch, for the obstacle-critical agents and the rest.

A diagnostic for the obstacle-collision figures of `bench table`: every evaluated agent whose
predicted path (the last observed position, then the 12 predicted ones, joined by straight
steps) comes within the body radius (0.2 m) of an obstacle is a hit, as the table counts it
(a swept disc; here by segment distances, so a figure can differ from parry2d's by an agent
whose path grazes an outline). An agent is obstacle-critical when its constant-velocity
continuation (the last observed step repeated) touches one while its ground-truth future does
not. It prints, for the critical agents and for the others, how many the prediction hits and
which obstacles, and how far the truth and the prediction travel in the 12 steps. Kinds: wall
(an open chain), shop_entrance (its walls, the door gap left open), lamp_post and tree (discs),
bench (a rotated rectangle), building and car (polygons).

The predictions are the Trajnet++ files of `bench eval --predictions DIR`. Usage, from the
repository root (standard library only):
    bench eval --checkpoint RUN [--checkpoint RUN ...] --scene eth --predictions out/pred
    python3 tools/obstacle_hits.py out/pred/ground_truth/eth/biwi_eth.ndjson \
        out/pred/MODEL/eth/biwi_eth.ndjson datasets/eth_ucy/obstacles/eth.json [RADIUS_M]
RADIUS_M is the body radius (default 0.2, `bench eval --body-radius-m`'s default).
"""

import collections
import json
import math
import sys

RADIUS_M = 0.2
OBS, PRED = 8, 12


def point_segment(p, a, b):
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    # A standing walker's step is a point.
    t = 0.0 if length2 == 0 else ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2
    t = max(0.0, min(1.0, t))
    return math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)


def segments_cross(p, q, a, b):
    def side(o, u, v):
        return (u[0] - o[0]) * (v[1] - o[1]) - (u[1] - o[1]) * (v[0] - o[0])

    return side(p, q, a) * side(p, q, b) < 0 and side(a, b, p) * side(a, b, q) < 0


def segment_distance(p, q, a, b):
    if segments_cross(p, q, a, b):
        return 0.0
    return min(
        point_segment(p, a, b),
        point_segment(q, a, b),
        point_segment(a, p, q),
        point_segment(b, p, q),
    )


def inside(p, polygon):
    crossings = 0
    for a, b in zip(polygon, polygon[1:] + polygon[:1]):
        if (a[1] > p[1]) != (b[1] > p[1]):
            x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
            crossings += x > p[0]
    return crossings % 2 == 1


def rectangle(center, size, angle_deg):
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    hx, hy = size[0] / 2, size[1] / 2
    return [
        (center[0] + c * x - s * y, center[1] + s * x + c * y)
        for x, y in [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
    ]


def door_walls(points, door_at, width):
    """The walls of a shop front: its chain with the gap of `width` m centred `door_at` m along it."""
    chains, current, walked = [], [tuple(points[0])], 0.0
    lo, hi = door_at - width / 2, door_at + width / 2
    for a, b in zip(points, points[1:]):
        length = math.dist(a, b)
        at = lambda t: (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)
        if walked < lo < walked + length:
            current.append(at((lo - walked) / length))
            chains.append(current)
            current = []
        if walked < hi < walked + length:
            current = [at((hi - walked) / length)]
        if current and not (lo <= walked + length <= hi):
            current.append(tuple(b))
        walked += length
    if len(current) > 1:
        chains.append(current)
    return chains


def load_obstacles(path):
    """(label, kind, chains, polygon, disc) per obstacle: chains of points to keep the disc
    from, a polygon whose inside is a hit too, or a disc (centre, radius)."""
    shapes = []
    for o in json.load(open(path))["obstacles"]:
        kind, label = o["kind"], o.get("label", o["kind"])
        if kind == "wall":
            shapes.append((label, [[tuple(p) for p in o["points"]]], None, None))
        elif kind == "shop_entrance":
            chains = door_walls(o["points"], o["door_at_m"], o["door_width_m"])
            shapes.append((label, chains, None, None))
        elif kind in ("lamp_post", "tree"):
            shapes.append((label, [], None, (tuple(o["center"]), o["radius_m"])))
        elif kind == "bench":
            poly = rectangle(o["center"], o["size_m"], o.get("angle_deg", 0.0))
            shapes.append((label, [poly + poly[:1]], poly, None))
        elif kind in ("building", "car"):
            poly = [tuple(p) for p in o["points"]]
            shapes.append((label, [poly + poly[:1]], poly, None))
        else:
            sys.exit(f"{path}: obstacle {label!r} is a {kind}; expected one of the kinds above")
    return shapes


def touched(path, shapes):
    hit = set()
    steps = list(zip(path, path[1:]))
    for label, chains, polygon, disc in shapes:
        if disc is not None:
            centre, r = disc
            if any(point_segment(centre, p, q) < RADIUS_M + r for p, q in steps):
                hit.add(label)
            continue
        near = any(
            segment_distance(p, q, a, b) < RADIUS_M
            for chain in chains
            for a, b in zip(chain, chain[1:])
            for p, q in steps
        )
        if near or (polygon is not None and any(inside(p, polygon) for p in path)):
            hit.add(label)
    return hit


def load_ndjson(path):
    scenes, tracks, predicted = [], collections.defaultdict(dict), collections.defaultdict(dict)
    for line in open(path):
        row = json.loads(line)
        if "scene" in row:
            scenes.append(row["scene"])
            continue
        t = row["track"]
        if "prediction_number" in t:
            predicted[t["scene_id"]][(t["p"], t["f"])] = (t["x"], t["y"])
        else:
            tracks[t["p"]][t["f"]] = (t["x"], t["y"])
    return scenes, tracks, predicted


def report(name, rows):
    hits = [r for r in rows if r["hit"]]
    people = {r["person"] for r in rows}
    print(f"{name}: {len(rows)} agents ({len(people)} people), the prediction hits {len(hits)}")
    for label, n in collections.Counter(", ".join(sorted(r["hit"])) for r in hits).most_common():
        print(f"  {label}: {n}")
    if rows:
        mean = lambda xs: sum(xs) / len(xs)
        print(
            f"  distance from the last observed position after {PRED} steps, mean: "
            f"truth {mean([r['truth_m'] for r in rows]):.2f} m, "
            f"prediction {mean([r['pred_m'] for r in rows]):.2f} m"
        )


def main(truth_file, model_file, obstacles_file):
    shapes = load_obstacles(obstacles_file)
    _, tracks, _ = load_ndjson(truth_file)
    scenes, _, predicted = load_ndjson(model_file)
    critical, others = [], []
    for s in scenes:
        step = (s["e"] - s["s"]) // (OBS + PRED - 1)
        frames = list(range(s["s"], s["e"] + 1, step))
        track = tracks[s["p"]]
        observed = [track[f] for f in frames[:OBS]]
        truth = [track[f] for f in frames[OBS:]]
        pred = [predicted[s["id"]][(s["p"], f)] for f in frames[OBS:]]
        last = observed[-1]
        v = (last[0] - observed[-2][0], last[1] - observed[-2][1])
        cv = [(last[0] + v[0] * (k + 1), last[1] + v[1] * (k + 1)) for k in range(PRED)]
        row = {
            "person": s["p"],
            "hit": touched([last] + pred, shapes),
            "truth_m": math.dist(last, truth[-1]),
            "pred_m": math.dist(last, pred[-1]),
        }
        is_critical = touched([last] + cv, shapes) and not touched([last] + truth, shapes)
        (critical if is_critical else others).append(row)
    report("obstacle-critical agents", critical)
    report("the other agents", others)


if __name__ == "__main__":
    if len(sys.argv) not in (4, 5):
        sys.exit(__doc__)
    if len(sys.argv) == 5:
        RADIUS_M = float(sys.argv[4])
    main(*sys.argv[1:4])
