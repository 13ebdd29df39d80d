// The software rasterizer and PNG encoder of render.h.
//
// One pass per view: every triangle is projected orthographically, its samples tested with edge
// functions and kept where nearer than what the z-buffer holds (ties: the triangle drawn first
// wins, so the picture depends only on the mesh and the options). Samples are averaged down to
// pixels. PNG: IHDR, one zlib-compressed IDAT, IEND (ISO/IEC 15948), each chunk with zlib's CRC-32.

#include "arbormesh/pipeline/render.h"

#include <zlib.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "arbormesh/core/error.h"
#include "arbormesh/pipeline/mesh_tree.h"
#include "arbormesh/core/tolerance.h"

namespace arbormesh::pipeline {

namespace tolerance = core::tolerance;
namespace {

Rgb mix(Rgb a, Rgb b, double t) {
  auto channel = [t](std::uint8_t x, std::uint8_t y) {
    return static_cast<std::uint8_t>(std::lround((1.0 - t) * x + t * y));
  };
  return {channel(a.r, b.r), channel(a.g, b.g), channel(a.b, b.b)};
}

Rgb scaled(Rgb c, double f) {
  auto channel = [f](std::uint8_t x) { return static_cast<std::uint8_t>(std::clamp(std::lround(f * x), 0L, 255L)); };
  return {channel(c.r), channel(c.g), channel(c.b)};
}

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}

void put_chunk(std::vector<std::uint8_t>& out, const char* type, const std::vector<std::uint8_t>& data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32(crc, out.data() + start, static_cast<uInt>(out.size() - start));
  put_u32(out, static_cast<std::uint32_t>(crc));
}

}  // namespace

Image::Image(int w, int h, Rgb fill) : width(w), height(h), rgb(static_cast<std::size_t>(3) * w * h) {
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = fill.r;
    rgb[i + 1] = fill.g;
    rgb[i + 2] = fill.b;
  }
}

