"""./alight demo: one simulated landing, written to runs/<timestamp>-<scenario>/ with its logs,
CSVs, the paper's figures as PNGs, the annotated camera video and summary.json, then printed
as a short table."""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import alight_sim  # noqa: E402
import plot_flight  # noqa: E402

# The mean errors the paper reports for its moving-platform experiment (its section V-B), m.
PAPER_MEAN_X, PAPER_MEAN_Y = 0.18, -0.06


def print_table(s, run_dir):
    def line(k, v):
        print(f"  {k:<22}{v}")

    def num(v, spec, scale=1.0):
        """A figure, or "none" where the flight gave none (no answers, nothing predicted)."""
        return "none" if v is None else format(scale * v, spec)

    print()
    line("scenario", f"{s['scenario']} (seed {s['seed']})")
    line("result", ("LANDED" if s["landed"] else "NOT LANDED") + f": {s['outcome']}")
    if s["touchdown_error_m"] is not None and s["touchdown_error_m"] >= 0:
        ox, oy = s["touchdown_offset_m"]
        line("touchdown error", f"{100 * s['touchdown_error_m']:.1f} cm ({100 * ox:+.1f} forward, {100 * oy:+.1f} right),"
                                f" {s['touchdown_speed_mps']:.2f} m/s down")
    if s["time_to_land_s"] is not None and s["time_to_land_s"] >= 0:
        line("time to land", f"{s['time_to_land_s']:.1f} s from the start command")
    # Two measures of one prediction: ours (what the drone flies on) and the paper's, which
    # its own figure of 0.18 m is a value of.
    for axis, k, paper in (("x", 0, PAPER_MEAN_X), ("y", 1, PAPER_MEAN_Y)):
        line(f"prediction error {axis}",
             f"ours: mean {num(s['prediction_mean_m'][k], '+.3f')} m, RMS {num(s['prediction_rms_m'][k], '.3f')} m"
             " (predicted - truth when predicted)")
        line("", f"the paper's: mean {num(s['paper_error_mean_m'][k], '+.3f')} m,"
                 f" RMS {num(s['paper_error_rms_m'][k], '.3f')} m (truth - prediction; paper {paper:+.2f} m)")
    line("vision error", f"x mean {num(s['vision_mean_m'][0], '+.3f')} m, RMS {num(s['vision_rms_m'][0], '.3f')} m;"
                         f" y mean {num(s['vision_mean_m'][1], '+.3f')} m, RMS {num(s['vision_rms_m'][1], '.3f')} m"
                         " (measured - truth at capture)")
    line("detection rate", f"{num(s['detection_rate'], '.1f', 100)} % of frames while aligning and descending")
    line("reply latency", f"p50 {num(s['latency_p50_ms'], '.2f')} ms, p99 {num(s['latency_p99_ms'], '.2f')} ms"
                          " (frame out -> answer in)")
    line("frames", f"{s['frames_sent']} sent, {s['answers']} answered")
    if s.get("control_loop"):
        c = s["control_loop"]
        line("control loop", f"{c['rate_hz']:.1f} Hz, jitter p50 {c['jitter_p50_us']:.0f} us, p99 {c['jitter_p99_us']:.0f} us,"
                             f" {c['overruns']} overruns (drone_app's own loop, in simulated time)")
    line("simulated", f"{s['sim_time_s']:.1f} s in {s['wall_time_s']:.1f} s ({s['real_time_factor']:.1f}x real time),"
                      f" after {s['start_wait_s']:.1f} s waiting for the ground station")
    line("written to", run_dir)
    if not s["scenario"].startswith("lab_"):
        print("\n  This world is ideal: the camera is its calibration, every stamp is exact, the mocap\n"
              "  bodies are the bodies. For a lab's errors: ./alight demo --scenario lab_moving")
    print()


def main():
    ap = argparse.ArgumentParser(prog="./alight demo", description=__doc__)
    ap.add_argument("--scenario", default="paper_moving", help="a name in config/scenarios/ or a YAML file")
    ap.add_argument("--speed", type=float, default=1.0, help="paced mode: simulated seconds per wall second")
    ap.add_argument("--lockstep", action="store_true", help="wait for every answer: deterministic, as fast as it goes")
    ap.add_argument("--view", action="store_true", help="also show the annotated camera view live (needs a display)")
    ap.add_argument("--seed", type=int, help="replace the scenario's seed")
    ap.add_argument("--out", help="run directory (default runs/<timestamp>-<scenario>)")
    ap.add_argument("--no-record", action="store_true", help="do not record the flight (logs/ in the run directory)")
    ap.add_argument("--bin", default=os.path.join(alight_sim.ROOT, "build", "default", "bin"))
    alight_sim.add_set_options(ap)
    a = ap.parse_args()
    if not 0.05 <= a.speed <= 20:
        ap.error("--speed must be within [0.05, 20]")
    if a.autopilot and not a.lockstep:
        ap.error("--autopilot flies in lockstep only: add --lockstep")
    try:
        info = alight_sim.scenario_info(a.scenario)
    except (FileNotFoundError, ValueError) as e:
        sys.exit(f"[alight] {e}")
    run_dir = a.out or os.path.join(alight_sim.ROOT, "runs", f"{alight_sim.timestamp()}-{info['name']}")
    mode = "lockstep" if a.lockstep else f"paced at {a.speed:g}x"
    print(f"[alight] flying '{info['name']}' ({mode}); ground station filter {info['kf']}; writing {run_dir}")
    logs = os.path.join(run_dir, "logs")
    record = [] if a.no_record else ["--record", logs]
    drone_sets, ground_sets = alight_sim.set_args(a)
    summary, code = alight_sim.run_flight(a.bin, a.scenario, run_dir, lockstep=a.lockstep, speed=a.speed, seed=a.seed,
                                          view=a.view, quiet=False, drone_args=record + drone_sets,
                                          ground_args=record + ground_sets, autopilot=a.autopilot)
    if summary is None:
        sys.exit(f"[alight] the flight wrote no summary (drone_app exit code {code}); see {run_dir}/drone_app.log")
    print_table(summary, run_dir)
    plots = plot_flight.plot_run(run_dir)
    print(f"[alight] {len(plots)} figures: " + ", ".join(os.path.basename(p) for p in plots))
    if not a.no_record and os.path.isdir(logs):
        ground = sorted(f for f in os.listdir(logs) if f.startswith("ground_station-"))
        if ground:
            def shown(path):  # relative to the checkout when inside it
                rel = os.path.relpath(path, alight_sim.ROOT)
                return os.path.abspath(path) if rel.startswith("..") else rel

            log = shown(os.path.join(logs, ground[-1]))
            print(f"[alight] flight recorded in {shown(logs)}/; replay it, or tune the filter on it:")
            print(f"           build/default/bin/ground_station replay {log}")
            print(f"           build/default/bin/ground_station tune {log} --out kf_mine.yaml")
    return 0 if summary["landed"] else 3


if __name__ == "__main__":
    sys.exit(main())
