"""gltf_retime against the built tool: every function, every exception, bytes in and out, a thread pool.
Run by ctest (test python_module) with PYTHONPATH at build/python, RETIME_TOOL the built gltf-retime and
RETIME_SAMPLES the samples folder."""
import ast
import base64
import concurrent.futures
import inspect
import json
import math
import os
import pathlib
import shutil
import struct
import subprocess
import sys
import threading
import time

import pytest

import gltf_retime

TOOL = os.environ["RETIME_TOOL"]
SAMPLES = pathlib.Path(os.environ["RETIME_SAMPLES"])
# Every sample the pool runs: GLBs, .gltf files with external and embedded buffers, Draco, pointers, splines.
POOL_SAMPLES = ["arm.gltf", "interpolation.gltf", "draco_arm.glb", "quantized.gltf", "multi_clip.glb",
                "pointer.gltf", "splines.gltf"]


def cli(*args, check=True):
    result = subprocess.run([TOOL, *map(str, args)], capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"gltf-retime {' '.join(map(str, args))} exited {result.returncode}: {result.stderr}")
    return result


def test_resample_writes_what_the_cli_writes_and_reports_it(tmp_path):
    src = SAMPLES / "arm.gltf"
    ours, theirs, report_file = tmp_path / "ours.glb", tmp_path / "cli.glb", tmp_path / "report.json"
    report = gltf_retime.resample(src, ours, fps=30, max_error=5, max_vertex_error="1%")
    cli("resample", src, "-o", theirs, "--fps", "30", "--max-error", "5", "--max-vertex-error", "1%")
    assert ours.read_bytes() == theirs.read_bytes()
    assert report.written
    assert report.input == str(src) and report.output == str(ours)
    assert 0 < report.max_rotation_deviation_degrees < 5
    assert report.max_vertex_deviation is not None and report.max_vertex_deviation > 0
    assert report.keys_in > report.keys_out > 0
    # to_dict() is the file's entry of --report, given the same paths
    cli("resample", src, "-o", ours, "--fps", "30", "--max-error", "5", "--max-vertex-error", "1%", "--report", report_file)
    assert report.to_dict() == json.loads(report_file.read_text())["files"][0]
    assert "Report" in repr(report)


def test_resample_maps_timing_and_compaction_keywords_as_the_flags(tmp_path):
    src = SAMPLES / "multi_clip.glb"
    gltf_retime.resample(src, tmp_path / "ours.glb", fps="30000/1001", trim=(0.25, None), animations=["wave", 2],
                         reduce=True, quantize_rotations=16, compress="meshopt", rotation_tolerance=0.05, threads=2)
    cli("resample", src, "-o", tmp_path / "cli.glb", "--fps", "30000/1001", "--trim", "0.25:", "--animation", "wave",
        "--animation", "2", "--reduce", "--quantize-rotations", "16", "--compress", "meshopt", "--rotation-tolerance", "0.05")
    assert (tmp_path / "ours.glb").read_bytes() == (tmp_path / "cli.glb").read_bytes()
    gltf_retime.resample(src, tmp_path / "speed.glb", speed=2, trim="0.5:2.5", keep_trim_times=True)
    cli("resample", src, "-o", tmp_path / "speed_cli.glb", "--speed", "2", "--trim", "0.5:2.5", "--keep-trim-times")
    assert (tmp_path / "speed.glb").read_bytes() == (tmp_path / "speed_cli.glb").read_bytes()


def test_convert_writes_what_the_cli_writes(tmp_path):
    # a .gltf names its buffer file after itself: the same name in two folders
    src = SAMPLES / "strided.glb"
    (tmp_path / "py").mkdir()
    (tmp_path / "cli").mkdir()
    report = gltf_retime.convert(src, tmp_path / "py" / "scene.gltf")
    cli("convert", src, "-o", tmp_path / "cli" / "scene.gltf")
    assert report.written
    ours = sorted(p.name for p in (tmp_path / "py").iterdir())
    assert ours == sorted(p.name for p in (tmp_path / "cli").iterdir()) and len(ours) == 2
    for name in ours:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_not_measured_figures_are_none(tmp_path):
    report = gltf_retime.resample(SAMPLES / "arm.gltf", tmp_path / "out.glb", fps=24, measure=False)
    assert report.written
    assert report.max_rotation_deviation_degrees is None
    assert report.max_vertex_deviation is None


