# Imports converter sources with Blender's own importers (FBX, BVH, Collada) and exports each scene with
# Blender's bundled glTF exporter: what a user gets who opens a file in Blender and saves it as glTF.
# Run headless: blender -b --factory-startup --python blender_import.py -- OUTDIR SOURCE_ROOT KIND:PATH...
# KIND is fbx, bvh or dae; PATH is relative to SOURCE_ROOT; each output is OUTDIR/blender_<stem>.glb.
# One Blender start serves every file (Blender is slow to start).
import builtins
import os
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1 :]
out, root, jobs = args[0], args[1], args[2:]
os.makedirs(out, exist_ok=True)

# BVH clips are long (01_01.bvh is 2752 frames at 120 fps); the test needs the importer's behaviour, not the whole
# take, so each action is cut to its first frames through the action's manual frame range, which the glTF
# exporter of Blender 3.4 samples (it bakes min..max of every action's frame_range).
BVH_FRAMES = 120


def bvh_importer():
    # Debian's Blender 3.4 runs Python 3.11, whose open() no longer takes the "rU" mode that io_anim_bvh's
    # reader passes: the reader gets an open() without the "U" in its module's namespace, nothing else changes.
    import io_anim_bvh.import_bvh as import_bvh

    import_bvh.open = lambda path, mode="r", *a, **k: builtins.open(path, mode.replace("U", ""), *a, **k)


for job in jobs:
    kind, rel = job.split(":", 1)
    src = os.path.join(root, rel)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    if kind == "fbx":
        bpy.ops.import_scene.fbx(filepath=src)
    elif kind == "bvh":
        bvh_importer()
        bpy.ops.import_anim.bvh(filepath=src, update_scene_fps=True, update_scene_duration=True)
        for action in bpy.data.actions:
            action.use_frame_range = True
            action.frame_start = 1
            action.frame_end = BVH_FRAMES
        bpy.context.scene.frame_end = BVH_FRAMES
    elif kind == "dae":
        bpy.ops.wm.collada_import(filepath=src)
    else:
        raise SystemExit(f"blender_import.py: unknown kind '{kind}' in {job}")
    stem = os.path.splitext(os.path.basename(rel))[0]
    bpy.ops.export_scene.gltf(
        filepath=os.path.join(out, f"blender_{kind}_{stem}.glb"),
        export_format="GLB",
        export_animations=True,
        export_skins=True,
        export_morph=True,
        export_apply=False,
    )
    print(f"blender_import.py: {job} -> blender_{kind}_{stem}.glb")
