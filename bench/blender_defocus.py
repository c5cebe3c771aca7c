# Blender's compositor Defocus node on the bench's flat frame, for the comparison in the README's performance
# section. Inputs from `fast_defocus_bench --blender-inputs DIR`; run as
#   blender -b --factory-startup -t 2 --python bench/blender_defocus.py -- DIR F_STOP OUT.exr [node|copy]
# It prints the seconds render() took: with `copy` the same graph without the Defocus node, the cost of loading
# and saving, to subtract. The camera is the bench lens's: 50 mm on a 36 mm sensor, focused at 2 m.
import sys
import time

import bpy

folder, f_stop, out = sys.argv[sys.argv.index("--") + 1:][:3]
mode = (sys.argv[sys.argv.index("--") + 1:] + ["node"])[3]
scene = bpy.context.scene
for name in ("Cube", "Light"):  # nothing of the startup scene is rendered
    if name in bpy.data.objects:
        bpy.data.objects.remove(bpy.data.objects[name], do_unlink=True)
scene.render.engine = "BLENDER_WORKBENCH"
scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 1920, 1080, 100
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
scene.render.image_settings.color_mode = "RGBA"
camera = scene.camera.data
camera.lens, camera.sensor_width, camera.sensor_fit = 50.0, 36.0, "HORIZONTAL"
camera.dof.focus_distance = 2.0
scene.use_nodes = True
tree = scene.node_tree
for node in list(tree.nodes):
    tree.nodes.remove(node)


def image_node(path, colour_space):
    image = bpy.data.images.load(path)
    image.colorspace_settings.name = colour_space
    node = tree.nodes.new("CompositorNodeImage")
    node.image = image
    return node


colour = image_node(folder + "/rgba.exr", "Linear")
depth = image_node(folder + "/z.exr", "Non-Color")
composite = tree.nodes.new("CompositorNodeComposite")
composite.use_alpha = True
if mode == "node":
    defocus = tree.nodes.new("CompositorNodeDefocus")
    defocus.bokeh, defocus.f_stop, defocus.blur_max, defocus.threshold = "CIRCLE", float(f_stop), 64.0, 0.0
    defocus.use_zbuffer, defocus.use_preview, defocus.use_gamma_correction = True, False, False
    defocus.scene = scene
    tree.links.new(colour.outputs["Image"], defocus.inputs["Image"])
    tree.links.new(depth.outputs["Image"], defocus.inputs["Z"])
    tree.links.new(defocus.outputs["Image"], composite.inputs["Image"])
else:
    tree.links.new(colour.outputs["Image"], composite.inputs["Image"])
scene.render.filepath = out
start = time.time()
bpy.ops.render.render(write_still=True)
print("render seconds %.3f" % (time.time() - start))