def test_resample_bytes_gives_the_cli_glb_byte_for_byte(tmp_path):
    for name in ["multi_clip.glb", "interpolation.gltf", "draco_arm.glb"]:
        src = SAMPLES / name
        glb, report = gltf_retime.resample_bytes(src.read_bytes(), fps=30)
        cli("resample", src, "-o", tmp_path / (name + ".glb"), "--fps", "30")
        assert glb == (tmp_path / (name + ".glb")).read_bytes(), name
        assert not report.written and report.input == "<memory>"
        assert report.max_rotation_deviation_degrees is not None
    data = bytearray((SAMPLES / "multi_clip.glb").read_bytes())
    assert gltf_retime.resample_bytes(data, fps=30)[0] == gltf_retime.resample_bytes(bytes(data), fps=30)[0]


def cli_facts(*args):
    """inspect --json from the tool, its problems' fixes named as the module names them (the keyword)."""
    facts = json.loads(cli("inspect", "--json", *args).stdout)
    for problem in facts["problems"]:
        if problem["fix"]:
            problem["fix"] = problem["fix"].removeprefix("--").replace("-", "_")
    return facts


def test_inspect_is_what_inspect_json_prints():
    for name in ["arm.gltf", "multi_clip.glb", "strided.glb"]:
        path = str(SAMPLES / name)
        assert gltf_retime.inspect(path) == cli_facts(path), name
    path = str(SAMPLES / "splines.gltf")
    facts = gltf_retime.inspect(path, channels=True)
    assert facts == cli_facts("--channels", path)
    assert "fps" in [p["fix"] for p in facts["problems"]]  # the keyword that fixes it


def test_usage_errors(tmp_path):
    src = SAMPLES / "arm.gltf"
    cases = [dict(), dict(fps="fast"), dict(fps=30, speed=2, duration=1), dict(fps=30, trim=(2, 1)),
             dict(fps=30, quantize_rotations=12), dict(fps=30, no_such_keyword=1), dict(fps=30, max_error=-1),
             dict(fps=30, max_vertex_error="lots"), dict(fps=30, animations=["no such animation"])]
    for keywords in cases:
        with pytest.raises(gltf_retime.UsageError) as caught:
            gltf_retime.resample(src, tmp_path / "out.glb", **keywords)
        assert caught.value.code == 2 and isinstance(caught.value, gltf_retime.Error), keywords
    assert not (tmp_path / "out.glb").exists()
    # the library's own messages name the keyword, not the C++ field (`inPlace`)
    copy = tmp_path / "copy.glb"
    shutil.copy(SAMPLES / "multi_clip.glb", copy)
    with pytest.raises(gltf_retime.UsageError, match="in_place allows"):
        gltf_retime.convert(copy, copy)
    assert gltf_retime.convert(copy, copy, in_place=True).written


def test_gate_failed_carries_the_report_and_writes_nothing(tmp_path):
    out = tmp_path / "out.glb"
    with pytest.raises(gltf_retime.GateFailed) as caught:
        gltf_retime.resample(SAMPLES / "arm.gltf", out, fps=10, max_error=0.001)
    gate = caught.value
    assert gate.code == 3 and isinstance(gate, gltf_retime.Error)
    assert "max_error" in str(gate)
    assert not out.exists()
    assert not gate.report.written
    assert gate.report.max_rotation_deviation_degrees > 0.001
    assert cli("resample", SAMPLES / "arm.gltf", "-o", out, "--fps", "10", "--max-error", "0.001", check=False).returncode == 3
    with pytest.raises(gltf_retime.GateFailed):
        gltf_retime.resample_bytes((SAMPLES / "multi_clip.glb").read_bytes(), fps=7, max_error=0.0001)


def test_input_errors(tmp_path):
    with pytest.raises(gltf_retime.InputError) as caught:
        gltf_retime.resample(tmp_path / "missing.glb", tmp_path / "out.glb", fps=30)
    assert caught.value.code == 4 and "missing.glb" in str(caught.value)
    with pytest.raises(gltf_retime.InputError):
        gltf_retime.resample_bytes(b"not a glTF at all", fps=30)
    with pytest.raises(gltf_retime.InputError):
        gltf_retime.inspect(tmp_path / "missing.glb")


def test_backticks_in_names_stay_the_names_and_name_no_keyword(tmp_path):
    # Messages mark options as `field` (shown as the keyword); a name from the file holding backticks around a
    # field's name is quoted as it is, never turned into the keyword.
    doc = json.loads(gltf_with_times(tmp_path / "ticks.gltf", [0, 1]).read_text())
    doc["animations"][0]["name"] = "`inPlace`"
    src = tmp_path / "names.gltf"
    src.write_text(json.dumps(doc))
    with pytest.raises(gltf_retime.UsageError) as caught:
        gltf_retime.resample(src, tmp_path / "out.glb", fps=30, animations=["walk"])
    assert "(the file has 0 '`inPlace`')" in str(caught.value)
    assert "in_place" not in str(caught.value)


