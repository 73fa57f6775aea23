"""./alight campaign: N seeds of one scenario in lockstep, several at a time, then the success
rate and the distribution of the errors; with --all, of every scenario in config/scenarios/,
and one table of them all (--docs writes it into docs/accuracy.md). Each run keeps its own
directory under the campaign's."""

import argparse
import json
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor, as_completed

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import alight_sim  # noqa: E402
import campaign_table  # noqa: E402
import doc_block  # noqa: E402
from campaign_stats import percentile, wilson_interval  # noqa: E402


def progress(label, done, total, landed, started):
    width = 30
    filled = int(width * done / total)
    elapsed = time.time() - started
    eta = f", {elapsed / done * (total - done):.0f} s to go" if done else ""
    sys.stderr.write(f"\r  {label}[{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs, {landed} landed, "
                     f"{elapsed:.0f} s{eta}   ")
    sys.stderr.flush()


# drone_app's and ground_station's exit code for a command line or configuration they refuse.
USAGE_ERROR = 2


def refusal(run_dir, binary):
    """What the binary's log says it refused at start-up (a bad --set, say), or None."""
    try:
        with open(os.path.join(run_dir, f"{binary}.log"), errors="replace") as f:
            lines = [line for line in f if "] critical configuration error" in line]
    except OSError:
        return None
    return f"{binary}: {lines[0].split('] critical ', 1)[1].strip()}" if lines else None


def spread(values):
    """Median, p95, p99 and max of a list; None each without values."""
    return {"median": percentile(values, 50), "p95": percentile(values, 95), "p99": percentile(values, 99),
            "max": max(values, default=None)}


