"""Runs one simulated flight: a ground_station and a `drone_app --platform sim` on free local
ports, the drone in the foreground, the station stopped when the drone is done. Shared by the
demo and the campaign; standard library only."""

import fcntl
import json
import os
import pty
import shutil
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
    """The scenario's name, description and filter preset, read the way drone_app reads them."""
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
        "description": sc.get("description", ""),
        "kf": sc.get("kf", "kf_paper_static.yaml"),
    }


def scenario_names():
    """Every scenario in config/scenarios/, by name."""
    folder = os.path.join(CONFIG, "scenarios")
    return sorted(os.path.splitext(f)[0] for f in os.listdir(folder) if f.endswith(".yaml"))


_ports_given = set()
_ports_lock = threading.Lock()


def free_port():
    """A port free for both TCP and UDP now (VRPN uses both on one number), and never one this
    process has handed out before. Another process can still take it before the binary binds
    it: run_flight then flies again on another (see PORT_TAKEN)."""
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


_key_made = {}
_key_lock = threading.Lock()


def link_key(bin_dir, path):
    """A link key at path (mode 600), made by `ground_station keygen` once for this process
    and copied for each later run: a campaign's runs need no key of their own, and each keygen
    would start the station's binary once more (0.2-0.3 s of loading its libraries)."""
    with _key_lock:
        if os.path.exists(path):
            os.remove(path)
        made = _key_made.get(bin_dir)
        if made and os.path.isfile(made):
            shutil.copy2(made, path)
            return
        subprocess.run([os.path.join(bin_dir, "ground_station"), "keygen", path], check=True,
                       stdout=subprocess.DEVNULL)
        _key_made[bin_dir] = path


# What drone_app logs when its simulated mocap server, or its stand-in autopilot, cannot have
# its port.
PORT_TAKEN = ("sim: cannot serve mocap on", "sim: cannot serve the autopilot's MAVLink on")


class GroundStationFailed(RuntimeError):
    """The station exited, or did not listen, before a drone could be started."""


