"""The tables of docs/performance.md, from the benchmarks' own reports: Google Benchmark's JSON
(repetitions reduced to their median) and bench_closedloop.py's. Pure functions, tested in
tests/tools/; bench_docs.py runs the benchmarks and writes the block."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "tools"))
import doc_block  # noqa: E402

DOC = "docs/performance.md"
BEGIN = "<!-- bench tables: written by ./alight bench --docs; do not edit by hand -->"
END = "<!-- end of bench tables -->"

# Google Benchmark appends these settings to a run's name; the tables name runs without them.
_SETTINGS = ("iterations:", "min_time:", "repeats:", "real_time", "threads:")
_TO_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


class MissingRun(KeyError):
    def __str__(self):
        return self.args[0]


def _key(run_name):
    return "/".join(p for p in run_name.split("/") if not p.startswith(_SETTINGS))


def medians(report, bench):
    """{run name: entry} of one benchmark binary's JSON report (bench names it in errors): the
    median of each run's repetitions, or its one entry when it ran once."""
    runs = {}
    for b in report["benchmarks"]:
        name = _key(b["run_name"])
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                runs[name] = b
        elif b.get("run_type") == "iteration":
            runs.setdefault(name, b)
    return Runs(bench, runs)


class Runs:
    def __init__(self, bench, runs):
        self.bench, self.runs = bench, runs

    def get(self, name):
        if name not in self.runs:
            raise MissingRun(f"{self.bench} has no run {name!r} in its report (was it filtered out?)")
        return self.runs[name]

    def ms(self, name, clock="real_time"):
        b = self.get(name)
        return b[clock] * _TO_MS[b["time_unit"]]

    def counter(self, name, counter):
        b = self.get(name)
        if counter not in b:
            raise MissingRun(f"{self.bench}'s run {name!r} has no counter {counter!r}")
        return b[counter]


def _ms(v):
    return f"{v:.2f} ms" if v >= 0.1 else f"{v:.3f} ms"


def _us(v):
    return f"{v:.2f} µs" if v < 1 else f"{v:.1f} µs" if v < 100 else f"{v:.0f} µs"


def _table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return lines


CAMERA_ROWS = [
    ("1.2 m, sharp", "render/Still"),
    ("1.2 m, the paper scenario's blur (8 ms at 0.3 m/s)", "render/PaperBlur"),
    ("1.2 m, `blur_dropouts`' blur (16 ms at 0.6 m/s)", "render/HeavyBlur"),
    ("1.2 m, the paper's blur, distorted lens", "render/PaperBlurDistorted"),
    ("1.2 m, `blur_dropouts`' blur, distorted lens", "render/HeavyBlurDistorted"),
] + [(f"{cm / 100:g} m, the paper's blur", f"render_by_height/PaperBlur/{cm}") for cm in (30, 50, 80, 120, 200, 400)]


def camera_table(sim):
    """One 320×240 frame by the camera's path and by the old path (each subframe rendered
    whole), one thread; then the camera's path on one thread and on two."""
    rows = []
    for label, run in CAMERA_ROWS:
        parts = run.split("/")
        parts[1] += "_Reference"
        ref = "/".join(parts)
        new, old = sim.ms(run), sim.ms(ref)
        rows.append((label, f"{sim.counter(run, 'subframes'):.0f}", _ms(new), _ms(old), f"{old / new:.1f}×"))
    lines = _table(("frame", "subframes", "the camera's path", "the old path", "old / camera"), rows)
    threads = []
    for label, run in (("0.3 m", "render_on_threads/At30cm"), ("1.2 m", "render_on_threads/At120cm")):
        one, two = sim.ms(run + "/1"), sim.ms(run + "/2")
        threads.append((f"{label}, the paper's blur", _ms(one), _ms(two), f"{one / two:.2f}×"))
    lines += [""] + _table(("frame (wall time)", "one thread", "two threads", "one / two"), threads)
    lines += ["", f"One physics step (airframe, vehicle, both mocap feeds), at 1 kHz of simulated time: "
              f"{_us(sim.ms('BM_PhysicsStep', 'cpu_time') * 1e3)}."]
    return lines


HEIGHTS_DM = (3, 5, 10, 20, 40)


