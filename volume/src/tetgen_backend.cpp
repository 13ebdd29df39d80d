// TetGen 1.5 behind volume::tetrahedralize. TetGen's types and its `throw int` stay in this file.

#ifndef TETLIBRARY
#define TETLIBRARY
#endif
#include <tetgen.h>

#include <Eigen/Geometry>

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <csignal>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <sstream>

#include "arbormesh/core/error.h"
#include "arbormesh/core/log.h"
#include "tetgen_backend.h"

namespace arbormesh::volume::detail {
namespace {

std::string tetgen_error_text(int code) {
  switch (code) {
    case 1: return "out of memory";
    case 2: return "internal error (please report)";
    case 3: return "a self-intersection was detected in the surface";
    case 4: return "a very small input feature size was detected";
    case 5: return "two very close input facets were detected";
    case 10: return "an input error was detected";
    default: return "error code " + std::to_string(code);
  }
}

/// Copies the surface into a tetgenio as a piecewise linear complex of triangles.
void surface_to_tetgenio(const core::SurfaceMesh& s, tetgenio& in) {
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(s.positions.size());
  in.pointlist = new REAL[3 * s.positions.size()];
  for (std::size_t i = 0; i < s.positions.size(); ++i)
    for (int k = 0; k < 3; ++k) in.pointlist[3 * i + static_cast<std::size_t>(k)] = s.positions[i][k];
  in.numberoffacets = static_cast<int>(s.triangles.size());
  in.facetlist = new tetgenio::facet[s.triangles.size()];
  in.facetmarkerlist = new int[s.triangles.size()];
  for (std::size_t f = 0; f < s.triangles.size(); ++f) {
    tetgenio::facet& fc = in.facetlist[f];
    tetgenio::init(&fc);
    fc.numberofpolygons = 1;
    fc.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&fc.polygonlist[0]);
    fc.polygonlist[0].numberofvertices = 3;
    fc.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k) fc.polygonlist[0].vertexlist[k] = s.triangles[f][static_cast<std::size_t>(k)];
    in.facetmarkerlist[f] = static_cast<int>(f) + 1;  // 1-based: 0 means "no marker" to TetGen
  }
}

using Face = std::array<int, 3>;
Face sorted(Face f) {
  std::sort(f.begin(), f.end());
  return f;
}

}  // namespace

std::optional<core::TetMesh> checked_tet_mesh(const core::SurfaceMesh& s, std::vector<Eigen::Vector3d> points,
                                              std::vector<std::array<int, 4>> tets, const std::string& mesher,
                                              std::string& why) {
  const std::size_t n_in = s.positions.size();
  if (points.size() < n_in || tets.empty()) {
    why = mesher + " produced no tetrahedra";
    return std::nullopt;
  }
  core::TetMesh m;
  m.positions = std::move(points);
  for (std::size_t i = 0; i < n_in; ++i)
    if (m.positions[i] != s.positions[i]) {
      why = mesher + " moved input point " + std::to_string(i);
      return std::nullopt;
    }
  m.tets = std::move(tets);
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    auto& e = m.tets[t];
    for (int v : e)
      if (v < 0 || static_cast<std::size_t>(v) >= m.positions.size()) {
        why = mesher + " returned a tetrahedron with an unknown node";
        return std::nullopt;
      }
    // Mesher orientation conventions differ (TetGen's fourth point lies below the first three).
    if (core::tet_volume(m, t) < 0) std::swap(e[2], e[3]);
    if (!(core::tet_volume(m, t) > 0)) {
      why = mesher + " returned a flat tetrahedron";
      return std::nullopt;
    }
  }
  // Boundary check: the tets' free faces must be exactly the input triangles.
  std::map<Face, int> face_count;
  for (const auto& e : m.tets) {
    const Face fs[4] = {{e[0], e[1], e[2]}, {e[0], e[1], e[3]}, {e[0], e[2], e[3]}, {e[1], e[2], e[3]}};
    for (const Face& f : fs) ++face_count[sorted(f)];
  }
  std::size_t free_faces = 0;
  for (const auto& [f, c] : face_count) {
    if (c > 2) {
      why = mesher + " returned a face shared by more than two tetrahedra";
      return std::nullopt;
    }
    if (c == 1) {
      ++free_faces;
      if (f[2] >= static_cast<int>(n_in)) {
        why = mesher + " inserted a Steiner point on the boundary";
        return std::nullopt;
      }
    }
  }
  for (const Face& t : s.triangles) {
    const auto it = face_count.find(sorted(t));
    if (it == face_count.end() || it->second != 1) {
      why = "a boundary triangle is missing from " + mesher + "'s tetrahedralization";
      return std::nullopt;
    }
  }
  if (free_faces != s.triangles.size()) {
    why = mesher + "'s tetrahedralization has boundary faces that are not input triangles";
    return std::nullopt;
  }
  m.boundary = s.triangles;
  m.boundary_tags = s.face_tags.empty() ? std::vector<int>(s.triangles.size(), 0) : s.face_tags;
  return m;
}