def test_output_errors(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    with pytest.raises(gltf_retime.OutputError) as caught:
        gltf_retime.resample(SAMPLES / "multi_clip.glb", blocker / "out.glb", fps=30)
    assert caught.value.code == 5 and isinstance(caught.value, gltf_retime.Error)
    assert str(blocker) in str(caught.value)


def test_a_thread_pool_gives_the_cli_outputs(tmp_path):
    jobs = [(SAMPLES / name, fps) for name in POOL_SAMPLES for fps in (24, 30)]

    def one(job):
        """GLBs through memory, the others from their files (their buffers are beside them)."""
        src, fps = job
        if src.suffix == ".glb":
            return gltf_retime.resample_bytes(src.read_bytes(), fps=fps)[0]
        out = tmp_path / f"py_{src.stem}_{fps}.glb"
        gltf_retime.resample(src, out, fps=fps, threads=1)
        return out.read_bytes()

    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(one, jobs))
    for (src, fps), result in zip(jobs, results):
        expected = tmp_path / f"cli_{src.stem}_{fps}.glb"
        cli("resample", src, "-o", expected, "--fps", fps)
        assert result == expected.read_bytes(), (src.name, fps)


def test_dash_m_runs_the_tool(tmp_path):
    ran = subprocess.run([sys.executable, "-m", "gltf_retime", "--version"], capture_output=True, text=True)
    assert ran.returncode == 0 and ran.stdout == cli("--version").stdout
    ran = subprocess.run([sys.executable, "-m", "gltf_retime", "resample", SAMPLES / "nothing.glb", "-o", tmp_path / "o.glb",
                          "--fps", "30"], capture_output=True, text=True)
    assert ran.returncode == 4 and "nothing.glb" in ran.stderr


def test_docstrings_and_stubs():
    for f in (gltf_retime.resample, gltf_retime.convert, gltf_retime.resample_bytes, gltf_retime.inspect):
        assert f.__doc__ and len(f.__doc__) > 80
    stub = pathlib.Path(gltf_retime.__file__).with_name("__init__.pyi").read_text()
    for name in gltf_retime.__all__:
        assert f" {name}" in stub, name


def test_the_gil_is_released_while_the_library_works(tmp_path):
    # A Python thread keeps running while another retimes: with the GIL held it would stall for the whole
    # call. 60000 fps makes the call last long enough (about half a second) to tell the two apart.
    src = SAMPLES / "arm.gltf"
    calls = {"file": lambda: gltf_retime.resample(src, tmp_path / "big.glb", fps=60000, threads=1),
             "bytes": lambda: gltf_retime.resample_bytes((SAMPLES / "multi_clip.glb").read_bytes(), fps=60000, threads=1)}
    for name, call in calls.items():
        spent = {}

        def work():
            start = time.perf_counter()
            call()
            spent["seconds"] = time.perf_counter() - start

        worker = threading.Thread(target=work)
        last = time.perf_counter()
        longest_stall = 0.0
        worker.start()
        while worker.is_alive():
            now = time.perf_counter()
            longest_stall, last = max(longest_stall, now - last), now
        worker.join()
        assert "seconds" in spent, name
        assert longest_stall < spent["seconds"] / 4, (name, longest_stall, spent["seconds"])


def bad_values_through_both(tmp_path, flag, keyword, values, extra=("--fps", "30")):
    """Each value refused by the CLI's flag and by the keyword with the same message, the flag's name
    aside: one parser (retime/impl/option_text.hpp) reads both."""
    src = SAMPLES / "arm.gltf"
    for value in values:
        ran = cli("resample", src, "-o", tmp_path / "cli.glb", *extra, flag, value, check=False)
        assert ran.returncode == 2, (flag, value, ran.stderr)
        expected = ran.stderr.strip().removeprefix("gltf-retime: error: ").replace(flag, keyword)
        keywords = {"fps": 30, keyword: value}
        with pytest.raises(gltf_retime.UsageError) as caught:
            gltf_retime.resample(src, tmp_path / "py.glb", **keywords)
        assert str(caught.value) == expected, (keyword, value)
    assert not (tmp_path / "cli.glb").exists() and not (tmp_path / "py.glb").exists()


