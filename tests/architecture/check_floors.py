#!/usr/bin/env python3
"""The floors of radiomap's libraries (docs/architecture.md), checked on the source tree.

    check_floors.py SOURCE_DIR      check the tree; exit 1 listing every violation
    check_floors.py --self-test     check that the checker finds a violation planted in a scratch tree

A library may include and link only libraries on lower floors (never one on its own floor or above). Checked:
  - every `#include "radiomap/..."` of a library's files resolves to a header in the include tree of a library
    on a lower floor (or of the library itself); a header no include tree holds is a violation too;
  - every `#include "name.hpp"` (a private header) resolves inside the including library's folder;
  - the radiomap libraries named in a library's target_link_libraries() are on lower floors;
  - public headers (include/ trees) include no PCL, VTK, OpenCV or OctoMap header; only render includes VTK;
  - every add_library(radiomap_*) of the tree has a floor in the table below, and every library of the table exists.
"""
import os
import re
import shutil
import sys
import tempfile

# name, floor, folder (its include tree is folder/include). Keep in step with docs/architecture.md.
LIBRARIES = [
    ("core", 0, "src/core"),
    ("descriptors", 1, "src/descriptors"),
    ("cloud_io", 1, "src/cloud_io"),
    ("sim", 1, "src/sim"),
    ("reloc", 2, "src/reloc"),
    ("maps", 2, "maps"),
    ("rosbag", 2, "src/rosbag"),
    ("eval", 3, "src/eval"),
    ("check", 4, "src/check"),
    ("radio", 4, "src/radio"),
    ("render", 5, "render"),
    ("report", 6, "render/report"),
    ("tools", 7, "tools"),
]
GENERATED = {"radiomap/version.hpp": "core"}  # configured by CMake into the build tree, owned by core
HEAVY = re.compile(r"^(pcl/|vtk|opencv2/|octomap/)")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
SOURCES = (".cpp", ".hpp", ".h", ".cc")


def owner_of(rel_path, libs):
    """The library whose folder is the longest prefix of rel_path, or None."""
    best = None
    for name, floor, folder in libs:
        if rel_path == folder or rel_path.startswith(folder + "/"):
            if best is None or len(folder) > len(best[2]):
                best = (name, floor, folder)
    return best


def check(root, libs=LIBRARIES):
    problems = []
    floors = {name: floor for name, floor, _ in libs}
    header_owner = {}
    for name, _, folder in libs:
        inc = os.path.join(root, folder, "include")
        if not os.path.isdir(os.path.join(root, folder)):
            problems.append("%s: the folder of library %s does not exist" % (folder, name))
            continue
        for d, _, files in os.walk(inc):
            for f in files:
                rel = os.path.relpath(os.path.join(d, f), inc)
                if rel in header_owner:
                    problems.append("%s is in the include trees of both %s and %s" % (rel, header_owner[rel], name))
                header_owner[rel] = name
    header_owner.update(GENERATED)

    for name, floor, folder in libs:
        for d, _, files in os.walk(os.path.join(root, folder)):
            for f in sorted(files):
                path = os.path.join(d, f)
                rel = os.path.relpath(path, root)
                lib = owner_of(rel, libs)
                if lib is None or lib[0] != name:
                    continue  # a nested library's file: checked as that library's
                if f == "CMakeLists.txt":
                    problems += check_links(root, rel, name, floors)
                if not f.endswith(SOURCES):
                    continue
                public = "/include/" in "/" + os.path.relpath(path, os.path.join(root, folder)).replace(os.sep, "/")
                for lineno, line in enumerate(open(path, encoding="utf-8", errors="replace"), 1):
                    m = INCLUDE.match(line)
                    if not m:
                        continue
                    where = "%s:%d" % (rel, lineno)
                    kind, target = m.group(1), m.group(2)
                    if kind == "<":
                        if HEAVY.match(target) and public:
                            problems.append("%s: public header includes <%s> (keep PCL, VTK, OpenCV and OctoMap "
                                            "inside .cpp files)" % (where, target))
                        if target.startswith("vtk") and name != "render":
                            problems.append("%s: <%s> outside render (only render draws with VTK)" % (where, target))
                        continue
                    if target.startswith("radiomap/"):
                        who = header_owner.get(target)
                        if who is None:
                            problems.append("%s: \"%s\" is in no library's include tree" % (where, target))
                        elif who != name and floors[who] >= floor:
                            problems.append("%s: %s (floor %d) includes \"%s\" of %s (floor %d): a library includes "
                                            "only libraries on lower floors" % (where, name, floor, target, who,
                                                                                floors[who]))
                        continue
                    # A private header: beside the file, or in the library's folder.
                    here = os.path.normpath(os.path.join(d, target))
                    at_lib = os.path.normpath(os.path.join(root, folder, target))
                    found = here if os.path.exists(here) else (at_lib if os.path.exists(at_lib) else None)
                    if found is None:
                        problems.append("%s: private header \"%s\" not found in %s" % (where, target, folder))
                    else:
                        other = owner_of(os.path.relpath(found, root), libs)
                        if other is None or other[0] != name:
                            problems.append("%s: \"%s\" is a private header of %s" %
                                            (where, target, other[0] if other else "no library"))

    # Every library target has a floor.
    known = set(floors)
    for d, dirs, files in os.walk(root):
        dirs[:] = [x for x in dirs if not x.startswith(".") and not x.startswith("build")]
        if "CMakeLists.txt" in files:
            rel = os.path.relpath(os.path.join(d, "CMakeLists.txt"), root)
            for m in re.finditer(r"add_library\(\s*radiomap_(\w+)", open(os.path.join(d, "CMakeLists.txt")).read()):
                if m.group(1) not in known:
                    problems.append("%s: library radiomap_%s has no floor (tests/architecture/check_floors.py)" %
                                    (rel, m.group(1)))
    return problems


