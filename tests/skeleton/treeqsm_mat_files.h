#pragma once
// Small TreeQSM .mat files for the tests, written at test time with matio's writer: TreeQSM
// 2.3+'s struct layout (one model or a struct array of models, under any name) and TreeQSM
// 2.0's top-level arrays, as MATLAB v5 (compressed or not) or v7.3 (HDF5) files. The classes
// are TreeQSM's own: single-precision geometry, uint16 parents, uint8 orders, logical `added`
// (TreeQSM 2.0 wrote doubles).

#include <matio.h>

#include <algorithm>
#include <array>
#include <string>
#include <vector>

namespace arbormesh::test {

/// Cylinders as TreeQSM stores them (1-based parent and extension, 0 = none).
struct MatCylinders {
  std::vector<double> radius, length;
  std::vector<std::array<double, 3>> start, axis;
  std::vector<int> parent, extension, branch, branch_order;
};

/// A trunk of two cylinders (0..1 m and 1..2 m, radii 0.1 and 0.08) and a branch of two
/// leaving the first trunk cylinder at 0.5 m from its surface (radii 0.03, 0.02), offset by `x`.
inline MatCylinders small_model(double x = 0.0) {
  MatCylinders c;
  c.radius = {0.1, 0.08, 0.03, 0.02};
  c.length = {1.0, 1.0, 0.5, 0.25};
  c.start = {{{x, 0, 0}}, {{x, 0, 1}}, {{x + 0.1, 0, 0.5}}, {{x + 0.6, 0, 0.5}}};
  c.axis = {{{0, 0, 1}}, {{0, 0, 1}}, {{1, 0, 0}}, {{1, 0, 0}}};
  c.parent = {0, 1, 1, 3};
  c.extension = {2, 0, 4, 0};
  c.branch = {1, 1, 2, 2};
  c.branch_order = {0, 0, 1, 1};
  return c;
}

namespace mat_detail {

/// A column of n values, or an n x 3 block, in the given class (matio copies the data).
template <class T>
matvar_t* column(const char* name, matio_classes cls, matio_types type, const std::vector<T>& v,
                 std::size_t cols = 1, bool logical = false) {
  size_t dims[2] = {v.size() / cols, cols};
  return Mat_VarCreate(name, cls, type, 2, dims, const_cast<T*>(v.data()), logical ? MAT_F_LOGICAL : 0);
}

template <class T>
std::vector<T> cast(const std::vector<double>& v) {
  return std::vector<T>(v.begin(), v.end());
}

template <class T>
std::vector<T> cast(const std::vector<int>& v) {
  return std::vector<T>(v.begin(), v.end());
}

/// Column-major n x 3.
template <class T>
std::vector<T> block(const std::vector<std::array<double, 3>>& rows) {
  std::vector<T> out(rows.size() * 3);
  for (std::size_t j = 0; j < 3; ++j)
    for (std::size_t i = 0; i < rows.size(); ++i) out[i + j * rows.size()] = static_cast<T>(rows[i][j]);
  return out;
}

/// TreeQSM 2.3+'s cylinder struct (1x1) with radius, length, start, axis, parent, extension,
/// added, branch, BranchOrder; `omit` leaves one field out.
inline matvar_t* cylinder_struct(const MatCylinders& c, const std::string& omit) {
  const char* fields[] = {"radius",    "length", "start",  "axis",        "parent",
                          "extension", "added",  "branch", "BranchOrder", nullptr};
  std::vector<const char*> kept;
  for (const char** f = fields; *f; ++f)
    if (omit != *f) kept.push_back(*f);
  kept.push_back(nullptr);
  size_t dims[2] = {1, 1};
  matvar_t* s = Mat_VarCreateStruct2("cylinder", 2, dims, kept.data());
  auto set = [&](const char* name, matvar_t* v) {
    if (omit == name)
      Mat_VarFree(v);
    else
      Mat_VarSetStructFieldByName(s, name, 0, v);
  };
  set("radius", column("radius", MAT_C_SINGLE, MAT_T_SINGLE, cast<float>(c.radius)));
  set("length", column("length", MAT_C_SINGLE, MAT_T_SINGLE, cast<float>(c.length)));
  set("start", column("start", MAT_C_SINGLE, MAT_T_SINGLE, block<float>(c.start), 3));
  set("axis", column("axis", MAT_C_SINGLE, MAT_T_SINGLE, block<float>(c.axis), 3));
  set("parent", column("parent", MAT_C_UINT16, MAT_T_UINT16, cast<mat_uint16_t>(c.parent)));
  set("extension", column("extension", MAT_C_UINT16, MAT_T_UINT16, cast<mat_uint16_t>(c.extension)));
  set("added",
      column("added", MAT_C_UINT8, MAT_T_UINT8, std::vector<mat_uint8_t>(c.radius.size(), 0), 1, true));
  set("branch", column("branch", MAT_C_UINT8, MAT_T_UINT8, cast<mat_uint8_t>(c.branch)));
  set("BranchOrder", column("BranchOrder", MAT_C_UINT8, MAT_T_UINT8, cast<mat_uint8_t>(c.branch_order)));
  return s;
}

/// A 1x1 struct `treedata` like TreeQSM's, with one scalar, so a model has more than its cylinders.
inline matvar_t* treedata_struct(double height) {
  const char* fields[] = {"TreeHeight", nullptr};
  size_t dims[2] = {1, 1};
  matvar_t* s = Mat_VarCreateStruct2("treedata", 2, dims, fields);
  std::vector<double> h{height};
  Mat_VarSetStructFieldByName(s, "TreeHeight", 0, column("TreeHeight", MAT_C_DOUBLE, MAT_T_DOUBLE, h));
  return s;
}

}  // namespace mat_detail

/// How write_treeqsm_mat lays the models out.
struct MatOptions {
  std::string struct_name = "qsm";  ///< the model struct's variable name
  bool compress = false;            ///< zlib (MATLAB's default for v7 files)
  bool v73 = false;                 ///< MATLAB v7.3 (HDF5) instead of v5
  std::string omit_field;           ///< a cylinder field to leave out (for error tests)
  bool with_decoy = true;           ///< also write a numeric array and a struct without cylinders first
};

/// Writes TreeQSM 2.3+'s layout: a struct array of models.size() models, each with `cylinder`
/// and `treedata`. @returns false when matio cannot create the file (v7.3 without HDF5)
inline bool write_treeqsm_mat(const std::string& path, const std::vector<MatCylinders>& models,
                              const MatOptions& o = {}) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, o.v73 ? MAT_FT_MAT73 : MAT_FT_MAT5);
  if (!mat) return false;
  const matio_compression z = o.compress ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE;
  bool ok = true;
  if (o.with_decoy) {
    std::vector<double> points{1, 2, 3, 4, 5, 6};
    matvar_t* p = mat_detail::column("P", MAT_C_DOUBLE, MAT_T_DOUBLE, points, 3);
    ok = ok && Mat_VarWrite(mat, p, z) == 0;
    Mat_VarFree(p);
    matvar_t* other = mat_detail::treedata_struct(1.0);
    ok = ok && Mat_VarWrite(mat, other, z) == 0;
    Mat_VarFree(other);
  }
  const char* fields[] = {"cylinder", "treedata", nullptr};
  size_t dims[2] = {1, models.size()};
  matvar_t* s = Mat_VarCreateStruct2(o.struct_name.c_str(), 2, dims, fields);
  for (std::size_t k = 0; k < models.size(); ++k) {
    Mat_VarSetStructFieldByName(s, "cylinder", k, mat_detail::cylinder_struct(models[k], o.omit_field));
    Mat_VarSetStructFieldByName(s, "treedata", k, mat_detail::treedata_struct(2.0));
  }
  ok = ok && Mat_VarWrite(mat, s, z) == 0;
  Mat_VarFree(s);
  Mat_Close(mat);
  return ok;
}

