#!/usr/bin/env python3
"""Keeps README.md and docs/*.md true to the tree and to the tool.

Without --tool (the ctest test docs_links):
  - README.md is a front door: at most 250 lines;
  - every [text](target) link resolves: the file exists, and a #fragment names a heading of it; links from
    docs/ stay in docs/, which is installed alone;
  - every repository path they mention (lib/..., tests/..., scripts/..., cli/..., retime/NAME.hpp, ...) exists,
    and every test they name (`the test NAME`, `ctest -R NAME`) is one tests/CMakeLists.txt adds;
  - docs/design.md lists each file of each lib/src/<stage>/ under that stage's heading, names no file that is
    not there, its table of public headers places each header of lib/include/retime/ in the stage
    scripts/check_layers.py gives it, and every identifier it writes in backticks occurs in the code;
  - README's usage synopsis is the one in docs/commands.md, its quick-start test command is the line .ci/run
    runs, and both exit-code tables have one row per code of retime::ExitCode.
With --tool GLTF_RETIME (the ctest test docs_examples):
  - every fenced block whose first line is `$ gltf-retime ...` is run in a fresh copy of samples/ and must print
    exactly the block's other lines (stdout and stderr; a last line `...` means the output goes on);
  - every `gltf-retime ...` line of a ```sh block in README.md runs there with exit code 0;
  - every long option of every command's --help is described in docs/commands.md;
  - `gltf-retime --help` lists every exit code.
Prints each problem and exits 1 when there is one.
Usage: check_docs.py [--tool GLTF_RETIME] [REPO_ROOT]"""
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

README_MAX_LINES = 250
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
# A repository path: starts with one of these folders, not inside a longer path (build/viewer/... is not viewer/).
PATH = re.compile(r"(?<![\w./-])((?:lib|tests|scripts|cli|bench|samples|viewer|cmake|docs|\.ci)/[\w./<>{}*-]*)")
PUBLIC_HEADER = re.compile(r"(?<![\w/])retime/([a-z_]+\.hpp)")
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.M | re.S)
CODE = re.compile(r"`([^`\n]+)`")
IDENTIFIER = re.compile(r"^[A-Za-z_]\w*(?:::[A-Za-z_]\w*)*(?:\(\))?$")
EXIT_CODE = re.compile(r"^\s*(\w+)\s*=\s*(\d+)\s*,", re.M)
STAGES = ["core", "boundary", "read", "measure", "transform", "write", "run", "report"]
# Commands whose --help options docs/commands.md must describe.
COMMANDS = [["resample"], ["convert"], ["inspect"], ["tracks", "export"], ["tracks", "import"], ["plot"], ["preview"]]


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def documents(root):
    docs = os.path.join(root, "docs")
    names = sorted(n for n in os.listdir(docs) if n.endswith(".md"))
    return [os.path.join(root, "README.md")] + [os.path.join(docs, n) for n in names]


def slug(heading):
    """The fragment GitHub gives a heading: lower case, punctuation but - and _ dropped, spaces to -."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def headings(text):
    """Fragments of a Markdown file's headings (outside fenced blocks), numbered as GitHub numbers repeats."""
    seen = {}
    out = set()
    for line in FENCE.sub("", text).split("\n"):
        m = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        s = slug(m.group(1))
        n = seen.get(s, 0)
        seen[s] = n + 1
        out.add(s if n == 0 else "%s-%d" % (s, n))
    return out


def rel(root, path):
    return os.path.relpath(path, root)