def test_text_values_are_read_by_the_clis_parsers(tmp_path):
    bad_values_through_both(tmp_path, "--trim", "trim", ["1", "2:1", ":", "a:b", "inf:"])
    bad_values_through_both(tmp_path, "--max-vertex-error", "max_vertex_error", ["lots", "-1%", "%", "1%%"])
    bad_values_through_both(tmp_path, "--vertex-tolerance", "vertex_tolerance", ["0", "0%", "-0.1"])
    bad_values_through_both(tmp_path, "--max-memory", "max_memory", ["12X", "0", "1.5G"])
    bad_values_through_both(tmp_path, "--max-resource-bytes", "max_resource_bytes", ["1T", "17179869184G"])
    bad_values_through_both(tmp_path, "--repair-times", "repair_times", ["0", "fast"])
    bad_values_through_both(tmp_path, "--fps", "fps", ["fast", "-30", "0"], extra=())
    # numbers are read as their text: a tuple's seconds, a percentage's number, a count's digits
    src = SAMPLES / "arm.gltf"
    with pytest.raises(gltf_retime.UsageError, match=r"^trim range '2.5:1' is empty$"):
        gltf_retime.resample(src, tmp_path / "py.glb", trim=(2.5, 1))
    with pytest.raises(gltf_retime.UsageError, match=r"^trim range '0.1:0.1' is empty$"):
        gltf_retime.resample(src, tmp_path / "py.glb", trim=(0.1, 0.1))
    with pytest.raises(gltf_retime.UsageError, match="^vertex_tolerance '0' is not a distance"):
        gltf_retime.resample(src, tmp_path / "py.glb", fps=30, vertex_tolerance=0)
    for keywords in [dict(trim=("0.5", None)), dict(trim=(True, 2)), dict(fps=True), dict(max_memory=[1])]:
        with pytest.raises(gltf_retime.UsageError):
            gltf_retime.resample(src, tmp_path / "py.glb", **keywords)
    # and what they accept is what the flag accepts
    cuts = [(dict(trim=(0.25, 1.5)), ["--trim", "0.25:1.5"]), (dict(trim=(None, 1)), ["--trim", ":1"]),
            (dict(fps=24, vertex_tolerance="0.1%", max_vertex_error=0.05),
             ["--fps", "24", "--vertex-tolerance", "0.1%", "--max-vertex-error", "0.05"])]
    for keywords, flags in cuts:
        gltf_retime.resample(src, tmp_path / "py.glb", **keywords)
        cli("resample", src, "-o", tmp_path / "cli.glb", *flags)
        assert (tmp_path / "py.glb").read_bytes() == (tmp_path / "cli.glb").read_bytes(), keywords


