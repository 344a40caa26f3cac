"""Run inside Blender (python/tests/blender.sh): build an animated cube and a skinned bar swung by a bone, export it with Blender's own glTF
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

# A skinned bar: an armature of one bone, keyframed, that bends a mesh bound to it (all weight on the bone).
armature = bpy.data.objects.new("Rig", bpy.data.armatures.new("Rig"))
scene.collection.objects.link(armature)
armature.location = (4.0, 0.0, 0.0)
bpy.context.view_layer.objects.active = armature
bpy.ops.object.mode_set(mode="EDIT")
bone = armature.data.edit_bones.new("Swing")
bone.head, bone.tail = (0.0, 0.0, 0.0), (0.0, 0.0, 2.0)
bpy.ops.object.mode_set(mode="OBJECT")
bpy.ops.mesh.primitive_cube_add(size=1.0, location=(4.0, 0.0, 1.0))
bar = bpy.context.active_object
bar.parent = armature
bar.matrix_parent_inverse = armature.matrix_world.inverted()
group = bar.vertex_groups.new(name="Swing")
group.add(list(range(len(bar.data.vertices))), 1.0, "REPLACE")
bar.modifiers.new("Rig", "ARMATURE").object = armature
pose_bone = armature.pose.bones["Swing"]
pose_bone.rotation_mode = "XYZ"
for frame, angle in [(1, 0.0), (25, 80.0), (49, -40.0)]:
    pose_bone.rotation_euler = (math.radians(angle), 0.0, 0.0)
    pose_bone.keyframe_insert("rotation_euler", frame=frame)

exported = os.path.join(scratch, "scene.glb")
bpy.ops.export_scene.gltf(filepath=exported, export_format="GLB", export_animations=True)

facts = gltf_retime.inspect(exported)
assert facts["animations"] and len(facts["skins"]) == 1, facts
retimed = os.path.join(scratch, "scene_30.glb")
report = gltf_retime.resample(exported, retimed, fps=30, max_error=1.0)
assert report.written and os.path.getsize(retimed) > 0
assert report.max_rotation_deviation_degrees is not None and report.max_rotation_deviation_degrees < 1.0
assert report.keys_out > 0
assert report.max_vertex_deviation is not None  # the skin was measured
data, from_memory = gltf_retime.resample_bytes(open(exported, "rb").read(), fps=30, max_error=1.0)
assert data == open(retimed, "rb").read()
assert from_memory.max_rotation_deviation_degrees == report.max_rotation_deviation_degrees
try:
    gltf_retime.resample(exported, os.path.join(scratch, "gated.glb"), fps=2, max_error=1e-6)
    raise AssertionError("a 2 fps resample of the turning cube and bone passed a 1e-6 degree gate")
except gltf_retime.GateFailed as gate:
    assert gate.report.max_rotation_deviation_degrees > 1e-6
print(f"blender {bpy.app.version_string}: exported {exported}, retimed to 30 fps: {report.keys_in} -> "
      f"{report.keys_out} keys, max rotation deviation {report.max_rotation_deviation_degrees:.4g} deg, "
      f"max vertex deviation {report.max_vertex_deviation:.4g} units")
