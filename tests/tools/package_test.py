#!/usr/bin/env python3
"""The Debian package, as Debian's own dpkg-deb reads it: its dependencies (read off the
binaries by dpkg-shlibdeps), its files, and its binaries unpacked under a prefix of their own,
finding their configuration there and running `log plot` with the script shipped beside
them, not the source tree's."""
import glob
import os
import subprocess
import sys
import tempfile

BUILD = os.path.abspath(sys.argv[1])
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def main():
    with tempfile.TemporaryDirectory() as tmp:
        r = run(["cpack", "-G", "DEB", "--config", os.path.join(BUILD, "CPackConfig.cmake"), "-B", tmp])
        if r.returncode != 0:
            print(r.stdout, r.stderr)
            return 1
        debs = glob.glob(os.path.join(tmp, "alight_*.deb"))
        check(len(debs) == 1, "one package written: %s" % debs)
        deb = debs[0]
        arch = run(["dpkg", "--print-architecture"]).stdout.strip()
        check(deb.endswith("_%s.deb" % arch), "named for this machine's architecture: " + deb)

        depends = run(["dpkg-deb", "--field", deb, "Depends"]).stdout
        for lib in ("libopencv-core", "libopencv-contrib", "libsodium", "libturbojpeg", "libyaml-cpp",
                    "python3-matplotlib"):
            check(lib in depends, "Depends names %s: %s" % (lib, depends))
        files = run(["dpkg-deb", "--contents", deb]).stdout
        for f in ("./usr/bin/drone_app", "./usr/bin/ground_station",
                  "./usr/share/alight/config/ground_station.yaml",
                  "./usr/share/alight/config/scenarios/paper_moving.yaml",
                  "./usr/share/alight/tools/plot_log.py", "./usr/share/alight/tools/plot_flight.py",
                  "./usr/share/doc/alight/README.md", "./usr/share/doc/alight/LICENSE",
                  "./usr/share/doc/alight/docs/lab-guide.md", "./usr/share/doc/alight/docs/reference.md"):
            check(" " + f + "\n" in files, "the package holds " + f)

        root = os.path.join(tmp, "root")
        check(run(["dpkg-deb", "-x", deb, root]).returncode == 0, "dpkg-deb unpacks it")
        bin_dir = os.path.join(root, "usr", "bin")
        config = os.path.join(root, "usr", "share", "alight", "config")
        for binary, default in (("drone_app", "drone_app.yaml"), ("ground_station", "ground_station.yaml")):
            r = run([os.path.join(bin_dir, binary), "--help"], cwd=tmp)
            check(r.returncode == 0 and os.path.join(config, default) in r.stdout,
                  "%s --help names its configuration under the prefix: %s" % (binary, r.stdout[:600] + r.stderr))

        # The marker's layout from the package's config, in a directory with no config/ near it.
        r = run([os.path.join(bin_dir, "ground_station"), "marker", "--out", "target.svg"], cwd=tmp)
        check(r.returncode == 0 and os.path.getsize(os.path.join(tmp, "target.svg")) > 1000,
              "the unpacked ground_station prints the marker: " + r.stdout + r.stderr)

        # `log plot` runs the script beside the binary: replaced by one that leaves a mark,
        # the mark must appear.
        log = os.path.join(tmp, "flight.alog")
        r = run([os.path.join(BUILD, "tests", "make_flight_log"), "--megabytes", "0.2", log])
        check(r.returncode == 0, "a log to plot: " + r.stdout + r.stderr)
        script = os.path.join(root, "usr", "share", "alight", "tools", "plot_log.py")
        mark = os.path.join(tmp, "plotted-by-the-package")
        with open(script, "w") as f:
            f.write("import sys\nopen(%r, 'w').write(' '.join(sys.argv[1:]))\n" % mark)
        r = run([os.path.join(bin_dir, "ground_station"), "log", "plot", log, "--out", os.path.join(tmp, "plots")],
                cwd=tmp)
        check(r.returncode == 0 and os.path.exists(mark),
              "log plot runs the package's tools/plot_log.py: " + r.stdout + r.stderr)
    print("%d failures" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
