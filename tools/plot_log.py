"""The demo's figures from any flight log, through the CSVs of `ground_station log export`:
altitude with the detection flag, x and y of the target (mocap truth, vision measurement,
filtered estimate, N-step prediction), the predicted velocities, and the prediction error
against the truth its horizon later. With the target on mocap, everything is placed on the
mocap server's timeline as `ground_station replay` places it (a frame at the newest target
sample that arrived before it), so a lockstep simulation plots on the world's time; without it,
on the recording process's clock. Seconds from the first sample. Run by
`ground_station log plot` with Debian's /usr/bin/python3.

usage: plot_log.py CSV_DIR OUT_DIR"""

import bisect
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_flight import floats, plt, read_csv, saver  # noqa: E402


def load(csv_dir, name):
    path = os.path.join(csv_dir, name + ".csv")
    if not os.path.exists(path):
        return {}, 0
    return read_csv(path)


def interp(ts, vs, t):
    i = bisect.bisect_left(ts, t)
    if i == 0 or i >= len(ts):
        return None
    a, b = ts[i - 1], ts[i]
    if b - a > 0.1:
        return None
    u = (t - a) / (b - a)
    return vs[i - 1] + u * (vs[i] - vs[i - 1])


def main(csv_dir, out_dir):
    images, n_img = load(csv_dir, "images")
    states, n_st = load(csv_dir, "target_states")
    # The recorder names the two bodies by their roles.
    target, n_target = load(csv_dir, "mocap_target")
    drone, n_drone = load(csv_dir, "mocap_drone")
    if not (n_img or n_st or n_target or n_drone):
        sys.exit("plot_log: the log has no frames, answers or mocap to plot")
    # Arrival (record) time -> the mocap server's time of the newest target sample by then.
    anchors = sorted((float(t), float(st)) for t, st in zip(target.get("time_ns", []), target.get("server_time_s", [])))
    arrival = [a[0] for a in anchors]

    def place(record_ns):
        if not anchors:
            return float(record_ns) * 1e-9
        i = bisect.bisect_right(arrival, float(record_ns))
        return anchors[max(i - 1, 0)][1]

    # An answer sits where its frame arrived; a frame the drone sent (a drone log) where it went.
    frame_at = {}
    if n_img:
        for t, c, q in zip(images["time_ns"], images["capture_time_ns"], images["frame_seq"]):
            frame_at.setdefault((c, q), place(t))
    img_t = [place(t) for t in images.get("time_ns", [])]
    st_t = [frame_at.get((c, q), place(t)) for t, c, q in
            zip(states.get("time_ns", []), states.get("capture_time_ns", []), states.get("frame_seq", []))]
    def mocap_times(body):
        return [float(v) if anchors else float(t) * 1e-9 for t, v in zip(body.get("time_ns", []), body.get("server_time_s", []))]

    target_t, drone_t = mocap_times(target), mocap_times(drone)
    t0 = min(x for x in (img_t[:1] + st_t[:1] + target_t[:1] + drone_t[:1]))
    img_t = [t - t0 for t in img_t]
    st_t = [t - t0 for t in st_t]
    target_t = [t - t0 for t in target_t]
    drone_t = [t - t0 for t in drone_t]
    os.makedirs(out_dir, exist_ok=True)
    written = []
    save = saver(out_dir, written)

    truth = {axis: (target_t, floats(target, axis + "_m")) for axis in ("x", "y")} if n_target else {}
    drone_z = [-v for v in floats(drone, "z_m")] if n_drone else []
    ts = st_t
    detected = [int(v) for v in states.get("detected", [])]

    if n_img or drone_t:
        fig, ax = plt.subplots(figsize=(8, 3.5))
        if n_img:
            alt = [-v for v in floats(images, "z_m")]
            ax.plot(img_t, alt, label="drone altitude (pose in the frames)")
        elif drone_t:
            ax.plot(drone_t, drone_z, label="drone altitude (mocap)")
        if ts:
            ax2 = ax.twinx()
            ax2.step(ts, detected, where="post", color="tab:green", alpha=0.5, label="detected")
            ax2.set_ylim(-0.1, 1.5)
            ax2.set_ylabel("detected")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("m")
        ax.legend(loc="upper right")
        save(fig, "altitude.png")

    if ts:
        for i, axis in enumerate(("x", "y")):
            fig, ax = plt.subplots(figsize=(8, 3.5))
            if axis in truth and truth[axis][0]:
                ax.plot(truth[axis][0], truth[axis][1], color="k", label="truth (mocap)")
            meas = [(t, v) for t, v, d in zip(ts, floats(states, f"meas_{axis}_m"), detected) if d]
            if meas:
                ax.plot(*zip(*meas), ".", ms=2, color="tab:orange", label="vision")
            valid = [int(v) for v in states["filter_valid"]]
            filt = [(t, v) for t, v, ok in zip(ts, floats(states, f"filt_{axis}_m"), valid) if ok]
            pred = [(t, v) for t, v, ok in zip(ts, floats(states, f"pred_{axis}_m"), valid) if ok]
            if filt:
                ax.plot(*zip(*filt), color="tab:blue", lw=1, label="filtered")
            if pred:
                ax.plot(*zip(*pred), color="tab:red", lw=1, label="N-step prediction")
            ax.set_xlabel("t (s)")
            ax.set_ylabel(f"target {axis} (m)")
            ax.legend(loc="best")
            save(fig, f"target_{axis}.png")

        fig, ax = plt.subplots(figsize=(8, 3.5))
        valid = [int(v) for v in states["filter_valid"]]
        for axis in ("vx", "vy"):
            pts = [(t, v) for t, v, ok in zip(ts, floats(states, f"pred_{axis}_mps"), valid) if ok]
            if pts:
                ax.plot(*zip(*pts), label=f"predicted {axis}")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("m/s")
        ax.legend(loc="best")
        save(fig, "velocity.png")

        if truth.get("x") and truth["x"][0]:
            horizon = floats(states, "horizon_s")
            fig, ax = plt.subplots(figsize=(8, 3.5))
            for axis in ("x", "y"):
                err = []
                for t, v, h, ok in zip(ts, floats(states, f"pred_{axis}_m"), horizon, valid):
                    tr = interp(truth[axis][0], truth[axis][1], t + h) if ok else None
                    if tr is not None:
                        err.append((t, v - tr))
                if err:
                    ax.plot(*zip(*err), lw=1, label=f"prediction error {axis}")
            ax.axhline(0, color="0.5", lw=0.5)
            ax.set_xlabel("t (s)")
            ax.set_ylabel("m")
            ax.legend(loc="best")
            save(fig, "prediction_error.png")
    for p in written:
        print(p)
    return 0 if written else 1


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
