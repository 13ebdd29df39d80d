// The rasterizer and PNG encoder of pipeline/render.h, and the HTML report of a meshed trunk.

#include "arbormesh/pipeline/render.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <string>

#include "arbormesh/pipeline/load.h"
#include "arbormesh/pipeline/mesh_tree.h"
#include "arbormesh/pipeline/report_html.h"

namespace arbormesh::pipeline {
namespace {

const Rgb kWhite{255, 255, 255};

/// An axis-aligned box as 12 outward triangles.
core::SurfaceMesh box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  core::SurfaceMesh m;
  for (int k = 0; k < 8; ++k)
    m.positions.emplace_back((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

/// A unit sphere: an icosahedron subdivided `levels` times, projected onto the sphere.
core::SurfaceMesh sphere(int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  core::SurfaceMesh m;
  for (auto p : {Eigen::Vector3d(-1, t, 0), {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t}, {0, -1, -t},
                 {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}})
    m.positions.push_back(p.normalized());
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},   {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9},  {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::vector<std::array<int, 3>> next;
    for (const auto& f : m.triangles) {
      int mid[3];
      for (int k = 0; k < 3; ++k) {
        m.positions.push_back((m.positions[f[k]] + m.positions[f[(k + 1) % 3]]).normalized());
        mid[k] = static_cast<int>(m.positions.size()) - 1;
      }
      next.push_back({f[0], mid[0], mid[2]});
      next.push_back({f[1], mid[1], mid[0]});
      next.push_back({f[2], mid[2], mid[1]});
      next.push_back({mid[0], mid[1], mid[2]});
    }
    m.triangles = next;
  }
  return m;
}

std::size_t covered(const Image& im, Rgb background = kWhite) {
  std::size_t n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) n += im.pixel(x, y) != background;
  return n;
}

/// Pixels weighted by how far from the background they are (an anti-aliased edge pixel counts
/// for its share): the area the shape covers, in pixels, for a shape of one colour.
double coverage(const Image& im, Rgb colour) {
  double sum = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const Rgb p = im.pixel(x, y);
      sum += std::clamp((255.0 - p.g) / (255.0 - colour.g), 0.0, 1.0);
    }
  return sum;
}

TEST(Render, SphereSilhouetteIsADiscOfTheProjectedRadius) {
  const core::SurfaceMesh s = sphere(4);
  const Rgb colour{0, 0, 0};
  RenderOptions o;
  o.ambient = 0.0;  // no light on the far side: shading stays black so coverage is exact
  for (View v : {View::front, View::side, View::top}) {
    const Projection p = fit_view(v, Eigen::Vector3d::Constant(-1), Eigen::Vector3d::Constant(1), 200, 200, 0.1);
    EXPECT_NEAR(p.scale, 80.0, 1e-9);  // 160 free pixels over a diameter of 2
    const Image im = render_surface(s, std::vector<Rgb>(s.triangles.size(), colour), p, o);
    // The inscribed polyhedron is a little smaller than the sphere (5120 faces: 0.1% of area).
    const double disc = M_PI * 80.0 * 80.0;
    EXPECT_NEAR(coverage(im, colour), disc, 0.01 * disc) << view_name(v);
    // The centre is covered, the corners are not, and it is round: as wide as it is high.
    EXPECT_NE(im.pixel(100, 100), kWhite);
    EXPECT_EQ(im.pixel(2, 2), kWhite);
    int left = 200, right = -1, top = 200, bottom = -1;
    for (int y = 0; y < 200; ++y)
      for (int x = 0; x < 200; ++x)
        if (im.pixel(x, y) != kWhite) left = std::min(left, x), right = std::max(right, x), top = std::min(top, y), bottom = std::max(bottom, y);
    EXPECT_NEAR(right - left, bottom - top, 1);
    EXPECT_NEAR(right - left + 1, 160, 2);
  }
}

TEST(Render, BoxViewsShowTheRightFaces) {
  // 1 wide (x), 2 deep (y), 4 high (z): front is 1 x 4, side 2 x 4, top 1 x 2.
  const core::SurfaceMesh b = box({0, 0, 0}, {1, 2, 4});
  const std::vector<Rgb> grey(b.triangles.size(), {128, 128, 128});
  const struct {
    View view;
    double w, h;
  } cases[] = {{View::front, 1, 4}, {View::side, 2, 4}, {View::top, 1, 2}};
  for (const auto& c : cases) {
    const Projection p = fit_view(c.view, {0, 0, 0}, {1, 2, 4}, 300, 300, 0.0);
    RenderOptions o;
    o.supersample = 1;  // a pixel is covered or not, by its centre
    const Image im = render_surface(b, grey, p, o);
    const double scale = std::min(300 / c.w, 300 / c.h);
    EXPECT_NEAR(static_cast<double>(covered(im)), c.w * c.h * scale * scale, 0.03 * c.w * c.h * scale * scale)
        << view_name(c.view);
  }
  // view_size keeps the aspect: a tall box gives a tall picture.
  const auto front = view_size(View::front, {0, 0, 0}, {1, 2, 4}, 400, 800);
  const auto top = view_size(View::top, {0, 0, 0}, {1, 2, 4}, 400, 800);
  EXPECT_EQ(front[1], 400);
  EXPECT_LT(front[0], 150);
  EXPECT_GT(top[0], 150);
}

TEST(Render, ColoursByPartAndNearestInFront) {
  // Two boxes side by side, coloured by their "part"; a third in front of the right one.
  core::SurfaceMesh m = box({0, 0, 0}, {1, 1, 1});
  auto append = [&](const core::SurfaceMesh& other) {
    const int off = static_cast<int>(m.positions.size());
    m.positions.insert(m.positions.end(), other.positions.begin(), other.positions.end());
    for (auto t : other.triangles) m.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  };
  append(box({2, 0, 0}, {3, 1, 1}));
  append(box({2.25, -1, 0.25}, {2.75, -0.5, 0.75}));  // nearer the viewer (front looks along +y)
  std::vector<Rgb> colours;
  for (int k = 0; k < 12; ++k) colours.push_back(part_kind_colour(0));
  for (int k = 0; k < 12; ++k) colours.push_back(part_kind_colour(2));
  for (int k = 0; k < 12; ++k) colours.push_back({0, 200, 0});
  const Projection p = fit_view(View::front, {0, -1, 0}, {3, 1, 1}, 300, 100, 0.0);
  RenderOptions o;
  o.shading = Shading::flat;
  // Same picture whichever box is drawn first: the z-buffer decides, not the order.
  core::SurfaceMesh reversed = m;
  std::vector<Rgb> reversed_colours = colours;
  std::reverse(reversed.triangles.begin(), reversed.triangles.end());
  std::reverse(reversed_colours.begin(), reversed_colours.end());
  const Image a = render_surface(m, colours, p, o), b = render_surface(reversed, reversed_colours, p, o);
  EXPECT_EQ(a.rgb, b.rgb);
  auto hue_of = [](Rgb c) { return std::atan2(std::sqrt(3.0) * (c.g - c.b), 2.0 * c.r - c.g - c.b); };
  const Rgb left = a.pixel(50, 50), right = a.pixel(230, 20), front = a.pixel(250, 50);
  EXPECT_NEAR(hue_of(left), hue_of(part_kind_colour(0)), 0.05);
  EXPECT_NEAR(hue_of(right), hue_of(part_kind_colour(2)), 0.05);
  EXPECT_EQ(front.r, 0);
  EXPECT_GT(front.g, 100);
  EXPECT_EQ(a.pixel(150, 50), kWhite);  // the gap between them
  // A face seen head on is lit more than the ambient share alone.
  EXPECT_GT(left.r, 0.5 * part_kind_colour(0).r);
}

/// The PNG's pixels, decoded with zlib (filter types 0 and 2, the ones encode_png writes).
Image decode_png(const std::vector<std::uint8_t>& png) {
  auto u32 = [&](std::size_t at) {
    return (std::uint32_t(png[at]) << 24) | (std::uint32_t(png[at + 1]) << 16) | (std::uint32_t(png[at + 2]) << 8) | png[at + 3];
  };
  EXPECT_EQ(std::memcmp(png.data(), "\x89PNG\r\n\x1a\n", 8), 0);
  Image im;
  std::vector<std::uint8_t> idat;
  for (std::size_t at = 8; at + 12 <= png.size();) {
    const std::uint32_t len = u32(at);
    const std::string type(reinterpret_cast<const char*>(&png[at + 4]), 4);
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), &png[at + 4], len + 4);
    EXPECT_EQ(crc, u32(at + 8 + len)) << type;
    if (type == "IHDR") {
      im.width = static_cast<int>(u32(at + 8)), im.height = static_cast<int>(u32(at + 12));
      EXPECT_EQ(png[at + 16], 8);
      EXPECT_EQ(png[at + 17], 2);
    }
    if (type == "IDAT") idat.insert(idat.end(), &png[at + 8], &png[at + 8 + len]);
    at += 12 + len;
  }
  const std::size_t row = 3u * im.width;
  std::vector<std::uint8_t> raw((row + 1) * im.height);
  uLongf size = raw.size();
  EXPECT_EQ(uncompress(raw.data(), &size, idat.data(), idat.size()), Z_OK);
  EXPECT_EQ(size, raw.size());
  im.rgb.resize(row * im.height);
  for (int y = 0; y < im.height; ++y) {
    const std::uint8_t filter = raw[y * (row + 1)];
    EXPECT_TRUE(filter == 0 || filter == 2);
    for (std::size_t i = 0; i < row; ++i) {
      const std::uint8_t v = raw[y * (row + 1) + 1 + i];
      im.rgb[y * row + i] = filter == 2 && y > 0 ? static_cast<std::uint8_t>(v + im.rgb[(y - 1) * row + i]) : v;
    }
  }
  return im;
}