Rgb Image::pixel(int x, int y) const {
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

void Image::set(int x, int y, Rgb c) {
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
  rgb[i] = c.r;
  rgb[i + 1] = c.g;
  rgb[i + 2] = c.b;
}

const char* view_name(View view) {
  switch (view) {
    case View::front: return "front";
    case View::side: return "side";
    case View::top: return "top";
  }
  return "?";
}

Eigen::Vector2d Projection::to_pixel(const Eigen::Vector3d& p) const {
  return {offset.x() + scale * p.dot(right), offset.y() - scale * p.dot(up)};
}

namespace {

Projection basis(View view) {
  Projection p;
  p.view = view;
  switch (view) {
    case View::front:
      p.right = Eigen::Vector3d::UnitX(), p.up = Eigen::Vector3d::UnitZ(), p.toward_viewer = -Eigen::Vector3d::UnitY();
      break;
    case View::side:
      p.right = Eigen::Vector3d::UnitY(), p.up = Eigen::Vector3d::UnitZ(), p.toward_viewer = Eigen::Vector3d::UnitX();
      break;
    case View::top:
      p.right = Eigen::Vector3d::UnitX(), p.up = Eigen::Vector3d::UnitY(), p.toward_viewer = Eigen::Vector3d::UnitZ();
      break;
  }
  return p;
}

/// The box's extent along the view's right and up directions: (lo_u, hi_u, lo_v, hi_v).
std::array<double, 4> extent(const Projection& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::array<double, 4> e{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                          std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d c((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
    e[0] = std::min(e[0], c.dot(p.right)), e[1] = std::max(e[1], c.dot(p.right));
    e[2] = std::min(e[2], c.dot(p.up)), e[3] = std::max(e[3], c.dot(p.up));
  }
  return e;
}

}  // namespace

Projection fit_view(View view, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int width, int height,
                    double margin) {
  if (width < 1 || height < 1) throw core::LogicError("fit_view: a picture of no pixels");
  Projection p = basis(view);
  p.width = width, p.height = height;
  const auto e = extent(p, lo, hi);
  const double m = margin * std::min(width, height);
  const double du = std::max(e[1] - e[0], 0.0), dv = std::max(e[3] - e[2], 0.0);
  const double aw = std::max(width - 2 * m, 1.0), ah = std::max(height - 2 * m, 1.0);
  p.scale = std::min(du > 0 ? aw / du : std::numeric_limits<double>::infinity(),
                     dv > 0 ? ah / dv : std::numeric_limits<double>::infinity());
  if (!std::isfinite(p.scale)) p.scale = 1.0;
  const double uc = 0.5 * (e[0] + e[1]), vc = 0.5 * (e[2] + e[3]);
  p.offset = {0.5 * width - uc * p.scale, 0.5 * height + vc * p.scale};
  return p;
}

std::array<int, 2> view_size(View view, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int height,
                             int max_width) {
  const auto e = extent(basis(view), lo, hi);
  const double du = std::max(e[1] - e[0], tolerance::kRounding), dv = std::max(e[3] - e[2], tolerance::kRounding);
  // The margin of fit_view on both sides, so that the box fills the free part.
  double h = height, w = std::round(du / dv * h * 0.92 + 0.08 * h);
  if (w > max_width) {
    w = max_width;
    h = std::round(dv / du * w * 0.92 + 0.08 * w);
  }
  return {std::max(16, static_cast<int>(w)), std::max(16, static_cast<int>(h))};
}

Image render_surface(const core::SurfaceMesh& mesh, const std::vector<Rgb>& colours, const Projection& proj,
                     const RenderOptions& o, const std::vector<int>& faces) {
  if (colours.size() != mesh.triangles.size())
    throw core::LogicError("render_surface: " + std::to_string(colours.size()) + " colours for " +
                           std::to_string(mesh.triangles.size()) + " triangles");
  const int s = std::max(1, o.supersample);
  const int W = proj.width * s, H = proj.height * s;
  std::vector<float> depth(static_cast<std::size_t>(W) * H, -std::numeric_limits<float>::infinity());
  std::vector<Rgb> sample(static_cast<std::size_t>(W) * H, o.background);

  std::vector<int> all;
  const std::vector<int>* list = &faces;
  if (faces.empty()) {
    all.resize(mesh.triangles.size());
    for (std::size_t f = 0; f < all.size(); ++f) all[f] = static_cast<int>(f);
    list = &all;
  }
  // Light from the viewer's side, above and to the left, so that round branches read as round.
  const Eigen::Vector3d light = (proj.toward_viewer + 0.6 * proj.up - 0.4 * proj.right).normalized();
  auto lit = [&](const Eigen::Vector3d& n) { return o.ambient + (1.0 - o.ambient) * std::max(0.0, n.dot(light)); };

  std::vector<Eigen::Vector3d> vertex_normal;
  if (o.shading == Shading::gouraud) {
    vertex_normal.assign(mesh.positions.size(), Eigen::Vector3d::Zero());
    for (int f : *list) {
      const auto& t = mesh.triangles[static_cast<std::size_t>(f)];
      const Eigen::Vector3d n =
          (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
      for (int k : t) vertex_normal[static_cast<std::size_t>(k)] += n;  // area-weighted
    }
  }

  for (int f : *list) {
    const auto& t = mesh.triangles[static_cast<std::size_t>(f)];
    const Eigen::Vector3d& A = mesh.positions[t[0]];
    const Eigen::Vector3d& B = mesh.positions[t[1]];
    const Eigen::Vector3d& C = mesh.positions[t[2]];
    Eigen::Vector3d n = (B - A).cross(C - A);
    const double nn = n.norm();
    if (!(nn > 0)) continue;
    n /= nn;
    if (n.dot(proj.toward_viewer) < 0) n = -n;  // the side that faces the viewer
    std::array<double, 3> shade{};
    if (o.shading == Shading::gouraud) {
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d vn = vertex_normal[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
        const double l = vn.norm();
        vn = l > 0 ? Eigen::Vector3d(vn / l) : n;
        if (vn.dot(n) < 0) vn = -vn;
        shade[static_cast<std::size_t>(k)] = lit(vn);
      }
    } else {
      shade.fill(lit(n));
    }
    std::array<Eigen::Vector2d, 3> q;
    std::array<double, 3> z{};
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& P = mesh.positions[t[static_cast<std::size_t>(k)]];
      q[static_cast<std::size_t>(k)] = proj.to_pixel(P) * s;
      z[static_cast<std::size_t>(k)] = proj.depth(P);
    }
    auto edge = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
      return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
    };
    const double area = edge(q[0], q[1], q[2]);
    if (!(std::abs(area) > tolerance::kRounding)) continue;
    const double lens[3] = {(q[2] - q[1]).norm(), (q[0] - q[2]).norm(), (q[1] - q[0]).norm()};
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({q[0].x(), q[1].x(), q[2].x()}))));
    const int x1 = std::min(W - 1, static_cast<int>(std::ceil(std::max({q[0].x(), q[1].x(), q[2].x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({q[0].y(), q[1].y(), q[2].y()}))));
    const int y1 = std::min(H - 1, static_cast<int>(std::ceil(std::max({q[0].y(), q[1].y(), q[2].y()}))));
    const Rgb base = colours[static_cast<std::size_t>(f)];
    // Barycentric weight k as a linear function of the sample: a[k] x + b[k] y + c[k].
    double a[3], b[3], c[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d& u = q[static_cast<std::size_t>((k + 1) % 3)];
      const Eigen::Vector2d& v = q[static_cast<std::size_t>((k + 2) % 3)];
      a[k] = -(v.y() - u.y()) / area, b[k] = (v.x() - u.x()) / area;
      c[k] = -(a[k] * u.x() + b[k] * u.y());
    }
    for (int y = y0; y <= y1; ++y) {
      // The samples of this row inside all three half-planes (then tested one by one, exactly).
      const double yc = y + 0.5;
      double lo = x0, hi = x1;
      for (int k = 0; k < 3; ++k) {
        const double r = b[k] * yc + c[k];
        if (a[k] > 0)
          lo = std::max(lo, std::ceil(-r / a[k] - 0.5) - 1);
        else if (a[k] < 0)
          hi = std::min(hi, std::floor(-r / a[k] - 0.5) + 1);
        else if (r < 0)
          hi = lo - 1;
      }
      // Bounds far outside (an edge seen nearly end on) or NaN: clamp before converting to int.
      lo = std::max(lo, static_cast<double>(x0)), hi = std::min(hi, static_cast<double>(x1));
      if (!(lo <= hi)) continue;
      for (int x = static_cast<int>(lo); x <= static_cast<int>(hi); ++x) {
        const Eigen::Vector2d p(x + 0.5, yc);
        const double w0 = edge(q[1], q[2], p) / area, w1 = edge(q[2], q[0], p) / area, w2 = edge(q[0], q[1], p) / area;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const float d = static_cast<float>(w0 * z[0] + w1 * z[1] + w2 * z[2]);
        const std::size_t i = static_cast<std::size_t>(y) * W + x;
        if (!(d > depth[i])) continue;
        depth[i] = d;
        double intensity = w0 * shade[0] + w1 * shade[1] + w2 * shade[2];
        if (o.edges) {
          // Distance to the nearest edge in output pixels: barycentric weight x twice the area / edge length.
          const double a2 = std::abs(area);
          const double dist = std::min({w0 * a2 / lens[0], w1 * a2 / lens[1], w2 * a2 / lens[2]}) / s;
          if (dist < 0.55) intensity *= 0.55;
        }
        sample[i] = scaled(base, intensity);
      }
    }
  }

  Image image(proj.width, proj.height, o.background);
  const int n = s * s;
  for (int y = 0; y < proj.height; ++y)
    for (int x = 0; x < proj.width; ++x) {
      int r = 0, g = 0, b = 0;
      for (int j = 0; j < s; ++j)
        for (int i = 0; i < s; ++i) {
          const Rgb& c = sample[static_cast<std::size_t>(y * s + j) * W + (x * s + i)];
          r += c.r, g += c.g, b += c.b;
        }
      image.set(x, y, {static_cast<std::uint8_t>((r + n / 2) / n), static_cast<std::uint8_t>((g + n / 2) / n),
                       static_cast<std::uint8_t>((b + n / 2) / n)});
    }
  return image;
}

Image side_by_side(const std::vector<Image>& images, int gap, Rgb background) {
  int w = 0, h = 0;
  for (std::size_t k = 0; k < images.size(); ++k) {
    w += images[k].width + (k ? gap : 0);
    h = std::max(h, images[k].height);
  }
  Image out(std::max(w, 1), std::max(h, 1), background);
  int x0 = 0;
  for (const Image& im : images) {
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x) out.set(x0 + x, y, im.pixel(x, y));
    x0 += im.width + gap;
  }
  return out;
}

