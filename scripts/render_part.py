"""Renders a cut part's .glb with Blender (headless, Cycles on the CPU) to a PNG: the README's
picture of a part cut from the log, drawn by a real renderer from the file xylo wrote.

  blender -b -P scripts/render_part.py -- OUT.png SAMPLES PART.glb [PART.glb ...]

Several parts of one piece of furniture (their .glb files are in the frame they were modelled
in) come together as the piece. The parts are framed by a camera looking down at it from the front-right, lit by a sun and the
world's grey; its material is the .glb's (base colour texture; Blender 3.4's importer does not
read KHR_materials_anisotropy, so the fibre highlight is not shown here).
"""
import math
import sys

import bpy
import numpy
from mathutils import Vector

# Blender 3.4's glTF importer still uses numpy.bool, which Debian 12's numpy 1.24 removed.
if not hasattr(numpy, "bool_alias_for_blender"):
    numpy.bool = bool
    numpy.bool_alias_for_blender = True

argv = sys.argv[sys.argv.index("--") + 1:]
out, samples, glbs = argv[0], int(argv[1]), argv[2:]

bpy.ops.wm.read_factory_settings(use_empty=True)
for glb in glbs:
    bpy.ops.import_scene.gltf(filepath=glb)
objs = [o for o in bpy.context.scene.objects if o.type == "MESH"]
lo = Vector((1e9, 1e9, 1e9))
hi = Vector((-1e9, -1e9, -1e9))
for o in objs:
    for c in o.bound_box:
        w = o.matrix_world @ Vector(c)
        lo = Vector(map(min, lo, w))
        hi = Vector(map(max, hi, w))
centre, size = (lo + hi) / 2, (hi - lo).length

cam_data = bpy.data.cameras.new("camera")
cam_data.lens = 50
cam = bpy.data.objects.new("camera", cam_data)
bpy.context.scene.collection.objects.link(cam)
direction = Vector((1.0, -1.6, 0.9)).normalized()
cam.location = centre + direction * size * 1.9
cam.rotation_euler = (centre - cam.location).to_track_quat("-Z", "Y").to_euler()
bpy.context.scene.camera = cam

sun_data = bpy.data.lights.new("sun", type="SUN")
sun_data.energy = 3.0
sun = bpy.data.objects.new("sun", sun_data)
sun.rotation_euler = (math.radians(50), math.radians(10), math.radians(35))
bpy.context.scene.collection.objects.link(sun)
world = bpy.data.worlds.new("world")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs[0].default_value = (0.8, 0.8, 0.82, 1)
world.node_tree.nodes["Background"].inputs[1].default_value = 0.6
bpy.context.scene.world = world

scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = samples
scene.cycles.use_denoising = False  # Debian's build has no OpenImageDenoise
scene.render.resolution_x, scene.render.resolution_y = 900, 700
scene.render.film_transparent = False
scene.view_settings.view_transform = "Standard"
scene.render.filepath = out
bpy.ops.render.render(write_still=True)