def detection_table(vision):
    """Ours against OpenCV's default detector on the same frames, taking turns (BM_Versus)."""
    header = ("",) + tuple(f"{h / 10:g} m" for h in HEIGHTS_DM)
    rows = []
    for noise in (3, 8):
        runs = [f"BM_Versus/h_dm:{h}/noise:{noise}" for h in HEIGHTS_DM]

        def c(counter):
            return [vision.counter(r, counter) for r in runs]

        rows.append((f"OpenCV default, noise {noise}, p50",) + tuple(_ms(v / 1e3) for v in c("opencv_p50_us")))
        rows.append((f"ours, whole frame, noise {noise}: p50 (ours / OpenCV's)",)
                    + tuple(f"{_ms(v / 1e3)} ({r:.2f})" for v, r in zip(c("full_p50_us"), c("full_vs_opencv"))))
        rows.append((f"ours, tracked, noise {noise}: p50 / p99",)
                    + tuple(f"{_ms(a / 1e3)} / {_ms(b / 1e3)}" for a, b in zip(c("track_p50_us"), c("track_p99_us"))))
        rows.append((f"ours, tracked, noise {noise}: p50 ratio (frames tracked)",)
                    + tuple(f"{r:.3f} ({p:.0f} %)" for r, p in zip(c("track_vs_opencv"), c("tracked_pct"))))
    lines = _table(header, rows)
    rows = []
    for noise in (3, 8):
        runs = [f"BM_NoMarker/noise:{noise}/altitude:{known}" for known in (0, 1)]
        rows.append((f"noise {noise}", _ms(vision.counter(runs[0], "opencv_p50_us") / 1e3))
                    + tuple(f"{_ms(vision.counter(r, 'full_p50_us') / 1e3)} ({vision.counter(r, 'full_vs_opencv'):.2f})"
                            for r in runs))
    lines += ["", "No marker in view (the bare floor from 1.2 m; the drone searching), the whole frame, p50 "
              "(ours / OpenCV's):", ""]
    lines += _table(("", "OpenCV default", "ours, the altitude not known", "ours, the altitude known (the station)"),
                    rows)
    return lines


PIPELINE_DM = (5, 10, 20, 40)


def pipeline_table(pipeline):
    """The ground station's whole pipeline per frame, bytes in to the answer out (BM_Pipeline)."""
    header = ("",) + tuple(f"{h / 10:g} m" for h in PIPELINE_DM)
    rows = []
    for label, jpeg in (("GRAY8: p50 / p99", 0), ("JPEG: p50 / p99", 1)):
        runs = [f"BM_Pipeline/h_dm:{h}/jpeg:{jpeg}" for h in PIPELINE_DM]
        rows.append((label,) + tuple(f"{_ms(pipeline.counter(r, 'p50_us') / 1e3)} / "
                                     f"{_ms(pipeline.counter(r, 'p99_us') / 1e3)}" for r in runs))
    for label, counter in (("of which detection (JPEG, p50)", "detect_us"), ("JPEG decoding (p50)", "decode_us"),
                           ("the marker's pose (p50)", "pose_us"), ("the filter (p50)", "filter_us")):
        rows.append((label,) + tuple(_us(pipeline.counter(f"BM_Pipeline/h_dm:{h}/jpeg:1", counter))
                                     for h in PIPELINE_DM))
    return _table(header, rows)


def protocol_table(protocol):
    """A 320×240 frame through the protocol: encoded, signed, decoded, verified, and a loopback
    round trip (BM_*Frame, BM_LoopbackRoundTrip)."""
    rows = []
    for label, frame in (("GRAY8", "gray8_320x240"), ("JPEG", "jpeg_320x240")):
        rtt = f"BM_LoopbackRoundTrip/{frame}"
        rows.append((f"{label} ({protocol.counter('BM_EncodeFrame/' + frame, 'frame_bytes') / 1e3:.0f} kB)",
                     _us(protocol.ms("BM_EncodeFrame/" + frame, "cpu_time") * 1e3),
                     _us(protocol.ms("BM_EncodeSignedFrame/" + frame, "cpu_time") * 1e3),
                     _us(protocol.ms("BM_DecodeFrame/" + frame, "cpu_time") * 1e3),
                     _us(protocol.ms("BM_DecodeVerifySignedFrame/" + frame, "cpu_time") * 1e3),
                     f"{_us(protocol.counter(rtt, 'p50_us'))} / {_us(protocol.counter(rtt, 'p99_us'))}",
                     f"{_us(protocol.counter(rtt + '_signed', 'p50_us'))} / "
                     f"{_us(protocol.counter(rtt + '_signed', 'p99_us'))}"))
    return _table(("frame", "encode", "encode and sign", "decode", "decode and verify",
                   "round trip p50 / p99", "signed round trip p50 / p99"), rows)


