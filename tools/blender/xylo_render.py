"""Renders a xylo bake (.vdb) with Blender as solid wood: headless from the shell, or as an add-on
(File > Import > xylo wood (.vdb)) that sets the volume up for interactive work.

  blender -b --python tools/blender/xylo_render.py -- IN.vdb [IN2.vdb|PART.glb ...] OUT.png
          [--look solid|fog|vessel|ray] [--view oblique|end|side] [--samples N] [--size W,H]
          [--transparent] [--camera-json FILE]

The volume is imported with its grids (density, color, and vessel or ray where baked) and given a
Principled Volume that reads `density` as its density and `color`, turned into the albedo whose
thick volume reflects that colour (reflectance_to_albedo: the .glb of the same part, rendered by
this script with the same light, has the same colour), as its albedo. For a solid look
the density is scaled so that light scatters within the first voxel: a voxel of size v (the
grid's, in the file's world units, metres or mm) and wood of density ρ ≈ 0.6 g/cm³ get a scale of
k / (ρ v), k = 3 (a voxel's optical depth: 95 % of the light is scattered or absorbed in it), so
the scale follows the voxel size whatever the units (0.25 mm voxels in metres: 2·10⁴). `fog`
keeps k = 0.05 (a translucent haze, the grids' raw look); `vessel` and `ray` darken the albedo
where those grids are, to show where the pores and rays run.

The log's axis (+Y in xylo's frame) is stood upright (Blender's +Z), so the end face is on top;
a bake made with `xylo bake --up z` already stands so and is left as it is. Several files are
rendered together, each turned so: the parts `xylo cut` wrote for one piece of furniture (each
in the furniture's frame) stand assembled, as Blender shows the parts' .glb files; a .glb among
the inputs is imported as it is (its own material), so a part's surface and volume can be
rendered in one light.
The camera frames the object's box whatever its units: `oblique` from the front-right and
above, `end` straight down onto the end face, `side` level from the front. Cycles on the CPU;
Debian's build has no denoiser (denoising off). `--transparent` renders the background
transparent (the alpha is then the volume's coverage); `--camera-json` writes the camera's
placement and the object's world box (for tests that know where the wood must appear).
"""
import math
import os
import sys

import bpy
from mathutils import Vector

bl_info = {
    "name": "xylo wood (.vdb)",
    "author": "xylo",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "File > Import > xylo wood (.vdb)",
    "description": "Imports a xylo bake as a volume that renders as solid wood",
    "category": "Import-Export",
}

LOOKS = {"solid": 3.0, "fog": 0.05, "vessel": 3.0, "ray": 3.0}
WOOD_DENSITY = 0.6  # g/cm³, a typical value of the density grid


def index_axes(volume_obj):
    """The first grid's index-to-object matrix (its voxel size and where its index axes go)."""
    grids = volume_obj.data.grids
    grids.load()
    for g in grids:
        return g.matrix_object
    raise RuntimeError("the .vdb holds no grids Blender reads")


def voxel_size(volume_obj):
    """The first grid's voxel size in the file's world units."""
    m = index_axes(volume_obj)
    return Vector((m[0][0], m[1][0], m[2][0])).length


def tree_axis_is_z(volume_obj):
    """Whether the bake already stands upright (xylo bake --up z: its index y, the tree's axis, is world z)."""
    m = index_axes(volume_obj)
    return abs(m[2][1]) > abs(m[1][1])


def reflectance_to_albedo(nodes, links, colour):
    """The single-scattering albedo a whose thick volume reflects the colour c as a surface does.

    Light scattered many times in a thick medium comes back far darker than its single-scattering
    albedo (an albedo of 0.6 looks about 0.2). The colour grid holds the wood's colour as its
    surface shows it (the .glb's base colour is the same field), so each channel's albedo is the
    inverse of that darkening for a path-traced isotropic medium, Chiang, Kutz and Burley's fit
    (2016): a = 1 - (4.09712 + 4.20863 c - sqrt(9.59217 + 41.6808 c + 17.7126 c^2))^2.
    """
    def math(op, a, b=None):
        n = nodes.new("ShaderNodeMath")
        n.operation = op
        for i, v in enumerate((a, b)):
            if v is None:
                continue
            if isinstance(v, float):
                n.inputs[i].default_value = v
            else:
                links.new(v, n.inputs[i])
        return n.outputs["Value"]
    split = nodes.new("ShaderNodeSeparateColor")
    links.new(colour, split.inputs["Color"])
    join = nodes.new("ShaderNodeCombineColor")
    for k, channel in enumerate(("Red", "Green", "Blue")):
        c = math("MINIMUM", math("MAXIMUM", split.outputs[channel], 0.0), 0.999)
        root = math("SQRT", math("ADD", math("MULTIPLY", math("MULTIPLY", c, c), 17.7126),
                                 math("ADD", math("MULTIPLY", c, 41.6808), 9.59217)))
        inner = math("SUBTRACT", math("ADD", math("MULTIPLY", c, 4.20863), 4.09712), root)
        links.new(math("SUBTRACT", 1.0, math("MULTIPLY", inner, inner)), join.inputs[k])
    return join.outputs["Color"]