def fly(a, scenario, out, label=""):
    """Flies a.runs seeds of one scenario into out; returns its report, also in out/campaign.json."""
    info = alight_sim.scenario_info(scenario)
    os.makedirs(out, exist_ok=True)
    seeds = list(range(a.first_seed, a.first_seed + a.runs))
    results = {}
    started = time.time()
    # The cores shared out: a drone draws its camera's images on as many threads as it has.
    render = ["--render-threads", str(max(1, (os.cpu_count() or 1) // a.jobs))]
    drone_sets, ground_sets = alight_sim.set_args(a)
    with ThreadPoolExecutor(max_workers=a.jobs) as pool:
        futures = {pool.submit(alight_sim.run_flight, a.bin, scenario, os.path.join(out, f"seed-{s}"), True, 1.0, s,
                               a.video, drone_args=render + drone_sets, ground_args=ground_sets, autopilot=a.autopilot): s
                   for s in seeds}
        landed = 0
        progress(label, 0, len(seeds), 0, started)
        for f in as_completed(futures):
            s = futures[f]
            run_dir = os.path.join(out, f"seed-{s}")
            try:
                summary, code = f.result()
                results[s] = summary or {"landed": False, "outcome": f"no summary (drone_app exit code {code})"}
                refused = refusal(run_dir, "drone_app") if code == USAGE_ERROR else None
            except (OSError, alight_sim.GroundStationFailed) as e:  # a failed run, not a crash
                results[s] = {"landed": False, "outcome": f"could not run: {e}"}
                refused = refusal(run_dir, "ground_station")
            if refused:
                # Every other run would be refused the same way: none is flown.
                for other in futures:
                    other.cancel()
                sys.exit(f"\n[alight] {refused}")
            landed += 1 if results[s].get("landed") else 0
            progress(label, len(results), len(seeds), landed, started)
    sys.stderr.write("\n")
    ok = [r for r in results.values() if r.get("landed")]

    def mean_of(key, axis):
        values = [r[key][axis] for r in ok]
        return {"median": percentile(values, 50), "max_abs": max(map(abs, values), default=None)}

    lo, hi = wilson_interval(len(ok), len(seeds))
    report = {
        "scenario": info["name"], "settings": {"drone_app": a.drone_set, "ground_station": a.ground_set},
        "runs": len(seeds), "landed": len(ok),
        "success_rate": len(ok) / len(seeds), "success_rate_95": [lo, hi],
        "touchdown_error_m": spread([r["touchdown_error_m"] for r in ok]),
        "touchdown_speed_mps": spread([r["touchdown_speed_mps"] for r in ok]),
        "prediction_mean_x_m": mean_of("prediction_mean_m", 0),
        "prediction_mean_y_m": mean_of("prediction_mean_m", 1),
        "prediction_rms_x_m": spread([r["prediction_rms_m"][0] for r in ok]),
        "prediction_rms_y_m": spread([r["prediction_rms_m"][1] for r in ok]),
        # The paper's measure of the same prediction: truth - prediction at the same time.
        "paper_error_mean_x_m": mean_of("paper_error_mean_m", 0),
        "paper_error_mean_y_m": mean_of("paper_error_mean_m", 1),
        "vision_mean_x_m": mean_of("vision_mean_m", 0),
        "vision_mean_y_m": mean_of("vision_mean_m", 1),
        "time_to_land_s": spread([r["time_to_land_s"] for r in ok]),
        "failures": [{"seed": s, "outcome": r.get("outcome"),
                      "replay": f"./alight demo --scenario {scenario} --seed {s} --lockstep{alight_sim.set_options_text(a)}"}
                     for s, r in sorted(results.items()) if not r.get("landed")],
        "wall_time_s": time.time() - started,
    }
    with open(os.path.join(out, "campaign.json"), "w") as f:
        json.dump(report, f, indent=2, allow_nan=False)  # no run landed: nulls, never NaN
    return report


def print_report(report, out):
    lo, hi = report["success_rate_95"]
    print(f"\n  landed                {report['landed']}/{report['runs']} ({100 * report['success_rate']:.0f} %, "
          f"95 % interval {100 * lo:.1f} to {100 * hi:.1f} %)")
    if report["landed"]:
        t = report["touchdown_error_m"]
        print(f"  touchdown error       median {100 * t['median']:.1f} cm, p95 {100 * t['p95']:.1f} cm,"
              f" p99 {100 * t['p99']:.1f} cm, max {100 * t['max']:.1f} cm")
        print(f"  touchdown speed       median {report['touchdown_speed_mps']['median']:.2f} m/s,"
              f" max {report['touchdown_speed_mps']['max']:.2f} m/s")
        for axis in ("x", "y"):
            print(f"  prediction mean {axis}     ours: median {report[f'prediction_mean_{axis}_m']['median']:+.3f} m, "
                  f"RMS median {report[f'prediction_rms_{axis}_m']['median']:.3f} m; the paper's measure: median "
                  f"{report[f'paper_error_mean_{axis}_m']['median']:+.3f} m")
        print(f"  vision mean           x median {report['vision_mean_x_m']['median']:+.3f} m,"
              f" y median {report['vision_mean_y_m']['median']:+.3f} m (measured - truth at capture)")
        tl = report["time_to_land_s"]
        print(f"  time to land          median {tl['median']:.1f} s, p95 {tl['p95']:.1f} s")
    for fail in report["failures"]:
        print(f"  seed {fail['seed']}: {fail['outcome']}\n    replay: {fail['replay']}")
    print(f"  {report['wall_time_s']:.0f} s; report in {out}/campaign.json\n")


def main():
    ap = argparse.ArgumentParser(prog="./alight campaign", description=__doc__)
    which = ap.add_mutually_exclusive_group()
    which.add_argument("--scenario", default="paper_moving")
    which.add_argument("--all", action="store_true", help="every scenario in config/scenarios/, and their table")
    ap.add_argument("--runs", type=int, default=20, help="seeds (of each scenario)")
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="runs at a time (default: one a core; a run's two processes take turns)")
    ap.add_argument("--out", help="campaign directory (default runs/campaign-<timestamp>-<scenario or all>)")
    ap.add_argument("--video", action="store_true", help="keep each run's camera video (large)")
    ap.add_argument("--bin", default=os.path.join(alight_sim.ROOT, "build", "default", "bin"))
    ap.add_argument("--min-landed", type=int, help="exit 1 unless at least this many runs land (of each scenario)")
    ap.add_argument("--docs", action="store_true", help="with --all: write the table into docs/accuracy.md")
    alight_sim.add_set_options(ap)
    a = ap.parse_args()
    if a.runs < 1 or a.jobs < 1:
        ap.error("--runs and --jobs must be at least 1")
    if a.docs and not a.all:
        ap.error("--docs needs --all: the table has every scenario")
    if a.docs and (a.drone_set or a.ground_set):
        ap.error("--docs takes the scenarios as they are: no --set or --ground-set")
    doc = os.path.join(alight_sim.ROOT, campaign_table.DOC)
    if a.docs:
        doc_block.read(doc, campaign_table.BEGIN, campaign_table.END, "scenario table")
    names = alight_sim.scenario_names() if a.all else [a.scenario]
    try:
        infos = [alight_sim.scenario_info(n) for n in names]
    except (FileNotFoundError, ValueError) as e:
        sys.exit(f"[alight] {e}")
    tag = "all" if a.all else infos[0]["name"]
    out = a.out or os.path.join(alight_sim.ROOT, "runs", f"campaign-{alight_sim.timestamp()}-{tag}")
    os.makedirs(out, exist_ok=True)
    print(f"[alight] campaign: {a.runs} runs of {', '.join(repr(i['name']) for i in infos)} in lockstep, "
          f"{a.jobs} at a time{', with' + alight_sim.set_options_text(a) if a.drone_set or a.ground_set else ''}, "
          f"into {out}")
    started = time.time()
    entries = []
    for k, (name, info) in enumerate(zip(names, infos)):
        where = os.path.join(out, info["name"]) if a.all else out
        label = f"{info['name']} ({k + 1}/{len(names)}) " if a.all else ""
        report = fly(a, name, where, label)
        print_report(report, where)
        entries.append((report, info["description"]))
    failed = a.min_landed is not None and any(r["landed"] < a.min_landed for r, _ in entries)
    if not a.all:
        return 1 if failed else 0
    minutes = (time.time() - started) / 60
    setup = (f"{a.runs} seeds of each scenario in lockstep, {a.jobs} at a time, on {doc_block.machine()}, "
             f"{time.strftime('%Y-%m-%d')} (`./alight campaign --all --runs {a.runs}`, {minutes:.0f} min).")
    block = campaign_table.table(entries, setup)
    with open(os.path.join(out, "scenarios.md"), "w") as f:
        f.write(block)
    with open(os.path.join(out, "campaign.json"), "w") as f:
        json.dump({"runs": a.runs, "scenarios": [r for r, _ in entries], "wall_time_s": time.time() - started}, f,
                  indent=2, allow_nan=False)
    print(block)
    if a.docs:
        with open(doc) as f:
            text = campaign_table.replace_block(f.read(), block)
        with open(doc, "w") as f:
            f.write(text)
        print(f"[alight] the table is in {doc}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