/// Writes TreeQSM 2.0's layout: doubles Rad, Len, Sta, Axe, CPar, CExt, BoC (branch of each
/// cylinder), BOrd (order of each branch), Added, plus TreeData and the point cloud P.
inline bool write_treeqsm_2_0_mat(const std::string& path, const MatCylinders& c, bool compress = false) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  if (!mat) return false;
  const matio_compression z = compress ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE;
  int max_branch = 0;
  for (int b : c.branch) max_branch = std::max(max_branch, b);
  std::vector<double> bord(static_cast<std::size_t>(max_branch), 0.0);
  for (std::size_t i = 0; i < c.branch.size(); ++i)
    bord[static_cast<std::size_t>(c.branch[i] - 1)] = c.branch_order[i];
  std::vector<double> points{0, 1, 0, 0, 0, 0, 0, 1, 2};
  std::vector<double> tree_data{2.0, 1.0};
  using mat_detail::cast;
  using mat_detail::column;
  matvar_t* vars[] = {
      column("TreeData", MAT_C_DOUBLE, MAT_T_DOUBLE, tree_data),
      column("Sta", MAT_C_DOUBLE, MAT_T_DOUBLE, mat_detail::block<double>(c.start), 3),
      column("Axe", MAT_C_DOUBLE, MAT_T_DOUBLE, mat_detail::block<double>(c.axis), 3),
      column("Rad", MAT_C_DOUBLE, MAT_T_DOUBLE, c.radius),
      column("Len", MAT_C_DOUBLE, MAT_T_DOUBLE, c.length),
      column("CPar", MAT_C_DOUBLE, MAT_T_DOUBLE, cast<double>(c.parent)),
      column("CExt", MAT_C_DOUBLE, MAT_T_DOUBLE, cast<double>(c.extension)),
      column("BoC", MAT_C_DOUBLE, MAT_T_DOUBLE, cast<double>(c.branch)),
      column("BOrd", MAT_C_DOUBLE, MAT_T_DOUBLE, bord),
      column("Added", MAT_C_UINT8, MAT_T_UINT8, std::vector<mat_uint8_t>(c.radius.size(), 0), 1, true),
      column("P", MAT_C_DOUBLE, MAT_T_DOUBLE, points, 3)};
  bool ok = true;
  for (matvar_t* v : vars) {
    ok = ok && Mat_VarWrite(mat, v, z) == 0;
    Mat_VarFree(v);
  }
  Mat_Close(mat);
  return ok;
}

}  // namespace arbormesh::test
