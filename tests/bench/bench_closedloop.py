"""Real-time factor of lockstep closed-loop runs on this machine, both processes included:
simulated seconds per wall second, median of several seeds, for each scenario asked for.
    bench_closedloop.py --bin BUILD/bin [--runs 3] [--against TREE] [SCENARIO ...]
With --against, another checkout (built, with its binaries in TREE/build/default/bin) flies the
same seeds in turn with this one, each through its own tools/alight_sim.py, so that both
trees' figures come from the same minutes of a noisy machine, with their ratio.
Not a test: it prints figures."""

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
s, rc = alight_sim.run_flight(sys.argv[2], sys.argv[3], sys.argv[4], seed=int(sys.argv[5]), video=sys.argv[6] == "1")
print(json.dumps(s and [s["real_time_factor"], s["latency_p50_ms"]]))
print(rc)
"""


def fly(tools, bin_dir, scenario, out, seed, video):
    r = subprocess.run([sys.executable, "-c", FLY, tools, bin_dir, scenario, out, str(seed), "1" if video else "0"],
                       capture_output=True, text=True)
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
    ap.add_argument("scenarios", nargs="*", default=["paper_static", "paper_moving", "blur_dropouts"])
    a = ap.parse_args()
    trees = [("this", os.path.join(ROOT, "tools"), a.bin)]
    if a.against:
        trees.append(("against", os.path.join(a.against, "tools"), os.path.join(a.against, "build", "default", "bin")))
    print(f"{'scenario':<18}{'tree':<9}{'runs':>5}{'RTF median':>12}{'RTF min':>9}{'RTF max':>9}{'reply p50 ms':>14}")
    with tempfile.TemporaryDirectory() as tmp:
        for sc in a.scenarios:
            got = {name: [] for name, _, _ in trees}
            for seed in range(1, a.runs + 1):
                for name, tools, bin_dir in trees:
                    f = fly(tools, bin_dir, sc, os.path.join(tmp, f"{sc}-{name}-{seed}"), seed, a.video)
                    if f:
                        got[name].append(f)
            for name, _, _ in trees:
                rtf = [f[0] for f in got[name]]
                if rtf:
                    p50 = statistics.median(f[1] for f in got[name])
                    print(f"{sc:<18}{name:<9}{len(rtf):>5}{statistics.median(rtf):>12.2f}{min(rtf):>9.2f}"
                          f"{max(rtf):>9.2f}{p50:>14.2f}")
                else:
                    print(f"{sc:<18}{name:<9} no run finished")
            if a.against and got["this"] and got["against"]:
                ratio = statistics.median(f[0] for f in got["this"]) / statistics.median(f[0] for f in got["against"])
                print(f"{sc:<18}this / against: {ratio:.2f}x")


if __name__ == "__main__":
    main()
