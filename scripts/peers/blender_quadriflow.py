# Peer adapter (issue 7): Blender's QuadriFlow remesher on one mesh.
# Usage: blender -b --factory-startup --python blender_quadriflow.py -- INPUT.obj OUTPUT.obj FACES
# Imports INPUT (OBJ), runs bpy.ops.object.quadriflow_remesh(target_faces=FACES) and exports the
# result as OBJ (positions and faces only, same units and axes as the input). Exit 0 on success,
# 1 when QuadriFlow fails (Blender then leaves the mesh unchanged, which this script detects).
import sys

import bpy

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if len(argv) != 3:
    print("usage: blender -b --python blender_quadriflow.py -- INPUT.obj OUTPUT.obj FACES", file=sys.stderr)
    sys.exit(64)
src, dst, faces = argv[0], argv[1], int(argv[2])

bpy.ops.wm.read_factory_settings(use_empty=True)
# Keep the file's axes (Blender would otherwise rotate Y-up OBJ files to Z-up and back).
if hasattr(bpy.ops.wm, "obj_import"):
    bpy.ops.wm.obj_import(filepath=src, forward_axis="Y", up_axis="Z")
else:
    bpy.ops.import_scene.obj(filepath=src, axis_forward="Y", axis_up="Z", split_mode="OFF")
objs = [o for o in bpy.context.scene.objects if o.type == "MESH"]
if len(objs) != 1:
    print("blender_quadriflow: expected one mesh object, got %d" % len(objs), file=sys.stderr)
    sys.exit(1)
obj = objs[0]
bpy.context.view_layer.objects.active = obj
obj.select_set(True)
before = len(obj.data.polygons)
result = bpy.ops.object.quadriflow_remesh(target_faces=faces, use_preserve_sharp=True,
                                          use_preserve_boundary=True, use_mesh_symmetry=False,
                                          seed=0)
after = len(obj.data.polygons)
quads = sum(1 for p in obj.data.polygons if len(p.vertices) == 4)
print("blender_quadriflow: %s, %d -> %d faces (%d quads)" % (result, before, after, quads), file=sys.stderr)
if "FINISHED" not in result or quads == 0:
    print("blender_quadriflow: QuadriFlow failed", file=sys.stderr)
    sys.exit(1)
me = obj.data
M = obj.matrix_world
with open(dst, "w") as f:
    f.write("# QuadriFlow (Blender %s), target %d faces\n" % (bpy.app.version_string, faces))
    for v in me.vertices:
        p = M @ v.co
        f.write("v %.9g %.9g %.9g\n" % (p.x, p.y, p.z))
    for p in me.polygons:
        f.write("f " + " ".join(str(i + 1) for i in p.vertices) + "\n")
sys.exit(0)
