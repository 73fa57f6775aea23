"""A generated block of a document, between two marker lines, and the machine that made its
figures: for the tables that the campaign and bench tools write into docs/."""

import os
import platform


def replace(text, begin, end, block, what):
    """text with the lines from begin to end (both included) replaced by block, which carries
    its own markers. Raises ValueError, naming what, unless both markers appear once, in order."""
    first, last = text.find(begin), text.find(end)
    if first < 0 or last < 0 or text.count(begin) != 1 or text.count(end) != 1 or last < first:
        raise ValueError(f"the document has no {what} block (its two marker lines, once each, in order)")
    stop = last + len(end)
    if text[stop:stop + 1] == "\n":
        stop += 1
    return text[:first] + block + text[stop:]


def read(path, begin, end, what):
    """The document at path, checked to hold the block (before an hour's run, not after):
    exits naming the document when it does not."""
    with open(path) as f:
        text = f.read()
    try:
        replace(text, begin, end, "", what)
    except ValueError as e:
        raise SystemExit(f"[alight] {path}: {e}")
    return text


def machine():
    """The machine's cores and CPU model, as a table's setup line gives them."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            model = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), model)
    except OSError:
        pass
    return f"{os.cpu_count()} cores ({model})"
