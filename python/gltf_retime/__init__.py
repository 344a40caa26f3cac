"""gltf-retime for Python: resample glTF 2.0 animations with exact slerp and measure how far the result
strays from the source as a player plays it.

    import gltf_retime
    report = gltf_retime.resample("walk.glb", "walk_30.glb", fps=30, max_error=0.5)
    print(report.max_rotation_deviation_degrees)

The keywords are the CLI's options (``--fps`` is ``fps``, ``--rotation-tolerance`` is ``rotation_tolerance``);
failures raise :class:`Error` or one of its kinds, each carrying the CLI's exit code as ``.code``. The work
runs with the GIL released, so a thread pool retimes several files at once.
"""
import math as _math
import os as _os

from . import _core
from ._core import Error, GateFailed, InputError, OutputError, Report, UsageError

__all__ = ["resample", "convert", "resample_bytes", "inspect", "Report",
           "Error", "UsageError", "GateFailed", "InputError", "OutputError"]
__version__ = _core.version

# Keywords besides the named ones (the CLI's flag for each in the comment).
_TOLERANCES = {
    "rotation_tolerance": "rotation",        # --rotation-tolerance DEGREES
    "translation_tolerance": "translation",  # --translation-tolerance UNITS
    "scale_tolerance": "scale",              # --scale-tolerance RATIO
    "weights_tolerance": "weights",          # --weights-tolerance ABS
}
_OTHER = {"vertex_tolerance", "drop_rest_channels", "measure", "keep_trim_times", "max_keys",
          "allow_roots", "max_resource_bytes", "in_place", "max_weight_error", "repair_times", "max_memory",
          "max_work", "strict"}


def _usage(message):
    error = UsageError(message)
    error.code = 2
    error.path = ""
    return error


