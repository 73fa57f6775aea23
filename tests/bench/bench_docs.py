"""Runs the benchmarks that docs/performance.md reports and writes their tables into it, between
its markers, with the machine, the date, the commit and how long it took.
    bench_docs.py --bin BUILD/bin [--out DIR] [--no-docs]
Each C++ bench runs 3 repetitions and reports their medians; the lockstep flights are
bench_closedloop.py's, 3 seeds a scenario, each plain, on one core and through a distorted
lens in turn.
The reports stay in DIR (default: a temporary directory) as JSON. Not a test: the figures are
this machine's at this hour; the ratios in each table come from the same minutes."""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import bench_tables  # noqa: E402
import doc_block  # noqa: E402

# Each bench and its filter: only the runs the tables show.
BENCHES = [
    ("sim", "bench_sim", "^render|PhysicsStep"),
    ("vision", "bench_vision", "^BM_Versus|^BM_NoMarker"),
    ("pipeline", "bench_pipeline", "^BM_Pipeline"),
    ("protocol", "bench_protocol", "Frame|RoundTrip"),
    ("drone", "bench_drone", "."),
]


def run_bench(bin_dir, name, filt, out):
    path = os.path.join(bin_dir, name)
    report = os.path.join(out, f"{name}.json")
    print(f"[alight] {name} --benchmark_filter='{filt}'", flush=True)
    r = subprocess.run([path, f"--benchmark_filter={filt}", "--benchmark_repetitions=3",
                        "--benchmark_report_aggregates_only=true", f"--benchmark_out={report}",
                        "--benchmark_out_format=json"], stdout=subprocess.DEVNULL)
    if r.returncode != 0:
        sys.exit(f"[alight] {name} failed (exit code {r.returncode})")
    with open(report) as f:
        return json.load(f)


def commit():
    r = subprocess.run(["git", "-C", ROOT, "describe", "--always", "--dirty"], capture_output=True, text=True)
    return r.stdout.strip() or "unknown"


def main():
    ap = argparse.ArgumentParser(prog="./alight bench --docs", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True, help="the build's bin/ directory")
    ap.add_argument("--out", help="keep the benches' JSON reports here")
    ap.add_argument("--no-docs", action="store_true", help="print the block, leave the document as it is")
    a = ap.parse_args()
    doc = os.path.join(ROOT, bench_tables.DOC)
    doc_block.read(doc, bench_tables.BEGIN, bench_tables.END, "bench tables")
    started = time.time()
    with tempfile.TemporaryDirectory() as tmp:
        out = a.out or tmp
        os.makedirs(out, exist_ok=True)
        reports = {key: run_bench(a.bin, name, filt, out) for key, name, filt in BENCHES}
        closedloop = os.path.join(out, "bench_closedloop.json")
        print("[alight] bench_closedloop.py --one-core --distorted --runs 3", flush=True)
        r = subprocess.run([sys.executable, os.path.join(HERE, "bench_closedloop.py"), "--bin", a.bin, "--runs", "3",
                            "--one-core", "--distorted", "--json", closedloop])
        if r.returncode != 0:
            sys.exit(f"[alight] bench_closedloop.py failed (exit code {r.returncode})")
        with open(closedloop) as f:
            reports["closedloop"] = json.load(f)
        minutes = (time.time() - started) / 60
        setup = (f"On {doc_block.machine()}, {time.strftime('%Y-%m-%d')}, commit {commit()} "
                 f"(`./alight bench --docs`, {minutes:.0f} min). Figures of that machine in that hour: "
                 "compare the figures within a table, not with another day's.")
        try:
            new_block = bench_tables.block(reports, setup)
        except bench_tables.MissingRun as e:
            sys.exit(f"[alight] {e}")
    print(new_block)
    if not a.no_docs:
        with open(doc) as f:  # again: it may have been edited while the benches ran
            text = bench_tables.replace_block(f.read(), new_block)
        with open(doc, "w") as f:
            f.write(text)
        print(f"[alight] the tables are in {doc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
