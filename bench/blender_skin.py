# Blender's Skin modifier on a tree skeleton (run by bench_quads.sh inside Blender:
#   blender -b --factory-startup --python bench/blender_skin.py -- TREE.swc
# ). Prints one line: "skin seconds S faces F quads Q closed yes|no self_intersecting_pairs P".
# The skeleton's nodes become vertices with their radii as skin radii, its segments edges; the
# modifier's result is evaluated (as applying it would) and checked: quad share, every edge in
# exactly two faces, and face pairs that overlap without sharing a vertex (mathutils BVH).
import sys
import time

import bmesh
import bpy
from mathutils.bvhtree import BVHTree

swc = sys.argv[sys.argv.index("--") + 1]
nodes, parents = [], []
index = {}
for line in open(swc):
    f = line.split()
    if not f or f[0].startswith("#"):
        continue
    index[int(f[0])] = len(nodes)
    nodes.append((float(f[2]), float(f[3]), float(f[4]), float(f[5])))
    parents.append(int(f[6]))
edges = [(index[p], i) for i, p in enumerate(parents) if p in index]

bpy.ops.wm.read_factory_settings(use_empty=True)
mesh = bpy.data.meshes.new("tree")
mesh.from_pydata([n[:3] for n in nodes], edges, [])
obj = bpy.data.objects.new("tree", mesh)
bpy.context.scene.collection.objects.link(obj)
skin = obj.modifiers.new("skin", "SKIN")
for i, sv in enumerate(mesh.skin_vertices[0].data):
    sv.radius = (nodes[i][3], nodes[i][3])
    sv.use_root = parents[i] not in index
t0 = time.perf_counter()
depsgraph = bpy.context.evaluated_depsgraph_get()
evaluated = obj.evaluated_get(depsgraph)
result = evaluated.to_mesh()
seconds = time.perf_counter() - t0
bm = bmesh.new()
bm.from_mesh(result)
faces = len(bm.faces)
quads = sum(1 for f in bm.faces if len(f.verts) == 4)
closed = all(len(e.link_faces) == 2 for e in bm.edges)
bm.faces.ensure_lookup_table()
tree = BVHTree.FromBMesh(bm)
pairs = 0
for a, b in tree.overlap(tree):
    if a < b and not set(v.index for v in bm.faces[a].verts) & set(v.index for v in bm.faces[b].verts):
        pairs += 1
print("skin seconds %.3f faces %d quads %d closed %s self_intersecting_pairs %d"
      % (seconds, faces, quads, "yes" if closed else "no", pairs))
