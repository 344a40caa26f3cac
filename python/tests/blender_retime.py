"""Run inside Blender (python/tests/blender.sh): build an animated cube, export it with Blender's own glTF
exporter, then retime the export with gltf_retime in the same process and check the report.
Arguments after "--": the folder holding the gltf_retime package, and a scratch folder."""
import math
import os
import sys

import bpy

module_dir, scratch = sys.argv[sys.argv.index("--") + 1:][:2]
sys.path.insert(0, module_dir)
import gltf_retime  # noqa: E402  (after the path is set)

scene = bpy.context.scene
scene.render.fps = 24
scene.frame_start, scene.frame_end = 1, 49
cube = bpy.data.objects["Cube"]  # the factory startup scene's
for frame, angle, height in [(1, 0.0, 0.0), (25, 170.0, 1.0), (49, 340.0, 0.0)]:
    cube.rotation_euler = (math.radians(angle * 0.25), 0.0, math.radians(angle))
    cube.location = (0.0, 0.0, height)
    cube.keyframe_insert("rotation_euler", frame=frame)
    cube.keyframe_insert("location", frame=frame)

exported = os.path.join(scratch, "cube.glb")
bpy.ops.export_scene.gltf(filepath=exported, export_format="GLB", export_animations=True)

facts = gltf_retime.inspect(exported)
assert len(facts["animations"]) == 1, facts
retimed = os.path.join(scratch, "cube_30.glb")
report = gltf_retime.resample(exported, retimed, fps=30, max_error=1.0)
assert report.written and os.path.getsize(retimed) > 0
assert report.max_rotation_deviation_degrees is not None and report.max_rotation_deviation_degrees < 1.0
assert report.keys_out > 0
data, from_memory = gltf_retime.resample_bytes(open(exported, "rb").read(), fps=30, max_error=1.0)
assert data == open(retimed, "rb").read()
assert from_memory.max_rotation_deviation_degrees == report.max_rotation_deviation_degrees
try:
    gltf_retime.resample(exported, os.path.join(scratch, "gated.glb"), fps=2, max_error=1e-6)
    raise AssertionError("a 2 fps resample of the turning cube passed a 1e-6 degree gate")
except gltf_retime.GateFailed as gate:
    assert gate.report.max_rotation_deviation_degrees > 1e-6
print(f"blender {bpy.app.version_string}: exported {exported}, retimed to 30 fps: {report.keys_in} -> "
      f"{report.keys_out} keys, max rotation deviation {report.max_rotation_deviation_degrees:.4g} deg")
