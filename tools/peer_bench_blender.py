# Blender side of tools/peer-bench: run as
#   blender -b --factory-startup --python tools/peer_bench_blender.py -- OBJ OUT.exr SAMPLES SEED
# Builds the peer-bench scene (the OBJ, a ground plane, one point light of radius 0, the
# fbtrace camera) with Cycles set to direct light only, renders it and writes linear float
# EXR. Prints "peer-bench: import S s" and "peer-bench: render S s" for the driver.
import sys
import time

import bpy

# The scene, in fbtrace's coordinates (y up); the OBJ is imported without axis conversion so
# both renderers see the same numbers. tools/peer-bench writes the same values into the .mi.
CAMERA_AT = (0.0, 0.2, 2.6)
LIGHT_AT = (3.0, 4.0, 2.0)
FLOOR_Y = -1.1
FLOOR_HALF = 20.0
RESOLUTION = (640, 480)
DIFFUSE = 0.8
# fbtrace's camera: focal 1, aperture 1 (film width at the focal distance). Blender's lens
# over its sensor width is the same ratio.
SENSOR_MM = 36.0
LENS_MM = SENSOR_MM * 1.0 / 1.0
# mib_light_point has no distance falloff and mib_illum_lambert no 1/pi: radiance is
# diffuse * cos. A Cycles point light of strength S has intensity S / (4 pi), and a constant
# Light Falloff cancels its 1 / d^2; through a Diffuse BSDF (albedo / pi) the same radiance
# needs S / (4 pi) = pi. tools/peer-bench prints both references' means as the check.
LIGHT_STRENGTH = 4.0 * 3.14159265358979 ** 2


def clear_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    for mesh in list(bpy.data.meshes):
        bpy.data.meshes.remove(mesh)


def lambert_material():
    mat = bpy.data.materials.new("lambert")
    mat.use_nodes = True
    nodes = mat.node_tree.nodes
    nodes.clear()
    bsdf = nodes.new("ShaderNodeBsdfDiffuse")
    bsdf.inputs["Color"].default_value = (DIFFUSE, DIFFUSE, DIFFUSE, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.0
    out = nodes.new("ShaderNodeOutputMaterial")
    mat.node_tree.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return mat


def add_floor(mat):
    h = FLOOR_HALF
    verts = [(-h, FLOOR_Y, h), (h, FLOOR_Y, h), (h, FLOOR_Y, -h), (-h, FLOOR_Y, -h)]
    mesh = bpy.data.meshes.new("floor")
    mesh.from_pydata(verts, [], [(0, 1, 2, 3)])
    mesh.materials.append(mat)
    obj = bpy.data.objects.new("floor", mesh)
    bpy.context.scene.collection.objects.link(obj)


def add_light():
    light = bpy.data.lights.new("key", "POINT")
    light.shadow_soft_size = 0.0  # radius 0: a true point, hard shadows
    light.energy = 1.0
    light.use_nodes = True
    nodes = light.node_tree.nodes
    emission = nodes["Emission"]
    falloff = nodes.new("ShaderNodeLightFalloff")
    falloff.inputs["Strength"].default_value = LIGHT_STRENGTH
    light.node_tree.links.new(falloff.outputs["Constant"], emission.inputs["Strength"])
    obj = bpy.data.objects.new("key", light)
    obj.location = LIGHT_AT
    bpy.context.scene.collection.objects.link(obj)


def add_camera(scene):
    cam = bpy.data.cameras.new("cam")
    cam.sensor_fit = "HORIZONTAL"
    cam.sensor_width = SENSOR_MM
    cam.lens = LENS_MM
    cam.clip_start = 1e-3
    cam.clip_end = 1e4
    obj = bpy.data.objects.new("cam", cam)
    obj.location = CAMERA_AT  # no rotation: looks down -z with y up, as fbtrace's camera
    scene.collection.objects.link(obj)
    scene.camera = obj


def black_world(scene):
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0, 0, 0, 1)
    scene.world = world


def set_cycles(scene, samples, seed):
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = samples
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.max_bounces = 0
    c.diffuse_bounces = 0
    c.glossy_bounces = 0
    c.transmission_bounces = 0
    c.volume_bounces = 0
    c.transparent_max_bounces = 0
    c.caustics_reflective = False
    c.caustics_refractive = False
    c.light_sampling_threshold = 0.0
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.pixel_filter_type = "BOX"
    c.filter_width = 1.0
    c.seed = seed
    c.use_animated_seed = False
    c.time_limit = 0.0
    scene.render.filter_size = 1.0
    scene.render.threads_mode = "AUTO"
    scene.render.resolution_x, scene.render.resolution_y = RESOLUTION
    scene.render.resolution_percentage = 100
    scene.render.pixel_aspect_x = scene.render.pixel_aspect_y = 1.0
    scene.render.film_transparent = True
    scene.render.use_compositing = False
    scene.render.use_sequencer = False
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    settings = scene.render.image_settings
    settings.file_format = "OPEN_EXR"
    settings.color_mode = "RGBA"
    settings.color_depth = "32"
    settings.exr_codec = "ZIP"


def main():
    args = sys.argv[sys.argv.index("--") + 1:]
    obj_path, out_path, samples, seed = args[0], args[1], int(args[2]), int(args[3])
    scene = bpy.context.scene
    clear_scene()
    start = time.perf_counter()
    bpy.ops.wm.obj_import(filepath=obj_path, forward_axis="Y", up_axis="Z")
    print("peer-bench: import %.3f s" % (time.perf_counter() - start), flush=True)
    mat = lambert_material()
    for obj in scene.objects:
        if obj.type == "MESH":
            obj.data.materials.clear()
            obj.data.materials.append(mat)
    add_floor(mat)
    add_light()
    add_camera(scene)
    black_world(scene)
    set_cycles(scene, samples, seed)
    scene.render.filepath = out_path
    start = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    print("peer-bench: render %.3f s" % (time.perf_counter() - start), flush=True)


main()
