#!/usr/bin/env python3
"""Which walls a model's predictions cross for the obstacle-critical agents of a scene.

A diagnostic for the obstacle-collision figures of `bench table` on a scene whose obstacles are
walls (eth): for every evaluated agent whose constant-velocity continuation touches a wall
while its ground-truth future does not (the table's obstacle-critical rule: the last observed
step repeated, a swept disc of radius 0.2 m), it says whether the model's prediction touches
one, which, and how far the truth and the prediction travel in the 12 predicted steps. Walls
only (polylines, `"kind": "wall"`); a file with other kinds is refused, since the swept-disc
test here is the segment-distance one.

The predictions are the Trajnet++ files of `bench eval --predictions DIR`. Usage, from the
repository root (standard library only):
    bench eval --checkpoint RUN [--checkpoint RUN ...] --scene eth --predictions out/pred
    python3 tools/wall_hits.py out/pred/ground_truth/eth/biwi_eth.ndjson \
        out/pred/MODEL/eth/biwi_eth.ndjson datasets/eth_ucy/obstacles/eth.json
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


def walls_touched(path, walls):
    touched = set()
    for label, points in walls.items():
        for a, b in zip(points, points[1:]):
            if any(segment_distance(p, q, a, b) < RADIUS_M for p, q in zip(path, path[1:])):
                touched.add(label)
    return touched


def load_walls(path):
    doc = json.load(open(path))
    walls = {}
    for o in doc["obstacles"]:
        if o["kind"] != "wall":
            sys.exit(f"{path}: obstacle {o.get('label')!r} is a {o['kind']}; expected walls only")
        walls[o["label"]] = [tuple(p) for p in o["points"]]
    return walls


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


def main(truth_file, model_file, obstacles_file):
    walls = load_walls(obstacles_file)
    _, tracks, _ = load_ndjson(truth_file)
    scenes, _, predicted = load_ndjson(model_file)
    hit_by = collections.Counter()
    critical, hit, people = 0, 0, set()
    travel_truth, travel_pred = [], []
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
        if not walls_touched([last] + cv, walls) or walls_touched([last] + truth, walls):
            continue
        critical += 1
        people.add(s["p"])
        touched = walls_touched([last] + pred, walls)
        if touched:
            hit += 1
            hit_by[", ".join(sorted(touched))] += 1
        travel_truth.append(math.dist(last, truth[-1]))
        travel_pred.append(math.dist(last, pred[-1]))
    print(f"obstacle-critical agents: {critical} ({len(people)} people)")
    print(f"the prediction touches a wall: {hit} ({100.0 * hit / max(critical, 1):.1f} %)")
    for label, n in hit_by.most_common():
        print(f"  {label}: {n}")
    if critical:
        mean = lambda xs: sum(xs) / len(xs)
        print(
            f"distance from the last observed position after {PRED} steps, mean: "
            f"truth {mean(travel_truth):.2f} m, prediction {mean(travel_pred):.2f} m"
        )


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