std::optional<core::TetMesh> run_tetgen(const core::SurfaceMesh& s, const std::string& switches, std::string& why) {
  tetgenio in, out;
  surface_to_tetgenio(s, in);
  std::vector<char> sw(switches.begin(), switches.end());
  sw.push_back('\0');
  tetgenbehavior b;
  if (!b.parse_commandline(sw.data())) {
    why = "bad TetGen switches '" + switches + "'";
    return std::nullopt;
  }
  try {
    ::tetrahedralize(&b, &in, &out);
  } catch (int code) {
    why = "TetGen: " + tetgen_error_text(code);
    return std::nullopt;
  }
  if (out.numberoftetrahedra <= 0) {
    why = "TetGen produced no tetrahedra";
    return std::nullopt;
  }
  std::vector<Eigen::Vector3d> points(static_cast<std::size_t>(out.numberofpoints));
  for (std::size_t i = 0; i < points.size(); ++i)
    points[i] = {out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]};
  std::vector<std::array<int, 4>> tets(static_cast<std::size_t>(out.numberoftetrahedra));
  for (std::size_t t = 0; t < tets.size(); ++t)
    for (int k = 0; k < 4; ++k) tets[t][static_cast<std::size_t>(k)] = out.tetrahedronlist[4 * t + static_cast<std::size_t>(k)];
  return checked_tet_mesh(s, std::move(points), std::move(tets), "TetGen", why);
}

namespace {

bool write_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

template <class T>
bool write_vector(int fd, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  return write_all(fd, &n, sizeof n) && (n == 0 || write_all(fd, v.data(), n * sizeof(T)));
}

/// Reads a whole message: [u64 ok][u64 n, bytes: why] or [u64 ok][positions][tets][boundary][tags].
struct Reader {
  const std::string& buf;
  std::size_t at = 0;
  bool get(void* out, std::size_t n) {
    if (at + n > buf.size()) return false;
    std::memcpy(out, buf.data() + at, n);
    at += n;
    return true;
  }
  template <class T>
  bool get_vector(std::vector<T>& v) {
    std::uint64_t n = 0;
    if (!get(&n, sizeof n) || n > (buf.size() - at) / sizeof(T)) return false;
    v.resize(n);
    return n == 0 || get(v.data(), n * sizeof(T));
  }
};

}  // namespace

std::optional<core::TetMesh> run_isolated(const std::function<std::optional<core::TetMesh>(std::string&)>& mesher,
                                          const std::string& name, std::string& why) {
  int fds[2];
  if (::pipe(fds) != 0) {
    why = std::string("cannot create a pipe for " + name + ": ") + std::strerror(errno);
    return std::nullopt;
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    why = std::string("cannot start a process for " + name + ": ") + std::strerror(errno);
    return std::nullopt;
  }
  if (pid == 0) {  // child: mesh, send, leave without running any exit handler
    ::close(fds[0]);
    std::string child_why;
    std::optional<core::TetMesh> m;
    try {
      m = mesher(child_why);
    } catch (const std::exception& e) {
      child_why = e.what();
    }
    const std::uint64_t ok = m ? 1 : 0;
    bool sent = write_all(fds[1], &ok, sizeof ok);
    if (m) {
      sent = sent && write_vector(fds[1], m->positions) && write_vector(fds[1], m->tets) &&
             write_vector(fds[1], m->boundary) && write_vector(fds[1], m->boundary_tags);
    } else {
      sent = sent && write_vector(fds[1], std::vector<char>(child_why.begin(), child_why.end()));
    }
    ::close(fds[1]);
    ::_exit(sent ? 0 : 3);
  }
  ::close(fds[1]);
  std::string buf;
  char chunk[1 << 16];
  while (true) {
    const ssize_t r = ::read(fds[0], chunk, sizeof chunk);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    buf.append(chunk, static_cast<std::size_t>(r));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status)) {
    why = name + " crashed (signal " + std::to_string(WTERMSIG(status)) + ")";
    return std::nullopt;
  }
  Reader in{buf};
  std::uint64_t ok = 0;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !in.get(&ok, sizeof ok)) {
    why = name + "'s process ended without a result";
    return std::nullopt;
  }
  if (ok == 0) {
    std::vector<char> text;
    in.get_vector(text);
    why = std::string(text.begin(), text.end());
    return std::nullopt;
  }
  core::TetMesh m;
  if (!in.get_vector(m.positions) || !in.get_vector(m.tets) || !in.get_vector(m.boundary) ||
      !in.get_vector(m.boundary_tags)) {
    why = name + "'s result was cut short";
    return std::nullopt;
  }
  return m;
}

}  // namespace arbormesh::volume::detail

namespace arbormesh::volume::detail {

std::optional<core::TetMesh> run_tetgen_isolated(const core::SurfaceMesh& surface, const std::string& switches,
                                                 std::string& why) {
  return run_isolated([&](std::string& w) { return run_tetgen(surface, switches, w); }, "TetGen", why);
}

}  // namespace arbormesh::volume::detail
