#!/usr/bin/env python3
"""Checks that includes point down the stage order (docs/design.md): a file of lib/src/<stage>/ or a
public header of that stage includes only headers of its own stage or of a stage below it; public headers
include no internal one; cli/ includes only public headers. Prints each include that runs back up and
exits 1 when there is one. Usage: check_layers.py [REPO_ROOT]"""
import os
import re
import sys

STAGES = ["core", "boundary", "read", "measure", "transform", "write", "run", "report", "cli"]
# The stage of each public header (lib/include/retime/): a new header must be placed here.
PUBLIC = {
    "core": "document error evaluate format memory metric rate rotation suggest timing track",
    "boundary": "boundary fd_stream",
    "read": "decode gltf_read json_text",
    "measure": "deviation pose skin",
    "transform": "compact hemisphere quantize reduce resample",
    "write": "encode gltf_write",
    "run": "batch manifest pipeline",
    "report": "inspect plot preview report report_page retime table",
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    public = {}
    for stage, names in PUBLIC.items():
        for n in names.split():
            public["retime/%s.hpp" % n] = stage
    problems = []
    files = []  # (path, stage, is public header)
    pub_dir = os.path.join(root, "lib/include/retime")
    for name in sorted(os.listdir(pub_dir)):
        rel = "retime/" + name
        if not name.endswith(".hpp"):
            continue
        if rel not in public:
            problems.append("lib/include/%s: a public header without a stage (add it to scripts/check_layers.py)" % rel)
            continue
        files.append((os.path.join(pub_dir, name), public[rel], True))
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
    for path, stage, is_public in files:
        text = open(path, encoding="utf-8").read()
        for m in INCLUDE.finditer(text):
            inc = m.group(1)
            rel = os.path.relpath(path, root)
            if inc in public:
                target = public[inc]
            elif "/" in inc and inc.split("/")[0] in STAGES:
                target = inc.split("/")[0]
                if is_public:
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
    print("%d files checked, %d includes running back up or misplaced" % (len(files), len(problems)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
