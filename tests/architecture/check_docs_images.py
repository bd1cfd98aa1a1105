#!/usr/bin/env python3
"""The docs' images come from the demo (docs/images/SOURCES.txt, scripts/docs-images.sh): every image README.md and
docs/*.md show under docs/images/ exists and is listed in SOURCES.txt, every file in docs/images/ is listed, and
every listed one is shown somewhere. Exit 1 naming each violation. --self-test: the check finds planted ones."""
import os
import re
import sys
import tempfile

IMG = re.compile(r"!\[[^\]]*\]\(([^)\s]+)\)")


def problems(root):
    out = []
    images = os.path.join(root, "docs", "images")
    listed = {}
    with open(os.path.join(images, "SOURCES.txt")) as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            parts = line.split()
            if len(parts) != 2:
                out.append("docs/images/SOURCES.txt line %d: expected 'NAME DEMO_PATH', got %r" % (n, line))
                continue
            listed[parts[0]] = parts[1]
    docs = [os.path.join(root, "README.md")] + [os.path.join(root, "docs", d) for d in
                                                 sorted(os.listdir(os.path.join(root, "docs"))) if d.endswith(".md")]
    shown = set()
    for doc in docs:
        text = open(doc).read()
        for target in IMG.findall(text):
            path = os.path.normpath(os.path.join(os.path.dirname(doc), target))
            rel = os.path.relpath(path, root)
            if not rel.startswith("docs" + os.sep + "images" + os.sep):
                continue
            name = os.path.basename(rel)
            shown.add(name)
            if not os.path.isfile(path):
                out.append("%s shows %s, which does not exist" % (os.path.relpath(doc, root), target))
            if name not in listed:
                out.append("%s shows %s, which docs/images/SOURCES.txt does not list (not from the demo)"
                           % (os.path.relpath(doc, root), target))
    for f in sorted(os.listdir(images)):
        if f != "SOURCES.txt" and f not in listed:
            out.append("docs/images/%s is not listed in SOURCES.txt" % f)
    for name in sorted(listed):
        if name not in shown:
            out.append("docs/images/SOURCES.txt lists %s, which no document shows" % name)
    return out


def self_test():
    with tempfile.TemporaryDirectory() as d:
        os.makedirs(os.path.join(d, "docs", "images"))
        open(os.path.join(d, "docs", "images", "SOURCES.txt"), "w").write("a.png views/a.png\nb.png views/b.png\n")
        open(os.path.join(d, "docs", "images", "a.png"), "w").write("x")
        open(os.path.join(d, "docs", "images", "stray.png"), "w").write("x")
        open(os.path.join(d, "README.md"), "w").write("![a](docs/images/a.png) ![c](docs/images/c.png)\n")
        open(os.path.join(d, "docs", "x.md"), "w").write("no images\n")
        found = problems(d)
        expect = ["shows docs/images/c.png, which does not exist", "c.png, which docs/images/SOURCES.txt does not",
                  "stray.png is not listed", "lists b.png, which no document shows"]
        missing = [e for e in expect if not any(e in p for p in found)]
        if missing or len(found) != 4:
            print("self-test failed: found %s; missing %s" % (found, missing))
            return 1
    print("self-test: the 4 planted problems found")
    return 0


if __name__ == "__main__":
    if sys.argv[1:] == ["--self-test"]:
        sys.exit(self_test())
    p = problems(sys.argv[1])
    for line in p:
        print(line)
    print("docs images: %d problem(s)" % len(p))
    sys.exit(1 if p else 0)
