"""gltf_retime against the built tool: every function, every exception, bytes in and out, a thread pool.
Run by ctest (test python_module) with PYTHONPATH at build/python, RETIME_TOOL the built gltf-retime and
RETIME_SAMPLES the samples folder."""
import concurrent.futures
import json
import os
import pathlib
import shutil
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
