"""Imitates REF.pcd's relation with TEST.pcd's objects: python3 imitate.py REF.pcd TEST.pcd [OUTDIR]"""
import json, sys
from pathlib import Path

import spatialrel

reference, test = spatialrel.load_scene(sys.argv[1]), spatialrel.load_scene(sys.argv[2])
out = Path(sys.argv[3] if len(sys.argv) > 3 else "imitation-output")
summary = spatialrel.imitate(spatialrel.Model.load(), reference, test)
print(summary.brief_report())
for obj, motion in zip(summary.result.objects, summary.motions):
    print(f"{obj.name}: rotate by q (w, x, y, z) = {motion.quaternion.round(4)}, then move by {motion.translation.round(4)}")
out.mkdir(parents=True, exist_ok=True)
spatialrel.save_scene(out / "result.pcd", summary.result)
timeline = [{"distance": d, "poses": [p.matrix.tolist() for p in poses]}
            for d, poses in zip(summary.distances.tolist(), summary.trajectory)]
(out / "timeline.json").write_text(json.dumps({
    "final_distance": summary.final_distance,
    "final_poses": [p.matrix.tolist() for p in summary.final_poses],
    "motions": [m.matrix.tolist() for m in summary.motions],
    "timeline": timeline}, indent=1))
print(f"wrote {out / 'result.pcd'} and {out / 'timeline.json'}")