def check_links(root, rel, name, floors):
    problems = []
    text = open(os.path.join(root, rel)).read()
    for m in re.finditer(r"target_link_libraries\(\s*radiomap_(\w+)([^)]*)\)", text):
        if m.group(1) != name:
            continue
        for dep in re.findall(r"\bradiomap(?:::|_)(\w+)", m.group(2)):
            if dep in floors and dep != name and floors[dep] >= floors[name]:
                problems.append("%s: radiomap_%s (floor %d) links radiomap_%s (floor %d): a library links only "
                                "libraries on lower floors" % (rel, name, floors[name], dep, floors[dep]))
    return problems


def self_test():
    """A scratch tree with one planted violation of each kind; the checker must name each, and pass the clean tree."""
    tmp = tempfile.mkdtemp(prefix="radiomap-floors-")
    try:
        def put(rel, text):
            p = os.path.join(tmp, rel)
            os.makedirs(os.path.dirname(p), exist_ok=True)
            open(p, "w").write(text)
        libs = [("core", 0, "src/core"), ("maps", 2, "maps"), ("reloc", 2, "src/reloc")]
        put("src/core/include/radiomap/types.hpp", "#pragma once\n")
        put("src/core/CMakeLists.txt", "add_library(radiomap_core types.cpp)\n")
        put("src/core/types.cpp", '#include "radiomap/types.hpp"\n')
        put("maps/include/radiomap/maps/store.hpp", '#pragma once\n#include "radiomap/types.hpp"\n')
        put("maps/CMakeLists.txt", "add_library(radiomap_maps x.cpp)\ntarget_link_libraries(radiomap_maps PUBLIC "
            "radiomap::core)\n")
        put("src/reloc/include/radiomap/reloc/engine.hpp", "#pragma once\n")
        put("src/reloc/CMakeLists.txt", "add_library(radiomap_reloc x.cpp)\ntarget_link_libraries(radiomap_reloc "
            "PUBLIC radiomap::core)\n")
        clean = check(tmp, libs)
        if clean:
            print("self-test: the clean tree was refused:\n  " + "\n  ".join(clean))
            return 1
        # Planted: core includes maps (upward), reloc includes maps (same floor), a heavy public header,
        # an upward link, a library without a floor.
        put("src/core/types.cpp", '#include "radiomap/types.hpp"\n#include "radiomap/maps/store.hpp"\n')
        put("src/reloc/include/radiomap/reloc/engine.hpp", '#pragma once\n#include "radiomap/maps/store.hpp"\n'
            "#include <pcl/point_cloud.h>\n")
        put("src/core/CMakeLists.txt", "add_library(radiomap_core types.cpp)\ntarget_link_libraries(radiomap_core "
            "PUBLIC radiomap::maps)\n")
        put("src/extra/CMakeLists.txt", "add_library(radiomap_extra x.cpp)\n")
        found = check(tmp, libs)
        expect = ["src/core/types.cpp:2: core (floor 0) includes \"radiomap/maps/store.hpp\"",
                  "src/reloc/include/radiomap/reloc/engine.hpp:2: reloc (floor 2) includes \"radiomap/maps/store.hpp\"",
                  "src/reloc/include/radiomap/reloc/engine.hpp:3: public header includes <pcl/point_cloud.h>",
                  "src/core/CMakeLists.txt: radiomap_core (floor 0) links radiomap_maps",
                  "src/extra/CMakeLists.txt: library radiomap_extra has no floor"]
        missed = [e for e in expect if not any(p.startswith(e) for p in found)]
        if missed or len(found) != len(expect):
            print("self-test: expected\n  " + "\n  ".join(expect) + "\nfound\n  " + "\n  ".join(found))
            return 1
        print("self-test: the %d planted violations were found, the clean tree passed" % len(expect))
        return 0
    finally:
        shutil.rmtree(tmp)


def main(argv):
    if argv[1:] == ["--self-test"]:
        return self_test()
    if len(argv) != 2:
        print(__doc__)
        return 2
    problems = check(argv[1])
    for p in problems:
        print(p)
    if problems:
        print("%d violations of the floors (docs/architecture.md)" % len(problems))
        return 1
    print("floors hold: %d libraries, every include and link goes down" % len(LIBRARIES))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
