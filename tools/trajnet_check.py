"""Cross-check `bench eval` against Trajnet++'s own reader and collision function.

Usage (not part of the test suite; needs Python):
    pip install trajnetplusplustools scipy pykalman pysparkling
    cargo run --release -- eval --model cvm --scene hotel --predictions pred --json hotel.json
    python3 tools/trajnet_check.py pred/ground_truth/hotel/biwi_hotel.ndjson pred/cvm/hotel/biwi_hotel.ndjson

Prints ADE, FDE, Col-I and Col-II computed with trajnetplusplustools.Reader and
trajnetplusplustools.metrics.collision, to compare with the row in hotel.json. Neighbours for
Col-II are the scene's other tracks except those first seen after the observed part.
"""
import sys, json, numpy as np
from trajnetplusplustools.reader import Reader
from trajnetplusplustools import metrics
gt_file, pr_file = sys.argv[1], sys.argv[2]
gt = Reader(gt_file, scene_type='paths')
scenes = list(gt.scenes())
# predictions: scene_id -> ped -> list of TrackRow
from collections import defaultdict
pred = defaultdict(lambda: defaultdict(list))
from trajnetplusplustools.data import TrackRow
for line in open(pr_file):
    r = json.loads(line)
    if 'track' in r:
        t = r['track']
        pred[t['scene_id']][t['p']].append(TrackRow(t['f'], t['p'], t['x'], t['y'], t['prediction_number'], t['scene_id']))
obs=8; n=0; ade=fde=0; c1=c2=0
for sid, paths in scenes:
    primary = paths[0]
    # neighbours: drop those first appearing after the observed part
    obs_frames = set(r.frame for r in primary[:obs])
    neigh = [p for p in paths[1:] if any(r.frame in obs_frames for r in p)]
    pp = pred[sid][primary[0].pedestrian]
    fut = primary[obs:]
    ade += np.mean([np.hypot(a.x-b.x, a.y-b.y) for a,b in zip(pp, fut)]); fde += np.hypot(pp[-1].x-fut[-1].x, pp[-1].y-fut[-1].y)
    if any(metrics.collision(pp, nb) for nb in neigh): c2 += 1
    others = [v for k,v in pred[sid].items() if k != primary[0].pedestrian]
    if any(metrics.collision(pp, o) for o in others): c1 += 1
    n += 1
print(f'scenes {n} ADE {ade/n:.6f} FDE {fde/n:.6f} Col-I {100*c1/n:.4f} Col-II {100*c2/n:.4f}')