def import_surface(path):
    """Imports a part's .glb (xylo cut's textured surface) as it is, for a render beside its volume."""
    if not os.path.exists(path):
        raise FileNotFoundError(path + ": no such file")
    import numpy
    if not hasattr(numpy, "bool"):  # Blender 3.4's glTF importer still uses numpy.bool (numpy 1.24 removed it)
        numpy.bool = bool
    before = set(bpy.context.scene.objects)
    bpy.ops.import_scene.gltf(filepath=path)
    meshes = [o for o in bpy.context.scene.objects if o not in before and o.type == "MESH"]
    if not meshes:
        raise RuntimeError(path + ": no mesh in it")
    return meshes[0]


def import_wood(path, look="solid"):
    """Imports the .vdb as a volume object standing upright, with the wood material; returns it."""
    if look not in LOOKS:
        raise ValueError("--look: expected one of %s, got %r" % (", ".join(LOOKS), look))
    if not os.path.exists(path):
        raise FileNotFoundError(path + ": no such file")
    bpy.ops.object.volume_import(filepath=path, align="WORLD", location=(0, 0, 0))
    obj = bpy.context.active_object
    obj.data.grids.load()
    names = {g.name for g in obj.data.grids}
    if "density" not in names:
        raise RuntimeError(path + ": no density grid (bake it with density among --grids)")
    if not tree_axis_is_z(obj):
        obj.rotation_euler = (math.radians(90), 0, 0)  # the log's +Y up (Blender's +Z)
    v = voxel_size(obj)
    scale = LOOKS[look] / (WOOD_DENSITY * v)

    mat = bpy.data.materials.new("xylo wood")
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    vol = nodes.new("ShaderNodeVolumePrincipled")
    vol.inputs["Density"].default_value = scale
    vol.inputs["Density Attribute"].default_value = "density"
    vol.inputs["Anisotropy"].default_value = 0.0
    vol.inputs["Absorption Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    if "color" in names:
        colour = nodes.new("ShaderNodeAttribute")
        colour.attribute_name = "color"
        albedo = colour.outputs["Color"]
        mark = {"vessel": "vessel", "ray": "ray"}.get(look)
        if mark:
            if mark not in names:
                raise RuntimeError(path + ": no %s grid (bake it with %s among --grids)" % (mark, mark))
            occupancy = nodes.new("ShaderNodeAttribute")
            occupancy.attribute_name = mark
            mix = nodes.new("ShaderNodeMixRGB")
            mix.inputs["Color2"].default_value = (0.05, 0.02, 0.01, 1) if mark == "vessel" else (0.9, 0.75, 0.4, 1)
            links.new(occupancy.outputs["Fac"], mix.inputs["Fac"])
            links.new(albedo, mix.inputs["Color1"])
            albedo = mix.outputs["Color"]
        if look != "fog":
            albedo = reflectance_to_albedo(nodes, links, albedo)
        links.new(albedo, vol.inputs["Color"])
    links.new(vol.outputs["Volume"], out.inputs["Volume"])
    obj.data.materials.append(mat)
    obj["xylo_density_scale"] = scale
    return obj


def world_box(obj):
    corners = [obj.matrix_world @ Vector(c) for c in obj.bound_box]
    lo = Vector(map(min, *corners))
    hi = Vector(map(max, *corners))
    return lo, hi


def render(paths, out, look="solid", view="oblique", samples=32, size=(640, 480), transparent=False, camera_json=None):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    if isinstance(paths, str):
        paths = [paths]
    objs = [import_surface(p) if p.lower().endswith((".glb", ".gltf")) else import_wood(p, look) for p in paths]
    bpy.context.view_layer.update()
    boxes = [world_box(o) for o in objs]
    lo = Vector(map(min, *(b[0] for b in boxes))) if len(boxes) > 1 else boxes[0][0]
    hi = Vector(map(max, *(b[1] for b in boxes))) if len(boxes) > 1 else boxes[0][1]
    centre, extent = (lo + hi) / 2, (hi - lo).length
    directions = {"oblique": Vector((1.0, -1.5, 1.1)), "end": Vector((0.0, -1e-4, 1.0)), "side": Vector((0.0, -1.0, 0.0))}
    if view not in directions:
        raise ValueError("--view: expected oblique, end or side, got %r" % view)
    cam_data = bpy.data.cameras.new("camera")
    cam_data.lens = 50
    cam_data.clip_start = extent * 1e-3
    cam_data.clip_end = extent * 100
    cam = bpy.data.objects.new("camera", cam_data)
    bpy.context.scene.collection.objects.link(cam)
    # Far enough that the box's bounding sphere fits the narrower field of view, 5 % to spare
    # (Blender fits the 36 mm sensor to the image's longer side).
    half = math.atan(cam_data.sensor_width / 2 / cam_data.lens)
    narrow = half if size[0] == size[1] else math.atan(math.tan(half) * min(size) / max(size))
    cam.location = centre + directions[view].normalized() * (extent / 2 / math.sin(narrow) * 1.05)
    cam.rotation_euler = (centre - cam.location).to_track_quat("-Z", "Y").to_euler()
    scene = bpy.context.scene
    scene.camera = cam

    sun_data = bpy.data.lights.new("sun", type="SUN")
    sun_data.energy = 4.0
    sun = bpy.data.objects.new("sun", sun_data)
    sun.rotation_euler = (math.radians(35), math.radians(15), math.radians(30))
    scene.collection.objects.link(sun)
    world = bpy.data.worlds.new("world")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs[0].default_value = (0.85, 0.85, 0.87, 1)
    world.node_tree.nodes["Background"].inputs[1].default_value = 0.5
    scene.world = world

    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False  # Debian's build has no OpenImageDenoise
    scene.cycles.volume_step_rate = 1.0  # a step per voxel
    scene.cycles.volume_max_steps = 4096
    # Multiple scattering, as in the wood: Cycles scatters once by default (volume_bounces 0), which
    # renders a thick volume far darker than its surface.
    scene.cycles.volume_bounces = 64
    scene.cycles.max_bounces = 64
    scene.render.resolution_x, scene.render.resolution_y = size
    scene.render.film_transparent = transparent
    scene.render.image_settings.color_mode = "RGBA" if transparent else "RGB"
    if camera_json:
        import json
        with open(camera_json, "w") as f:
            json.dump({"location": list(cam.location), "lens_mm": cam_data.lens, "sensor_mm": cam_data.sensor_width,
                       "box_lo": list(lo), "box_hi": list(hi), "size": list(size),
                       "density_scale": objs[0].get("xylo_density_scale", 0)}, f)
    scene.view_settings.view_transform = "Standard"
    scene.render.filepath = out
    bpy.ops.render.render(write_still=True)


# ---- the add-on: File > Import > xylo wood (.vdb) ----

class ImportXyloWood(bpy.types.Operator):
    """Import a xylo bake as a volume that renders as solid wood"""
    bl_idname = "import_scene.xylo_wood"
    bl_label = "Import xylo wood (.vdb)"
    bl_options = {"REGISTER", "UNDO"}
    filepath: bpy.props.StringProperty(subtype="FILE_PATH")
    filter_glob: bpy.props.StringProperty(default="*.vdb", options={"HIDDEN"})
    look: bpy.props.EnumProperty(
        name="Look", items=[(k, k, "") for k in LOOKS], default="solid")

    def execute(self, context):
        try:
            import_wood(self.filepath, self.look)
        except Exception as e:  # shown to the user, not a traceback
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        return {"FINISHED"}

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}


