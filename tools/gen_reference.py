#!/usr/bin/env python3
"""docs/reference.md from the binaries themselves: every command's --help and every
configuration key of --help-params (default, unit, range, meaning), so that the reference
cannot drift from the code. --check compares instead of writing (the test docs.reference)."""
import argparse
import difflib
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "docs", "reference.md")
KEY = re.compile(r"^  (?P<key>[a-z0-9_]+\.[A-Za-z0-9_.]+) = (?P<default>.*?)  \((?P<kind>[^()]*(?:\([^()]*\))?[^()]*)\)  (?P<meaning>.*)$")


def run(bin_dir, program, args):
    """The program's output, with the checkout's path taken out (it differs per clone)."""
    r = subprocess.run([program, *args], executable=os.path.join(bin_dir, program), capture_output=True, text=True,
                       check=True)
    return r.stdout.replace(ROOT + "/", "")


def subcommands(help_text):
    """The names in a --help text's Subcommands block."""
    names, inside = [], False
    for line in help_text.splitlines():
        if line.startswith("Subcommands:"):
            inside = True
        elif inside:
            m = re.match(r"^  (\S+)\s", line)
            if m:
                names.append(m.group(1))
            elif line.strip() and not line.startswith("    "):
                inside = False
    return names


def help_sections(bin_dir, program, path=()):
    """(title, text) of the program's --help and of every subcommand's, depth first."""
    text = run(bin_dir, program, [*path, "--help"])
    sections = [(" ".join((program, *path)), text)]
    for name in subcommands(text):
        sections += help_sections(bin_dir, program, (*path, name))
    return sections


def cell(text):
    return text.replace("|", "\\|")


def key_tables(params_text, source):
    """Markdown tables of the keys, one a section, in the program's order."""
    out, section = [], None
    for line in params_text.splitlines():
        m = KEY.match(line)
        if not m:
            raise ValueError("%s --help-params: a line that is not a key: %r" % (source, line))
        head = m.group("key").split(".")[0]
        if head != section:
            section = head
            out += ["", "### `%s` (%s)" % (section, source), "",
                    "| key | default | allowed | meaning |", "|---|---|---|---|"]
        out.append("| `%s` | %s | %s | %s |" % (m.group("key"), cell(m.group("default")) or "(empty)",
                                              cell(m.group("kind")), cell(m.group("meaning"))))
    return out


def reference(bin_dir):
    lines = ["# Reference", "",
             "Generated from the binaries' own `--help` and `--help-params` by `tools/gen_reference.py`;",
             "do not edit by hand. The test `docs.reference` fails when this file and the binaries differ",
             "(run `/usr/bin/python3 tools/gen_reference.py --bin build/default/bin` to write it again).",
             "", "## Configuration keys", "",
             "Each key is `section.key` in a YAML file (`--config`) and on the command line (`--set",
             "section.key=value`). A value outside its range, a key that does not exist and a section",
             "that does not exist stop the program at start-up, naming the file and the key.",
             "`drone_app` reads the `scenario`, `vehicle`, `camera_sim`, `mocap_sim`, `wind` and",
             "`camera_errors` sections from a scenario file (`--scenario`) when it flies the simulator."]
    for program in ("ground_station", "drone_app"):
        lines += key_tables(run(bin_dir, program, ["--help-params"]), program)
    lines += ["", "## Command lines", ""]
    for program in ("ground_station", "drone_app"):
        for title, text in help_sections(bin_dir, program):
            lines += ["### `%s`" % title, "", "```", text.rstrip("\n"), "```", ""]
    return "\n".join(lines).rstrip("\n") + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--bin", required=True, help="the directory of drone_app and ground_station")
    ap.add_argument("--check", action="store_true", help="exit 1 when docs/reference.md differs, with the diff")
    a = ap.parse_args()
    text = reference(os.path.abspath(a.bin))
    if a.check:
        with open(OUT) as f:
            committed = f.read()
        if committed != text:
            sys.stdout.writelines(difflib.unified_diff(committed.splitlines(True), text.splitlines(True),
                                                       "docs/reference.md", "from the binaries"))
            print("docs/reference.md is out of date: run /usr/bin/python3 tools/gen_reference.py --bin %s" % a.bin)
            return 1
        return 0
    with open(OUT, "w") as f:
        f.write(text)
    print("wrote", os.path.relpath(OUT, ROOT))
    return 0


if __name__ == "__main__":
    sys.exit(main())