def control_table(drone):
    """One control cycle of the flight core, and the fixed-rate loop's timing (bench_drone)."""
    rows = [("one control cycle (estimator, mission, laws, mixer)",
             _us(drone.ms("BM_ControllerStep", "cpu_time") * 1e3), "", "", "")]
    for hz in (200, 1000):
        run = f"BM_FixedRateLoop/{hz}"
        rows.append((f"the fixed-rate loop at {hz} Hz", f"{drone.counter(run, 'rate_hz'):.1f} Hz",
                     _us(drone.counter(run, "jitter_p50_us")), _us(drone.counter(run, "jitter_p99_us")),
                     f"{drone.counter(run, 'overruns'):.0f}"))
    return _table(("", "time or rate", "jitter p50", "jitter p99", "overruns"), rows)


def closedloop_table(closedloop):
    """Lockstep flights, both real binaries (bench_closedloop.py --json): simulated seconds per
    wall second, median over the seeds, and the same scenario through a distorted lens."""
    rows = []
    for sc in closedloop["scenarios"]:
        plain = sc["trees"].get("this")
        if not plain:
            raise MissingRun(f"bench_closedloop.py flew no run of {sc['scenario']!r}")
        cells = [f"`{sc['scenario']}`", f"{plain['runs']}", f"{plain['rtf_median']:.1f}× "
                 f"({plain['rtf_min']:.1f}–{plain['rtf_max']:.1f})", _ms(plain["reply_p50_ms"])]
        for other in ("one core", "distorted"):
            o = sc["trees"].get(other)
            cells.append(f"{o['rtf_median']:.1f}× ({plain['rtf_median'] / o['rtf_median']:.2f})" if o else "–")
        rows.append(tuple(cells))
    return _table(("scenario", "seeds", "real-time factor, median (min–max)", "station's reply p50",
                   "both processes on one core: median (all cores / one)",
                   "distorted lens: median (plain / distorted)"), rows)


def block(reports, setup):
    """The whole block: reports maps each bench ('sim', 'vision', 'pipeline', 'protocol', 'drone',
    'closedloop') to its report; setup says on what machine and when."""
    sim = medians(reports["sim"], "bench_sim")
    vision = medians(reports["vision"], "bench_vision")
    pipeline = medians(reports["pipeline"], "bench_pipeline")
    protocol = medians(reports["protocol"], "bench_protocol")
    drone = medians(reports["drone"], "bench_drone")
    lines = [BEGIN, "", setup, ""]
    sections = [
        ("### The camera", "`bench_sim`: one 320×240 frame, medians of 3 repetitions, both paths in the same run.",
         camera_table(sim)),
        ("### Detection", "`bench_vision --benchmark_filter='Versus|NoMarker'`: ours and OpenCV's default detector in turn on "
         "the same frames, one core; the ratio is ours over OpenCV's p50, from the same moments.",
         detection_table(vision)),
        ("### The ground station's pipeline", "`bench_pipeline`: one frame from the bytes off the wire to the "
         "answer encoded, one core.", pipeline_table(pipeline)),
        ("### The link", "`bench_protocol`: CPU time per frame; the round trips are wall time over loopback.",
         protocol_table(protocol)),
        ("### The drone's control loop", "`bench_drone`: the flight core's step, and the loop on this machine's "
         "clock (not the drone's).", control_table(drone)),
        ("### Lockstep flights", "`tests/bench/bench_closedloop.py --one-core --distorted`: both real binaries, seeds "
         "from 1; the plain flight of each seed on every core, then pinned to one, then through a distorted lens.",
         closedloop_table(reports["closedloop"])),
    ]
    for title, how, table in sections:
        lines += [title, "", how, ""] + table + [""]
    lines.append(END)
    return "\n".join(lines) + "\n"


def replace_block(text, new_block):
    """text with the bench tables' block replaced by new_block (doc_block.replace)."""
    return doc_block.replace(text, BEGIN, END, new_block, "bench tables")