def gltf_with_times(path, times):
    """A .gltf (its buffer a data: URI) of one node moved along X by one channel keyed at `times`, which may
    be NaN or infinite, as the DirectX .x files without a frame rate that converters write have them."""
    count = len(times)
    data = struct.pack(f"<{count}f", *times) + struct.pack(f"<{3 * count}f", *[c for k in range(count) for c in (k, 0, 0)])
    doc = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"name": "hips"}],
        "buffers": [{"byteLength": len(data), "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
        "bufferViews": [{"buffer": 0, "byteLength": 4 * count}, {"buffer": 0, "byteOffset": 4 * count, "byteLength": 12 * count}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": count, "type": "SCALAR"},
                      {"bufferView": 1, "componentType": 5126, "count": count, "type": "VEC3"}],
        "animations": [{"name": "ticks", "samplers": [{"input": 0, "output": 1}],
                        "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}],
    }
    path.write_text(json.dumps(doc))
    return path


def test_repair_times_rebuilds_key_times_that_are_not_finite(tmp_path):
    src = gltf_with_times(tmp_path / "ticks.gltf", [math.nan, math.inf, math.inf])
    with pytest.raises(gltf_retime.InputError) as caught:
        gltf_retime.convert(src, tmp_path / "refused.glb")
    assert "repair_times FPS rebuilds their times as k / FPS" in str(caught.value)  # the way out, by its keyword
    assert not (tmp_path / "refused.glb").exists()
    report = gltf_retime.convert(src, tmp_path / "py.glb", repair_times=24)
    assert report.written
    assert report.to_dict()["animations"][0]["channels"][0]["repairs"]["rebuiltTimesFps"] == "24"
    cli("convert", src, "-o", tmp_path / "cli.glb", "--repair-times", "24")
    assert (tmp_path / "py.glb").read_bytes() == (tmp_path / "cli.glb").read_bytes()
    # an NTSC rate as its exact ratio, given as a number; with repair too the channel is rebuilt, not dropped
    report = gltf_retime.resample(src, tmp_path / "ntsc.glb", fps=30, repair=True, repair_times=29.97)
    assert report.to_dict()["animations"][0]["channels"][0]["repairs"]["rebuiltTimesFps"] == "30000/1001"


def test_max_weight_error_gates_morph_weights(tmp_path):
    src, out = SAMPLES / "interpolation.gltf", tmp_path / "out.glb"
    with pytest.raises(gltf_retime.GateFailed) as caught:
        gltf_retime.resample(src, out, fps=5, max_weight_error=1e-9)
    gate = caught.value
    assert gate.code == 3 and "max_weight_error" in str(gate) and not out.exists()
    assert gate.report.max_weight_deviation > 1e-9
    assert cli("resample", src, "-o", out, "--fps", "5", "--max-weight-error", "1e-9", check=False).returncode == 3
    report = gltf_retime.resample(src, out, fps=5, max_weight_error=1.0)
    assert report.written and report.max_weight_deviation == gate.report.max_weight_deviation
    for keywords in [dict(max_weight_error=-0.1), dict(max_weight_error="0.1"), dict(max_weight_error=1, measure=False)]:
        with pytest.raises(gltf_retime.UsageError, match="max_weight_error"):
            gltf_retime.resample(src, tmp_path / "refused.glb", fps=5, **keywords)
    assert not (tmp_path / "refused.glb").exists()


def test_max_memory_and_max_work_refuse_a_run_before_it_starts(tmp_path):
    src, out = SAMPLES / "arm.gltf", tmp_path / "out.glb"
    with pytest.raises(gltf_retime.UsageError) as caught:
        gltf_retime.resample(src, out, fps=30, max_memory="1K")
    message = str(caught.value)
    assert caught.value.code == 2 and "the limit is 1 KB (max_memory); raise max_memory" in message, message
    with pytest.raises(gltf_retime.UsageError, match=r"more than max_work 1; leave measuring out \(measure\), raise max_work"):
        gltf_retime.resample(src, out, fps=30, max_work=1)
    assert not out.exists()
    # the same runs under limits that hold them, and the work limit only counts measuring
    assert gltf_retime.resample(src, out, fps=30, max_memory=64 << 20, max_work=2e10).written
    assert gltf_retime.resample(src, out, fps=30, max_work=1, measure=False).written
    with pytest.raises(gltf_retime.UsageError, match="^max_work must be a positive number$"):
        gltf_retime.resample(src, out, fps=30, max_work=0)


def test_strict_refuses_a_missing_image_that_is_otherwise_kept_as_its_uri(tmp_path):
    # arm.gltf without the arm_albedo.png it names
    for name in ["arm.gltf", "arm.bin"]:
        shutil.copy(SAMPLES / name, tmp_path / name)
    src = tmp_path / "arm.gltf"
    (tmp_path / "kept").mkdir()
    assert gltf_retime.convert(src, tmp_path / "kept" / "arm.gltf").written
    assert "arm_albedo.png" in (tmp_path / "kept" / "arm.gltf").read_text()
    with pytest.raises(gltf_retime.InputError) as caught:
        gltf_retime.convert(src, tmp_path / "strict.gltf", strict=True)
    assert caught.value.code == 4 and "arm_albedo.png" in str(caught.value), str(caught.value)
    assert "leave out strict to keep the URI" in str(caught.value)
    assert not (tmp_path / "strict.gltf").exists()
    assert cli("convert", src, "-o", tmp_path / "strict_cli.gltf", "--strict", check=False).returncode == 4


def test_the_stubs_list_every_keyword():
    stub = ast.parse(pathlib.Path(gltf_retime.__file__).with_name("__init__.pyi").read_text())
    stubbed = {f.name: {a.arg for a in f.args.args + f.args.kwonlyargs} for f in stub.body if isinstance(f, ast.FunctionDef)}
    further = set(gltf_retime._TOLERANCES) | gltf_retime._OTHER
    # resample_bytes writes no file to rewrite; convert has no trim for keep_trim_times to keep
    not_taken = {"resample": set(), "convert": {"keep_trim_times"}, "resample_bytes": {"in_place"}}
    for name, left_out in not_taken.items():
        named = set(inspect.signature(getattr(gltf_retime, name)).parameters) - {"tolerances"}
        assert stubbed[name] == named | further - left_out, name
    assert stubbed["inspect"] == set(inspect.signature(gltf_retime.inspect).parameters)
