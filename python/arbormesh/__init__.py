"""arbormesh: tree skeletons (MTG, SWC, QSM, treetools) to tagged finite-element meshes.

    import arbormesh
    tree = arbormesh.read("walnut.mtg")[0]
    result = arbormesh.mesh(tree, order=2)
    result.write("walnut.msh", "walnut.inp")
    m = result.to_meshio()          # a meshio.Mesh with the cell data of the .msh writer
    result.report["quality"]        # the report of `arbormesh mesh --report`, as a dict

Errors raise arbormesh.InputError (a ValueError with .file and .line), arbormesh.MeshingError
(naming the piece and its skeleton nodes) or arbormesh.OutputError (an OSError with .file).
"""
import json
import os

import numpy as np

from ._arbormesh import Error, InputError, MeshingError, OutputError, Tree, MESH_OPTIONS
from . import _arbormesh

__all__ = ["read", "mesh", "write_report", "MeshResult", "Tree", "Error", "InputError", "MeshingError", "OutputError",
           "MESH_OPTIONS", "PART_KINDS"]

#: part_kind values: what each code of the per-element `part_kind` means.
PART_KINDS = {0: "trunk", 1: "branch", 2: "joint"}


def read(path, input_format="", radius_feature="", diameter_feature="", length_unit="", radius_unit="",
         to_unit="", tree=None, symbols=(), drop_symbols=()):
    """The trees of an input file (a list; one per plant or tree of the file).

    input_format: mtg, swc, treetools, treeqsm, qsm-csv, treeqsm-mat, ply, obj ("" = by extension);
    tree: one tree (0-based) of a file holding several; symbols / drop_symbols: MTG entity
    classes to keep / to leave out (the CLI's --symbols and --drop-symbols).
    """
    return _arbormesh._read(str(path), input_format or "", radius_feature or "", diameter_feature or "",
                            length_unit or "", radius_unit or "", to_unit or "", -1 if tree is None else int(tree),
                            list(symbols), list(drop_symbols))


def mesh(tree, **options):
    """Meshes one tree (a Tree from read(), or a path: its only tree) and returns a MeshResult.

    Options (the command line's, with underscores): see arbormesh.MESH_OPTIONS, e.g.
    segments_per_circumference=24, shrink=0.25, order=1, mesher="tetgen", materials="wood.json",
    threads=0, volume=True, surface=True, parts="all".
    """
    if not isinstance(tree, Tree):
        trees = read(tree)
        if len(trees) != 1:
            raise InputError("%s holds %d trees: read() it and mesh one of them" % (tree, len(trees)))
        tree = trees[0]
    return MeshResult(_arbormesh._mesh(tree, **options), tree)


def write_report(path, *results):
    """Writes the HTML report of `arbormesh mesh --report r.html` covering these MeshResults
    (shaded views, quality histograms, stage times, what regularization changed on the skeleton
    as read, warnings): one self-contained file."""
    inputs = [r._tree for r in results]
    _arbormesh._write_report([r._r for r in results], inputs if all(inputs) else [], str(path))


class MeshResult:
    """What mesh() made: the volume mesh (points, tetrahedra, boundary triangles), per-element
    data, the closed surface, the report; write() and to_meshio()."""

    def __init__(self, native, tree=None):
        self._r = native
        self._tree = tree  # the tree as read: the report draws what regularization changed
        self._data = None

    # --- volume mesh
    @property
    def has_volume(self):
        return self._r.has_volume

    @property
    def order(self):
        return self._r.order

    @property
    def unit(self):
        return self._r.unit

    @property
    def points(self):
        """(N, 3) node coordinates; with order 2 the mid-edge nodes follow the corner nodes."""
        return self._r.points

    @property
    def tetrahedra(self):
        """(T, 4) or (T, 10) node indices (VTK / CalculiX node order for 10-node elements)."""
        return self._r.tetrahedra

    @property
    def triangles(self):
        """(F, 3) or (F, 6) boundary triangles, outward."""
        return self._r.boundary

    @property
    def triangle_kind(self):
        """Per boundary triangle: 1 bark, 2 base (the physical surfaces)."""
        return self._r.boundary_kind

    def _element(self, name):
        if self._data is None:
            self._data = self._r._element_data()
        return self._data[name]

    part_id = property(lambda self: self._element("part_id"), doc="per tetrahedron: index of its piece")
    part_kind = property(lambda self: self._element("part_kind"), doc="per tetrahedron: 0 trunk, 1 branch, 2 joint")
    branch_order = property(lambda self: self._element("branch_order"), doc="per tetrahedron")
    radius = property(lambda self: self._element("radius"), doc="per tetrahedron: its piece's radius")
    fibre = property(lambda self: self._element("fibre"), doc="per tetrahedron: (T, 3) unit wood fibre direction")
    material_id = property(lambda self: self._element("material_id"), doc="per tetrahedron")

    @property
    def piece_names(self):
        return self._r.piece_names

    # --- surface
    @property
    def surface_points(self):
        return self._r.surface_points

    @property
    def surface_triangles(self):
        return self._r.surface_triangles

    @property
    def surface_part_id(self):
        return self._r.surface_part_id

    # --- report, outputs
    @property
    def report(self):
        """The report of this tree (`trees[k]` of `arbormesh mesh --report`) as a dict."""
        return json.loads(self._r.report_json)

    def write(self, *paths, msh_version="4.1", binary=False):
        """Writes every path (format by extension: .msh .vtu .inp .obj .ply .stl .off; .png: the
        shaded front and side views, as --preview), all or nothing, with the parts sidecar beside
        the first volume file, as the command line does."""
        version = {"4.1": 41, "41": 41, "2.2": 22, "22": 22}.get(str(msh_version))
        if version is None:
            raise InputError("msh_version must be 4.1 or 2.2, not %r" % (msh_version,))
        self._r._write([str(p) for p in paths], version, bool(binary))

    def to_meshio(self):
        """A meshio.Mesh with the blocks, cell data and field data of the .msh this result
        writes (bark and base triangles, then each piece's tetrahedra; cell data gmsh:physical,
        gmsh:geometrical, part_id, part_kind, branch_order, radius, fibre, material_id; field
        data the physical names): the .msh writer's own output (binary MSH 4.1, in a temporary
        folder), read by meshio, so the two cannot differ."""
        import tempfile
        import meshio
        with tempfile.TemporaryDirectory(prefix="arbormesh-") as tmp:
            path = os.path.join(tmp, "mesh.msh")
            self._r._write([path], 41, True)
            return meshio.read(path)

    def __repr__(self):
        if self.has_volume:
            return "<arbormesh.MeshResult: %d nodes, %d tetrahedra, order %d>" % (
                len(self.points), len(self.tetrahedra), self.order)
        return "<arbormesh.MeshResult: surface only>"