TEST(Render, PngRoundTripsAndIsDeterministic) {
  const core::SurfaceMesh s = sphere(3);
  std::vector<Rgb> colours;
  for (std::size_t f = 0; f < s.triangles.size(); ++f) colours.push_back(branch_order_colour(static_cast<int>(f % 5)));
  const Projection p = fit_view(View::side, Eigen::Vector3d::Constant(-1), Eigen::Vector3d::Constant(1), 123, 77);
  const Image a = render_surface(s, colours, p), b = render_surface(s, colours, p);
  EXPECT_EQ(a.rgb, b.rgb);
  const std::vector<std::uint8_t> png = encode_png(a);
  EXPECT_EQ(png, encode_png(b));
  const Image back = decode_png(png);
  EXPECT_EQ(back.width, 123);
  EXPECT_EQ(back.height, 77);
  EXPECT_EQ(back.rgb, a.rgb);
}

TEST(Render, QualityColoursRunFromRedToGreen) {
  EXPECT_GT(dihedral_colour(1).r, 100);
  EXPECT_LT(dihedral_colour(1).g, 20);
  EXPECT_GT(dihedral_colour(70).g, dihedral_colour(70).r);
  for (double d = 0; d < 70; d += 5) EXPECT_GE(dihedral_colour(d + 5).g + 0, dihedral_colour(d).g - 60) << d;
  EXPECT_EQ(quality_colour(1.0), dihedral_colour(70.5288));
  EXPECT_NE(branch_order_colour(1), branch_order_colour(2));
  EXPECT_NE(part_kind_colour(0), part_kind_colour(2));
}

