#!/usr/bin/env python3
"""Checks that an HTML report is self-contained: every src/href (and CSS url()) names a file that exists beside
it or an anchor id of the page; nothing refers to the network (a scheme such as http:, https:, ftp:, or a
protocol-relative //host). Prints each problem on stderr; exit 0 when none, 1 otherwise.

usage: check_html.py FILE.html [REQUIRED_TEXT ...]   (each REQUIRED_TEXT must appear in the page's text)"""
import os
import re
import sys
from html.parser import HTMLParser


class Refs(HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs, self.ids, self.text, self.styles = [], set(), [], []
        self._in_style = False

    def handle_starttag(self, tag, attrs):
        for name, value in attrs:
            if name in ("src", "href", "srcset", "poster", "data", "action") and value is not None:
                self.refs.append((tag, name, value))
            if name == "id" and value:
                self.ids.add(value)
            if name == "style" and value:
                self.styles.append(value)
        self._in_style = tag == "style"

    def handle_endtag(self, tag):
        if tag == "style":
            self._in_style = False

    def handle_data(self, data):
        (self.styles if self._in_style else self.text).append(data)


def main() -> int:
    path = sys.argv[1]
    required = sys.argv[2:]
    base = os.path.dirname(os.path.abspath(path))
    with open(path, encoding="utf-8") as f:
        page = f.read()
    p = Refs()
    p.feed(page)
    refs = list(p.refs)
    for css in p.styles:
        refs += [("style", "url", u.strip("'\"")) for u in re.findall(r"url\(([^)]*)\)", css)]
        refs += [("style", "@import", u) for u in re.findall(r"@import\s+['\"]([^'\"]+)", css)]
    problems = []
    for tag, attr, value in refs:
        v = value.strip()
        if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", v) or v.startswith("//"):
            problems.append(f"<{tag} {attr}={v!r}>: network or external reference")
            continue
        if v.startswith("#"):
            if v[1:] not in p.ids:
                problems.append(f"<{tag} {attr}={v!r}>: no element with this id")
            continue
        target = os.path.join(base, v.split("#")[0].split("?")[0])
        if not os.path.isfile(target):
            problems.append(f"<{tag} {attr}={v!r}>: missing file {target}")
    text = " ".join(p.text)
    for r in required:
        if r not in text:
            problems.append(f"text {r!r} not in the page")
    for msg in problems:
        print(f"{path}: {msg}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
