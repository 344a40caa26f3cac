# Builds small animated scenes in Blender and exports each with Blender's bundled glTF exporter.
# Run headless: blender -b --factory-startup --python blender_scenes.py -- OUTDIR
# One Blender start exports every scene (Blender is slow to start). Everything is built from code, so
# the output depends only on Blender's version and this script.
import math
import os
import sys

import bpy

out = sys.argv[sys.argv.index("--") + 1]
os.makedirs(out, exist_ok=True)


def reset():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = 24
    scene.render.fps_base = 1.0
    scene.frame_start = 1
    scene.frame_end = 48
    return scene


def export(name, fmt="GLB", **extra):
    # Options every scene shares; Blender 3.4's exporter names. Sampling bakes constraints and drivers.
    options = dict(
        filepath=os.path.join(out, name),
        export_format=fmt,
        export_animations=True,
        export_force_sampling=True,
        export_nla_strips=True,
        export_skins=True,
        export_morph=True,
        export_cameras=True,
        export_lights=True,
        export_apply=False,
    )
    options.update(extra)
    bpy.ops.export_scene.gltf(**options)


def key_rotation(obj_or_bone, frame, euler):
    obj_or_bone.rotation_mode = "XYZ"
    obj_or_bone.rotation_euler = euler
    obj_or_bone.keyframe_insert("rotation_euler", frame=frame)


def column_mesh(name, height, rings, radius):
    # A closed tube of `rings` rings of 8 vertices from z=0 to z=height (mesh units).
    verts, faces = [], []
    for r in range(rings):
        z = height * r / (rings - 1)
        for s in range(8):
            a = 2 * math.pi * s / 8
            verts.append((radius * math.cos(a), radius * math.sin(a), z))
    for r in range(rings - 1):
        for s in range(8):
            a, b = r * 8 + s, r * 8 + (s + 1) % 8
            faces.append((a, b, b + 8, a + 8))
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    return mesh


