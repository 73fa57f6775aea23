"""ground_station's log commands on large and on crafted logs: the peak resident memory of
`log info`, `log export`, `replay` and `tune` on a generated flight log of the size asked for,
and the time `log info` takes over false frame starts.
    bench_log_files.py --bin BUILD/bin --tools BUILD/tests [--megabytes 3072] [--limit-mb 200] [--work DIR]
It prints the figures, and fails when a command exits non-zero or, with --limit-mb, peaks
above the limit (ctest runs it so, on a smaller log).
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time


def run(args, timeout_s):
    """Runs args; its exit status, wall seconds, peak resident memory in MB (its own, from
    wait4) and its output (both streams)."""
    start = time.monotonic()
    out = tempfile.TemporaryFile()
    p = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT)
    deadline = start + timeout_s
    while True:
        pid, status, usage = os.wait4(p.pid, os.WNOHANG)
        if pid:
            break
        if time.monotonic() > deadline:
            p.kill()
            pid, status, usage = os.wait4(p.pid, 0)
            break
        time.sleep(0.05)
    out.seek(0)
    text = out.read().decode(errors="replace")
    out.close()
    # ru_maxrss is in kilobytes on Linux.
    return os.waitstatus_to_exitcode(status), time.monotonic() - start, usage.ru_maxrss / 1024.0, text


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--tools", required=True, help="where make_flight_log is")
    ap.add_argument("--megabytes", type=float, default=3072)
    ap.add_argument("--limit-mb", type=float, help="fail above this peak RSS")
    ap.add_argument("--work", help="where the logs go (default: a temporary directory)")
    a = ap.parse_args()
    work = a.work or tempfile.mkdtemp(prefix="alight_logs_")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    gs = os.path.join(a.bin, "ground_station")
    failures = []
    try:
        flight = os.path.join(work, "flight.alog")
        code, secs, _, err = run([os.path.join(a.tools, "make_flight_log"), flight, "--megabytes", str(a.megabytes)], 3600)
        if code != 0:
            sys.exit("make_flight_log failed: " + err)
        size_mb = os.path.getsize(flight) / 1e6
        print(f"log of {size_mb:.0f} MB written in {secs:.1f} s")
        print(f"{'command':<14}{'exit':>5}{'wall s':>9}{'peak RSS MB':>13}")
        commands = [
            ("log info", ["log", "info", flight]),
            ("log export", ["log", "export", flight, "--csv", os.path.join(work, "csv")]),
            ("replay", ["replay", flight, "--json", os.path.join(work, "replay.json")]),
            ("tune", ["tune", flight, "--out", os.path.join(work, "kf_tuned.yaml"), "--space", "Q_p=1e-12:1e-2",
                      "--max-evals", "3"]),
        ]
        for name, args in commands:
            code, secs, rss, err = run([gs] + args, 3600)
            print(f"{name:<14}{code:>5}{secs:>9.1f}{rss:>13.1f}")
            if code != 0:
                failures.append(f"{name} exited {code}: {err[-2000:]}")
            elif a.limit_mb and rss > a.limit_mb:
                failures.append(f"{name} peaked at {rss:.0f} MB, above {a.limit_mb:.0f} MB, on a {size_mb:.0f} MB log")
        os.remove(flight)

        # False starts every 16 bytes, each announcing 2 MiB: before, 512 KiB took 2.4 s and
        # 2 MiB did not finish in 30 s. The limit here is a hang guard, not a speed target.
        crafted = os.path.join(work, "crafted.alog")
        code, _, _, err = run([os.path.join(a.tools, "make_flight_log"), crafted, "--crafted", str(8 << 20)], 600)
        if code != 0:
            sys.exit("make_flight_log --crafted failed: " + err)
        code, secs, rss, err = run([gs, "log", "info", crafted], 60)
        print(f"{'log info':<14}{code:>5}{secs:>9.2f}{rss:>13.1f}   (8 MiB of crafted false frame starts)")
        if code != 0:
            failures.append(f"log info of the crafted log exited {code} after {secs:.1f} s: {err[-2000:]}")
        elif " 1 records" not in err:
            failures.append("log info of the crafted log did not find its one good record: " + err[-2000:])
    finally:
        if not a.work:
            shutil.rmtree(work, ignore_errors=True)
    for f in failures:
        print("FAIL: " + f, file=sys.stderr)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