std::vector<std::uint8_t> encode_png(const Image& image) {
  if (image.width < 1 || image.height < 1 || image.rgb.size() != 3u * image.width * image.height)
    throw core::LogicError("encode_png: an empty or inconsistent image");
  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> ihdr;
  put_u32(ihdr, static_cast<std::uint32_t>(image.width));
  put_u32(ihdr, static_cast<std::uint32_t>(image.height));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8 bits, RGB, deflate, adaptive filtering, no interlace
  put_chunk(out, "IHDR", ihdr);
  // Every row with the "Up" filter (the difference to the row above): shaded surfaces and flat
  // backgrounds become runs of zeros.
  const std::size_t row = 3u * image.width;
  std::vector<std::uint8_t> raw;
  raw.reserve((row + 1) * image.height);
  for (int y = 0; y < image.height; ++y) {
    raw.push_back(y == 0 ? 0 : 2);
    const std::uint8_t* cur = image.rgb.data() + y * row;
    for (std::size_t i = 0; i < row; ++i)
      raw.push_back(y == 0 ? cur[i] : static_cast<std::uint8_t>(cur[i] - cur[i - row]));
  }
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<std::uint8_t> idat(size);
  if (compress2(idat.data(), &size, raw.data(), static_cast<uLong>(raw.size()), 6) != Z_OK)
    throw core::LogicError("encode_png: zlib failed");
  idat.resize(size);
  put_chunk(out, "IDAT", idat);
  put_chunk(out, "IEND", {});
  return out;
}

