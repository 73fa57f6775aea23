"""The table of `./alight campaign --all`: one row per scenario from each scenario's report
(campaign.json), the failures under it with the command that replays each, and the block of
the document that holds it (DOC). Pure functions, tested in tests/tools/."""

import doc_block

DOC = "docs/accuracy.md"
BEGIN = "<!-- scenario table: written by ./alight campaign --all --docs; do not edit by hand -->"
END = "<!-- end of scenario table -->"


def _cm(v):
    return "–" if v is None else f"{100 * v:.1f}"


def _m(v, sign=False):
    if v is None:
        return "–"
    return f"{v:+.3f}" if sign else f"{v:.3f}"


def row(report, description):
    lo, hi = report["success_rate_95"]
    td = report["touchdown_error_m"]
    tl = report["time_to_land_s"]["median"]
    speed = report["touchdown_speed_mps"]["median"]
    return (f"| `{report['scenario']}`: {description} "
            f"| {report['landed']}/{report['runs']} ({100 * lo:.0f}–{100 * hi:.0f} %) "
            f"| {_cm(td['median'])} / {_cm(td['p95'])} / {_cm(td['p99'])} / {_cm(td['max'])} cm "
            f"| {'–' if speed is None else f'{speed:.2f} m/s'} "
            f"| {_m(report['prediction_mean_x_m']['median'], True)}, {_m(report['prediction_mean_y_m']['median'], True)} m "
            f"| {_m(report['prediction_rms_x_m']['median'])}, {_m(report['prediction_rms_y_m']['median'])} m "
            f"| {_m(report['paper_error_mean_x_m']['median'], True)}, {_m(report['paper_error_mean_y_m']['median'], True)} m "
            f"| {'–' if tl is None else f'{tl:.1f} s'} |")


def table(entries, setup):
    """entries: (report, description) for each scenario, in order; setup: one sentence on how
    the figures were made (runs, machine, command). Markdown, between DOC's markers."""
    lines = [BEGIN, "", setup, "",
             "| scenario | landed (95 % interval) | touchdown error median / p95 / p99 / max | touchdown speed (median) "
             "| prediction error, ours: mean x, y (median) | ours: RMS x, y (median) "
             "| the paper's measure: mean x, y (median) | time to land (median) |",
             "|---|---|---|---|---|---|---|---|"]
    lines += [row(r, d) for r, d in entries]
    # One line per scenario and reason, with every seed: a campaign of hundreds of runs can fail
    # the same way a hundred times. Each seed flies again with the replay command, seed changed.
    groups = {}
    for r, _ in entries:
        for f in r["failures"]:
            groups.setdefault((r["scenario"], f["outcome"]), []).append(f)
    lines.append("")
    if groups:
        lines.append("Runs that did not land, by scenario and reason, and the command that flies the first "
                     "again (another seed: change `--seed`):")
        lines.append("")
        for (scenario, outcome), fs in groups.items():
            seeds = ", ".join(str(f["seed"]) for f in fs)
            runs = "1 run" if len(fs) == 1 else f"{len(fs)} runs"
            lines.append(f"- `{scenario}`, {runs}: {outcome}. Seed{'' if len(fs) == 1 else 's'} {seeds}. "
                         f"`{fs[0]['replay']}`")
    else:
        lines.append("Every run landed.")
    lines += ["", END]
    return "\n".join(lines) + "\n"


def replace_block(text, block):
    """text with the scenario table block replaced by block (doc_block.replace)."""
    return doc_block.replace(text, BEGIN, END, block, "scenario table")


def scenarios_in_block(text):
    """The scenario names of the rows in the block."""
    first, last = text.find(BEGIN), text.find(END)
    if first < 0 or last < first:
        return []
    names = []
    for line in text[first:last].splitlines():
        if line.startswith("| `"):
            names.append(line[3:line.index("`", 3)])
    return names
