"""The paper's figures (5 to 11) from one simulated run's CSVs, as PNGs next to them:
altitude with the detection flag, x and y of the target (truth, vision estimate, N-step
prediction), the predicted velocities, plus a top view and the prediction error. Run with
Debian's /usr/bin/python3 (python3-matplotlib)."""

import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    cols = {}
    for r in rows:
        for k, v in r.items():
            cols.setdefault(k, []).append(v)
    return cols, len(rows)


def column(cols, key):
    """A column's values; none when the file has no rows (a flight that got no answers)."""
    return cols.get(key, [])


def floats(cols, key):
    return [float(v) for v in column(cols, key)]


def saver(out_dir, written):
    """save(fig, name): the figure as out_dir/name, its path appended to written."""

    def save(fig, name):
        path = os.path.join(out_dir, name)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)

    return save


def shade_states(ax, t, states, names=("Descend", "Touchdown")):
    """Background bands where the mission was landing."""
    start = None
    for ti, s in zip(t, states):
        if s in names and start is None:
            start = ti
        elif s not in names and start is not None:
            ax.axvspan(start, ti, color="0.92", zorder=0)
            start = None
    if start is not None:
        ax.axvspan(start, t[-1], color="0.92", zorder=0)


def plot_run(run_dir):
    flight, n = read_csv(os.path.join(run_dir, "flight.csv"))
    answers, m = read_csv(os.path.join(run_dir, "answers.csv"))
    if n == 0:
        raise ValueError(f"{run_dir}/flight.csv has no rows")
    t = floats(flight, "t")
    states = flight["state"]
    at = floats(answers, "t_capture")
    det = [v == "1" for v in column(answers, "detected")]
    valid = [v == "1" for v in column(answers, "filter_valid")]
    horizon = floats(answers, "horizon_s")
    t_pred = [a + h for a, h in zip(at, horizon)]
    written = []
    save = saver(run_dir, written)

    # Figures 5 and 9: altitude, the detection flag, and the vision estimate of the target's z.
    fig, ax = plt.subplots(figsize=(8, 4))
    shade_states(ax, t, states)
    ax.plot(t, [-z for z in floats(flight, "z")], label="drone altitude (truth)", color="C0")
    ax.plot(t, [-z for z in floats(flight, "z_d")], "--", label="altitude setpoint", color="C0", alpha=0.5)
    ax.plot(t, [-z for z in floats(flight, "target_z")], label="platform top (truth)", color="0.4")
    ax.plot([a for a, d in zip(at, det) if d], [-float(z) for z, d in zip(column(answers, "meas_z"), det) if d], ".",
            ms=2, label="target z, vision", color="C2")
    ax.step(at, [0.1 * d for d in det], where="post", label="detected (flag x 0.1)", color="C1", lw=0.8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("height (m)")
    ax.set_title("Altitude and marker detection (grey: descending)")
    ax.legend(loc="upper right", fontsize=8)
    save(fig, "altitude.png")

    # Figures 6, 7, 10, 11: x and y of the target.
    for axis in ("x", "y"):
        fig, ax = plt.subplots(figsize=(8, 4))
        shade_states(ax, t, states)
        ax.plot(t, floats(flight, f"target_{axis}"), label=f"{axis}_t truth", color="k", lw=1.2)
        ax.plot([a for a, d in zip(at, det) if d],
                [float(v) for v, d in zip(column(answers, f"meas_{axis}"), det) if d], ".", ms=2,
                label=f"{axis} vision estimate", color="C2")
        ax.plot([a for a, v in zip(t_pred, valid) if v],
                [float(p) for p, v in zip(column(answers, f"pred_{axis}"), valid) if v],
                label=f"{axis} N-step prediction", color="C3", lw=1)
        ax.plot(t, floats(flight, axis), label=f"drone {axis}", color="C0", alpha=0.5, lw=1)
        ax.set_xlabel("time (s)")
        ax.set_ylabel(f"{axis} (m)")
        ax.set_title(f"Target {axis}: truth, vision, prediction")
        ax.legend(loc="best", fontsize=8)
        save(fig, f"target_{axis}.png")

    # Figure 8: the predicted velocities.
    fig, ax = plt.subplots(figsize=(8, 4))
    tv = [a for a, v in zip(t_pred, valid) if v]
    for key, label, c in (("pred_vx", "vx predicted", "C3"), ("pred_vy", "vy predicted", "C4")):
        ax.plot(tv, [float(p) for p, v in zip(column(answers, key), valid) if v], label=label, color=c)
    ax.plot(t, floats(flight, "target_vx"), "--", label="vx truth", color="C3", alpha=0.6)
    ax.plot(t, floats(flight, "target_vy"), "--", label="vy truth", color="C4", alpha=0.6)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("m/s")
    ax.set_title("Predicted target velocities")
    ax.legend(loc="best", fontsize=8)
    save(fig, "velocities.png")

    # The prediction error against the truth at the time each prediction is for.
    tx, ty = floats(flight, "target_x"), floats(flight, "target_y")

    def truth_at(ti, col):
        if ti < t[0] or ti > t[-1]:
            return None
        lo, hi = 0, len(t) - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            (lo, hi) = (mid, hi) if t[mid] <= ti else (lo, mid)
        u = 0.0 if t[hi] == t[lo] else (ti - t[lo]) / (t[hi] - t[lo])
        return col[lo] + u * (col[hi] - col[lo])

    fig, ax = plt.subplots(figsize=(8, 3.5))
    for axis, col, c in (("x", tx, "C3"), ("y", ty, "C4")):
        pts = []
        for tp, p, v in zip(t_pred, column(answers, f"pred_{axis}"), valid):
            tr = truth_at(tp, col)
            if v and tr is not None:
                pts.append((tp, float(p) - tr))
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], label=f"{axis} prediction - truth", color=c, lw=1)
    ax.axhline(0, color="0.5", lw=0.5)
    ax.set_ylim(-0.3, 0.3)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("m")
    ax.set_title("Prediction error")
    ax.legend(loc="best", fontsize=8)
    save(fig, "prediction_error.png")

    # Top view.
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.plot(floats(flight, "y"), floats(flight, "x"), label="drone", color="C0")
    ax.plot(ty, tx, label="platform", color="k")
    ax.plot(ty[-1:], tx[-1:], "ks")
    ax.plot(floats(flight, "y")[-1:], floats(flight, "x")[-1:], "o", color="C0")
    ax.set_xlabel("y, right (m)")
    ax.set_ylabel("x, forward (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("Top view")
    ax.legend(loc="best", fontsize=8)
    save(fig, "topview.png")
    return written


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_flight.py RUN_DIR")
    for p in plot_run(sys.argv[1]):
        print(p)