Rgb part_kind_colour(int kind) {
  switch (kind) {
    case 0: return {139, 90, 43};    // trunk: bark brown
    case 1: return {214, 170, 104};  // branch: light wood
    default: return {63, 136, 197};  // joint: blue
  }
}

Rgb branch_order_colour(int order) {
  static const Rgb palette[] = {{139, 90, 43},  {78, 121, 167},  {242, 142, 43}, {89, 161, 79},
                                {225, 87, 89},  {176, 122, 161}, {237, 201, 72}, {118, 183, 178}};
  const int n = static_cast<int>(sizeof(palette) / sizeof(palette[0]));
  return palette[std::clamp(order, 0, n - 1)];
}

Rgb dihedral_colour(double deg) { return quality_colour(deg / 70.5288); }

Rgb quality_colour(double share) {
  struct Stop {
    double at;
    Rgb c;
  };
  // In degrees of a tetrahedron's smallest dihedral angle (70.53 for the regular one).
  static const Stop stops[] = {{0.0, {110, 0, 0}},     {10.0, {215, 25, 28}},  {20.0, {253, 141, 60}},
                               {30.0, {254, 224, 139}}, {45.0, {166, 217, 106}}, {70.5288, {26, 150, 65}}};
  const double deg = share * 70.5288;
  if (!(deg > stops[0].at)) return stops[0].c;
  for (std::size_t k = 1; k < sizeof(stops) / sizeof(stops[0]); ++k)
    if (deg <= stops[k].at) return mix(stops[k - 1].c, stops[k].c, (deg - stops[k - 1].at) / (stops[k].at - stops[k - 1].at));
  return stops[sizeof(stops) / sizeof(stops[0]) - 1].c;
}

