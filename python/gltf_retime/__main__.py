"""``python3 -m gltf_retime ARGS`` runs the gltf-retime tool with ARGS.

The tool is the gltf-retime executable built or installed with this package: GLTF_RETIME_TOOL when set,
else the one at the path CMake recorded in _tool.py relative to this folder (build/bin in a build tree,
PREFIX/bin after ``cmake --install``), else the first on PATH. The process is replaced by it (exec), so the
exit code, standard input and output are the tool's.
"""
import os
import shutil
import sys


def tool():
    explicit = os.environ.get("GLTF_RETIME_TOOL")
    if explicit:
        return explicit
    try:
        from ._tool import RELATIVE_TOOL
    except ImportError:  # the sources, not a build or an install
        RELATIVE_TOOL = None
    if RELATIVE_TOOL:
        beside = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), RELATIVE_TOOL))
        if os.access(beside, os.X_OK):
            return beside
    return shutil.which("gltf-retime")


def main():
    path = tool()
    if not path:
        sys.stderr.write("gltf_retime: error: the gltf-retime tool is not on PATH (install it, or set GLTF_RETIME_TOOL)\n")
        return 2
    sys.stdout.flush()
    sys.stderr.flush()
    os.execv(path, [path] + sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
