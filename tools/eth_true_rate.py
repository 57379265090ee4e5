#!/usr/bin/env python3
"""Writes datasets/eth_true_rate/: the ETH recording at its true rate, from the EWAP obsmat.

The benchmark's biwi_eth.txt (Social-GAN) is the obsmat resampled to every 10 video frames and
read at 0.4 s per step, so it plays about 5/3 too fast (card caveat C1). The obsmat itself
samples every 6 frames of a 15 fps video, i.e. every 0.4 s ("annotation done at 2.5 fps",
maps/eth/info.txt). This keeps those samples as they are: frame step 6, dt 0.4 s, positions
(pos_x, pos_y) in the same world frame as biwi_eth.txt (which the SGAN file was interpolated
from), so the eth obstacles apply unchanged.

Run from the repository root: python3 tools/eth_true_rate.py
It reads datasets/eth_true_rate/source/obsmat.txt (the project's copy of OpenTraj
datasets/ETH/seq_eth/obsmat.txt) and datasets/eth_ucy/obstacles/eth.json, and rewrites the
rest. Standard library only; the output is the same bytes every run.
"""

import collections
import hashlib
import json
import os
import shutil

ROOT = os.path.join("datasets", "eth_true_rate")
SOURCE = os.path.join(ROOT, "source", "obsmat.txt")
OBSMAT_BLOB_SHA1 = "8939a150003affebc28aba84b195a7f483d2ae61"
NAME = "biwi_eth_true_rate"
FRAME_STEP = 6
DT_S = 0.4


def git_blob_sha1(data):
    return hashlib.sha1(b"blob %d\0" % len(data) + data).hexdigest()


def main():
    raw = open(SOURCE, "rb").read()
    blob = git_blob_sha1(raw)
    if blob != OBSMAT_BLOB_SHA1:
        raise SystemExit(f"{SOURCE}: git blob sha1 {blob}, expected {OBSMAT_BLOB_SHA1}")
    rows = []
    for n, line in enumerate(raw.decode().splitlines(), 1):
        v = line.split()
        if not v:
            continue
        if len(v) != 8:
            raise SystemExit(f"{SOURCE}: line {n}: {len(v)} columns, expected 8")
        frame, ped = round(float(v[0])), round(float(v[1]))
        rows.append((frame, ped, float(v[2]), float(v[4])))
    rows.sort()
    tracks = collections.defaultdict(list)
    for f, p, _, _ in rows:
        tracks[p].append(f)
    for p, fs in tracks.items():
        for a, b in zip(fs, fs[1:]):
            if (b - a) % FRAME_STEP:
                raise SystemExit(f"pedestrian {p}: frames {a} -> {b} off the {FRAME_STEP}-frame step")
    text = "".join(f"{f}\t{p}\t{x:.4f}\t{y:.4f}\n" for f, p, x, y in rows)
    split_dir = os.path.join(ROOT, "splits", "eth", "test")
    os.makedirs(split_dir, exist_ok=True)
    out = os.path.join(split_dir, NAME + ".txt")
    with open(out, "w", newline="\n") as fh:
        fh.write(text)
    os.makedirs(os.path.join(ROOT, "obstacles"), exist_ok=True)
    shutil.copyfile(
        os.path.join("datasets", "eth_ucy", "obstacles", "eth.json"),
        os.path.join(ROOT, "obstacles", "eth.json"),
    )
    frames = sorted({r[0] for r in rows})
    card = {
        "name": "eth_true_rate",
        "description": (
            "The ETH main-building entrance recording (EWAP, Pellegrini et al. 2009) at its true "
            "rate: the original obsmat samples (every 6 video frames of 15 fps = 0.4 s), not the "
            "Social-GAN resampling that the benchmark's eth scene uses (every 10 frames read as "
            "0.4 s, about 5/3 too fast; caveat C1). For comparisons (crowd statistics, a "
            "time-correct eth); the benchmark's eth in eth_ucy stays as it is. Test part only: "
            "the one recording."
        ),
        "format": {
            "columns": "frame_id ped_id x y",
            "separator": "tab",
            "frame_step": FRAME_STEP,
            "dt_s": DT_S,
            "units": "metres",
            "ids": "whole numbers: the obsmat frame and pedestrian ids",
        },
        "scenes": {
            "eth": {
                "camera": "eth",
                "test": [NAME],
                "description": "ETH main building entrance (ETH-univ), 640x480 camera, time-correct",
                "axes": "the obsmat frame (pos_x, pos_y), the same world frame as eth_ucy's biwi_eth.txt",
                "caveats": [
                    "Same people and world frame as eth_ucy's biwi_eth (360 pedestrians), sampled every 6 frames instead of resampled to every 10.",
                    "Positions written to 0.1 mm (the obsmat has 7 significant digits); biwi_eth.txt rounds to 1 cm.",
                    "No train/val parts: use it for statistics and as an extra test set, not in the leave-one-scene-out protocol.",
                ],
            }
        },
        "cameras": {
            "eth": {
                "obstacles": "obstacles/eth.json",
                "obstacle_source": "copied from eth_ucy/obstacles/eth.json (same world frame)",
            }
        },
        "recordings": {
            NAME: {
                "camera": "eth",
                "file": f"splits/eth/test/{NAME}.txt",
                "rows": len(rows),
                "pedestrians": len(tracks),
                "frames": len(frames),
                "frame_range": [frames[0], frames[-1]],
                "sha256": hashlib.sha256(text.encode()).hexdigest(),
                "source": {
                    "file": "source/obsmat.txt",
                    "repository": "crowdbotp/OpenTraj",
                    "path": "datasets/ETH/seq_eth/obsmat.txt",
                    "commit": "97ec1d5e1b579f26febeaa9083705952deac338a",
                    "git_blob_sha1": OBSMAT_BLOB_SHA1,
                    "columns": "frame ped pos_x pos_z pos_y v_x v_z v_y (z unused)",
                    "conversion": "tools/eth_true_rate.py: frame, ped, pos_x, pos_y of every row, sorted by (frame, ped); nothing interpolated or dropped",
                },
            }
        },
        "provenance": {"generator": "tools/eth_true_rate.py"},
        "licence": {
            "eth": "No licence information is available with the EWAP dataset (OpenTraj README); contact stefpell@vision.ee.ethz.ch.",
            "opentraj": "OpenTraj is MIT (c) 2020-2021 Javad Amirian and contributors; the data keeps the ETH terms.",
        },
        "citation": [
            "S. Pellegrini, A. Ess, K. Schindler, L. Van Gool. You'll never walk alone: Modeling social behavior for multi-target tracking. ICCV 2009.",
            "J. Amirian et al. OpenTraj: Assessing prediction complexity in human trajectories datasets. ACCV 2020.",
        ],
    }
    with open(os.path.join(ROOT, "dataset.json"), "w", newline="\n") as fh:
        fh.write(json.dumps(card, indent=2, ensure_ascii=False) + "\n")
    print(f"{out}: {len(rows)} rows, {len(tracks)} pedestrians, frames {frames[0]}..{frames[-1]}")


if __name__ == "__main__":
    main()