def check_links(root, path, text, problems):
    for m in LINK.finditer(text):
        target = m.group(1)
        if re.match(r"^[a-z]+:", target):  # http:, https:, mailto:
            continue
        file_part, _, fragment = target.partition("#")
        dest = os.path.normpath(os.path.join(os.path.dirname(path), file_part)) if file_part else path
        where = "%s: link (%s)" % (rel(root, path), target)
        docs = os.path.join(root, "docs")
        if os.path.dirname(path) == docs and os.path.commonpath([dest, docs]) != docs:
            problems.append("%s: leads out of docs/, which is installed alone (share/doc/gltf-retime)" % where)
        elif not os.path.exists(dest):
            problems.append("%s: %s does not exist" % (where, rel(root, dest)))
        elif fragment:
            if not dest.endswith(".md"):
                problems.append("%s: a #fragment into a file that is not Markdown" % where)
            elif fragment not in headings(read(dest)):
                problems.append("%s: %s has no heading #%s" % (where, rel(root, dest), fragment))


def check_paths(root, path, text, problems):
    for m in PATH.finditer(text):
        p = m.group(1).rstrip(".,:;")
        if any(c in p for c in "<>{}*") or "node_modules" in p:
            continue  # a pattern (tests/unit/<stage>/), or what npm installs at test time
        if not os.path.exists(os.path.join(root, p)):
            problems.append("%s: names %s, which does not exist" % (rel(root, path), p))
    for m in PUBLIC_HEADER.finditer(text):
        if not os.path.exists(os.path.join(root, "lib/include/retime", m.group(1))):
            problems.append("%s: names retime/%s, which is no public header" % (rel(root, path), m.group(1)))


def code_words(root):
    """Every identifier in the code, the build files and the scripts: what design.md may name."""
    words = set()
    for top in ["lib", "cli", "tests", "scripts", "bench", "samples", "viewer", "cmake", ".ci"]:
        for dirpath, dirnames, names in os.walk(os.path.join(root, top)):
            dirnames[:] = [d for d in dirnames if d != "node_modules"]
            for n in names:
                if n.endswith((".cpp", ".hpp", ".c", ".h", ".py", ".sh", ".js", ".mjs", ".txt", ".cmake", ".in")) or n == "run":
                    try:
                        words.update(re.findall(r"\w+", read(os.path.join(dirpath, n))))
                    except UnicodeDecodeError:
                        pass
    words.update(re.findall(r"\w+", read(os.path.join(root, "CMakeLists.txt"))))
    return words


def check_design(root, problems):
    path = os.path.join(root, "docs/design.md")
    text = read(path)
    # The stage sections: "### core (public: ...)" up to the next heading.
    sections = {}
    for m in re.finditer(r"^### (\w+)\b[^\n]*\n(.*?)(?=^#)", text, re.M | re.S):
        sections[m.group(1)] = m.group(2)
    for stage in STAGES:
        folder = os.path.join(root, "lib/src", stage)
        files = sorted(os.listdir(folder)) if os.path.isdir(folder) else []
        section = sections.get(stage)
        if section is None:
            problems.append("docs/design.md: no section '### %s' for lib/src/%s/" % (stage, stage))
            continue
        named = set(re.findall(r"(?<![\w/.])`(\w+\.(?:cpp|hpp))`", section))
        for f in files:
            if f not in named:
                problems.append("docs/design.md: lib/src/%s/%s is not described under '### %s'" % (stage, f, stage))
        for f in sorted(named - set(files)):
            problems.append("docs/design.md: '### %s' names %s, which is not in lib/src/%s/" % (stage, f, stage))
    # The public headers' table: each header of lib/include/retime/ in the row of its stage, and nothing else.
    table = text.split("## Public headers", 1)[-1].split("\n## ", 1)[0]
    listed = {}
    for m in re.finditer(r"^\| (\w+) \| ([^|]*)\|", table, re.M):
        for name in re.findall(r"`(\w+)`", m.group(2)):
            listed[name] = m.group(1)
    stages_of = layer_stages(root)
    for name, stage in sorted(stages_of.items()):
        if listed.get(name) != stage:
            problems.append("docs/design.md: the public header retime/%s.hpp (%s) is not in the '%s' row of 'Public headers'"
                            % (name, stage, stage))
    for name in sorted(set(listed) - set(stages_of)):
        problems.append("docs/design.md: 'Public headers' lists %s, which is no public header" % name)
    # Stage-relative paths (the data-flow block's run/pipeline.cpp) lie under lib/src/.
    for m in re.finditer(r"(?<![\w./-])((?:%s)/\w+\.(?:cpp|hpp))" % "|".join(STAGES), text):
        if not os.path.exists(os.path.join(root, "lib/src", m.group(1))):
            problems.append("docs/design.md: names %s, which is not in lib/src/" % m.group(1))
    words = code_words(root)
    for m in CODE.finditer(FENCE.sub("", text)):
        token = m.group(1)
        if not IDENTIFIER.match(token):
            continue
        for part in token.rstrip("()").split("::"):
            if part not in words:
                problems.append("docs/design.md: `%s` does not occur in the code" % token)
                break


