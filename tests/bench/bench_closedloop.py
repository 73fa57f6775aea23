"""Real-time factor of lockstep closed-loop runs on this machine, both processes included:
simulated seconds per wall second, median of several seeds, for each scenario asked for.
    bench_closedloop.py --bin BUILD/bin [--runs 3] [--against TREE] [--distorted] [--one-core] [--json FILE]
                        [SCENARIO ...]
With --against, another checkout (built, with its binaries in TREE/build/default/bin) flies the
same seeds in turn with this one, each through its own tools/alight_sim.py, so that both
trees' figures come from the same minutes of a noisy machine, with their ratio. With
--distorted, each scenario is flown in turn as it is and with a distorted lens (a barrel lens of
k1 = -0.25, k2 = 0.08, the calibration known to both the camera and the station), with their
ratio. With --one-core, each is also flown with both processes pinned to the first CPU (their
threads sharing it), in turn with the others. With --json, the figures are also written to FILE
(bench_docs.py reads them). Not a test: it prints figures."""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# One run, in a process of its own, through the given tree's harness (another tree's binaries
# may not take this tree's options).
FLY = """
import json, sys
sys.path.insert(0, sys.argv[1])
import alight_sim
extra = json.loads(sys.argv[7])
s, rc = alight_sim.run_flight(sys.argv[2], sys.argv[3], sys.argv[4], seed=int(sys.argv[5]), video=sys.argv[6] == "1",
                              **extra)
print(json.dumps(s and [s["real_time_factor"], s["latency_p50_ms"]]))
print(rc)
"""

# A barrel lens such as a wide bottom camera has, in OpenCV's calibration layout.
DISTORTED = """%YAML:1.0
---
image_width: 320
image_height: 240
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 320., 0., 159.5, 0., 320., 119.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.25, 0.08, 0.001, -0.0005, 0. ]
"""


def fly(tools, bin_dir, scenario, out, seed, video, extra, cpus=None):
    # The harness and both binaries it starts inherit the affinity.
    pin = (lambda: os.sched_setaffinity(0, cpus)) if cpus else None
    r = subprocess.run([sys.executable, "-c", FLY, tools, bin_dir, scenario, out, str(seed), "1" if video else "0",
                        json.dumps(extra)], capture_output=True, text=True, preexec_fn=pin)
    lines = r.stdout.strip().splitlines()
    figures = json.loads(lines[-2]) if len(lines) >= 2 else None
    if not figures:
        code = lines[-1] if lines else r.returncode
        print(f"{scenario} seed {seed} ({bin_dir}): no summary (drone_app exit code {code}); left out", file=sys.stderr)
    return figures


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--against", help="another built checkout, flown in turn with this one")
    ap.add_argument("--video", action="store_true", help="with the ground station writing its video, as the demo does")
    ap.add_argument("--distorted", action="store_true", help="each scenario also flown with a distorted lens, in turn")
    ap.add_argument("--one-core", action="store_true", help="each scenario also flown on one CPU, in turn")
    ap.add_argument("--json", help="also write the figures to this file")
    ap.add_argument("scenarios", nargs="*", default=["paper_static", "paper_moving", "blur_dropouts"])
    a = ap.parse_args()
    trees = [("this", os.path.join(ROOT, "tools"), a.bin, {}, None)]
    if a.against:
        trees.append(("against", os.path.join(a.against, "tools"), os.path.join(a.against, "build", "default", "bin"), {},
                      None))
    if a.one_core:
        trees.append(("one core", os.path.join(ROOT, "tools"), a.bin, {}, {min(os.sched_getaffinity(0))}))
    print(f"{'scenario':<18}{'tree':<10}{'runs':>5}{'RTF median':>12}{'RTF min':>9}{'RTF max':>9}{'reply p50 ms':>14}")
    report = {"runs": a.runs, "scenarios": []}
    with tempfile.TemporaryDirectory() as tmp:
        if a.distorted:
            lens = os.path.join(tmp, "camera_distorted.yaml")
            with open(lens, "w") as f:
                f.write(DISTORTED)
            # The camera draws through it (a scenario key) and the station undistorts with it.
            trees.append(("distorted", os.path.join(ROOT, "tools"), a.bin,
                          {"drone_args": ["--set", f"camera.calibration={lens}"],
                           "ground_args": ["--set", f"camera.calibration={lens}"]}, None))
        for sc in a.scenarios:
            got = {name: [] for name, _, _, _, _ in trees}
            for seed in range(1, a.runs + 1):
                for name, tools, bin_dir, extra, cpus in trees:
                    f = fly(tools, bin_dir, sc, os.path.join(tmp, f"{sc}-{name}-{seed}"), seed, a.video, extra, cpus)
                    if f:
                        got[name].append(f)
            figures = {"scenario": sc, "trees": {}}
            for name, _, _, _, _ in trees:
                rtf = [f[0] for f in got[name]]
                if rtf:
                    p50 = statistics.median(f[1] for f in got[name])
                    print(f"{sc:<18}{name:<10}{len(rtf):>5}{statistics.median(rtf):>12.2f}{min(rtf):>9.2f}"
                          f"{max(rtf):>9.2f}{p50:>14.2f}")
                    figures["trees"][name] = {"runs": len(rtf), "rtf_median": statistics.median(rtf),
                                              "rtf_min": min(rtf), "rtf_max": max(rtf), "reply_p50_ms": p50}
                else:
                    print(f"{sc:<18}{name:<10} no run finished")
            report["scenarios"].append(figures)
            for other in ("against", "distorted", "one core"):
                if got.get(other) and got["this"]:
                    ratio = statistics.median(f[0] for f in got["this"]) / statistics.median(f[0] for f in got[other])
                    print(f"{sc:<18}this / {other}: {ratio:.2f}x")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(report, f, indent=2, allow_nan=False)


if __name__ == "__main__":
    main()