def _number(value, name, positive):
    """A finite number (> 0 with positive, else >= 0), or UsageError naming the keyword."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _usage(f"{name} must be a number, not {value!r}")
    value = float(value)
    if not _math.isfinite(value) or not (value > 0 if positive else value >= 0):
        raise _usage(f"{name} must be a {'positive' if positive else 'non-negative'} number")
    return value


def _text(value, name):
    """A keyword's value as the CLI's flag would have it written: text as given, a number as its digits
    (a float's repr, which reads back as the same float). The library's parser then reads it as it reads the
    flag (retime/impl/option_text.hpp), and refuses it with the flag's message."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _usage(f"{name} must be a number or text, not {value!r}")
    return str(value) if isinstance(value, int) else repr(float(value))


def _trim(job, trim):
    """trim=(start, end) in source seconds, either side None; or the CLI's "START:END" text."""
    if not isinstance(trim, str):
        try:
            start, end = trim
        except (TypeError, ValueError):
            raise _usage(f"trim must be (start, end) in seconds or 'START:END', not {trim!r}") from None
        for side in (start, end):
            if side is not None and (isinstance(side, (bool, str)) or not isinstance(side, (int, float))):
                raise _usage(f"trim must be (start, end) in seconds, not {trim!r}")
        trim = ":".join("" if side is None else _text(side, "trim") for side in (start, end))
    job.set_trim(trim)


def _job(retime, fps=None, speed=None, duration=None, trim=None, animations=None, max_error=None,
         max_vertex_error=None, reduce=False, quantize_rotations=None, compress=None, repair=False,
         threads=0, **options):
    """The keywords into a JobOptions, checked as the CLI checks its flags (UsageError otherwise)."""
    job = _core.JobOptions()
    job.retime = retime
    if retime:
        if fps is None and speed is None and duration is None and trim is None:
            raise _usage("resample needs at least one of fps, speed, duration, trim")
        if fps is not None:
            job.set_fps(_text(fps, "fps"))
        if speed is not None and duration is not None:
            raise _usage("speed and duration exclude each other")
        if speed is not None:
            job.speed = _number(speed, "speed", True)
        if duration is not None:
            job.duration = _number(duration, "duration", True)
        if trim is not None:
            _trim(job, trim)
    if animations is not None:
        if isinstance(animations, (str, int)):
            animations = [animations]
        job.animations = [str(a) for a in animations]
    if max_error is not None:
        job.max_error = _number(max_error, "max_error", False)
    if max_vertex_error is not None:
        job.set_max_vertex_error(_text(max_vertex_error, "max_vertex_error"))
    job.reduce = bool(reduce)
    if quantize_rotations is not None:
        if quantize_rotations not in (8, 16) or isinstance(quantize_rotations, bool):
            raise _usage(f"quantize_rotations must be 16 or 8, not {quantize_rotations!r}")
        job.quantize_bits = int(quantize_rotations)
    if compress not in (None, "none", "meshopt"):
        raise _usage(f"compress must be 'meshopt' or None, not {compress!r}")
    job.meshopt = compress == "meshopt"
    job.repair = bool(repair)
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 0:
        raise _usage(f"threads must be 0 (one per core) or more, not {threads!r}")
    job.threads = threads
    unknown = sorted(set(options) - set(_TOLERANCES) - _OTHER)
    if unknown:
        raise _usage(f"unknown keyword {unknown[0]!r} (tolerances: {', '.join(sorted(_TOLERANCES))}, vertex_tolerance)")
    for name, kind in _TOLERANCES.items():
        if options.get(name) is not None:
            job.set_tolerance(kind, _number(options[name], name, False))
    if options.get("vertex_tolerance") is not None:
        job.set_vertex_tolerance(_text(options["vertex_tolerance"], "vertex_tolerance"))
    if options.get("drop_rest_channels"):
        job.drop_rest_channels = True
        job.reduce = True
    if options.get("keep_trim_times"):
        if trim is None:
            raise _usage("keep_trim_times only applies with trim")
        job.keep_trim_times = True
    if options.get("max_weight_error") is not None:
        job.max_weight_error = _number(options["max_weight_error"], "max_weight_error", False)
    if options.get("measure", True) is False:
        if max_error is not None or max_vertex_error is not None:
            raise _usage("measure=False leaves max_error and max_vertex_error nothing to check")
        if options.get("max_weight_error") is not None:
            raise _usage("measure=False leaves max_weight_error nothing to check")
        job.measure = False
    if options.get("repair_times") is not None:
        job.set_repair_times(_text(options["repair_times"], "repair_times"))
    if options.get("max_keys") is not None:
        job.max_keys = int(options["max_keys"])
    for root in options.get("allow_roots") or ():
        if not _os.path.isdir(root):
            raise _usage(f"allow_roots: {root!r} must name an existing folder")
        job.add_allowed_root(_os.fspath(root))
    if options.get("max_resource_bytes") is not None:
        job.set_max_resource_bytes(_text(options["max_resource_bytes"], "max_resource_bytes"))
    if options.get("max_memory") is not None:
        job.set_max_memory(_text(options["max_memory"], "max_memory"))
    if options.get("max_work") is not None:
        job.max_work = _number(options["max_work"], "max_work", True)
    job.strict = bool(options.get("strict", False))
    job.in_place = bool(options.get("in_place", False))
    return job


def resample(src, dst, fps=None, speed=None, duration=None, trim=None, animations=None, max_error=None,
             max_vertex_error=None, reduce=False, quantize_rotations=None, compress=None, repair=False,
             threads=0, **tolerances):
    """Retime the animations of the glTF file ``src`` and write ``dst`` (.glb or .gltf, by its extension), as
    ``gltf-retime resample SRC -o DST`` does.

    fps: output frame rate: 30, 29.97, "30000/1001". speed: playback factor (2 = twice as fast); duration:
    seconds each selected animation lasts (not with speed); trim: (start, end) source seconds, either side
    None, or "START:END". animations: names or indices (default all). max_error: degrees a rotation may
    stray, else GateFailed and nothing written; max_vertex_error: scene units, or "0.5%" of the skin's
    size. reduce: drop keys within the tolerances; quantize_rotations: 16 or 8; compress: "meshopt";
    repair: replace invalid keys instead of refusing the file; threads: inside the file (0 = one per core).
    Further keywords, each the CLI flag of its name: rotation_tolerance, translation_tolerance,
    scale_tolerance, weights_tolerance, vertex_tolerance, drop_rest_channels, keep_trim_times, measure (False
    is --no-measure), max_keys, allow_roots, max_resource_bytes and max_memory (bytes, or "512M"), max_work,
    max_weight_error (absolute, else GateFailed), repair_times (a rate: key times that are not finite become
    k / rate), strict (a missing image file is an InputError), in_place.

    Returns a Report; raises UsageError, GateFailed, InputError or OutputError.
    """
    job = _job(True, fps, speed, duration, trim, animations, max_error, max_vertex_error, reduce,
               quantize_rotations, compress, repair, threads, **tolerances)
    return _core.run_file(_os.fspath(src), _os.fspath(dst), job)


def convert(src, dst, animations=None, max_error=None, max_vertex_error=None, reduce=False,
            quantize_rotations=None, compress=None, repair=False, threads=0, **tolerances):
    """Rewrite ``src`` as ``dst`` (glTF <-> GLB) with the animation values unchanged and their data tightly
    packed FLOAT, as ``gltf-retime convert SRC -o DST`` does; the keywords are resample's without the timing
    ones. Returns a Report."""
    job = _job(False, None, None, None, None, animations, max_error, max_vertex_error, reduce,
               quantize_rotations, compress, repair, threads, **tolerances)
    return _core.run_file(_os.fspath(src), _os.fspath(dst), job)


def resample_bytes(data, fps=None, speed=None, duration=None, trim=None, animations=None, max_error=None,
                   max_vertex_error=None, reduce=False, quantize_rotations=None, compress=None, repair=False,
                   threads=0, **tolerances):
    """resample() in memory: ``data`` is a GLB or a self-contained .gltf (buffers as data: URIs); returns
    ``(glb_bytes, report)``, the bytes being what ``resample`` writes to a .glb. Nothing touches the disk
    (a .gltf's relative URIs would resolve from the current folder, inside allow_roots)."""
    job = _job(True, fps, speed, duration, trim, animations, max_error, max_vertex_error, reduce,
               quantize_rotations, compress, repair, threads, **tolerances)
    return _core.run_bytes(data, job)


def inspect(path, channels=False, allow_roots=None, max_resource_bytes=None):
    """The facts about one file that ``gltf-retime inspect --json FILE`` prints, as a dict: its animations,
    rates, skins and problems (with channels=True, one entry per channel too, as --channels). Problems name
    options by their keyword here (``repair``) where the CLI names its flag."""
    job = _job(False, allow_roots=allow_roots, max_resource_bytes=max_resource_bytes)
    return _core.inspect_file(_os.fspath(path), bool(channels), job)