def layer_stages(root):
    """The stage of each public header, as scripts/check_layers.py places them."""
    sys.path.insert(0, os.path.join(root, "scripts"))
    import check_layers
    stages = {}
    for stage, names in check_layers.PUBLIC.items():
        for n in names.split():
            stages[n] = stage
    for n in os.listdir(os.path.join(root, "lib/include/retime")):
        if n.endswith(".hpp"):
            stages.setdefault(n[:-4], "(no stage)")
    return stages


def exit_codes(root):
    text = read(os.path.join(root, "lib/include/retime/error.hpp"))
    enum = re.search(r"enum class ExitCode\b[^{]*\{(.*?)\};", text, re.S)
    return sorted(int(n) for _, n in EXIT_CODE.findall(enum.group(1)))


def check_agreements(root, readme, problems):
    commands = read(os.path.join(root, "docs/commands.md"))

    def synopsis(text):
        for m in FENCE.finditer(text):
            if m.group(2).startswith("gltf-retime resample INPUT..."):
                return m.group(2)
        return None

    ours, theirs = synopsis(readme), synopsis(commands)
    if ours is None or theirs is None:
        problems.append("README.md and docs/commands.md must both show the usage synopsis (a block starting "
                        "'gltf-retime resample INPUT...')")
    elif ours != theirs:
        problems.append("README.md: the usage synopsis differs from the one in docs/commands.md")
    ci = read(os.path.join(root, ".ci/run")).split("\n")
    quick = readme.split("## Quick start", 1)[-1].split("\n## ", 1)[0]
    blocks = [m.group(2).rstrip("\n") for m in FENCE.finditer(quick)]
    tests = [b for b in blocks if "RETIME_BUILD_TESTS=ON" in b]
    if len(tests) != 1 or tests[0] not in ci:
        problems.append("README.md: the quick-start test command is not, byte for byte, a line of .ci/run")
    codes = exit_codes(root)
    for name, text in [("README.md", readme), ("docs/commands.md", commands)]:
        section = text.split("## Exit codes", 1)[-1].split("\n## ", 1)[0] if "## Exit codes" in text else ""
        rows = sorted(int(n) for n in re.findall(r"^\| (\d+) \|", section, re.M))
        if rows != codes:
            problems.append("%s: the exit-code table has rows %s; retime::ExitCode has %s" % (name, rows, codes))


def check_test_names(root, path, text, problems):
    """`the test NAME` and `ctest -R NAME` name a ctest test of tests/CMakeLists.txt."""
    tests = set(re.findall(r"add_test\(NAME (\w+)", read(os.path.join(root, "tests/CMakeLists.txt"))))
    for m in re.finditer(r"\b(?:ctest )?tests? `(\w+)`|`ctest -R (\w+)`", text):
        name = m.group(1) or m.group(2)
        if name not in tests:
            problems.append("%s: names the test %s, which tests/CMakeLists.txt does not add" % (rel(root, path), name))


