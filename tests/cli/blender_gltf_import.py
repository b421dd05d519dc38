# Run by glb_export_test.cpp as `blender -b --factory-startup --python THIS -- FILE.glb OUT.json`:
# imports the .glb with Blender's own glTF importer and writes what it made of it.
import json
import sys

import bpy
import numpy

# Debian 12's Blender 3.4.1 glTF importer still uses numpy.bool, which Debian 12's NumPy
# 1.24 removed: without this alias it fails on every glTF mesh, whatever the file.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

glb, out = sys.argv[sys.argv.index("--") + 1:]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=glb)
objects = {}
for o in bpy.data.objects:
    d = {"type": o.type, "parent": o.parent.name if o.parent else None}
    if o.type == "MESH":
        mesh = o.data
        d["vertices"] = len(mesh.vertices)
        d["polygons"] = len(mesh.polygons)
        d["first_vertex_world"] = list(o.matrix_world @ mesh.vertices[0].co)
        colours = mesh.color_attributes
        d["colour_attributes"] = [a.name for a in colours]
        if len(colours):
            a = colours[0]
            d["colour_domain"] = a.domain
            d["colour_values"] = len(a.data)  # CORNER colours: none on points without faces
            d["first_colour"] = list(a.data[0].color) if len(a.data) else None
    objects[o.name] = d
with open(out, "w") as f:
    json.dump(objects, f)
