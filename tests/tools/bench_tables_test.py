"""The tables of docs/performance.md from Google Benchmark's JSON and bench_closedloop.py's: the
median picked of each run's repetitions, names with Google Benchmark's settings appended found,
units converted, a run that is missing named; and the document's block in place."""

import os
import sys
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tests", "bench"))
import bench_tables  # noqa: E402


def entry(run_name, aggregate, real, unit="ms", cpu=None, **counters):
    e = {"name": f"{run_name}_{aggregate}", "run_name": run_name, "run_type": "aggregate",
         "aggregate_name": aggregate, "real_time": real, "cpu_time": real if cpu is None else cpu, "time_unit": unit}
    e.update(counters)
    return e


def report(*entries):
    return {"context": {"num_cpus": 2}, "benchmarks": list(entries)}


def each(run_name, real, unit="ms", cpu=None, **counters):
    """A run's mean, median and stddev; only the median is the one reported."""
    return [entry(run_name, "mean", real * 10, unit, None if cpu is None else cpu * 10, **counters),
            entry(run_name, "median", real, unit, cpu, **counters),
            entry(run_name, "stddev", real / 10, unit, None if cpu is None else cpu / 10, **counters)]


def sim_report():
    runs = []
    for _, run in bench_tables.CAMERA_ROWS:
        parts = run.split("/")
        ref = "/".join([parts[0], parts[1] + "_Reference"] + parts[2:])
        runs += each(run, 0.25, subframes=2.0) + each(ref, 3.75, subframes=2.0)
    for run in ("render_on_threads/At30cm", "render_on_threads/At120cm"):
        runs += each(run + "/1/real_time", 1.5) + each(run + "/2/real_time", 0.75)
    runs += each("BM_PhysicsStep", 270.0, "ns")
    return report(*runs)


def vision_report():
    runs = []
    for noise in (3, 8):
        for h in bench_tables.HEIGHTS_DM:
            runs += each(f"BM_Versus/h_dm:{h}/noise:{noise}/min_time:0.300", 3000.0, "us", opencv_p50_us=2000.0,
                         full_p50_us=500.0, full_vs_opencv=0.25, track_p50_us=90.0, track_p99_us=190.0,
                         track_vs_opencv=0.045, tracked_pct=100.0)
        for known in (0, 1):
            ours = 700.0 if known else 1100.0
            runs += each(f"BM_NoMarker/noise:{noise}/altitude:{known}/min_time:0.300", 5000.0, "us",
                         opencv_p50_us=1400.0 * noise, full_p50_us=ours, full_vs_opencv=ours / (1400.0 * noise))
    return report(*runs)


def pipeline_report():
    runs = []
    for h in bench_tables.PIPELINE_DM:
        for jpeg in (0, 1):
            runs += each(f"BM_Pipeline/h_dm:{h}/jpeg:{jpeg}/min_time:0.500", 400.0, "us", p50_us=380.0,
                         p99_us=560.0, detect_us=210.0, decode_us=140.0, pose_us=11.0, filter_us=2.5)
    return report(*runs)


def protocol_report():
    runs = []
    for frame, size in (("gray8_320x240", 76_850.0), ("jpeg_320x240", 16_300.0)):
        runs += each(f"BM_EncodeFrame/{frame}", 8300.0, "ns", frame_bytes=size)
        runs += each(f"BM_EncodeSignedFrame/{frame}", 26_800.0, "ns")
        runs += each(f"BM_DecodeFrame/{frame}", 8000.0, "ns")
        runs += each(f"BM_DecodeVerifySignedFrame/{frame}", 26_300.0, "ns")
        for tail in ("", "_signed"):
            runs += each(f"BM_LoopbackRoundTrip/{frame}{tail}/iterations:3000/real_time", 120.0, "us",
                         p50_us=111.0, p99_us=147.0)
    return report(*runs)


def drone_report():
    runs = each("BM_ControllerStep", 800.0, "ns", cpu=790.0)
    for hz in (200, 1000):
        runs += each(f"BM_FixedRateLoop/{hz}/iterations:1/real_time", 2000.0, rate_hz=float(hz) - 0.1,
                     jitter_p50_us=60.0, jitter_p99_us=140.0, overruns=0.0)
    return report(*runs)


def closedloop_report():
    return {"runs": 3, "scenarios": [
        {"scenario": "paper_moving", "trees": {
            "this": {"runs": 3, "rtf_median": 12.0, "rtf_min": 11.0, "rtf_max": 13.5, "reply_p50_ms": 0.7},
            "distorted": {"runs": 3, "rtf_median": 10.0, "rtf_min": 9.0, "rtf_max": 11.0, "reply_p50_ms": 0.8},
            "one core": {"runs": 3, "rtf_median": 8.0, "rtf_min": 7.0, "rtf_max": 9.0, "reply_p50_ms": 0.9}}},
        {"scenario": "blur_dropouts", "trees": {
            "this": {"runs": 2, "rtf_median": 7.0, "rtf_min": 6.5, "rtf_max": 7.5, "reply_p50_ms": 0.9}}}]}


def reports():
    return {"sim": sim_report(), "vision": vision_report(), "pipeline": pipeline_report(),
            "protocol": protocol_report(), "drone": drone_report(), "closedloop": closedloop_report()}


