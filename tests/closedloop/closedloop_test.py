"""Closed-loop landings: the real ground_station and drone_app --platform sim in lockstep,
judged on the simulator's truth. Each test is one ctest entry:
    closedloop_test.py --bin BUILD/bin --work DIR Class.test_name
"""

import argparse
import csv
import filecmp
import json
import math
import shutil
import os
import re
import select
import signal
import socket
import subprocess
import sys
import threading
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import alight_sim  # noqa: E402

BIN = None
WORK = None

# The bounds docs/simulator.md and docs/accuracy.md state. The paper reports mean prediction errors of 0.18 m (x) and
# -0.06 m (y) on its moving platform; we hold ours to half of that or better.
STATIC_TOUCHDOWN_M = 0.05
MOVING_TOUCHDOWN_M = 0.10
PRED_MEAN_X_M = 0.09
PRED_MEAN_Y_M = 0.03
PRED_RMS_M = 0.10


def work_dir(name):
    d = os.path.join(WORK, name)
    shutil.rmtree(d, ignore_errors=True)
    return d


def fly(name, scenario, seed=None):
    summary, code = alight_sim.run_flight(BIN, scenario, work_dir(name), lockstep=True, seed=seed, video=False)
    return summary, code


def states(events):
    return [e[1] for e in events]


def wait_for_line(flight, needle, timeout_s=120):
    """Reads the drone's console until a line contains needle; the line, or None at its end."""
    deadline = time.time() + timeout_s
    for line in flight.lines():
        if needle in line:
            return line
        if time.time() > deadline:
            return None
    return None


def drain(flight):
    for _ in flight.lines():
        pass


