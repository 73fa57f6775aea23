"""Runs one simulated flight: a ground_station and a `drone_app --platform sim` on free local
ports, the drone in the foreground, the station stopped when the drone is done. Shared by the
demo and the campaign; standard library only."""

import json
import os
import signal
import socket
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIG = os.path.join(ROOT, "config")


def scenario_path(name_or_file):
    if "/" in name_or_file or name_or_file.endswith(".yaml"):
        return os.path.abspath(name_or_file)
    return os.path.join(CONFIG, "scenarios", name_or_file + ".yaml")


def scenario_info(name_or_file):
    """The scenario's name and filter preset, read the way drone_app reads them."""
    import yaml  # Debian's python3-yaml; only needed here

    path = scenario_path(name_or_file)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no scenario '{name_or_file}' ({path}); see config/scenarios/")
    with open(path) as f:
        doc = yaml.safe_load(f) or {}
    sc = doc.get("scenario", {}) or {}
    return {
        "path": path,
        "name": sc.get("name", os.path.splitext(os.path.basename(path))[0]),
        "kf": sc.get("kf", "kf_paper_static.yaml"),
    }


def free_port():
    """A port free for both TCP and UDP now (VRPN uses both on one number)."""
    for _ in range(50):
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as t:
            t.bind(("127.0.0.1", 0))
            port = t.getsockname()[1]
            try:
                with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as u:
                    u.bind(("127.0.0.1", port))
                return port
            except OSError:
                continue
    raise RuntimeError("no free local port")


def run_flight(bin_dir, scenario, out_dir, lockstep=True, speed=1.0, seed=None, video=True, view=False,
               timeout_s=900, quiet=True):
    """Flies one run into out_dir; returns (summary dict or None, drone exit code)."""
    info = scenario_info(scenario)
    os.makedirs(out_dir, exist_ok=True)
    link_port, mocap_port = free_port(), free_port()
    while mocap_port == link_port:
        mocap_port = free_port()
    common = ["--set", f"link.port={link_port}", "--set", f"mocap.server=127.0.0.1:{mocap_port}"]
    gs_cmd = [os.path.join(bin_dir, "ground_station"), "--kf", info["kf"], "--set", "link.bind_address=127.0.0.1",
              "--log-file", os.path.join(out_dir, "ground_station.log")] + common
    if video:
        gs_cmd += ["--video", os.path.join(out_dir, "camera.avi")]
    if view:
        gs_cmd += ["--view"]
    drone_cmd = [os.path.join(bin_dir, "drone_app"), "--platform", "sim", "--scenario", info["path"], "--out", out_dir,
                 "--log-file", os.path.join(out_dir, "drone_app.log")] + common
    drone_cmd += ["--lockstep"] if lockstep else ["--speed", str(speed)]
    if seed is not None:
        drone_cmd += ["--seed", str(seed)]
    devnull = subprocess.DEVNULL
    gs = subprocess.Popen(gs_cmd, stdout=devnull, stderr=devnull)
    code = None
    try:
        drone = subprocess.Popen(drone_cmd, stdout=devnull if quiet else subprocess.PIPE, stderr=devnull, text=True)
        if not quiet:
            # The mission's transitions and any trouble, as they happen; the rest is in the log.
            for line in drone.stdout:
                if " mission: " in line or " warning " in line or " error " in line or " critical " in line:
                    print("  " + line.rstrip().split(" ", 2)[-1])
        try:
            code = drone.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            drone.send_signal(signal.SIGINT)
            code = drone.wait(timeout=30)
    finally:
        gs.send_signal(signal.SIGINT)
        try:
            gs.wait(timeout=30)
        except subprocess.TimeoutExpired:
            gs.kill()
    summary_file = os.path.join(out_dir, "summary.json")
    summary = None
    if os.path.isfile(summary_file):
        with open(summary_file) as f:
            summary = json.load(f)
    with open(os.path.join(out_dir, "commands.txt"), "w") as f:
        f.write(" ".join(gs_cmd) + "\n" + " ".join(drone_cmd) + "\n")
    return summary, code


def timestamp():
    return time.strftime("%Y%m%d-%H%M%S")