def menu_import(self, context):
    self.layout.operator(ImportXyloWood.bl_idname, text="xylo wood (.vdb)")


def register():
    bpy.utils.register_class(ImportXyloWood)
    bpy.types.TOPBAR_MT_file_import.append(menu_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_import)
    bpy.utils.unregister_class(ImportXyloWood)


def main(argv):
    import argparse
    ap = argparse.ArgumentParser(prog="blender -b --python tools/blender/xylo_render.py --",
                                 description="Render a xylo bake (.vdb) as solid wood")
    ap.add_argument("files", nargs="+", metavar="IN.vdb [IN2.vdb ...] OUT.png")
    ap.add_argument("--look", default="solid", choices=sorted(LOOKS))
    ap.add_argument("--view", default="oblique", choices=["oblique", "end", "side"])
    ap.add_argument("--samples", type=int, default=32)
    ap.add_argument("--size", default="640,480")
    ap.add_argument("--transparent", action="store_true")
    ap.add_argument("--camera-json")
    a = ap.parse_args(argv)
    try:
        w, h = (int(x) for x in a.size.split(","))
    except ValueError:
        ap.error("--size: expected W,H in pixels, got %r" % a.size)
    if len(a.files) < 2 or not a.files[-1].lower().endswith(".png"):
        ap.error("expected one or more .vdb files and then the .png to write, got %s" % " ".join(a.files))
    try:
        render(a.files[:-1], a.files[-1], a.look, a.view, a.samples, (w, h), a.transparent, a.camera_json)
    except (FileNotFoundError, RuntimeError, ValueError) as e:
        print("xylo_render: error: %s" % e, file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__" and "--" in sys.argv:
    main(sys.argv[sys.argv.index("--") + 1:])
