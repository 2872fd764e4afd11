"""The Python bindings' overhead next to the C++ library on the same work:

  embed    Model.embed of 64 scenes (projection with the model's settings +
           the network), against Projector::project_batch + Network::embed;
  imitate  spatialrel.imitate with the default options, against
           spatialrel::imitate.

The C++ side is bench/python_overhead_bench.cpp (built as
<build>/python/spatialrel_python_overhead_bench with the Python package). The
scenes are the demo's (scripts/demo.sh): a can in a bowl imitated by a tray and
a box side by side, composed here from data/objects and written to a
temporary folder that both sides read. Rounds alternate between the two sides
(a fresh C++ process, then the same number of calls in this process) so that
a change of the machine's load hits both; the first call of each round is a
warm-up and not counted. Prints the medians, the minima and the overheads
(also the median over the rounds of each round's ratio, which a slow change
of the load affects least); docs/results/python.md has the figures.

    PYTHONPATH=build/python python3 bench/python_overhead.py --build build [--rounds 3 --repeats 5]
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--build", default="build", help="the CMake build folder (default: build)")
parser.add_argument("--rounds", type=int, default=3)
parser.add_argument("--repeats", type=int, default=5, help="counted calls per round and side")
parser.add_argument("--threads", type=int, default=2, help="OpenMP threads of both sides")
parser.add_argument("--only", choices=["embed", "imitate", "both"], default="both")
parser.add_argument("--tiny", action="store_true", help="only the fixed cost of a call (with --threads 1)")
args = parser.parse_args()

# OpenMP reads this when the library is loaded: before the import.
os.environ["OMP_NUM_THREADS"] = str(args.threads)
import spatialrel  # noqa: E402

root = Path(__file__).resolve().parents[1]
objects = root / "data" / "objects"
program = Path(args.build) / "python" / "spatialrel_python_overhead_bench"
if not program.is_file():
    sys.exit(f"{program}: not built (cmake --build {args.build} --target spatialrel_python_overhead_bench)")


def bottom(path, **options):
    return spatialrel.load_object(path, origin="bounding_box_bottom", **options)


workdir = Path(tempfile.mkdtemp(prefix="spatialrel-bench-"))
reference_path, test_path = workdir / "can_in_bowl.pcd", workdir / "tray_and_box.pcd"
spatialrel.save_scene(reference_path, spatialrel.Scene(
    bottom(objects / "bowl.obj", point_spacing=0.001), bottom(objects / "can.obj", point_spacing=0.001),
    poses=[spatialrel.Pose(), spatialrel.Pose(translation=[0.01, 0, 0.006])]))
spatialrel.save_scene(test_path, spatialrel.Scene(
    bottom(objects / "real" / "mesh" / "tray.obj", point_spacing=0.002, fit_to_size=0.3),
    bottom(objects / "box.obj", point_spacing=0.002),
    poses=[spatialrel.Pose(), spatialrel.Pose(translation=[0.25, 0, 0])]))

model = spatialrel.Model.load()
reference, test = spatialrel.load_scene(reference_path), spatialrel.load_scene(test_path)


def tiny_costs():
    cpp_out = subprocess.run([str(program), model.path, str(reference_path), str(test_path), "1", "1", "tiny"],
                             capture_output=True, text=True, check=True).stdout.split()
    cpp = {cpp_out[0]: float(cpp_out[1]), cpp_out[3]: float(cpp_out[4])}
    corners = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float32)
    tiny = spatialrel.Scene(corners, corners, poses=[spatialrel.Pose(), spatialrel.Pose(translation=[2, 0, 0])])
    batch = [tiny] * 64
    batch_s, single_s = [], []
    for _ in range(2000):
        start = time.perf_counter()
        projector = spatialrel.Projector(resolution=8)
        projector.project_images(batch)
        batch_s.append(time.perf_counter() - start)
        start = time.perf_counter()
        projector.project(tiny)
        single_s.append(time.perf_counter() - start)
    print("\nthe fixed cost of a call (one OpenMP thread, medians of 2000 calls):")
    print("| call | C++ us | Python us | difference us |")
    print("|---|---|---|---|")
    for name, key, values in (("Projector + project_images of 64 scenes of 8 points, 8 px", "tiny_batch", batch_s),
                              ("Projector.project of one, with its tape", "tiny_single", single_s)):
        p = statistics.median(values)
        print(f"| {name} | {1e6 * cpp[key]:.1f} | {1e6 * p:.1f} | {1e6 * (p - cpp[key]):+.1f} |")


if args.tiny:
    tiny_costs()
    for path in (reference_path, test_path):
        path.unlink()
    workdir.rmdir()
    sys.exit(0)
scenes = [reference if k % 2 == 0 else test for k in range(64)]


def cpp_round(what):
    out = subprocess.run([str(program), model.path, str(reference_path), str(test_path),
                          str(args.repeats + 1), str(args.threads), what],
                         capture_output=True, text=True, check=True).stdout
    times = {"embed": [], "imitate": []}
    distances = []
    for line in out.splitlines():
        kind, seconds, value = line.split()
        times[kind].append(float(seconds))
        if kind == "imitate":
            distances.append(float(value))
    return {k: v[1:] for k, v in times.items()}, distances


def python_round(what):
    times = {"embed": [], "imitate": []}
    distances = []
    for _ in range(args.repeats + 1):
        if what in ("embed", "both"):
            start = time.perf_counter()
            model.embed(scenes)
            times["embed"].append(time.perf_counter() - start)
        if what in ("imitate", "both"):
            start = time.perf_counter()
            summary = spatialrel.imitate(model, reference, test, threads=args.threads)
            times["imitate"].append(time.perf_counter() - start)
            distances.append(summary.final_distance)
    return {k: v[1:] for k, v in times.items()}, distances


cpp = {"embed": [], "imitate": []}
py = {"embed": [], "imitate": []}
ratios = {"embed": [], "imitate": []}  # per round: Python median / C++ median
for r in range(args.rounds):
    c, c_distances = cpp_round(args.only)
    p, p_distances = python_round(args.only)
    if c_distances and p_distances and set(c_distances) != set(p_distances):
        sys.exit(f"the two sides disagree: final distances {c_distances} (C++) vs {p_distances} (Python)")
    for k in cpp:
        cpp[k] += c[k]
        py[k] += p[k]
        if c[k]:
            ratios[k].append(statistics.median(p[k]) / statistics.median(c[k]))
    print(f"round {r + 1}/{args.rounds}: " + ", ".join(
        f"{k} C++ {statistics.median(c[k]):.4f} s, Python {statistics.median(p[k]):.4f} s" for k in cpp if c[k]),
        flush=True)

print(f"\n{args.rounds} rounds x {args.repeats} calls per side, {args.threads} threads, "
      f"precision {spatialrel.effective_precision(None).name} ({spatialrel.kernel_isa(None)})")
print("| call | C++ median s | Python median s | overhead of the medians | median of the rounds' overheads "
      "| C++ min s | Python min s | overhead of the minima |")
print("|---|---|---|---|---|---|---|---|")
for k in ("embed", "imitate"):
    if not cpp[k]:
        continue
    c_med, p_med = statistics.median(cpp[k]), statistics.median(py[k])
    c_min, p_min = min(cpp[k]), min(py[k])
    print(f"| {'embed, 64 scenes' if k == 'embed' else 'imitate'} | {c_med:.4f} | {p_med:.4f} | "
          f"{100 * (p_med - c_med) / c_med:+.1f} % | {100 * (statistics.median(ratios[k]) - 1):+.1f} % | "
          f"{c_min:.4f} | {p_min:.4f} | {100 * (p_min - c_min) / c_min:+.1f} % |")
# The fixed cost of a call, where the library has almost nothing to do: 64
# scenes of 8 points projected at 8 px (the path of embed's scenes: borrowing
# them, the options, releasing the GIL, wrapping the result), and one with its
# tape, on both sides. In a child process with one OpenMP thread: on a loaded
# machine the start of a parallel region (waking a worker) takes milliseconds
# on both sides and would hide what is measured here.
out = subprocess.run([sys.executable, __file__, "--build", args.build, "--tiny", "--threads", "1"],
                     capture_output=True, text=True, check=True).stdout
print(out, end="")
for path in (reference_path, test_path):
    path.unlink()
workdir.rmdir()