class Recorder(unittest.TestCase):
    def run_tool(self, *args):
        r = subprocess.run([os.path.join(BIN, "ground_station")] + list(args), capture_output=True, text=True,
                           timeout=600)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        return r.stdout

    def test_replay_of_a_recorded_lockstep_flight_equals_the_live_answers(self):
        d = work_dir("record")
        logs = os.path.join(WORK, "record_logs")
        shutil.rmtree(logs, ignore_errors=True)
        # The station's mocap client asks the server to connect back at the lab's default
        # period (0.5 s), not the harness's 20 ms, so that its first request misses the drone's
        # server and the flight's wait for the client is what keeps the first samples.
        s, code = alight_sim.run_flight(BIN, "paper_moving", d, lockstep=True, video=False,
                                        drone_args=("--record", logs),
                                        ground_args=("--record", logs, "--set", "mocap.lob_retry_s=0.5"))
        self.assertIsNotNone(s, "no summary")
        self.assertTrue(s["landed"], s["outcome"])
        ground = [os.path.join(logs, f) for f in os.listdir(logs) if f.startswith("ground_station-")]
        drone = [os.path.join(logs, f) for f in os.listdir(logs) if f.startswith("drone_app-")]
        self.assertEqual((len(ground), len(drone)), (1, 1), os.listdir(logs))

        out = os.path.join(d, "replay.json")
        self.run_tool("replay", ground[0], "--json", out)
        with open(out) as f:
            j = json.load(f)
        # Every frame the drone sent was received, answered live, and answered the same again.
        self.assertEqual(j["frames"], s["frames_sent"], j)
        self.assertEqual(j["compared"], s["frames_sent"], j)
        self.assertEqual(j["identical"], j["compared"], j)
        # The replay's error against the recorded mocap is the drone's own, judged on the
        # simulator's truth, within 5 mm: the truth and the window line up.
        self.assertEqual(j["prediction"]["samples"], s["prediction_samples"], j)
        for axis in (0, 1):
            self.assertAlmostEqual(j["prediction"]["mean"][axis], s["prediction_mean_m"][axis], delta=0.005)
            self.assertAlmostEqual(j["prediction"]["rms"][axis], s["prediction_rms_m"][axis], delta=0.005)
            # And the paper's measure of it, truth minus prediction at the same time.
            self.assertAlmostEqual(j["paper"]["mean"][axis], s["paper_error_mean_m"][axis], delta=0.005)
            # And the vision's measurement, against the same truth at capture.
            self.assertAlmostEqual(j["vision"]["mean"][axis], s["vision_mean_m"][axis], delta=0.005)
            self.assertAlmostEqual(j["vision"]["rms"][axis], s["vision_rms_m"][axis], delta=0.005)
        self.assertAlmostEqual(j["paper"]["samples"], s["paper_samples"], delta=0.02 * s["paper_samples"])

        # The station recorded every target mocap sample, from the first simulated instant: a
        # flight that started before the station's mocap client was there lost its first
        # samples (half of them at 10x real time), and the replay judged fewer frames.
        counted = re.search(r"mocap target +(\d+)", self.run_tool("log", "info", ground[0]))
        self.assertIsNotNone(counted)
        self.assertGreaterEqual(int(counted.group(1)), int(120 * s["sim_time_s"]))
        info = self.run_tool("log", "info", drone[0])
        self.assertIn("ImageFrame sent", info)
        self.assertIn("TargetState received", info)
        csv = os.path.join(d, "csv")
        listed = self.run_tool("log", "export", ground[0], "--csv", csv)
        for name in ("images", "target_states", "mocap_target", "mocap_drone", "events", "heartbeats", "hellos"):
            self.assertIn(f"{name}.csv", listed)
        with open(os.path.join(csv, "target_states.csv")) as f:
            self.assertEqual(sum(1 for _ in f) - 1, j["compared"])  # one row a live answer

        plots = os.path.join(d, "plots")
        self.run_tool("log", "plot", ground[0], "--out", plots)
        for png in ("altitude", "target_x", "target_y", "velocity", "prediction_error"):
            self.assertGreater(os.path.getsize(os.path.join(plots, png + ".png")), 10000, png)

        # Tuning from a deliberately bad preset (velocity pinned at zero) on this flight: the
        # held-out part of the landing must come out at least ten times better, and the preset
        # written must load and replay.
        bad = os.path.join(ROOT, "tests", "data", "kf", "kf_deliberately_bad.yaml")
        # A preset's path with a quote, a comma and a backslash in it: the report names it whole.
        tuned = os.path.join(d, 'kf "tuned", v1\\b.yaml')
        tj = os.path.join(d, "tune.json")
        self.run_tool("tune", ground[0], "--kf", bad, "--out", tuned, "--json", tj, "--max-evals", "200")
        with open(tj) as f:
            t = json.load(f)
        self.assertEqual(t["out"], tuned)
        self.assertGreater(t["held_before"]["samples"], 50, t)
        self.assertLess(t["held_after"]["rms"], t["held_before"]["rms"] / 10, t)
        self.assertLess(t["train_after"]["rms"], t["train_before"]["rms"] / 10, t)
        self.run_tool("replay", ground[0], "--kf", tuned, "--json", out)
        with open(out) as f:
            retuned = json.load(f)
        self.assertLess(max(retuned["prediction"]["rms"]), 0.02, retuned)
        r = subprocess.run([os.path.join(BIN, "ground_station"), "tune", ground[0], "--kf", bad, "--out", tuned],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 2, "an existing preset is not replaced without --force")
        self.assertIn("--force", r.stderr + r.stdout)
        # Without --out, into the working directory: an installed copy's config/ is the system's.
        here = os.path.join(d, "here")
        os.makedirs(here)
        r = subprocess.run([os.path.join(BIN, "ground_station"), "tune", ground[0], "--kf", bad, "--max-evals", "20"],
                           capture_output=True, text=True, timeout=120, cwd=here)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.isfile(os.path.join(here, "kf_tuned.yaml")), os.listdir(here))
        self.assertFalse(os.path.exists(os.path.join(ROOT, "config", "kf_tuned.yaml")))

        # Cut the log mid-record, as a crash would: what is whole still reads and replays.
        with open(ground[0], "rb") as f:
            data = f.read()
        cut = os.path.join(d, "cut.alog")
        with open(cut, "wb") as f:
            f.write(data[: len(data) // 2 + 13])
        self.assertRegex(self.run_tool("log", "info", cut), r"[1-9][0-9]* bytes cut at the end")
        self.run_tool("replay", cut, "--json", out)
        with open(out) as f:
            half = json.load(f)
        self.assertGreater(half["compared"], 100)
        self.assertEqual(half["identical"], half["compared"])


class PaperExperiments(unittest.TestCase):
    def check_prediction(self, s):
        self.assertGreater(s["prediction_samples"], 200)
        self.assertLess(abs(s["prediction_mean_m"][0]), PRED_MEAN_X_M, s)
        self.assertLess(abs(s["prediction_mean_m"][1]), PRED_MEAN_Y_M, s)
        self.assertLess(max(s["prediction_rms_m"]), PRED_RMS_M, s)

    def test_static_platform_lands(self):
        s, code = fly("static", "paper_static")
        self.assertIsNotNone(s, "no summary")
        self.assertTrue(s["landed"], s["outcome"])
        self.assertEqual(code, 0)
        self.assertLess(s["touchdown_error_m"], STATIC_TOUCHDOWN_M)
        self.check_prediction(s)
        self.assertGreater(s["detection_rate"], 0.9)
        self.assertEqual(s["answers_lost"], 0)

    def test_moving_platform_lands(self):
        s, code = fly("moving", "paper_moving")
        self.assertIsNotNone(s, "no summary")
        self.assertTrue(s["landed"], s["outcome"])
        self.assertLess(s["touchdown_error_m"], MOVING_TOUCHDOWN_M)
        self.check_prediction(s)
        self.assertGreater(s["detection_rate"], 0.9)


class Campaign(unittest.TestCase):
    def test_twenty_seeds_of_the_moving_platform_land_at_least_nineteen_times(self):
        out = os.path.join(WORK, "campaign")
        # With a setting of each binary that changes nothing here, written in the report.
        r = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "campaign.py"), "--bin", BIN, "--scenario",
                            "paper_moving", "--runs", "20", "--jobs", "1", "--out", out, "--min-landed", "19",
                            "--set", "runner.stamp_offset_s=0.01", "--ground-set", "camera.layout=marker_earuco.yaml"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("landed", r.stdout)
        with open(os.path.join(out, "campaign.json")) as f:
            self.assertEqual(json.load(f)["settings"], {"drone_app": ["runner.stamp_offset_s=0.01"],
                                                        "ground_station": ["camera.layout=marker_earuco.yaml"]})

    def test_a_setting_that_a_binary_refuses_stops_the_campaign_with_its_words(self):
        """Every run would be refused alike: the campaign stops at the first refusal instead of
        flying them all, and says what the binary said."""
        for option, words in (("--set", "drone_app: configuration error: command line --set runner.nosuch=1: key "
                                        "'runner.nosuch': unknown key"),
                              ("--ground-set", "ground_station: configuration error: command line --set "
                                               "camera.nosuch=1: key 'camera.nosuch': unknown key")):
            out = work_dir("campaign_refused")
            key = "runner.nosuch=1" if option == "--set" else "camera.nosuch=1"
            r = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "campaign.py"), "--bin", BIN,
                                "--scenario", "paper_static", "--runs", "8", "--jobs", "2", "--out", out, option, key],
                               capture_output=True, text=True, timeout=300)
            self.assertNotEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertIn(f"[alight] {words}", r.stderr)
            self.assertLess(len([d for d in os.listdir(out) if d.startswith("seed-")]), 8, "it went on")


class Ports(unittest.TestCase):
    def test_stations_started_together_listen_on_ports_of_their_own(self):
        flights = [alight_sim.Flight(BIN, "paper_static", work_dir(f"ports_{k}"), video=False) for k in range(4)]
        try:
            for f in flights:
                f.start_ground()
            ports = [f.link_port for f in flights]
        finally:
            for f in flights:
                f.stop_ground()
        self.assertNotIn(0, ports)
        self.assertEqual(len(set(ports)), len(ports), ports)
        for f in flights:
            with open(os.path.join(f.out_dir, "ground_station.log")) as log:
                self.assertIn(f"listening on 127.0.0.1:{f.link_port}", log.read())

    def test_a_mocap_port_taken_before_the_drone_binds_it_is_flown_again_on_another(self):
        # Another process holds the port that the run is handed, as a parallel run could.
        holder = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        holder.bind(("127.0.0.1", 0))
        holder.listen(1)
        taken = holder.getsockname()[1]
        handed = []
        real = alight_sim.free_port

        def taken_first():
            handed.append(taken if not handed else real())
            return handed[-1]

        alight_sim.free_port = taken_first
        try:
            once = alight_sim.run_flight(BIN, "paper_static", work_dir("port_taken_once"), video=False, attempts=1)
            handed.clear()
            again = alight_sim.run_flight(BIN, "paper_static", work_dir("port_taken"), video=False)
        finally:
            alight_sim.free_port = real
            holder.close()
        self.assertIsNone(once[0], "with one attempt the run cannot fly")
        self.assertNotEqual(once[1], 0)
        self.assertEqual(handed[0], taken)
        self.assertEqual(len(handed), 2, "a second attempt, on another port")
        self.assertTrue(again[0] and again[0]["landed"], again)


