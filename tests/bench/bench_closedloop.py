"""Real-time factor of lockstep closed-loop runs on this machine, both processes included:
simulated seconds per wall second, median of several seeds, for each scenario asked for.
    bench_closedloop.py --bin BUILD/bin [--runs 3] [SCENARIO ...]
Not a test: it prints figures."""

import argparse
import os
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "tools"))
import alight_sim  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--video", action="store_true", help="with the ground station writing its video, as the demo does")
    ap.add_argument("scenarios", nargs="*", default=["paper_static", "paper_moving", "blur_dropouts"])
    a = ap.parse_args()
    print(f"{'scenario':<18}{'runs':>5}{'RTF median':>12}{'RTF min':>9}{'RTF max':>9}{'reply p50 ms':>14}")
    with tempfile.TemporaryDirectory() as tmp:
        for sc in a.scenarios:
            rtf, p50 = [], []
            for seed in range(1, a.runs + 1):
                s, rc = alight_sim.run_flight(a.bin, sc, os.path.join(tmp, f"{sc}-{seed}"), seed=seed, video=a.video)
                if s:
                    rtf.append(s["real_time_factor"])
                    p50.append(s["latency_p50_ms"])
                else:
                    print(f"{sc} seed {seed}: no summary (drone_app exit code {rc}); left out", file=sys.stderr)
            if rtf:
                print(f"{sc:<18}{len(rtf):>5}{statistics.median(rtf):>12.2f}{min(rtf):>9.2f}{max(rtf):>9.2f}"
                      f"{statistics.median(p50):>14.2f}")
            else:
                print(f"{sc:<18} no run finished")


if __name__ == "__main__":
    main()