/// A meshed straight trunk (TetGen, a second or so).
const MeshTreeResult& trunk() {
  static const MeshTreeResult result = [] {
    InputOptions in;
    in.path = std::string(ARBORMESH_SOURCE_DIR) + "/examples/trees/straight_trunk.swc";
    MeshTreeOptions o;
    o.build_surface = true;
    o.threads = 1;
    return mesh_tree(load_trees(in).at(0), o);
  }();
  return result;
}

TEST(Render, TreeSurfaceIsTheVolumeBoundaryWithItsTetrahedra) {
  const MeshTreeResult& r = trunk();
  const TreeSurface s = tree_surface(r);
  ASSERT_EQ(s.mesh.triangles.size(), r.volume->mesh.boundary.size());
  ASSERT_EQ(s.tet.size(), s.mesh.triangles.size());
  for (std::size_t f = 0; f < s.tet.size(); ++f) {
    ASSERT_GE(s.tet[f], 0) << f;
    const auto& e = r.volume->mesh.tets[static_cast<std::size_t>(s.tet[f])];
    for (int v : s.mesh.triangles[f]) EXPECT_NE(std::find(e.begin(), e.end(), v), e.end());
  }
  EXPECT_NEAR(s.hi.z() - s.lo.z(), 5.0, 0.2);
  EXPECT_NEAR(s.hi.x() - s.lo.x(), 0.3, 0.01);
}

TEST(Render, PreviewIsTheTrunkInBarkColour) {
  const Image im = render_preview(trunk(), 200);
  EXPECT_EQ(im.height, 200);
  // A 5 m x 0.3 m trunk twice: narrow. Its pixels are the trunk's brown, shaded.
  EXPECT_LT(im.width, 100);
  std::size_t brown = 0, other = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const Rgb p = im.pixel(x, y);
      if (p == kWhite) continue;
      // Shading scales the bark colour and anti-aliasing mixes in white: red stays the largest
      // channel and blue the smallest; any other hue is not bark.
      if (p.r > p.b + 15 && p.g >= p.b && p.r >= p.g) ++brown;
      if (p.b > p.r || p.g > p.r) ++other;
    }
  EXPECT_GT(brown, 2u * 150u * 5u);  // two views, ~150 px high, >= 5 px wide
  EXPECT_EQ(other, 0u);
  EXPECT_EQ(encode_png(im), encode_png(render_preview(trunk(), 200)));
}

TEST(Render, HtmlReportOfATrunkIsSelfContained) {
  const MeshTreeResult& r = trunk();
  ReportRun run;
  run.input = "straight_trunk.swc";
  run.options = describe_options(MeshTreeOptions{});
  const std::string html = report_html({{&r, nullptr}}, run);
  EXPECT_EQ(html, report_html({{&r, nullptr}}, run));
  EXPECT_NE(html.find("default-src 'none'"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  // Nine views (three colourings of three views), the close-up's three, as PNG data.
  std::size_t images = 0;
  for (std::size_t at = 0; (at = html.find("href=\"data:image/png;base64,", at)) != std::string::npos; ++at) ++images;
  EXPECT_EQ(images, 12u);
  EXPECT_NE(html.find("data-key=\"trees/0/volume/tetrahedra\" data-value=\"" +
                      std::to_string(r.volume->mesh.tets.size()) + "\""),
            std::string::npos);
  EXPECT_NE(html.find("data-histogram=\"dihedral\" data-count-0=\"" + std::to_string(r.volume->mesh.tets.size())),
            std::string::npos);
  EXPECT_NE(html.find("segments-per-circumference"), std::string::npos);
}

}  // namespace
}  // namespace arbormesh::pipeline