class RigCalibration(unittest.TestCase):
    def test_a_landing_without_a_turn_is_refused_naming_the_turn_and_the_stations_log_is_refused(self):
        """lab_static's landing (take-off, align, descend: no yaw) leaves the camera's offset in
        the body and the marker's in the platform undetermined; calibrate-rig says so, and that
        it reads the drone's log, not the station's; a cut log is read to its cut, and a file
        that is no log is refused."""
        d = work_dir("rig_lab_static")
        logs = os.path.join(d, "logs")
        shutil.rmtree(logs, ignore_errors=True)
        s, _ = alight_sim.run_flight(BIN, "lab_static", d, lockstep=True, video=False,
                                     drone_args=("--record", logs), ground_args=("--record", logs))
        self.assertIsNotNone(s, "no summary")
        drone = [os.path.join(logs, f) for f in os.listdir(logs) if f.startswith("drone_app-")]
        ground = [os.path.join(logs, f) for f in os.listdir(logs) if f.startswith("ground_station-")]
        gs = os.path.join(BIN, "ground_station")
        r = subprocess.run([gs, "calibrate-rig", drone[0]], capture_output=True, text=True, timeout=600)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertRegex(r.stdout, r"the marker found in [1-9]\d\d")
        self.assertIn("cannot calibrate: this flight does not determine the camera's offset in the body from the "
                      "marker's in the platform: turn the drone (yaw) over the marker", r.stdout)
        r = subprocess.run([gs, "calibrate-rig", ground[0]], capture_output=True, text=True, timeout=600)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("calibrate-rig reads drone_app's", r.stderr)
        # A log cut mid-write is read up to the cut, saying so; a file that is no log, or none,
        # is refused saying which.
        with open(drone[0], "rb") as f:
            data = f.read()
        cut, junk = os.path.join(d, "cut.alog"), os.path.join(d, "junk.alog")
        with open(cut, "wb") as f:
            f.write(data[:len(data) // 2])
        with open(junk, "wb") as f:
            f.write(bytes(range(256)) * 4)
        r = subprocess.run([gs, "calibrate-rig", cut], capture_output=True, text=True, timeout=600)
        self.assertIn("cut short", r.stderr)
        self.assertRegex(r.stdout, r"the marker found in [1-9]\d\d")
        r = subprocess.run([gs, "calibrate-rig", junk], capture_output=True, text=True, timeout=600)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("does not begin with a log's header", r.stderr)
        r = subprocess.run([gs, "calibrate-rig", os.path.join(d, "missing.alog")], capture_output=True, text=True,
                           timeout=600)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("cannot read", r.stderr)


    def fly_calibration(self, name, sets=()):
        """lab_static with the calibration pattern before the landing, recorded; its summary and
        the drone's log."""
        d = work_dir(name)
        logs = os.path.join(d, "logs")
        shutil.rmtree(logs, ignore_errors=True)
        sets = ["mission.calibration_flight=true", "scenario.duration_s=90", *sets]
        s, _ = alight_sim.run_flight(BIN, "lab_static", d, lockstep=True, video=False,
                                     drone_args=["--record", logs] + [a for o in sets for a in ("--set", o)])
        self.assertIsNotNone(s, "no summary")
        self.assertTrue(s["landed"], s["outcome"])
        with open(os.path.join(d, "events.csv")) as f:
            st = [r["state"] for r in csv.DictReader(f)]
        self.assertLess(st.index("Calibrate"), st.index("Descend"), st)
        return s, [os.path.join(logs, f) for f in os.listdir(logs) if f.startswith("drone_app-")][0]

    def calibrate_rig(self, *args, code=0):
        r = subprocess.run([os.path.join(BIN, "ground_station"), "calibrate-rig", *args], capture_output=True,
                           text=True, timeout=600)
        self.assertEqual(r.returncode, code, r.stdout + r.stderr)
        return r

    def check_rig(self, out, truth):
        """The camera in the drone's mocap body within 0.2 degrees and 5 mm, the stamp offset
        (against the mocap's arrival, so less its latency) within 2 ms, the marker in the
        platform's mocap body within 5 mm and 0.2 degrees."""
        q = [float(v) for v in re.search(r"camera\.q_body_cam=\[([^\]]+)\]", out).group(1).split(",")]
        t = [float(v) for v in re.search(r"camera\.t_body_cam=\[([^\]]+)\]", out).group(1).split(",")]
        dot = abs(sum(a * b for a, b in zip(q, truth["body_cam"]["q"])))
        self.assertLess(math.degrees(2 * math.acos(min(1.0, dot))), 0.2, out)
        self.assertLess(math.dist(t, truth["body_cam"]["t"]), 0.005, out)
        offset_ms = float(re.search(r"stamp offset\s+([+-][\d.]+) ms", out).group(1))
        self.assertAlmostEqual(offset_ms, 1e3 * (truth["stamp_offset_s"] - truth["mocap_latency_s"]), delta=2.0)
        m = re.search(r"turned ([+-][\d.]+) deg about its z \(\+- [\d.]+\), at x ([+-][\d.]+) y ([+-][\d.]+) m", out)
        # The marker's frame is the platform body's turned over about x (z up), which leaves its
        # x axis where it was: the printed turn is that axis's heading in the body.
        w, x, y, z = truth["platform_target"]["q"]
        yaw = math.degrees(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
        self.assertLess(abs(float(m.group(1)) - yaw), 0.2, (out, yaw))
        self.assertLess(math.dist([float(m.group(2)), float(m.group(3))], truth["platform_target"]["t"][:2]), 0.005,
                        out)

    def test_the_calibration_flight_gives_the_rig_as_the_simulator_made_it(self):
        """With the camera's intrinsics left true: the rig alone. Then the settings it prints,
        applied to lab_moving (the same rig, the platform driving): the station's measure of the
        marker comes within a few millimetres of the truth at each image's stamp, where the
        nominal mount left it 4 cm off; the drone's stamp settings, on top of the camera's
        mount, halve what the mount leaves along the platform's way."""
        true_camera = ["camera_errors.focal_scale=0", "camera_errors.principal_point_px=[0,0]",
                       "camera_errors.distortion=[0,0,0,0,0]"]
        s, log = self.fly_calibration("rig_calibration_flight", true_camera)
        out = self.calibrate_rig(log).stdout
        self.check_rig(out, s["rig_truth"])
        mount = re.search(r"^  (--set camera\.q_body_cam=\S+ --set camera\.t_body_cam=\S+)$", out, re.M).group(1).split()
        stamps = re.search(r"^  (--set runner\.pose_at_stamp=true --set runner\.stamp_offset_s=\S+ "
                           r"--set runner\.target_marker_offset_m=\S+ --set runner\.target_marker_yaw_deg=\S+)$",
                           out, re.M).group(1).split()
        sets = [a for o in true_camera for a in ("--set", o)]

        def vision_x(name, drone=(), ground=()):
            r, _ = alight_sim.run_flight(BIN, "lab_moving", work_dir(name), lockstep=True, video=False,
                                         drone_args=sets + list(drone), ground_args=list(ground))
            self.assertIsNotNone(r, "no summary")
            return abs(r["vision_mean_m"][0]), r["vision_rms_m"][0]
        nominal = vision_x("rig_applied_none")
        mounted = vision_x("rig_applied_mount", ground=mount)
        stamped = vision_x("rig_applied_mount_stamps", drone=stamps, ground=mount)
        self.assertGreater(nominal[0], 0.03, (nominal, mounted, stamped))
        self.assertLess(mounted[0], 0.006, (nominal, mounted, stamped))
        self.assertLess(stamped[0], 0.7 * mounted[0], (nominal, mounted, stamped))
        self.assertLess(stamped[1], mounted[1], (nominal, mounted, stamped))

    def test_with_intrinsics_the_lab_camera_and_the_rig_come_out_together_and_no_file_is_replaced(self):
        """With every one of lab_static's errors (the focal length 3 % long, the principal point
        4 and 3 px off, k1 -0.08 and k2 +0.02 against the nominal file): --intrinsics finds fx, fy
        within 1 %, the principal point within 1 px and k1 within 0.01 (k2 is kept at the
        file's), and the rig as well as with a true camera; the file it writes is not replaced
        by a second run without --force."""
        s, log = self.fly_calibration("rig_calibration_intrinsics")
        cam = os.path.join(os.path.dirname(log), "camera_calibrated.yaml")
        if os.path.exists(cam):
            os.remove(cam)
        out = self.calibrate_rig(log, "--intrinsics", cam).stdout
        self.check_rig(out, s["rig_truth"])
        truth = s["rig_truth"]["camera"]
        fx, fy = (float(v) for v in re.search(r"fx ([\d.]+) fy ([\d.]+) px", out).groups())
        cx, cy = (float(v) for v in re.search(r"cx ([\d.]+) cy ([\d.]+) px", out).groups())
        k1 = float(re.search(r"k1 ([+-][\d.]+)", out).group(1))
        self.assertLess(abs(fx / truth["fx"] - 1), 0.01, out)
        self.assertLess(abs(fy / truth["fy"] - 1), 0.01, out)
        self.assertLess(math.dist([cx, cy], [truth["cx"], truth["cy"]]), 1.0, out)
        self.assertLess(abs(k1 - truth["k1"]), 0.01, out)
        with open(cam) as f:
            self.assertIn("camera_matrix", f.read())
        again = self.calibrate_rig(log, "--intrinsics", cam, code=1)
        self.assertIn("exists: --force replaces it", again.stderr)


class Operator(unittest.TestCase):
    def command(self, f, *args, key=True, timeout_s=10):
        gs = os.path.join(BIN, "ground_station")
        cmd = [gs, "command", *args, "--server", f"127.0.0.1:{f.link_port}", "--timeout", str(timeout_s)]
        if key:
            cmd += ["--key", f.key]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=60)

    def test_a_kill_from_the_command_line_stops_the_motors_in_the_descent(self):
        # Paced at 1x: the descent lasts long enough for three commands from outside.
        f = alight_sim.Flight(BIN, "paper_static", work_dir("operator_kill"), lockstep=False, speed=1.0, video=False)
        f.start_ground()
        f.start_drone(capture=True)
        try:
            self.assertIsNotNone(wait_for_line(f, "mission: Descend"), "never descended")
            # A wrong drone id is refused by the station; an unsigned console gets no answer.
            r = self.command(f, "land", "--drone", "nobody")
            self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
            self.assertIn("no drone 'nobody' is connected", r.stdout)
            r = self.command(f, "kill", key=False, timeout_s=1)
            self.assertEqual(r.returncode, 3, r.stdout + r.stderr)
            r = self.command(f, "kill", "--drone", "ardrone2-01")
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertIn("kill accepted: motors stopped", r.stdout)
            drain(f)
            code = f.wait_drone()
        finally:
            f.stop_ground()
        ev = f.events()
        st = states(ev)
        self.assertIn("Kill", st, ev)
        self.assertEqual(ev[st.index("Kill")][2], "operator kill")
        self.assertNotIn("Landed", st[st.index("Kill"):], "nothing flies after a kill")
        self.assertEqual(code, 3)

    def test_keys_in_the_serve_terminal_abort_then_kill_with_the_status_line_showing_the_drone(self):
        # The station in a pseudo-terminal, as an operator runs it; paced at 1x.
        f = alight_sim.Flight(BIN, "paper_static", work_dir("operator_keys"), lockstep=False, speed=1.0, video=False)
        f.start_ground(terminal=True)
        f.start_drone(capture=True)
        try:
            self.assertIsNotNone(wait_for_line(f, "mission: Descend"), "never descended")
            time.sleep(1.5)  # a telemetry period, for the status area to show the phase
            screen = f.screen()
            self.assertIn("keys: s start  l land  a abort  k k KILL", screen)
            self.assertRegex(screen, r"ardrone2-01  Descend \(.*\) \| battery \d+\.\d\d V \d+% \| loop \d+ Hz")
            self.assertRegex(screen, r"link \d+ fps, rtt \d+\.\d ms, signed")
            self.assertNotIn("status: drone", screen, "the status area's lines also scrolled in the log")
            f.press("a")
            self.assertIsNotNone(wait_for_line(f, "mission: Abort"), "the abort key did nothing")
            # One k only asks; the kill needs the second within a second.
            f.press("k")
            time.sleep(1.3)
            f.press("k")
            time.sleep(0.5)
            self.assertIn("KILL drone ardrone2-01's motors? press k again within 1 s", f.screen())
            f.press("k")
            self.assertIsNotNone(wait_for_line(f, "mission: Kill"), "k k did not kill")
            drain(f)
            code = f.wait_drone()
            deadline = time.time() + 5
            while "kill accepted: motors stopped" not in f.screen() and time.time() < deadline:
                time.sleep(0.1)
            self.assertIn("drone ardrone2-01: kill accepted: motors stopped", f.screen())
        finally:
            f.stop_ground()
        with open(os.path.join(f.out_dir, "ground_station.log")) as log:
            self.assertIn("status: drone ardrone2-01  Descend", log.read(), "the log file lost the status lines")
        ev = f.events()
        st = states(ev)
        self.assertEqual(st.count("Kill"), 1, ev)
        self.assertEqual(ev[st.index("Abort")][2], "operator abort")
        self.assertEqual(ev[st.index("Kill")][2], "operator kill")
        self.assertLess(st.index("Abort"), st.index("Kill"))
        self.assertEqual(code, 3)


class Failsafes(unittest.TestCase):
    def fly_and_kill_the_station_in_descent(self, name, restart_after_s=None, drone_args=(), lines=None):
        """Kills the ground station (SIGKILL) once the drone descends; restarts it on the same
        port restart_after_s after the drone noticed, if given. Returns the flight, finished;
        the drone's console lines after the kill go to the list `lines`, if given."""
        f = alight_sim.Flight(BIN, "paper_static", work_dir(name), video=False, drone_args=drone_args)
        f.start_ground()
        f.start_drone(capture=True)
        try:
            self.assertIsNotNone(wait_for_line(f, "mission: Descend"), "never descended")
            f.stop_ground(signal.SIGKILL)
            if restart_after_s is not None:
                self.assertIsNotNone(wait_for_line(f, "mission: LinkLost"), "the drone did not notice")
                time.sleep(restart_after_s)
                f.start_ground()
            for line in f.lines():
                if lines is not None:
                    lines.append(line)
            f.wait_drone()
        finally:
            f.stop_ground()
        return f

    def test_ground_station_killed_during_descent_then_hold_and_land_in_place(self):
        f = self.fly_and_kill_the_station_in_descent("link_lost")
        ev = f.events()
        st = states(ev)
        self.assertIn("LinkLost", st)
        i = st.index("LinkLost")
        self.assertEqual(st[i + 1:i + 3], ["LandInPlace", "Landed"], ev)
        held = ev[i + 1][0] - ev[i][0]
        self.assertAlmostEqual(held, 5.0, delta=0.2)  # mission.link_lost_land_after_s
        self.assertIn("link still lost", ev[i + 1][2])

    def test_sonar_dead_at_40_cm_in_the_landing_in_place_and_it_still_lands(self):
        # The sonar's last echo stays, stamped when it came: it expires, and the touchdown is
        # found from the accelerometer and the thrust. Before, the motors ran on.
        lines = []
        f = self.fly_and_kill_the_station_in_descent("sonar_dead", drone_args=(
            "--set", "airframe.sonar_dead_below_m=0.4"), lines=lines)
        ev = f.events()
        st = states(ev)
        dead = [ln for ln in lines if "the sonar is dead from t = " in ln]
        self.assertTrue(dead, "the sonar never died")
        dead_t = float(dead[0].split("t = ")[1].split(" ")[0])
        i = st.index("LandInPlace")
        self.assertLess(ev[i][0], dead_t, "the sonar died before the landing in place")
        self.assertEqual(st[i + 1], "Landed", ev)
        self.assertLess(ev[i + 1][0] - dead_t, 10.0, ev)
        s = f.summary()
        self.assertEqual(s["outcome"], "landed", s)

    def test_mocap_lost_at_1_25_m_and_the_descent_touches_down_slowly(self):
        # The drone's body lost 1.25 m above the plate in the descent (1.45 m above the floor):
        # before, the blind descent was open loop at 0.9 of hover thrust and touched down at
        # about 1.7 m/s from 1.5 m. Now it holds a slow vertical speed.
        s, _ = alight_sim.run_flight(BIN, "paper_static", work_dir("mocap_lost"), lockstep=True, video=False,
                                     drone_args=("--set", "mocap_sim.drone_lost_below_m=1.25"))
        ev = alight_sim.Flight.events(type("F", (), {"out_dir": os.path.join(WORK, "mocap_lost")})())
        st = states(ev)
        self.assertIn("MocapLost", st, ev)
        i = st.index("MocapLost")
        self.assertEqual(st[i - 1], "Descend", ev)
        self.assertEqual(st[i + 1], "Landed", ev)
        self.assertLess(abs(s["touchdown_speed_mps"]), 0.6, s)

    def test_ground_station_back_within_the_timeout_and_the_landing_resumes(self):
        f = self.fly_and_kill_the_station_in_descent("link_back", restart_after_s=1.5)
        st = states(f.events())
        i = st.index("LinkLost")
        self.assertEqual(st[i + 1], "Hover", st)
        self.assertNotIn("LandInPlace", st)
        self.assertIn("Descend", st[i + 1:])
        s = f.summary()
        self.assertTrue(s["landed"], s["outcome"])
        self.assertLess(s["touchdown_error_m"], STATIC_TOUCHDOWN_M)

    def test_marker_occluded_for_three_seconds_during_descent(self):
        s, _ = fly("occluded", os.path.join(HERE, "scenarios", "occluded_descent.yaml"))
        ev = alight_sim.Flight.events(type("F", (), {"out_dir": os.path.join(WORK, "occluded")})())
        st = states(ev)
        # The first loss once the occluder is there (it appears at 8 s, in the descent).
        i = next(k for k, e in enumerate(ev) if e[1] == "TargetLost" and e[0] >= 8.0)
        self.assertEqual(st[i - 1], "Descend", st)
        self.assertLess(ev[i][0], 8.0 + 0.5)
        self.assertEqual(st[i + 1], "Search", st)
        self.assertIn("Align", st[i + 2:])
        self.assertIn("Descend", st[i + 2:])
        self.assertTrue(s["landed"], s["outcome"])
        self.assertLess(s["touchdown_error_m"], STATIC_TOUCHDOWN_M)


class Turning(unittest.TestCase):
    def test_a_platform_circling_at_0_2_rad_s_is_landed_on_with_the_turn_model_and_not_without(self):
        """sharp_turn (1.5 m radius at 0.3 m/s, 12 ms exposure): kf_turning.yaml's coordinated
        turn lands within 5 cm; the same route with kf_agile.yaml's constant velocity, whose
        prediction trails the curve, flown by the paper's law (no integral action, which would
        take up some of the trail), does not land before the scenario's time is out."""
        path = os.path.join(alight_sim.ROOT, "config", "scenarios", "sharp_turn.yaml")
        s, _ = fly("sharp_turn", path)
        self.assertIsNotNone(s, "no summary")
        self.assertTrue(s["landed"], s["outcome"])
        self.assertLess(s["touchdown_error_m"], STATIC_TOUCHDOWN_M)
        with open(path) as f:
            agile = f.read().replace("kf: kf_turning.yaml", "kf: kf_agile.yaml")
        other = os.path.join(work_dir("sharp_turn_agile_scenario"), "sharp_turn_agile.yaml")
        os.makedirs(os.path.dirname(other))
        with open(other, "w") as f:
            f.write(agile)
        s, _ = alight_sim.run_flight(BIN, other, work_dir("sharp_turn_agile"), lockstep=True, video=False,
                                     drone_args=("--set", "mission.position_ki=0"))
        self.assertIsNotNone(s, "no summary")
        self.assertFalse(s["landed"], s["outcome"])


class StampCheck(unittest.TestCase):
    """The station's online estimate of how far the poses sent with the images are from the
    instants the images show. In paper_moving the mocap reaches the drone 5 ms after each
    sample; with pose_at_stamp the drone sends each image with the pose that arrived at its
    stamp, less runner.stamp_offset_s: 5 ms old at 0, 25 ms old at 0.020 s."""

    def estimate(self, name, stamp_offset_s):
        d = work_dir(name)
        s, _ = alight_sim.run_flight(BIN, "paper_moving", d, lockstep=True, seed=1, video=False,
                                     drone_args=["--set", "runner.pose_at_stamp=true",
                                                 "--set", f"runner.stamp_offset_s={stamp_offset_s}"])
        self.assertIsNotNone(s, "no summary")
        with open(os.path.join(d, "ground_station.log")) as f:
            log = f.read()
        m = re.search(r"the poses sent with its images were ([-+][0-9.]+) ms \(\+- ([0-9.]+)\) from the instants", log)
        self.assertIsNotNone(m, log[-2000:])
        return float(m.group(1)), float(m.group(2)), log

    def test_the_poses_age_against_their_images_is_estimated_and_an_old_one_warned_of(self):
        near, near_sigma, near_log = self.estimate("stamps_at_0", 0.0)
        old, old_sigma, old_log = self.estimate("stamps_at_20ms", 0.020)
        self.assertLess(abs(near - -5.0), 2.0, near)
        self.assertLess(abs(old - -25.0), 2.0, old)
        self.assertLess(max(near_sigma, old_sigma), 1.5)
        self.assertNotIn("the stamps' calibration is off", near_log)
        self.assertIn("the poses sent with the images are ", old_log)
        self.assertIn("older than the instants the images show", old_log)


class MavlinkOutput(unittest.TestCase):
    """The station's answers as MAVLink LANDING_TARGETs over UDP, to a stand-in autopilot
    written with node-mavlink (tests/tools/mavlink_autopilot.mjs), which also sends it
    heartbeats and TIMESYNC requests; what it received is read back by node-mavlink
    (tests/tools/mavlink_read.mjs): every frame's CRC and every field by an implementation that
    is not ours."""

    NODE_DIR = os.path.join(ROOT, "tests", "tools")

    def fly_with_autopilot(self, name, scenario, ground_args=()):
        d = work_dir(name)
        os.makedirs(d, exist_ok=True)
        port_file, bytes_file = os.path.join(d, "autopilot.port"), os.path.join(d, "autopilot.bin")
        autopilot = subprocess.Popen(["node", os.path.join(self.NODE_DIR, "mavlink_autopilot.mjs"), port_file,
                                      bytes_file, "1"], stdout=subprocess.PIPE, text=True)
        try:
            deadline = time.time() + 30
            while not os.path.isfile(port_file) and time.time() < deadline:
                time.sleep(0.01)
            with open(port_file) as f:
                port = int(f.read())
            s, code = alight_sim.run_flight(BIN, scenario, d, lockstep=True, seed=1, video=False,
                                            ground_args=["--mavlink", f"udp://127.0.0.1:{port}", *ground_args])
        finally:
            autopilot.terminate()
            out, _ = autopilot.communicate(timeout=30)
        self.assertEqual(code, 0, s)
        sent = json.loads(out)
        r = subprocess.run(["node", os.path.join(self.NODE_DIR, "mavlink_read.mjs"), bytes_file], capture_output=True,
                           text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        read = json.loads(r.stdout)
        with open(os.path.join(d, "answers.csv")) as f:
            answers = list(csv.DictReader(f))
        with open(os.path.join(d, "ground_station.log")) as f:
            log = f.read()
        return sent, read, answers, log

    def check_link(self, sent, read, log):
        self.assertEqual(read["crcErrors"], 0)
        self.assertEqual(read["invalid"], 0)
        names = [fr.get("name") for fr in read["frames"]]
        for fr in read["frames"]:
            self.assertEqual((fr["magic"], fr["sysid"], fr["compid"]), (0xFD, 1, 191), fr)
        heartbeats = [fr["fields"] for fr in read["frames"] if fr.get("name") == "HEARTBEAT"]
        self.assertGreaterEqual(len(heartbeats), 1)
        self.assertTrue(all(h["type"] == 18 and h["autopilot"] == 8 for h in heartbeats), heartbeats)
        # Nearly every request answered (the last ones may cross the station's stop).
        self.assertGreater(sent["requests"], 5, sent)
        self.assertGreaterEqual(sent["answered"], sent["requests"] - 3, sent)
        self.assertIn("TIMESYNC", names)
        self.assertIn("autopilot heard", log)
        return [fr["fields"] for fr in read["frames"] if fr.get("name") == "LANDING_TARGET"]

    def test_px4_form_each_answer_with_the_marker_is_the_predicted_position_in_local_ned(self):
        sent, read, answers, log = self.fly_with_autopilot("mavlink_px4", "paper_moving")
        targets = self.check_link(sent, read, log)
        seen = [a for a in answers if a["detected"] == "1" and a["filter_valid"] == "1"]
        self.assertGreater(len(seen), 100)
        self.assertEqual(len(targets), len(seen))
        stamps = [int(t["time_usec"]) for t in targets]
        self.assertEqual(stamps, sorted(stamps))
        for t, a in zip(targets, seen):
            self.assertEqual((t["frame"], t["position_valid"], t["type"]), (1, 1, 2), t)
            self.assertEqual(t["target_num"], 0)
            for axis in "xyz":
                self.assertAlmostEqual(t[axis], float(a["pred_" + axis]), delta=2e-5, msg=(axis, t, a))

    def test_ardupilot_form_is_the_vector_from_the_camera_in_the_body_frame(self):
        sent, read, answers, log = self.fly_with_autopilot("mavlink_ardupilot", "paper_static",
                                                           ["--set", "mavlink.flavour=ardupilot"])
        targets = self.check_link(sent, read, log)
        seen = [a for a in answers if a["detected"] == "1" and a["filter_valid"] == "1"]
        self.assertGreater(len(seen), 100)
        self.assertEqual(len(targets), len(seen))
        for t, a in zip(targets, seen):
            self.assertEqual((t["frame"], t["position_valid"]), (12, 1), t)
            v = (t["x"], t["y"], t["z"])
            # ArduPilot's two readings (angles, and position over distance) give one vector.
            from_angles = (-math.tan(t["angle_y"]), math.tan(t["angle_x"]), 1.0)
            n = math.sqrt(sum(c * c for c in from_angles))
            for got, want in zip(from_angles, v):
                self.assertAlmostEqual(got / n, want / t["distance"], delta=1e-5)
            # Its length is the camera's distance to the predicted target (the camera 2 cm below
            # the body's centre; the image's pose a few ms older than the simulator's truth).
            drone = [float(a["drone_" + k]) for k in "xyz"]
            pred = [float(a["pred_" + k]) for k in "xyz"]
            self.assertGreater(t["z"], 0)
            self.assertAlmostEqual(t["distance"], math.dist(pred, (drone[0], drone[1], drone[2] + 0.02)), delta=0.01,
                                   msg=(t, a))


    def test_over_a_serial_device_each_target_reaches_the_radio(self):
        # A pseudo-terminal stands in for the telemetry radio: what the station writes to it is
        # read off its other end and handed to node-mavlink.
        d = work_dir("mavlink_serial")
        os.makedirs(d, exist_ok=True)
        master, slave = os.openpty()
        chunks, done = [], threading.Event()

        def read_radio():
            while not done.is_set():
                ready, _, _ = select.select([master], [], [], 0.05)
                if ready:
                    try:
                        chunks.append(os.read(master, 65536))
                    except OSError:
                        return

        reader = threading.Thread(target=read_radio)
        reader.start()
        try:
            s, code = alight_sim.run_flight(BIN, "paper_static", d, lockstep=True, seed=1, video=False,
                                            ground_args=["--mavlink", f"serial://{os.ttyname(slave)}:115200"])
        finally:
            done.set()
            reader.join()
            os.close(master)
            os.close(slave)
        self.assertEqual(code, 0, s)
        bytes_file = os.path.join(d, "radio.bin")
        with open(bytes_file, "wb") as f:
            f.write(b"".join(chunks))
        r = subprocess.run(["node", os.path.join(self.NODE_DIR, "mavlink_read.mjs"), bytes_file], capture_output=True,
                           text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        read = json.loads(r.stdout)
        self.assertEqual((read["crcErrors"], read["invalid"]), (0, 0))
        targets = [fr["fields"] for fr in read["frames"] if fr.get("name") == "LANDING_TARGET"]
        with open(os.path.join(d, "answers.csv")) as f:
            seen = [a for a in csv.DictReader(f) if a["detected"] == "1" and a["filter_valid"] == "1"]
        self.assertGreater(len(seen), 100)
        self.assertEqual(len(targets), len(seen))
        for t, a in zip(targets, seen):
            for axis in "xyz":
                self.assertAlmostEqual(t[axis], float(a["pred_" + axis]), delta=2e-5, msg=(axis, t, a))
        self.assertIn("HEARTBEAT", [fr.get("name") for fr in read["frames"]])
        with open(os.path.join(d, "ground_station.log")) as f:
            self.assertNotIn("could not go out", f.read())


class Autopilot(unittest.TestCase):
    """The whole MAVLink path flown: the station sends its LANDING_TARGETs to the simulator's
    stand-in PX4 vehicle (drone_app --autopilot-port), which flies on them alone, as PX4's
    precision landing does, with the station's images streamed from its camera as before."""

    def fly(self, name, scenario, ground_args=()):
        d = work_dir(name)
        s, code = alight_sim.run_flight(BIN, scenario, d, lockstep=True, seed=1, video=False, autopilot=True,
                                        ground_args=ground_args)
        with open(os.path.join(d, "answers.csv")) as f:
            seen = sum(1 for a in csv.DictReader(f) if a["detected"] == "1" and a["filter_valid"] == "1")
        with open(os.path.join(d, "events.csv")) as f:
            steps = [r["reason"].split(":")[0] for r in csv.DictReader(f)]
        with open(os.path.join(d, "ground_station.log")) as f:
            self.assertIn("autopilot heard", f.read())
        with open(os.path.join(d, "drone_app.log")) as f:
            taken = re.search(r"the autopilot took (\d+) LANDING_TARGETs and refused (\d+)", f.read())
        self.assertIsNotNone(taken, "no count of the autopilot's LANDING_TARGETs in the drone's log")
        return s, code, seen, steps, (int(taken[1]), int(taken[2]))

    def check_landing(self, s, code, seen, steps, counts):
        self.assertEqual(code, 0, s)
        self.assertEqual(s["outcome"], "landed")
        self.assertGreater(seen, 100)
        # One LANDING_TARGET for each answer that saw the marker, those lost on the way too.
        self.assertEqual(counts[1], 0)
        self.assertGreaterEqual(counts[0], seen)
        self.assertLessEqual(counts[0], seen + s["answers_lost"])
        self.assertEqual(steps[:4], ["Takeoff", "Start", "HorizontalApproach", "DescendAboveTarget"])
        self.assertEqual(steps[-1], "Landed")
        self.assertNotIn("Fallback", steps)

    def test_on_the_moving_platform_it_lands_on_the_plate_and_a_lead_cancels_its_lag(self):
        plain = self.fly("autopilot_paper_moving", "paper_moving")
        self.check_landing(*plain)
        # A vehicle that flies to the target trails a moving one by speed / MPC_XY_P (0.95 /s):
        # at 0.15 m/s, about 0.16 m. The prediction led by that second lands on the mark.
        led = self.fly("autopilot_paper_moving_led", "paper_moving", ["--set", "mavlink.lead_s=1.05"])
        self.check_landing(*led)
        self.assertLess(led[0]["touchdown_error_m"], MOVING_TOUCHDOWN_M)
        self.assertLess(led[0]["touchdown_error_m"], plain[0]["touchdown_error_m"] / 2)

    def test_the_lab_scenario_with_a_lead_lands_on_the_plate(self):
        s = self.fly("autopilot_lab_moving", "lab_moving", ["--set", "mavlink.lead_s=1.05"])
        self.check_landing(*s)
        self.assertLess(s[0]["touchdown_error_m"], MOVING_TOUCHDOWN_M)

    def test_landing_targets_in_ardupilots_form_are_refused_and_it_lands_without_them(self):
        s, code, seen, steps, counts = self.fly("autopilot_refused", "paper_moving",
                                                ["--set", "mavlink.flavour=ardupilot"])
        self.assertGreater(seen, 10)
        self.assertEqual(counts, (0, seen))
        self.assertNotIn("HorizontalApproach", steps)
        self.assertEqual(steps[-2:], ["Fallback", "Landed"])
        with open(os.path.join(WORK, "autopilot_refused", "drone_app.log")) as f:
            self.assertIn("the autopilot refused a LANDING_TARGET: it takes PX4's form only", f.read())


class LabLink(unittest.TestCase):
    def test_answers_come_after_the_scenarios_delays_and_some_are_lost(self):
        """A link of 25 ms median, 80 ms p99, losing 5 % of the answers: the answers applied
        are that late after their frames' capture (to the next control tick), and about one
        in twenty never is."""
        d = work_dir("lab_link")
        overrides = ["scenario.link_latency_s=0.025", "scenario.link_latency_p99_s=0.08", "scenario.answer_loss=0.05"]
        s, _ = alight_sim.run_flight(BIN, "paper_static", d, lockstep=True, seed=2, video=False,
                                     drone_args=[a for o in overrides for a in ("--set", o)])
        self.assertIsNotNone(s, "no summary")
        self.assertIsNone(s["control_loop"], "lockstep steps the flight core from the world's own loop")
        self.assertGreater(s["frames_sent"], 500)
        lost = s["answers_lost"] / s["frames_sent"]
        self.assertGreater(lost, 0.025, s)
        self.assertLess(lost, 0.08, s)
        import csv
        with open(os.path.join(d, "answers.csv")) as f:
            late = sorted(float(r["t_applied"]) - float(r["t_capture"]) for r in csv.DictReader(f))
        median, p99 = late[len(late) // 2], late[len(late) * 99 // 100]
        self.assertGreaterEqual(median, 0.025, median)
        self.assertLess(median, 0.032, median)
        self.assertGreater(p99, 0.065, p99)
        self.assertLess(p99, 0.100, p99)


    def test_paced_with_the_scenarios_delays_answers_come_late_and_some_are_lost(self):
        """The same link in a paced run (4x wall time), with paced_delays: each answer is held
        back to its drawn delay after its frame's capture, on top of the loopback's own."""
        d = work_dir("lab_link_paced")
        overrides = ["scenario.link_latency_s=0.025", "scenario.link_latency_p99_s=0.08", "scenario.answer_loss=0.05",
                     "scenario.paced_delays=true"]
        s, _ = alight_sim.run_flight(BIN, "paper_static", d, lockstep=False, speed=4.0, seed=2, video=False,
                                     drone_args=[a for o in overrides for a in ("--set", o)])
        self.assertIsNotNone(s, "no summary")
        lost = s["answers_lost"] / s["frames_sent"]
        self.assertGreater(lost, 0.02, s)
        self.assertLess(lost, 0.09, s)
        import csv
        with open(os.path.join(d, "answers.csv")) as f:
            late = sorted(float(r["t_applied"]) - float(r["t_capture"]) for r in csv.DictReader(f))
        self.assertGreaterEqual(late[len(late) // 2], 0.025)
        self.assertGreater(late[len(late) * 99 // 100], 0.065)
        # Paced, the drone flew its own runtime (FlightRunner's threads on the simulated devices):
        # its control loop reports its cycles, about 200 a simulated second.
        loop = s["control_loop"]
        self.assertIsNotNone(loop, s)
        self.assertGreater(loop["cycles"], 0.5 * 200 * s["sim_time_s"], loop)


class Determinism(unittest.TestCase):
    def test_same_seed_same_logs_and_another_seed_differs(self):
        runs = []
        for name, seed in (("seed7a", 7), ("seed7b", 7), ("seed8", 8)):
            s, _ = fly(name, "paper_moving", seed)
            self.assertTrue(s and s["landed"], name)
            runs.append(os.path.join(WORK, name))
        for f in ("flight.csv", "answers.csv", "events.csv"):
            self.assertTrue(filecmp.cmp(os.path.join(runs[0], f), os.path.join(runs[1], f), shallow=False), f)
        self.assertFalse(filecmp.cmp(os.path.join(runs[0], "flight.csv"), os.path.join(runs[2], "flight.csv"),
                                     shallow=False))


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("tests", nargs="*")
    a, rest = ap.parse_known_args()
    BIN, WORK = a.bin, a.work
    os.makedirs(WORK, exist_ok=True)
    unittest.main(argv=[sys.argv[0]] + a.tests + rest, verbosity=2)
