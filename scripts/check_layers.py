#!/usr/bin/env python3
"""Checks that includes point down the stage order (docs/design.md): a file of lib/src/<stage>/ or a
header of lib/include/retime/ of that stage includes only headers of its own stage or of a stage below it;
headers under lib/include/ include no lib/src/ one; cli/ includes only the public headers (retime/NAME.hpp),
never the internals under retime/impl/ nor lib/src/ ones; at most MAX_PUBLIC_HEADERS headers lie directly
in lib/include/retime/; each installed header is declared beside its definitions: lib/include/retime/[impl/]NAME.hpp
of stage S is implemented in lib/src/S/NAME.cpp (so the stage a header is given here is the stage its code is
in), but for the header-only ones of HEADER_ONLY. Prints each problem and exits 1 when there is one.
Usage: check_layers.py [REPO_ROOT]"""
import os
import re
import sys

STAGES = ["core", "boundary", "read", "measure", "transform", "write", "run", "report", "cli"]
# The stage of each public header (lib/include/retime/NAME.hpp): what a program using the library includes.
# A new header must be placed here or in IMPL.
PUBLIC = {
    "core": "document error format",
    "boundary": "boundary",
    "read": "gltf_read",
    "write": "gltf_write",
    "run": "batch manifest pipeline",
    "report": "inspect plot preview report report_page retime table",
}
# The stage of each installed internal header (lib/include/retime/impl/NAME.hpp): types and stages the public
# headers are built from, reachable through them, callable one at a time, but not what a program starts from.
IMPL = {
    "core": "evaluate memory metric option_text rate rotation track",
    "read": "decode json_text",
    "measure": "deviation pose skin",
    "transform": "compact hemisphere quantize reduce resample",
    "write": "encode",
}
# Installed headers without a NAME.cpp of their own: the one-include entry, which only gathers the others.
HEADER_ONLY = {"retime/retime.hpp"}
# The public interface stays small (issue 34): the internals are under impl/.
MAX_PUBLIC_HEADERS = 16
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def header_stages():
    """retime/NAME.hpp and retime/impl/NAME.hpp, each with its stage."""
    out = {}
    for table, prefix in ((PUBLIC, "retime/"), (IMPL, "retime/impl/")):
        for stage, names in table.items():
            for n in names.split():
                out["%s%s.hpp" % (prefix, n)] = stage
    return out


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    headers = header_stages()
    problems = []
    files = []  # (path, stage, is an installed header)
    inc_dir = os.path.join(root, "lib/include")
    public_count = 0
    for sub, table in (("retime", "PUBLIC"), ("retime/impl", "IMPL")):
        folder = os.path.join(inc_dir, sub)
        if not os.path.isdir(folder):
            continue
        for name in sorted(os.listdir(folder)):
            if not name.endswith(".hpp"):
                continue
            rel = "%s/%s" % (sub, name)
            if sub == "retime":
                public_count += 1
            if rel not in headers:
                problems.append("lib/include/%s: a header without a stage (add it to %s in scripts/check_layers.py)"
                                % (rel, table))
                continue
            files.append((os.path.join(folder, name), headers[rel], True))
            definitions = "lib/src/%s/%s.cpp" % (headers[rel], name[: -len(".hpp")])
            if rel not in HEADER_ONLY and not os.path.exists(os.path.join(root, definitions)):
                problems.append("lib/include/%s (%s): no %s beside its declarations (define them there, or give "
                                "the header the stage its definitions are in)" % (rel, headers[rel], definitions))
    if public_count > MAX_PUBLIC_HEADERS:
        problems.append("lib/include/retime/: %d public headers, more than %d (internals belong in retime/impl/ or "
                        "lib/src/<stage>/)" % (public_count, MAX_PUBLIC_HEADERS))
    src = os.path.join(root, "lib/src")
    for entry in sorted(os.listdir(src)):
        path = os.path.join(src, entry)
        if not os.path.isdir(path):
            problems.append("lib/src/%s: a source outside the stage folders" % entry)
            continue
        if entry not in STAGES:
            problems.append("lib/src/%s/: not a stage folder (%s)" % (entry, ", ".join(STAGES[:-1])))
            continue
        for dirpath, _, names in os.walk(path):
            for n in sorted(names):
                files.append((os.path.join(dirpath, n), entry, False))
    for n in sorted(os.listdir(os.path.join(root, "cli"))):
        if n.endswith((".cpp", ".hpp")):
            files.append((os.path.join(root, "cli", n), "cli", False))
    for path, stage, installed in files:
        text = open(path, encoding="utf-8").read()
        for m in INCLUDE.finditer(text):
            inc = m.group(1)
            rel = os.path.relpath(path, root)
            if inc in headers:
                target = headers[inc]
                if stage == "cli" and inc.startswith("retime/impl/"):
                    problems.append("%s: includes the internal %s (cli/ uses public headers only)" % (rel, inc))
                    continue
            elif "/" in inc and inc.split("/")[0] in STAGES:
                target = inc.split("/")[0]
                if installed:
                    problems.append("%s: includes the internal %s" % (rel, inc))
                    continue
                if stage == "cli":
                    problems.append("%s: includes the library's internal %s" % (rel, inc))
                    continue
            elif stage == "cli" and os.path.exists(os.path.join(root, "cli", inc)):
                continue
            else:
                problems.append("%s: includes %s, which is no stage's header" % (rel, inc))
                continue
            if STAGES.index(target) > STAGES.index(stage):
                problems.append("%s (%s) includes %s (%s), a later stage" % (rel, stage, inc, target))
    for p in problems:
        print(p)
    print("%d files checked, %d public headers, %d includes running back up or misplaced"
          % (len(files), public_count, len(problems)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