class Flight:
    """One simulated flight's two processes. The ground station listens on a port of the
    kernel's choosing (link.port=0), which it writes to a file that the drone's command is
    made from, so no two flights can be given one link port. The mocap port is the drone's
    (it plays the motion-capture system) and is chosen before either starts. The ground
    station can be killed and restarted on its port while the drone flies (the failsafe tests
    do). With autopilot, the drone flies as a PX4 vehicle's precision landing does, on the
    LANDING_TARGETs the station sends it over MAVLink (drone_app --autopilot-port; lockstep
    only)."""

    def __init__(self, bin_dir, scenario, out_dir, lockstep=True, speed=1.0, seed=None, video=True, view=False,
                 drone_args=(), ground_args=(), autopilot=False):
        self.info = scenario_info(scenario)
        self.out_dir = out_dir
        os.makedirs(out_dir, exist_ok=True)
        self.mocap_port = free_port()
        # The link is signed, as it should be in a lab.
        self.key = os.path.join(out_dir, "link.key")
        link_key(bin_dir, self.key)
        self.link_port = 0
        self.port_file = os.path.join(out_dir, "link.port")
        common = ["--set", f"mocap.server=127.0.0.1:{self.mocap_port}", "--key", self.key]
        # The station starts first, so its mocap client finds no server at first; asking every
        # 20 ms, not at a lab's pace, it is there as soon as the drone is (a lockstep flight
        # waits for it).
        self.gs_base = [os.path.join(bin_dir, "ground_station"), "--kf", self.info["kf"], "--set",
                        "link.bind_address=127.0.0.1", "--log-file", os.path.join(out_dir, "ground_station.log")]
        self.gs_base += [a for k in ("reconnect_min_s", "reconnect_max_s", "lob_retry_s")
                         for a in ("--set", f"mocap.{k}=0.02")]
        self.gs_base += common
        if autopilot:
            self.autopilot_port = free_port()
            self.gs_base += ["--mavlink", f"udp://127.0.0.1:{self.autopilot_port}"]
        self.gs_base += list(ground_args)
        if video:
            self.gs_base += ["--video", os.path.join(out_dir, "camera.mp4")]
        if view:
            self.gs_base += ["--view"]
        self.drone_base = [os.path.join(bin_dir, "drone_app"), "--platform", "sim", "--scenario", self.info["path"],
                           "--out", out_dir, "--log-file", os.path.join(out_dir, "drone_app.log")] + common
        self.drone_base += ["--lockstep"] if lockstep else ["--speed", str(speed)]
        if seed is not None:
            self.drone_base += ["--seed", str(seed)]
        if autopilot:
            self.drone_base += ["--autopilot-port", str(self.autopilot_port)]
        self.drone_base += list(drone_args)
        self.gs = None
        self.terminal = None
        self.drone = None

    @property
    def gs_cmd(self):
        """The station's command: on any free port the first time, on the same one after."""
        extra = ["--set", f"link.port={self.link_port}"]
        if not self.link_port:
            extra += ["--port-file", self.port_file]
        return self.gs_base + extra

    @property
    def drone_cmd(self):
        return self.drone_base + ["--set", f"link.port={self.link_port}"]

    def _await_port(self, timeout_s=30):
        deadline = time.time() + timeout_s
        while time.time() < deadline:
            if os.path.isfile(self.port_file):
                with open(self.port_file) as f:
                    self.link_port = int(f.read())
                return
            if self.gs.poll() is not None:
                raise GroundStationFailed(f"ground_station exited ({self.gs.returncode}) before listening; "
                                          f"see {self.out_dir}/ground_station.log")
            time.sleep(0.005)
        self.gs.kill()
        self.gs.wait()
        self.gs = None
        raise GroundStationFailed(f"ground_station did not listen within {timeout_s} s")

    def start_ground(self, terminal=False):
        """With terminal, the station runs in a pseudo-terminal as an operator would run it: its
        console reads keys (press()) and draws its status area (screen())."""
        first = not self.link_port
        if first and os.path.exists(self.port_file):
            os.remove(self.port_file)
        if not terminal:
            self.gs = subprocess.Popen(self.gs_cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            if first:
                self._await_port()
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
        if first:
            self._await_port()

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
        with open(os.path.join(self.out_dir, "commands.txt"), "w") as f:
            f.write(" ".join(self.gs_cmd) + "\n" + " ".join(self.drone_cmd) + "\n")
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

    def port_was_taken(self):
        try:
            with open(os.path.join(self.out_dir, "drone_app.log"), errors="replace") as f:
                log = f.read()
                return any(m in log for m in PORT_TAKEN)
        except OSError:
            return False

    def events(self):
        """The mission's transitions: (t, state, reason) from events.csv."""
        import csv

        path = os.path.join(self.out_dir, "events.csv")
        if not os.path.isfile(path):
            return []
        with open(path) as f:
            return [(float(r["t"]), r["state"], r["reason"]) for r in csv.DictReader(f)]


def run_flight(bin_dir, scenario, out_dir, lockstep=True, speed=1.0, seed=None, video=True, view=False,
               timeout_s=900, quiet=True, drone_args=(), ground_args=(), attempts=3, autopilot=False):
    """Flies one run into out_dir; returns (summary dict or None, drone exit code). A run whose
    mocap or autopilot port another process took in the meantime is flown again on another,
    up to `attempts` times in all."""
    for attempt in range(attempts):
        flight = Flight(bin_dir, scenario, out_dir, lockstep, speed, seed, video, view, drone_args, ground_args,
                        autopilot)
        flight.start_ground()
        try:
            flight.start_drone(capture=not quiet)
            if not quiet:
                # The mission's transitions and any trouble, as they happen; the rest is in the log.
                for line in flight.lines():
                    trouble = any(f"] {level} " in line for level in ("warning", "error", "critical"))
                    if (" mission: " in line or " autopilot: " in line or trouble) and "client stopping" not in line:
                        print("  " + line.split(" ", 2)[-1])
            code = flight.wait_drone(timeout_s)
        finally:
            flight.stop_ground()
        if code == 0 or attempt + 1 == attempts or not flight.port_was_taken():
            return flight.summary(), code


def add_set_options(ap):
    """The demo's and the campaign's way to change a setting of either binary for a flight."""
    ap.add_argument("--set", dest="drone_set", action="append", default=[], metavar="KEY=VALUE",
                    help="a drone_app setting, a scenario's keys included (drone_app --help-params); repeatable")
    ap.add_argument("--ground-set", action="append", default=[], metavar="KEY=VALUE",
                    help="a ground_station setting (ground_station --help-params); repeatable")
    ap.add_argument("--autopilot", action="store_true",
                    help="lockstep: the drone flies as a PX4 vehicle's precision landing does, on the station's "
                         "MAVLink LANDING_TARGETs (docs/px4-ardupilot.md)")


def set_args(a):
    """(drone_app's, ground_station's) command-line options of add_set_options' arguments."""
    return [x for o in a.drone_set for x in ("--set", o)], [x for o in a.ground_set for x in ("--set", o)]


def set_options_text(a):
    """The same, as they are typed after ./alight demo or campaign: for a command to print."""
    import shlex

    return "".join(f" --set {shlex.quote(o)}" for o in a.drone_set) + \
        "".join(f" --ground-set {shlex.quote(o)}" for o in a.ground_set) + (" --autopilot" if a.autopilot else "")


def timestamp():
    return time.strftime("%Y%m%d-%H%M%S")