class Tables(unittest.TestCase):
    def test_each_table_takes_the_medians_in_their_units(self):
        lines = bench_tables.block(reports(), "On the test's machine.").splitlines()
        self.assertEqual(lines[0], bench_tables.BEGIN)
        self.assertEqual(lines[2], "On the test's machine.")
        self.assertEqual(lines[-1], bench_tables.END)
        self.assertIn("| 1.2 m, sharp | 2 | 0.25 ms | 3.75 ms | 15.0× |", lines)
        self.assertIn("| 0.3 m, the paper's blur | 2 | 0.25 ms | 3.75 ms | 15.0× |", lines)
        self.assertIn("| 0.3 m, the paper's blur | 1.50 ms | 0.75 ms | 2.00× |", lines)
        self.assertIn("One physics step (airframe, vehicle, both mocap feeds), at 1 kHz of simulated time: 0.27 µs.",
                      lines)
        self.assertIn("| OpenCV default, noise 8, p50 | 2.00 ms | 2.00 ms | 2.00 ms | 2.00 ms | 2.00 ms |", lines)
        self.assertIn("| ours, whole frame, noise 3: p50 (ours / OpenCV's) | " + " | ".join(["0.50 ms (0.25)"] * 5)
                      + " |", lines)
        self.assertIn("| ours, tracked, noise 3: p50 / p99 | " + " | ".join(["0.090 ms / 0.19 ms"] * 5) + " |", lines)
        self.assertIn("| ours, tracked, noise 8: p50 ratio (frames tracked) | " + " | ".join(["0.045 (100 %)"] * 5)
                      + " |", lines)
        self.assertIn("| noise 8 | 11.20 ms | 1.10 ms (0.10) | 0.70 ms (0.06) |", lines)
        self.assertIn("| JPEG: p50 / p99 | " + " | ".join(["0.38 ms / 0.56 ms"] * 4) + " |", lines)
        self.assertIn("| the filter (p50) | " + " | ".join(["2.5 µs"] * 4) + " |", lines)
        self.assertIn("| GRAY8 (77 kB) | 8.3 µs | 26.8 µs | 8.0 µs | 26.3 µs | 111 µs / 147 µs | 111 µs / 147 µs |",
                      lines)
        self.assertIn("| one control cycle (estimator, mission, laws, mixer) | 0.79 µs |  |  |  |", lines)
        self.assertIn("| the fixed-rate loop at 200 Hz | 199.9 Hz | 60.0 µs | 140 µs | 0 |", lines)
        self.assertIn("| `paper_moving` | 3 | 12.0× (11.0–13.5) | 0.70 ms | 8.0× (1.50) | 10.0× (1.20) |", lines)
        self.assertIn("| `blur_dropouts` | 2 | 7.0× (6.5–7.5) | 0.90 ms | – | – |", lines)

    def test_a_run_missing_from_a_report_is_named(self):
        r = reports()
        r["vision"]["benchmarks"] = [b for b in r["vision"]["benchmarks"] if "h_dm:20/noise:8" not in b["run_name"]]
        with self.assertRaises(bench_tables.MissingRun) as e:
            bench_tables.block(r, "")
        self.assertEqual(str(e.exception), "bench_vision has no run 'BM_Versus/h_dm:20/noise:8' in its report "
                                           "(was it filtered out?)")
        r = reports()
        del r["drone"]["benchmarks"][4]["overruns"]
        with self.assertRaises(bench_tables.MissingRun) as e:
            bench_tables.block(r, "")
        self.assertIn("has no counter 'overruns'", str(e.exception))

    def test_a_run_without_repetitions_is_its_one_entry(self):
        one = {"benchmarks": [{"name": "BM_ControllerStep", "run_name": "BM_ControllerStep", "run_type": "iteration",
                               "real_time": 0.5, "cpu_time": 0.4, "time_unit": "us"}]}
        self.assertAlmostEqual(bench_tables.medians(one, "bench_drone").ms("BM_ControllerStep", "cpu_time"), 0.0004)


class Document(unittest.TestCase):
    def test_the_block_is_replaced_and_a_document_without_it_refused(self):
        text = f"# Performance\n\nBefore.\n\n{bench_tables.BEGIN}\nold\n{bench_tables.END}\n\nAfter.\n"
        new = bench_tables.replace_block(text, f"{bench_tables.BEGIN}\nnew\n{bench_tables.END}\n")
        self.assertEqual(new, f"# Performance\n\nBefore.\n\n{bench_tables.BEGIN}\nnew\n{bench_tables.END}\n\nAfter.\n")
        with self.assertRaises(ValueError) as e:
            bench_tables.replace_block("# Performance\n", "")
        self.assertIn("no bench tables block", str(e.exception))

    def test_the_document_holds_the_block(self):
        with open(os.path.join(ROOT, bench_tables.DOC)) as f:
            text = f.read()
        self.assertEqual(text.count(bench_tables.BEGIN), 1)
        self.assertEqual(text.count(bench_tables.END), 1)
        block = text[text.index(bench_tables.BEGIN):text.index(bench_tables.END)]
        for title in ("### The camera", "### Detection", "### The ground station's pipeline", "### The link",
                      "### The drone's control loop", "### Lockstep flights"):
            self.assertIn(title, block)


if __name__ == "__main__":
    unittest.main()