TreeSurface tree_surface(const MeshTreeResult& result) {
  TreeSurface s;
  if (result.volume) {
    const core::TetMesh& m = result.volume->mesh;
    s.mesh.positions = m.positions;
    s.mesh.triangles = m.boundary;
    // The tetrahedron behind each boundary face: faces bucketed by their smallest vertex, each
    // tetrahedron's four faces looked up in their bucket (linear time, no map of all faces).
    const std::size_t nv = m.positions.size();
    std::vector<std::size_t> start(nv + 1, 0);
    auto sorted = [](std::array<int, 3> f) {
      std::sort(f.begin(), f.end());
      return f;
    };
    for (const auto& f : m.boundary) ++start[static_cast<std::size_t>(sorted(f)[0]) + 1];
    for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
    std::vector<std::size_t> at(start.begin(), start.end() - 1);
    std::vector<std::pair<std::array<int, 2>, int>> bucket(m.boundary.size());
    for (std::size_t f = 0; f < m.boundary.size(); ++f) {
      const auto k = sorted(m.boundary[f]);
      bucket[at[static_cast<std::size_t>(k[0])]++] = {{k[1], k[2]}, static_cast<int>(f)};
    }
    s.tet.assign(m.boundary.size(), -1);
    for (std::size_t t = 0; t < m.tets.size(); ++t) {
      const auto& e = m.tets[t];
      for (int skip = 0; skip < 4; ++skip) {
        std::array<int, 3> f{};
        for (int i = 0, n = 0; i < 4; ++i)
          if (i != skip) f[static_cast<std::size_t>(n++)] = e[static_cast<std::size_t>(i)];
        f = sorted(f);
        const auto v = static_cast<std::size_t>(f[0]);
        for (std::size_t b = start[v]; b < start[v + 1]; ++b)
          if (bucket[b].first[0] == f[1] && bucket[b].first[1] == f[2]) s.tet[static_cast<std::size_t>(bucket[b].second)] = static_cast<int>(t);
      }
    }
    s.mesh.face_tags.resize(m.boundary.size(), 0);
    for (std::size_t f = 0; f < m.boundary.size(); ++f)
      if (s.tet[f] >= 0) s.mesh.face_tags[f] = m.tet_tags[static_cast<std::size_t>(s.tet[f])];
  } else if (result.surface) {
    s.mesh = result.surface->mesh;
    if (s.mesh.face_tags.size() != s.mesh.triangles.size()) s.mesh.face_tags.assign(s.mesh.triangles.size(), 0);
  } else {
    throw core::InputError("nothing to draw: the result has neither a volume mesh nor a surface");
  }
  s.lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  s.hi = -s.lo;
  for (const auto& t : s.mesh.triangles)
    for (int v : t) {
      s.lo = s.lo.cwiseMin(s.mesh.positions[static_cast<std::size_t>(v)]);
      s.hi = s.hi.cwiseMax(s.mesh.positions[static_cast<std::size_t>(v)]);
    }
  if (s.mesh.triangles.empty()) s.lo = s.hi = Eigen::Vector3d::Zero();
  return s;
}

Image render_preview(const MeshTreeResult& result, int height) {
  const TreeSurface s = tree_surface(result);
  std::vector<Rgb> colours(s.mesh.triangles.size());
  for (std::size_t f = 0; f < colours.size(); ++f) {
    const auto piece = static_cast<std::size_t>(s.mesh.face_tags[f]);
    colours[f] = part_kind_colour(piece < result.pieces.size() ? static_cast<int>(result.pieces[piece].kind) : 1);
  }
  std::vector<Image> views;
  for (View v : {View::front, View::side}) {
    const auto size = view_size(v, s.lo, s.hi, height, 2 * height);
    views.push_back(render_surface(s.mesh, colours, fit_view(v, s.lo, s.hi, size[0], size[1])));
  }
  return side_by_side(views, height / 40);
}

}  // namespace arbormesh::pipeline