def character():
    # A 1.9 m character: an armature scaled by 0.01 (bones in centimetres, as FBX imports have them),
    # a skinned column with two shape keys, two clips as NLA strips and a head bone whose Damped Track
    # constraint follows an animated empty (baked by the exporter's sampling).
    scene = reset()
    arm_data = bpy.data.armatures.new("RigData")
    rig = bpy.data.objects.new("Rig", arm_data)
    scene.collection.objects.link(rig)
    rig.scale = (0.01, 0.01, 0.01)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    chain = [("hips", 0, 90), ("spine", 90, 140), ("neck", 140, 160), ("head", 160, 190)]
    prev = None
    for name, z0, z1 in chain:
        b = arm_data.edit_bones.new(name)
        b.head, b.tail = (0, 0, z0), (0, 0, z1)
        if prev:
            b.parent = prev
            b.use_connect = True
        prev = b
    for side, x in (("L", 1), ("R", -1)):
        upper = arm_data.edit_bones.new("upperarm." + side)
        upper.head, upper.tail = (x * 20, 0, 135), (x * 50, 0, 135)
        upper.parent = arm_data.edit_bones["spine"]
        fore = arm_data.edit_bones.new("forearm." + side)
        fore.head, fore.tail = (x * 50, 0, 135), (x * 80, 0, 135)
        fore.parent = upper
        fore.use_connect = True
    bpy.ops.object.mode_set(mode="OBJECT")

    mesh = column_mesh("BodyMesh", 190.0, 20, 15.0)
    body = bpy.data.objects.new("Body", mesh)
    scene.collection.objects.link(body)
    body.parent = rig
    mod = body.modifiers.new("Armature", "ARMATURE")
    mod.object = rig
    groups = {name: body.vertex_groups.new(name=name) for name, _, _ in chain}
    for v in mesh.vertices:
        z = v.co.z
        for name, z0, z1 in chain:
            if z0 - 1e-6 <= z <= z1 + 1e-6:
                groups[name].add([v.index], 1.0, "REPLACE")
                break
    body.shape_key_add(name="Basis")
    smile = body.shape_key_add(name="Smile")
    blink = body.shape_key_add(name="Blink")
    for i, v in enumerate(mesh.vertices):
        if v.co.z > 160:
            smile.data[i].co.x += 2.0
            blink.data[i].co.z -= 1.5

    target = bpy.data.objects.new("LookTarget", None)
    scene.collection.objects.link(target)
    target.location = (0.0, -1.0, 1.75)
    target.keyframe_insert("location", frame=1)
    target.location = (0.8, -1.0, 1.75)
    target.keyframe_insert("location", frame=48)
    head = rig.pose.bones["head"]
    track = head.constraints.new("DAMPED_TRACK")
    track.target = target
    track.track_axis = "TRACK_Y"

    rig.animation_data_create()
    clips = {}
    for clip, frames, amplitude in (("Walk", 48, 25), ("Wave", 30, 60)):
        action = bpy.data.actions.new(clip)
        rig.animation_data.action = action
        for f in range(1, frames + 1, 6):
            phase = 2 * math.pi * (f - 1) / (frames - 1)
            key_rotation(rig.pose.bones["spine"], f, (math.radians(8 * math.sin(phase)), 0, 0))
            key_rotation(rig.pose.bones["upperarm.L"], f, (0, 0, math.radians(amplitude * math.sin(phase))))
            key_rotation(rig.pose.bones["forearm.L"], f, (0, math.radians(amplitude * 0.5 * (1 - math.cos(phase))), 0))
            key_rotation(rig.pose.bones["upperarm.R"], f, (0, 0, math.radians(-amplitude * math.sin(phase))))
            rig.pose.bones["hips"].location = (0, 3 * math.sin(phase), 0)
            rig.pose.bones["hips"].keyframe_insert("location", frame=f)
        clips[clip] = action
    rig.animation_data.action = None
    for clip, action in clips.items():
        track_ = rig.animation_data.nla_tracks.new()
        track_.name = clip
        track_.strips.new(clip, 1, action)

    keys = body.data.shape_keys
    keys.animation_data_create()
    face = bpy.data.actions.new("Face")
    keys.animation_data.action = face
    for f, s, b in ((1, 0.0, 0.0), (12, 1.0, 0.0), (24, 0.2, 1.0), (36, 0.7, 0.0), (48, 0.0, 0.0)):
        smile.value, blink.value = s, b
        smile.keyframe_insert("value", frame=f)
        blink.keyframe_insert("value", frame=f)
    keys.animation_data.action = None
    t = keys.animation_data.nla_tracks.new()
    t.name = "Face"
    t.strips.new("Face", 1, face)

    export("blender_character.glb")
    export("blender_character.gltf", fmt="GLTF_SEPARATE")


def prop():
    # A morph-only prop: a box whose shape keys alone move, at 30 fps; a camera and a light whose
    # objects are animated (Blender 3.4 exports their transforms; their lens and power stay still).
    scene = reset()
    scene.render.fps = 30
    scene.frame_end = 31
    bpy.ops.mesh.primitive_cube_add(size=0.4)
    box = bpy.context.active_object
    box.name = "Box"
    box.shape_key_add(name="Basis")
    squash = box.shape_key_add(name="Squash")
    twist = box.shape_key_add(name="Twist")
    for i, v in enumerate(box.data.vertices):
        squash.data[i].co.z *= 0.5
        twist.data[i].co.x += 0.1 * v.co.z
    for f, a, b in ((1, 0.0, 0.0), (10, 1.0, 0.3), (20, 0.0, 1.0), (31, 0.5, 0.0)):
        squash.value, twist.value = a, b
        squash.keyframe_insert("value", frame=f)
        twist.keyframe_insert("value", frame=f)

    cam_data = bpy.data.cameras.new("Cam")
    cam = bpy.data.objects.new("Camera", cam_data)
    scene.collection.objects.link(cam)
    for f, x in ((1, -2.0), (31, 2.0)):
        cam.location = (x, -5.0, 1.5)
        cam.keyframe_insert("location", frame=f)
        key_rotation(cam, f, (math.radians(80), 0, math.radians(-x * 10)))
    light_data = bpy.data.lights.new("Spot", "SPOT")
    light = bpy.data.objects.new("Spot", light_data)
    scene.collection.objects.link(light)
    for f, z in ((1, 0.0), (16, 90.0), (31, 180.0)):
        light.location = (0, 0, 3)
        key_rotation(light, f, (0, math.radians(30), math.radians(z)))
    export("blender_prop.glb")


character()
prop()
