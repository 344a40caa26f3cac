#!/usr/bin/env python3
# The converter corpus (build.sh) through every command a user would try first: each file through `inspect`,
# `inspect --json`, `convert` and `resample --fps 30`, the last two with and without `--repair` (inspect has no
# --repair: it repairs nothing and must answer anyway). Fails on:
#   - a crash: a signal, or an exit code that is not a documented answer here (docs/commands.md, "Exit codes":
#     0 success, 4 bad input; 1 is an internal error, 2 a usage error our fixed options cannot cause, 3 a gate we
#     set none of, 5 a write failure: all bugs for these runs);
#   - inspect exiting non-zero, or inspect --json not printing JSON, on a file the validator can parse;
#   - a refusal (exit 4) whose message names no way out (--repair, --animation, --repair-times, --strict);
#   - an output holding a validator error code its input did not have (glTF-Validator, tests/validator);
#   - a success that wrote no output, or a refusal that left one.
# Cases listed in expected_failures.txt fail today for a known reason: they run and print XFAIL; one that passes
# is an XPASS and fails the test, so that it is taken off the list. Prints a table (file, command, exit, note).
# Usage: run.py TOOL VALIDATOR_JS CORPUS_DIR WORKDIR
import json
import os
import shutil
import signal
import subprocess
import sys

if len(sys.argv) != 5:
    sys.exit("usage: run.py TOOL VALIDATOR_JS CORPUS_DIR WORKDIR")
tool, validator, corpus, work = sys.argv[1:]
here = os.path.dirname(os.path.abspath(__file__))
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)

WAYS_OUT = ("--repair", "--animation", "--repair-times", "--strict")
ALLOWED_EXITS = {0, 4}

files = sorted(f for f in os.listdir(corpus) if f.endswith((".glb", ".gltf")))
if not files:
    sys.exit(f"run.py: no .glb or .gltf in {corpus} (run tests/converters/build.sh first)")

expected = {}  # "FILE COMMAND OPTIONS" -> reason
with open(os.path.join(here, "expected_failures.txt"), encoding="utf-8") as f:
    for line in f:
        text = line.split("#", 1)[0].strip()
        if text:
            key, _, reason = text.partition("|")
            expected[" ".join(key.split())] = reason.strip()


def validate(paths):
    # {path: {errors: {code: count}, warnings: {...}}}; the validator exits 1 when any file has an error
    r = subprocess.run(["node", validator, "--json", *paths], capture_output=True, text=True)
    if r.returncode not in (0, 1):
        sys.exit(f"run.py: the validator failed (exit {r.returncode}): {r.stderr.strip()}")
    return json.loads(r.stdout)


inputs = [os.path.join(corpus, f) for f in files]
input_codes = validate(inputs)

commands = [["inspect"], ["inspect", "--json"]]
for base in (["convert"], ["resample", "--fps", "30"]):
    commands += [base, base + ["--repair"]]

rows = []  # dicts: file, command, exit, note, problems, output
for index, name in enumerate(files):
    src = os.path.join(corpus, name)
    ext = os.path.splitext(name)[1]
    for number, command in enumerate(commands):
        label = " ".join(command)
        row = {"file": name, "command": label, "problems": [], "output": None, "note": ""}
        args = [tool, command[0], src, *command[1:]]
        out = None
        if command[0] != "inspect":
            # the output in the input's format, so .gltf + .bin writing is covered too
            out = os.path.join(work, f"{index:02d}_{number}{ext}")
            args += ["-o", out, "-q"]
        r = subprocess.run(args, capture_output=True, text=True, errors="replace")
        row["exit"] = r.returncode
        err = r.stderr.strip()
        first_error = next((l for l in err.splitlines() if "error:" in l), err.splitlines()[0] if err else "")
        if r.returncode < 0:
            row["problems"].append(f"killed by {signal.Signals(-r.returncode).name}")
        elif r.returncode not in ALLOWED_EXITS:
            row["problems"].append(f"exit {r.returncode}: {first_error[:300]}")
        if command[0] == "inspect":
            if r.returncode != 0:
                row["problems"].append("inspect refused a file the validator parses")
            elif "--json" in command:
                try:
                    report = json.loads(r.stdout)
                    problems = report.get("problems", []) if isinstance(report, dict) else []
                    row["note"] = f"{len(problems)} problems" + (
                        f" ({', '.join(sorted({p.get('code', '?') for p in problems}))})" if problems else "")
                except json.JSONDecodeError as e:
                    row["problems"].append(f"inspect --json printed no JSON: {e}")
        if r.returncode == 4:
            row["note"] = first_error.replace(src, name)[:160]
            if not any(w in err for w in WAYS_OUT):
                row["problems"].append(f"the refusal names no way out ({', '.join(WAYS_OUT)}): {first_error[:300]}")
        if out:
            made = os.path.exists(out)
            if r.returncode == 0 and not made:
                row["problems"].append("exit 0 but no output was written")
            if r.returncode != 0 and made:
                row["problems"].append(f"exit {r.returncode} but an output was left at {out}")
            if r.returncode == 0 and made:
                row["output"] = out
        rows.append(row)

outputs = [row["output"] for row in rows if row["output"]]
output_codes = validate(outputs) if outputs else {}
for row in rows:
    if not row["output"]:
        continue
    have = input_codes[os.path.join(corpus, row["file"])]["errors"]
    got = output_codes[row["output"]]["errors"]
    new = sorted(code for code in got if code not in have)
    if new:
        row["problems"].append("validator errors the input did not have: " + ", ".join(f"{c} x{got[c]}" for c in new))
    if not row["note"]:
        row["note"] = ("validator errors " + ", ".join(f"{c} x{n}" for c, n in sorted(got.items()))) if got else "validator-clean"

passed = failed = xfail = xpass = 0
seen = set()
for row in rows:
    key = f"{row['file']} {row['command']}"
    seen.add(key)
    listed = key in expected
    if row["problems"]:
        row["status"] = "XFAIL" if listed else "FAIL"
    else:
        row["status"] = "XPASS" if listed else "ok"
    row["reason"] = expected.get(key, "")
    if row["status"] == "ok":
        passed += 1
    elif row["status"] == "FAIL":
        failed += 1
    elif row["status"] == "XFAIL":
        xfail += 1
    else:
        xpass += 1
for key in expected:
    if key not in seen:
        print(f"note: expected_failures.txt lists '{key}', which is no case")

width = max(len(r["file"]) for r in rows)
cw = max(len(r["command"]) for r in rows)
print(f"{'status':<6} | {'file':<{width}} | {'command':<{cw}} | exit | note")
for row in rows:
    print(f"{row['status']:<6} | {row['file']:<{width}} | {row['command']:<{cw}} | {row['exit']:>4} | {row['note']}")
for row in rows:
    if row["status"] == "ok":
        continue
    print(f"\n{row['status']}: {row['file']} {row['command']}" + (f" (expected: {row['reason']})" if row["reason"] else ""))
    for p in row["problems"]:
        print(f"  {p}")
    if row["status"] == "XPASS":
        print("  passes now: take it off tests/converters/expected_failures.txt")
print(f"\n{len(files)} files, {len(rows)} runs; {xfail} expected failures, {xpass} unexpected passes")
print(f"{passed} passed, {failed + xpass} failed")
sys.exit(1 if failed + xpass else 0)
