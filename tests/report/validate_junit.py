#!/usr/bin/env python3
"""Validates a JUnit XML file against tests/report/junit.xsd (lxml) and checks its counts with Python's own XML
parser (xml.etree), the way a CI consumer reads it.

usage: validate_junit.py SCHEMA.xsd FILE.xml EXPECTED_TESTS EXPECTED_FAILURES [--skipped=N] [CASE_NAME ...]
Exit 0 when valid and every count matches (the totals attributes and the counted <testcase>/<failure>/<skipped>
elements), and every named case is among the failing ones (a name given as skip:NAME: among the skipped ones);
1 otherwise, with the reason on stderr."""
import sys
import xml.etree.ElementTree as ET

from lxml import etree


def main() -> int:
    schema_path, xml_path, want_tests, want_failures = sys.argv[1:5]
    want_skipped = None
    want_failing, want_skipping = [], []
    for a in sys.argv[5:]:
        if a.startswith("--skipped="):
            want_skipped = int(a.split("=", 1)[1])
        elif a.startswith("skip:"):
            want_skipping.append(a[5:])
        else:
            want_failing.append(a)
    schema = etree.XMLSchema(etree.parse(schema_path))
    doc = etree.parse(xml_path)
    if not schema.validate(doc):
        print(f"{xml_path}: not valid against {schema_path}: {schema.error_log}", file=sys.stderr)
        return 1
    root = ET.parse(xml_path).getroot()
    cases = root.findall("./testsuite/testcase")
    failing = [c.get("name") for c in cases if c.find("failure") is not None]
    skipped = [c.get("name") for c in cases if c.find("skipped") is not None]
    attr_skipped = sum(int(s.get("skipped", 0)) for s in root.findall("./testsuite"))
    attr_tests = sum(int(s.get("tests")) for s in root.findall("./testsuite"))
    attr_failures = sum(int(s.get("failures")) for s in root.findall("./testsuite"))
    problems = []
    if len(cases) != int(want_tests):
        problems.append(f"{len(cases)} test cases, expected {want_tests}")
    if len(failing) != int(want_failures):
        problems.append(f"{len(failing)} failures, expected {want_failures}")
    if attr_tests != len(cases) or int(root.get("tests", attr_tests)) != len(cases):
        problems.append(f"tests= attributes ({attr_tests}, {root.get('tests')}) disagree with {len(cases)} cases")
    if attr_failures != len(failing) or int(root.get("failures", attr_failures)) != len(failing):
        problems.append(f"failures= attributes ({attr_failures}, {root.get('failures')}) disagree with {len(failing)}")
    if attr_skipped != len(skipped) or int(root.get("skipped", attr_skipped)) != len(skipped):
        problems.append(f"skipped= attributes ({attr_skipped}, {root.get('skipped')}) disagree with {len(skipped)}")
    if want_skipped is not None and len(skipped) != want_skipped:
        problems.append(f"{len(skipped)} skipped, expected {want_skipped}")
    for name in want_skipping:
        if name not in skipped:
            problems.append(f"case {name!r} is not skipped (skipped: {skipped})")
    for name in want_failing:
        if name not in failing:
            problems.append(f"case {name!r} is not failing (failing: {failing})")
    if problems:
        print(f"{xml_path}: " + "; ".join(problems), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
