"""Runs one simulated flight: a ground_station and a `drone_app --platform sim` on free local
ports, the drone in the foreground, the station stopped when the drone is done. Shared by the
demo and the campaign; standard library only."""

import fcntl
import json
import os
import pty
import signal
import socket
import struct
import subprocess
import termios
import threading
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


_ports_given = set()
_ports_lock = threading.Lock()


def free_port():
    """A port free for both TCP and UDP now (VRPN uses both on one number), and never one this
    process has handed out before: a campaign's parallel runs, each asking before its binaries
    bind, would otherwise be given the same one."""
    with _ports_lock:
        for _ in range(200):
            with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as t:
                t.bind(("127.0.0.1", 0))
                port = t.getsockname()[1]
                if port in _ports_given:
                    continue
                try:
                    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as u:
                        u.bind(("127.0.0.1", port))
                except OSError:
                    continue
                _ports_given.add(port)
                return port
    raise RuntimeError("no free local port")


class Flight:
    """One simulated flight's two processes. The ground station can be killed and restarted on
    its port while the drone flies (the failsafe tests do)."""

    def __init__(self, bin_dir, scenario, out_dir, lockstep=True, speed=1.0, seed=None, video=True, view=False,
                 drone_args=(), ground_args=()):
        self.info = scenario_info(scenario)
        self.out_dir = out_dir
        os.makedirs(out_dir, exist_ok=True)
        link_port, mocap_port = free_port(), free_port()
        while mocap_port == link_port:
            mocap_port = free_port()
        # The link is signed, as it should be in a lab: a fresh key for each run.
        key = os.path.join(out_dir, "link.key")
        if os.path.exists(key):
            os.remove(key)
        subprocess.run([os.path.join(bin_dir, "ground_station"), "keygen", key], check=True, stdout=subprocess.DEVNULL)
        common = ["--set", f"link.port={link_port}", "--set", f"mocap.server=127.0.0.1:{mocap_port}", "--key", key]
        self.link_port, self.key = link_port, key
        self.gs_cmd = [os.path.join(bin_dir, "ground_station"), "--kf", self.info["kf"], "--set",
                       "link.bind_address=127.0.0.1", "--log-file", os.path.join(out_dir, "ground_station.log")]
        self.gs_cmd += common + list(ground_args)
        if video:
            self.gs_cmd += ["--video", os.path.join(out_dir, "camera.avi")]
        if view:
            self.gs_cmd += ["--view"]
        self.drone_cmd = [os.path.join(bin_dir, "drone_app"), "--platform", "sim", "--scenario", self.info["path"],
                          "--out", out_dir, "--log-file", os.path.join(out_dir, "drone_app.log")] + common
        self.drone_cmd += ["--lockstep"] if lockstep else ["--speed", str(speed)]
        if seed is not None:
            self.drone_cmd += ["--seed", str(seed)]
        self.drone_cmd += list(drone_args)
        self.gs = None
        self.terminal = None
        self.drone = None
        with open(os.path.join(out_dir, "commands.txt"), "w") as f:
            f.write(" ".join(self.gs_cmd) + "\n" + " ".join(self.drone_cmd) + "\n")

    def start_ground(self, terminal=False):
        """With terminal, the station runs in a pseudo-terminal as an operator would run it: its
        console reads keys (press()) and draws its status area (screen())."""
        if not terminal:
            self.gs = subprocess.Popen(self.gs_cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            return
        master, slave = pty.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 50, 250, 0, 0))
        # Its own session, with the terminal as its controlling one, in the foreground: as from a shell.
        self.gs = subprocess.Popen(self.gs_cmd, stdin=slave, stdout=slave, stderr=slave, start_new_session=True,
                                   preexec_fn=lambda: fcntl.ioctl(0, termios.TIOCSCTTY, 0))
        os.close(slave)
        self.terminal, self.screen_bytes = master, bytearray()
        self.screen_lock = threading.Lock()

        def read():
            while True:
                try:
                    b = os.read(master, 65536)
                except OSError:
                    return
                if not b:
                    return
                with self.screen_lock:
                    self.screen_bytes += b

        self.screen_reader = threading.Thread(target=read, daemon=True)
        self.screen_reader.start()

    def press(self, keys):
        os.write(self.terminal, keys.encode())

    def screen(self):
        """All the station's terminal has shown so far, escape sequences and all."""
        with self.screen_lock:
            return self.screen_bytes.decode(errors="replace")

    def stop_ground(self, sig=signal.SIGINT):
        if self.gs is None:
            return
        self.gs.send_signal(sig)
        try:
            self.gs.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.gs.kill()
            self.gs.wait()
        self.gs = None
        if getattr(self, "terminal", None) is not None:
            self.screen_reader.join(timeout=5)
            os.close(self.terminal)
            self.terminal = None

    def start_drone(self, capture=False):
        # Its log is on stderr, its summary on stdout: both, in order, when captured.
        out = subprocess.PIPE if capture else subprocess.DEVNULL
        err = subprocess.STDOUT if capture else subprocess.DEVNULL
        self.drone = subprocess.Popen(self.drone_cmd, stdout=out, stderr=err, text=True)

    def lines(self):
        """The drone's console lines as they come (start_drone(capture=True) first)."""
        for line in self.drone.stdout:
            yield line.rstrip()

    def wait_drone(self, timeout_s=900):
        try:
            return self.drone.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.drone.send_signal(signal.SIGINT)
            return self.drone.wait(timeout=30)

    def summary(self):
        path = os.path.join(self.out_dir, "summary.json")
        if not os.path.isfile(path):
            return None
        with open(path) as f:
            return json.load(f)

    def events(self):
        """The mission's transitions: (t, state, reason) from events.csv."""
        import csv

        path = os.path.join(self.out_dir, "events.csv")
        if not os.path.isfile(path):
            return []
        with open(path) as f:
            return [(float(r["t"]), r["state"], r["reason"]) for r in csv.DictReader(f)]


def run_flight(bin_dir, scenario, out_dir, lockstep=True, speed=1.0, seed=None, video=True, view=False,
               timeout_s=900, quiet=True, drone_args=(), ground_args=()):
    """Flies one run into out_dir; returns (summary dict or None, drone exit code)."""
    flight = Flight(bin_dir, scenario, out_dir, lockstep, speed, seed, video, view, drone_args, ground_args)
    flight.start_ground()
    try:
        flight.start_drone(capture=not quiet)
        if not quiet:
            # The mission's transitions and any trouble, as they happen; the rest is in the log.
            for line in flight.lines():
                trouble = any(f"] {level} " in line for level in ("warning", "error", "critical"))
                if (" mission: " in line or trouble) and "client stopping" not in line:
                    print("  " + line.split(" ", 2)[-1])
        code = flight.wait_drone(timeout_s)
    finally:
        flight.stop_ground()
    return flight.summary(), code


def timestamp():
    return time.strftime("%Y%m%d-%H%M%S")
