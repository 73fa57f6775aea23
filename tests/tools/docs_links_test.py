#!/usr/bin/env python3
"""Every link between the README and docs/ leads somewhere: each relative link names a file of
the repository, and each #anchor a heading of that file, as GitHub makes anchors of headings."""
import os
import re
import sys
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def anchors(path):
    """GitHub's anchors of a Markdown file's headings: lower case, punctuation dropped, spaces
    as hyphens, a repeated one numbered."""
    seen, out, fence = {}, set(), False
    with open(path) as f:
        for line in f:
            if line.startswith("```"):
                fence = not fence
            if fence or not re.match(r"^#{1,6} ", line):
                continue
            a = re.sub(r"[^\w\- ]", "", line.lstrip("#").strip().lower()).replace(" ", "-")
            n = seen.get(a, 0)
            seen[a] = n + 1
            out.add(a if n == 0 else "%s-%d" % (a, n))
    return out


def documents():
    docs = [os.path.join(ROOT, "README.md")]
    docs += sorted(os.path.join(ROOT, "docs", f) for f in os.listdir(os.path.join(ROOT, "docs")) if f.endswith(".md"))
    return docs


class DocsLinks(unittest.TestCase):
    def test_every_link_leads_to_a_file_and_a_heading(self):
        broken = []
        for doc in documents():
            fence = False
            with open(doc) as f:
                for number, line in enumerate(f, 1):
                    if line.startswith("```"):
                        fence = not fence
                    if fence:
                        continue
                    for target in LINK.findall(line):
                        if re.match(r"^[a-z]+:", target):
                            continue
                        path, _, anchor = target.partition("#")
                        file = os.path.normpath(os.path.join(os.path.dirname(doc), path)) if path else doc
                        where = "%s:%d: %s" % (os.path.relpath(doc, ROOT), number, target)
                        if not os.path.exists(file) or not file.startswith(ROOT + os.sep):
                            broken.append(where + " (no such file in the repository)")
                        elif anchor and anchor not in anchors(file):
                            broken.append(where + " (no such heading)")
        self.assertEqual(broken, [])

    def test_the_readme_links_every_document(self):
        with open(os.path.join(ROOT, "README.md")) as f:
            readme = f.read()
        for doc in documents()[1:]:
            name = os.path.relpath(doc, ROOT)
            self.assertIn("](%s)" % name, readme, name + " is not linked from the README")


if __name__ == "__main__":
    sys.exit(unittest.main())
