"""./alight campaign: N seeds of one scenario in lockstep, several at a time, then the success
rate and the distribution of the errors. Each run keeps its own directory under the
campaign's."""

import argparse
import json
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor, as_completed

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import alight_sim  # noqa: E402
from campaign_stats import percentile, wilson_interval  # noqa: E402


def progress(done, total, landed, started):
    width = 30
    filled = int(width * done / total)
    elapsed = time.time() - started
    eta = f", {elapsed / done * (total - done):.0f} s to go" if done else ""
    sys.stderr.write(f"\r  [{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs, {landed} landed, "
                     f"{elapsed:.0f} s{eta}   ")
    sys.stderr.flush()


def spread(values):
    """Median, p95, p99 and max of a list; None each without values."""
    return {"median": percentile(values, 50), "p95": percentile(values, 95), "p99": percentile(values, 99),
            "max": max(values, default=None)}


def main():
    ap = argparse.ArgumentParser(prog="./alight campaign", description=__doc__)
    ap.add_argument("--scenario", default="paper_moving")
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=max(1, (os.cpu_count() or 2) // 2),
                    help="runs at a time (each is two processes)")
    ap.add_argument("--out", help="campaign directory (default runs/campaign-<timestamp>-<scenario>)")
    ap.add_argument("--video", action="store_true", help="keep each run's camera video (large)")
    ap.add_argument("--bin", default=os.path.join(alight_sim.ROOT, "build", "default", "bin"))
    ap.add_argument("--min-landed", type=int, help="exit 1 unless at least this many runs land")
    a = ap.parse_args()
    if a.runs < 1 or a.jobs < 1:
        ap.error("--runs and --jobs must be at least 1")
    try:
        info = alight_sim.scenario_info(a.scenario)
    except (FileNotFoundError, ValueError) as e:
        sys.exit(f"[alight] {e}")
    out = a.out or os.path.join(alight_sim.ROOT, "runs", f"campaign-{alight_sim.timestamp()}-{info['name']}")
    os.makedirs(out, exist_ok=True)
    seeds = list(range(a.first_seed, a.first_seed + a.runs))
    print(f"[alight] campaign: {a.runs} runs of '{info['name']}' in lockstep, {a.jobs} at a time, into {out}")
    results = {}
    started = time.time()
    with ThreadPoolExecutor(max_workers=a.jobs) as pool:
        futures = {pool.submit(alight_sim.run_flight, a.bin, a.scenario, os.path.join(out, f"seed-{s}"), True, 1.0, s,
                               a.video): s for s in seeds}
        landed = 0
        progress(0, len(seeds), 0, started)
        for f in as_completed(futures):
            s = futures[f]
            try:
                summary, code = f.result()
                results[s] = summary or {"landed": False, "outcome": f"no summary (drone_app exit code {code})"}
            except OSError as e:  # the binaries could not be started: a failed run, not a crash
                results[s] = {"landed": False, "outcome": f"could not run: {e}"}
            landed += 1 if results[s].get("landed") else 0
            progress(len(results), len(seeds), landed, started)
    sys.stderr.write("\n")
    ok = [r for r in results.values() if r.get("landed")]
    td = [r["touchdown_error_m"] for r in ok]
    px = [r["prediction_mean_m"][0] for r in ok]
    py = [r["prediction_mean_m"][1] for r in ok]
    rx = [r["prediction_rms_m"][0] for r in ok]
    ry = [r["prediction_rms_m"][1] for r in ok]
    tl = [r["time_to_land_s"] for r in ok]
    lo, hi = wilson_interval(len(ok), len(seeds))
    report = {
        "scenario": info["name"], "runs": len(seeds), "landed": len(ok),
        "success_rate": len(ok) / len(seeds), "success_rate_95": [lo, hi],
        "touchdown_error_m": spread(td),
        "prediction_mean_x_m": {"median": percentile(px, 50), "max_abs": max(map(abs, px), default=None)},
        "prediction_mean_y_m": {"median": percentile(py, 50), "max_abs": max(map(abs, py), default=None)},
        "prediction_rms_x_m": spread(rx),
        "prediction_rms_y_m": spread(ry),
        "time_to_land_s": spread(tl),
        "failures": [{"seed": s, "outcome": r.get("outcome"),
                      "replay": f"./alight demo --scenario {a.scenario} --seed {s} --lockstep"}
                     for s, r in sorted(results.items()) if not r.get("landed")],
        "wall_time_s": time.time() - started,
    }
    with open(os.path.join(out, "campaign.json"), "w") as f:
        json.dump(report, f, indent=2, allow_nan=False)  # no run landed: nulls, never NaN
    print(f"\n  landed                {len(ok)}/{len(seeds)} ({100 * report['success_rate']:.0f} %, "
          f"95 % interval {100 * lo:.1f} to {100 * hi:.1f} %)")
    if ok:
        t = report["touchdown_error_m"]
        print(f"  touchdown error       median {100 * t['median']:.1f} cm, p95 {100 * t['p95']:.1f} cm,"
              f" p99 {100 * t['p99']:.1f} cm, max {100 * t['max']:.1f} cm")
        print(f"  prediction mean x     median {percentile(px, 50):+.3f} m; RMS median {percentile(rx, 50):.3f} m")
        print(f"  prediction mean y     median {percentile(py, 50):+.3f} m; RMS median {percentile(ry, 50):.3f} m")
        print(f"  time to land          median {percentile(tl, 50):.1f} s, p95 {percentile(tl, 95):.1f} s")
    for fail in report["failures"]:
        print(f"  seed {fail['seed']}: {fail['outcome']}\n    replay: {fail['replay']}")
    print(f"  {report['wall_time_s']:.0f} s; report in {out}/campaign.json\n")
    if a.min_landed is not None and len(ok) < a.min_landed:
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