def check_tree(root):
    problems = []
    readme_path = os.path.join(root, "README.md")
    readme = read(readme_path)
    lines = readme.count("\n")
    if lines > README_MAX_LINES:
        problems.append("README.md: %d lines; a front door has at most %d (move the detail to docs/)" % (lines, README_MAX_LINES))
    for path in documents(root):
        text = read(path)
        check_links(root, path, text, problems)
        check_paths(root, path, text, problems)
        check_test_names(root, path, text, problems)
    check_design(root, problems)
    check_agreements(root, readme, problems)
    return problems


def sandbox(root):
    """A fresh folder holding a copy of samples/, where the examples run as written."""
    work = tempfile.mkdtemp(prefix="retime-docs-")
    shutil.copytree(os.path.join(root, "samples"), os.path.join(work, "samples"))
    return work


def run(tool, argv, cwd):
    return subprocess.run([tool] + argv, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=300,
                          env=dict(os.environ, NO_COLOR="1")).stdout.decode("utf-8", "replace")


def check_examples(root, tool):
    problems = []
    tool = os.path.abspath(tool)
    for path in documents(root):
        text = read(path)
        for m in FENCE.finditer(text):
            lang, body = m.group(1), m.group(2)
            lines = body.rstrip("\n").split("\n")
            where = "%s line %d" % (rel(root, path), text[:m.start()].count("\n") + 1)
            if lines[0].startswith("$ gltf-retime "):
                work = sandbox(root)
                try:
                    out = run(tool, shlex.split(lines[0])[2:], work).rstrip("\n").split("\n")
                finally:
                    shutil.rmtree(work)
                want = lines[1:]
                if want and want[-1] == "...":
                    want, out = want[:-1], out[:len(want) - 1]
                if out != want:
                    problems.append("%s: `%s` prints\n%s\n  not what the block shows:\n%s" % (
                        where, lines[0][2:], "\n".join(out), "\n".join(want)))
            elif lang == "sh" and path.endswith("README.md"):
                for line in lines:
                    if not line.startswith("gltf-retime "):
                        continue
                    work = sandbox(root)
                    try:
                        argv = shlex.split(line)[1:]
                        code = subprocess.run([tool] + argv, cwd=work, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                              timeout=300)
                    finally:
                        shutil.rmtree(work)
                    if code.returncode != 0:
                        problems.append("%s: `%s` exits %d: %s" % (where, line, code.returncode, code.stderr.decode().strip()))
    commands = read(os.path.join(root, "docs/commands.md"))
    for command in COMMANDS:
        helptext = run(tool, command + ["--help"], root)
        options = helptext.split("Options:", 1)[-1].split("Examples:", 1)[0]
        for option in sorted(set(re.findall(r"(?<![\w-])--[a-z][a-z-]*", options))):
            if option == "--help":
                continue
            if not re.search(re.escape(option) + r"(?![\w-])", commands):
                problems.append("docs/commands.md: `gltf-retime %s` has %s, which it does not describe" % (" ".join(command), option))
    helptext = run(tool, ["--help"], root)
    status = helptext.split("Exit status:", 1)
    listed = sorted(int(n) for n in re.findall(r"^\s+(\d+)\s", status[1], re.M)) if len(status) == 2 else []
    if listed != exit_codes(root):
        problems.append("gltf-retime --help: its 'Exit status:' list has %s; retime::ExitCode has %s" % (listed, exit_codes(root)))
    return problems


def main():
    args = sys.argv[1:]
    tool = None
    if args[:1] == ["--tool"]:
        if len(args) < 2:
            sys.exit(__doc__)
        tool, args = args[1], args[2:]
    root = os.path.abspath(args[0] if args else os.path.join(os.path.dirname(__file__), ".."))
    problems = list(dict.fromkeys(check_examples(root, tool) if tool else check_tree(root)))  # each once, in order
    for p in problems:
        print(p)
    what = "examples and help" if tool else "README.md and docs/"
    print("%s checked: %d problems" % (what, len(problems)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
