// The point-cloud readers (skeleton/cloud_io.h): LAS 1.0-1.4 in every point format, extra
// bytes, far-away coordinates, text and PLY variants, the labelled PLY writer, format sniffing,
// and bad files with their exact messages. Every file is written at test time; RealClouds reads
// each file of ../shared/data/clouds (one test per file, skipped where absent).

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/cloud_io.h"
#include "arbormesh/skeleton/read_tree.h"
#include "checks.h"
#include "las_files.h"
#include "test_helpers.h"

namespace arbormesh::skeleton {
namespace {

using test::input_error;

std::string scratch(const std::string& name) { return (test::scratch_dir("cloud_readers") / name).string(); }

std::string write_file(const std::string& name, const std::string& bytes) {
  const std::string path = scratch(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

/// A small cloud with points on a helix, coordinates on a 1 mm grid.
std::vector<Eigen::Vector3d> helix(std::size_t n, const Eigen::Vector3d& at = Eigen::Vector3d::Zero()) {
  std::vector<Eigen::Vector3d> p;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 0.37 * static_cast<double>(i);
    const Eigen::Vector3d q(std::round(1000 * std::cos(t)) / 1000, std::round(1000 * std::sin(t)) / 1000,
                            0.001 * static_cast<double>(i));
    p.push_back(at + q);
  }
  return p;
}

void expect_points(const PointCloud& c, const std::vector<Eigen::Vector3d>& truth, double tol) {
  ASSERT_EQ(c.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i)
    ASSERT_LE((c.points[i] + c.origin - truth[i]).cwiseAbs().maxCoeff(), tol) << "point " << i;
}

// ---------------------------------------------------------------------------------------------
// LAS

TEST(LasReader, EveryVersionAndPointFormat) {
  // The formats each version defines: 1.0 and 1.1 0-1, 1.2 0-3, 1.3 0-5, 1.4 0-10.
  const int last_format[] = {1, 1, 3, 5, 10};
  for (int minor = 0; minor <= 4; ++minor)
    for (int format = 0; format <= last_format[minor]; ++format) {
      SCOPED_TRACE("LAS 1." + std::to_string(minor) + " format " + std::to_string(format));
      test::LasSpec s;
      s.minor = minor;
      s.format = format;
      s.points = helix(50, {10, 20, 5});
      for (std::size_t i = 0; i < s.points.size(); ++i) s.intensity.push_back(static_cast<std::uint16_t>(100 + 7 * i));
      const std::string path = write_file("v1" + std::to_string(minor) + "_f" + std::to_string(format) + ".las", test::write_las(s));
      EXPECT_TRUE(is_point_cloud(path));
      EXPECT_EQ(point_cloud_format(path), "las");
      const PointCloud c = read_point_cloud(path);
      expect_points(c, s.points, 1e-9);
      EXPECT_EQ(c.origin, Eigen::Vector3d::Zero());  // near zero: the file's coordinates
      ASSERT_TRUE(c.has_intensity());
      EXPECT_EQ(c.intensity_name, "intensity");
      for (std::size_t i = 0; i < s.points.size(); ++i) ASSERT_EQ(c.intensity[i], s.intensity[i]);
      EXPECT_EQ(c.format, "LAS 1." + std::to_string(minor) + " point format " + std::to_string(format));
      EXPECT_TRUE(c.warnings.empty());
      const LasHeader h = read_las_header(path);
      EXPECT_EQ(h.point_count, s.points.size());
      EXPECT_EQ(h.point_format, format);
      EXPECT_EQ(h.record_length, test::las_format_size(format));
    }
}

TEST(LasReader, Las14SixtyFourBitCount) {
  test::LasSpec s;
  s.minor = 4;
  s.format = 7;
  s.points = helix(30);
  s.legacy_count = 0;
  const std::string path = write_file("count64.las", test::write_las(s));
  EXPECT_EQ(read_point_cloud(path).size(), 30u);
  s.legacy_count = 29;
  const std::string bad = write_file("count_differ.las", test::write_las(s));
  EXPECT_EQ(input_error([&] { read_point_cloud(bad); }),
            bad + ": the header gives two point counts that differ: 29 (legacy) and 30 (LAS 1.4)");
}

TEST(LasReader, FarAwayCoordinatesKeepMillimetres) {
  // UTM-like coordinates: 512 km east, 5,400 km north; points a millimetre apart.
  test::LasSpec s;
  s.format = 1;
  s.offset = {500000, 5400000, 0};
  const Eigen::Vector3d base(512345.678, 5412345.432, 812.345);
  for (int i = 0; i < 20; ++i) s.points.push_back(base + Eigen::Vector3d(0.001 * i, -0.001 * i, 0.002 * i));
  const std::string path = write_file("far.las", test::write_las(s));
  const PointCloud c = read_point_cloud(path);
  EXPECT_EQ(c.origin, Eigen::Vector3d(512345, 5412345, 812));  // the minimum corner, rounded down
  expect_points(c, s.points, 1e-7);
  // Local coordinates are small, and neighbours a millimetre apart stay a millimetre apart.
  EXPECT_LT(c.points[0].cwiseAbs().maxCoeff(), 1.0);
  for (int i = 1; i < 20; ++i) EXPECT_NEAR((c.points[i] - c.points[i - 1]).x(), 0.001, 1e-9);
}

TEST(LasReader, ExtraBytesAndIntensityFromThem) {
  test::LasSpec s;
  s.format = 1;
  s.points = helix(40);
  s.intensity.assign(40, 7);  // constant: no information
  test::LasExtraField dev{"deviation", 9, 0, 0, {}}, amp{"Amplitude", 4, 0.01, 5, {}}, id{"id", 10, 0, 0, {}};
  for (int i = 0; i < 40; ++i) {
    dev.values.push_back(0.5 * i);
    amp.values.push_back(5 + 0.01 * (3 * i - 50));
    id.values.push_back(1e6 + i);
  }
  s.extra = {dev, amp, id};
  const std::string path = write_file("extra.las", test::write_las(s));
  const LasHeader h = read_las_header(path);
  EXPECT_EQ(h.extra_fields, (std::vector<std::string>{"deviation", "Amplitude", "id"}));
  EXPECT_EQ(h.record_length, 28 + 4 + 2 + 8);
  // The standard intensity is constant: dropped, with a warning.
  const PointCloud plain = read_point_cloud(path);
  EXPECT_FALSE(plain.has_intensity());
  ASSERT_EQ(plain.warnings.size(), 1u);
  EXPECT_EQ(plain.warnings[0], "intensity is 7 at every point: read as no intensity");
  CloudReadOptions o;
  o.intensity_field = "amplitude";  // case-insensitive; scaled and offset
  const PointCloud c = read_point_cloud(path, o);
  ASSERT_TRUE(c.has_intensity());
  EXPECT_EQ(c.intensity_name, "Amplitude");
  for (int i = 0; i < 40; ++i) ASSERT_NEAR(c.intensity[i], amp.values[i], 1e-5);
  o.intensity_field = "deviation";
  const PointCloud d = read_point_cloud(path, o);
  for (int i = 0; i < 40; ++i) ASSERT_EQ(d.intensity[i], static_cast<float>(dev.values[i]));
  o.intensity_field = "id";
  EXPECT_EQ(read_point_cloud(path, o).intensity[3], static_cast<float>(1e6 + 3));
  o.intensity_field = "reflectance";
  EXPECT_EQ(input_error([&] { read_point_cloud(path, o); }),
            path + ": --intensity-field reflectance: no such field (the file has: intensity, deviation, Amplitude, id)");
  o.intensity_field = "none";
  EXPECT_FALSE(read_point_cloud(path, o).has_intensity());
}

TEST(LasReader, LazIsRefusedNamingAConversion) {
  test::LasSpec s;
  s.format = 3;
  s.points = helix(10);
  s.raw_format_bits = 0x80;
  const std::string path = write_file("compressed.las", test::write_las(s));
  EXPECT_EQ(input_error([&] { read_point_cloud(path); }),
            path + ": LAZ (compressed LAS) cannot be read; convert it first: pdal translate " + path +
                " out.las  (or laszip -i " + path + " -o out.las)");
  s.raw_format_bits = 0;
  const std::string laz = write_file("named.laz", test::write_las(s));
  EXPECT_TRUE(is_point_cloud(laz));
  EXPECT_EQ(input_error([&] { read_point_cloud(laz); }),
            laz + ": LAZ (compressed LAS) cannot be read; convert it first: pdal translate " + laz +
                " out.las  (or laszip -i " + laz + " -o out.las)");
}

TEST(LasReader, BadHeadersWithExactMessages) {
  test::LasSpec good;
  good.format = 1;
  good.points = helix(10);
  const std::string bytes = test::write_las(good);
  auto error_of = [&](const std::string& name, const std::string& b, const CloudReadOptions& o = {}) {
    const std::string path = write_file(name, b);
    return input_error([&] { read_point_cloud(path, o); });
  };
  const std::string p = scratch("");
  EXPECT_EQ(error_of("short.las", bytes.substr(0, 100)),
            p + "short.las: not a LAS file: 100 bytes, shorter than a LAS header (227 bytes)");
  std::string no_sig = bytes;
  no_sig[0] = 'X';
  EXPECT_EQ(error_of("nosig.las", no_sig), p + "nosig.las: not a LAS file: it does not start with 'LASF'");
  // Truncated: the last point cut in half.
  EXPECT_EQ(error_of("cut.las", bytes.substr(0, bytes.size() - 14)),
            p + "cut.las: the header declares 10 points of 28 bytes from byte 227, but the file holds only 9 "
                "(truncated, or a wrong point count)");
  // More points than declared.
  test::LasSpec more = good;
  more.legacy_count = 8;
  EXPECT_EQ(error_of("more.las", test::write_las(more)),
            p + "more.las: the file holds 56 bytes after the 8 points its header declares, room for 2 more: the "
                "point count is wrong");
  test::LasSpec rec = good;
  rec.record_length = 20;
  EXPECT_EQ(error_of("record.las", test::write_las(rec)),
            p + "record.las: point records of 20 bytes are shorter than point format 1's 28");
  test::LasSpec hdr = good;
  hdr.minor = 4;
  hdr.header_size = 227;
  EXPECT_EQ(error_of("header14.las", test::write_las(hdr)), p + "header14.las: the header size is 227 bytes; LAS 1.4 needs 375");
  std::string fmt = bytes;
  fmt[104] = 11;
  EXPECT_EQ(error_of("fmt.las", fmt), p + "fmt.las: point data format 11 is not a LAS one (0 to 10)");
  std::string ver = bytes;
  ver[24] = 2;
  EXPECT_EQ(error_of("ver.las", ver), p + "ver.las: LAS version 2.2 is not one arbormesh reads (1.0 to 1.4)");
  test::LasSpec scale = good;
  scale.scale.y() = 0;
  EXPECT_EQ(error_of("scale.las", test::write_las(scale)).substr(0, p.size() + 30),
            (p + "scale.las: the y scale factor (0) or offset (0) is not a usable number").substr(0, p.size() + 30));
  test::LasSpec nan_scale = good;
  nan_scale.scale.z() = std::nan("");
  EXPECT_EQ(error_of("nanscale.las", test::write_las(nan_scale)),
            p + "nanscale.las: the z scale factor (nan) or offset (0) is not a usable number");
  // Bounds that lie: an error, or a warning when tolerated.
  test::LasSpec lie = good;
  lie.bounds_given = true;
  lie.min = {-1, -1, 0};
  lie.max = {1, 1, 0.005};
  const std::string lie_error = error_of("lie.las", test::write_las(lie));
  EXPECT_EQ(lie_error, p + "lie.las: the points span [-0.984, -0.187, 0] - [1, 0.996, 0.009], outside the header's "
                           "bounds [-1, -1, 0] - [1, 1, 0.005]: the header lies (a wrong point count, scale or "
                           "offset?); lasinfo -repair_bb or pdal translate rewrites the bounds");
  CloudReadOptions tolerate;
  tolerate.tolerate_bad_bounds = true;
  const PointCloud c = read_point_cloud(scratch("lie.las"), tolerate);
  EXPECT_EQ(c.size(), 10u);
  ASSERT_EQ(c.warnings.size(), 2u);  // and the intensity, 0 at every point
  EXPECT_CONTAINS(c.warnings[0], "outside the header's bounds");
  EXPECT_CONTAINS(c.warnings[0], "(the points' own bounds are used)");
  // An extra-bytes description wider than the records.
  test::LasSpec wide = good;
  wide.extra = {{"a", 10, 0, 0, std::vector<double>(10, 1.0)}};
  wide.record_length = 30;
  EXPECT_EQ(error_of("wide.las", test::write_las(wide)),
            p + "wide.las: the extra-bytes fields need 8 bytes per point but the records have 2 beyond point format "
                "1's 28");
  // A variable-length record running into the points.
  wide.record_length = -1;
  std::string vlr = test::write_las(wide);
  vlr[100] = 3;  // three records declared, one present
  EXPECT_CONTAINS(error_of("vlr.las", vlr), "vlr.las: variable-length record 2 of 3 starts at byte 473 and runs into the points");
  test::LasSpec none = good;
  none.points.clear();
  EXPECT_EQ(error_of("empty.las", test::write_las(none)), p + "empty.las: the header declares no points");
}

TEST(LasReader, WithinToleranceOfRoundedBounds) {
  // Bounds stored as floats (as some writers do) are off by a few ulps of float: accepted.
  test::LasSpec s;
  s.scale = Eigen::Vector3d::Constant(1e-7);
  s.points = {{-5.4155, 11.925, 0.69013}, {9.4081, -5.4155, 22.664}};
  s.bounds_given = true;
  for (int k = 0; k < 3; ++k) {
    s.min[k] = static_cast<float>(std::min(s.points[0][k], s.points[1][k]));
    s.max[k] = static_cast<float>(std::max(s.points[0][k], s.points[1][k]));
  }
  const std::string path = write_file("float_bounds.las", test::write_las(s));
  EXPECT_EQ(read_point_cloud(path).warnings,
            (std::vector<std::string>{"intensity is 0 at every point: read as no intensity"}));
}

// ---------------------------------------------------------------------------------------------
// Text

PointCloud text_cloud(const std::string& name, const std::string& text, const CloudReadOptions& o = {}) {
  return read_point_cloud(write_file(name, text), o);
}

TEST(TextCloud, Variants) {
  const std::vector<Eigen::Vector3d> truth = {{1.5, 2.25, 3}, {-4, 5.125, 6e-3}, {7, 8, 9}};
  struct Case {
    const char* name;
    const char* text;
    bool intensity;
  };
  const Case cases[] = {
      {"space.xyz", "1.5 2.25 3\n-4 5.125 6e-3\n7 8 9\n", false},
      {"tabs.txt", "1.5\t2.25\t3\n-4\t5.125\t6e-3\n7\t8\t9\n", false},
      {"comma.csv", "1.5,2.25,3\n-4,5.125,6e-3\n+7,8,9\n", false},
      {"trailing.xyz", "1.5 2.25 3 \n-4 5.125 6e-3 \n7 8 9 \n", false},
      {"trailing_comma.csv", "1.5,2.25,3,\n-4,5.125,6e-3,\n7,8,9,\n", false},
      {"crlf.txt", "1.5 2.25 3\r\n-4 5.125 6e-3\r\n7 8 9\r\n", false},
      {"comments.xyz", "# scanned 2026\n// by hand\n1.5 2.25 3\n\n-4 5.125 6e-3\n# middle\n7 8 9", false},
      {"header.csv", "x,y,z,intensity\n1.5,2.25,3,10\n-4,5.125,6e-3,20\n7,8,9,30\n", true},
      {"header_order.txt", "Intensity X Y Z\n10 1.5 2.25 3\n20 -4 5.125 6e-3\n30 7 8 9\n", true},
      {"cloudcompare.asc", "//X,Y,Z,R,G,B,Scalar_Reflectance\n1.5,2.25,3,1,2,3,10\n-4,5.125,6e-3,1,2,3,20\n"
                           "7,8,9,1,2,3,30\n", true},
      {"four.xyz", "1.5 2.25 3 10\n-4 5.125 6e-3 20\n7 8 9 30\n", true},
      {"count.pts", "3\n1.5 2.25 3 10 1 2 3\n-4 5.125 6e-3 20 1 2 3\n7 8 9 30 1 2 3\n", true},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.name);
    const std::string path = write_file(k.name, k.text);
    EXPECT_TRUE(is_point_cloud(path));
    const PointCloud c = read_point_cloud(path);
    expect_points(c, truth, 0);
    EXPECT_EQ(c.has_intensity(), k.intensity);
    if (k.intensity) {
      EXPECT_EQ(c.intensity, (std::vector<float>{10, 20, 30}));
    }
  }
  EXPECT_EQ(text_cloud("cc_name.asc", "//X,Y,Z,R,G,B,Scalar_Reflectance\n1,2,3,1,2,3,10\n1,2,4,1,2,3,20\n").intensity_name,
            "scalar_reflectance");
  CloudReadOptions o;
  o.intensity_field = "5";
  EXPECT_EQ(text_cloud("col5.xyz", "1 2 3 10 50\n1 2 4 20 60\n", o).intensity, (std::vector<float>{50, 60}));
  o.intensity_field = "g";
  EXPECT_EQ(text_cloud("g.csv", "x,y,z,r,g\n1,2,3,10,50\n1,2,4,20,61\n", o).intensity, (std::vector<float>{50, 61}));
  o.intensity_field = "none";
  EXPECT_FALSE(text_cloud("none.xyz", "1 2 3 10\n1 2 4 20\n", o).has_intensity());
}

TEST(TextCloud, FarAwayOriginAndConstantIntensity) {
  const PointCloud c = text_cloud("far.xyz", "512345.678 5412345.432 812.345 5\n512345.679 5412345.431 812.346 5\n");
  EXPECT_EQ(c.origin, Eigen::Vector3d(512345, 5412345, 812));
  EXPECT_NEAR(c.points[1].x() - c.points[0].x(), 0.001, 1e-9);
  EXPECT_NEAR(c.points[0].x(), 0.678, 1e-9);
  EXPECT_FALSE(c.has_intensity());
  EXPECT_EQ(c.warnings, (std::vector<std::string>{"column 4 is 5 at every point: read as no intensity"}));
}

TEST(TextCloud, BadFilesNameTheLine) {
  auto error_of = [&](const std::string& name, const std::string& text, const CloudReadOptions& o = {}) {
    const std::string path = write_file(name, text);
    return input_error([&] { read_point_cloud(path, o); });
  };
  const std::string p = scratch("");
  EXPECT_EQ(error_of("word.xyz", "1 2 3\n4 five 6\n"), p + "word.xyz:2: y: expected a number, found 'five'");
  EXPECT_EQ(error_of("nan.xyz", "1 2 3\nnan 5 6\n"), p + "nan.xyz:2: x is not a finite number ('nan')");
  EXPECT_EQ(error_of("inf.csv", "x,y,z\n1,2,3\n4,5,-inf\n"), p + "inf.csv:3: z is not a finite number ('-inf')");
  EXPECT_EQ(error_of("columns.xyz", "1 2 3 4\n4 5 6\n"), p + "columns.xyz:2: 3 columns, expected 4 as on line 1");
  EXPECT_EQ(error_of("two.xyz", "# two\n1 2\n"), p + "two.xyz:2: expected at least 3 columns (x y z), found 2");
  EXPECT_EQ(error_of("header_cols.csv", "x,y,z,intensity\n1,2,3\n"),
            p + "header_cols.csv:2: 3 columns, but the header on line 1 names 4");
  EXPECT_EQ(error_of("noxyz.xyz", "a b c\n1 2 3\n"),
            p + "noxyz.xyz:1: expected 'x y z [intensity ...]' numbers or a header line naming x, y and z columns, "
                "found 'a b c'");
  EXPECT_EQ(error_of("empty.xyz", "# nothing\n\n"),
            p + "empty.xyz: no points found (expected lines of 'x y z [intensity ...]')");
  EXPECT_EQ(error_of("count.pts", "4\n1 2 3\n4 5 6\n"), p + "count.pts:1: the first line says 4 points, the file has 2");
  EXPECT_EQ(error_of("intensity_word.xyz", "1 2 3 4\n4 5 6 bright\n"),
            p + "intensity_word.xyz:2: column 4: expected a finite number (of float range), found 'bright'");
  EXPECT_EQ(error_of("intensity_big.xyz", "1 2 3 4\n4 5 6 1e300\n"),
            p + "intensity_big.xyz:2: column 4: expected a finite number (of float range), found '1e300'");
  CloudReadOptions o;
  o.intensity_field = "reflectance";
  EXPECT_EQ(error_of("noname.xyz", "1 2 3 4\n", o),
            p + "noname.xyz: --intensity-field reflectance: the file has no header line naming its columns; give "
                "the column's number (from 1)");
  EXPECT_EQ(error_of("named.csv", "x,y,z,i\n1,2,3,4\n", o),
            p + "named.csv:1: --intensity-field reflectance: no such column (the header names: x, y, z, i)");
  o.intensity_field = "9";
  EXPECT_EQ(error_of("col9.xyz", "1 2 3 4\n", o), p + "col9.xyz: --intensity-field 9: the file has 4 columns (numbered from 1)");
  EXPECT_CONTAINS(error_of("nul.xyz", std::string("1 2 3\n4 5\0 6\n", 13)), "nul.xyz:2: binary data");
}

// ---------------------------------------------------------------------------------------------
// PLY

std::string ply_cloud(const std::string& format, const std::string& type, bool intensity, const std::vector<Eigen::Vector3d>& p,
                      const std::string& intensity_name = "intensity") {
  std::ostringstream h;
  h << "ply\nformat " << format << " 1.0\ncomment a cloud\nelement vertex " << p.size() << "\nproperty " << type
    << " x\nproperty " << type << " y\nproperty " << type << " z\n";
  if (intensity) h << "property ushort " << intensity_name << "\n";
  h << "property uchar red\nend_header\n";
  std::string body;
  const bool big = format == "binary_big_endian";
  auto put = [&](const void* v, std::size_t size) {
    unsigned char b[8];
    std::memcpy(b, v, size);
    if (big)
      for (std::size_t k = 0; k < size / 2; ++k) std::swap(b[k], b[size - 1 - k]);
    body.append(reinterpret_cast<const char*>(b), size);
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::uint16_t value = static_cast<std::uint16_t>(1000 + i);
    const std::uint8_t red = 200;
    if (format == "ascii") {
      std::ostringstream row;
      row.precision(17);
      row << p[i].x() << " " << p[i].y() << " " << p[i].z();
      if (intensity) row << " " << value;
      row << " 200\n";
      body += row.str();
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      if (type == "double") {
        put(&p[i][k], 8);
      } else {
        const float f = static_cast<float>(p[i][k]);
        put(&f, 4);
      }
    }
    if (intensity) put(&value, 2);
    put(&red, 1);
  }
  return h.str() + body;
}

TEST(PlyCloud, AsciiAndBinaryFloatAndDouble) {
  const auto truth = helix(25, {3, 4, 1});
  for (const std::string format : {"ascii", "binary_little_endian", "binary_big_endian"})
    for (const std::string type : {"float", "double"}) {
      SCOPED_TRACE(format + " " + type);
      const std::string path = write_file("cloud_" + format + "_" + type + ".ply", ply_cloud(format, type, true, truth));
      EXPECT_EQ(point_cloud_format(path), "ply");
      const PointCloud c = read_point_cloud(path);
      expect_points(c, truth, type == "float" ? 1e-6 : 0);
      ASSERT_TRUE(c.has_intensity());
      EXPECT_EQ(c.intensity_name, "intensity");
      EXPECT_EQ(c.intensity[24], 1024.0f);
    }
  const PointCloud s = read_point_cloud(write_file("scalar.ply", ply_cloud("ascii", "float", true, truth, "scalar_Amplitude")));
  EXPECT_EQ(s.intensity_name, "scalar_Amplitude");
  EXPECT_FALSE(read_point_cloud(write_file("noi.ply", ply_cloud("ascii", "float", false, truth))).has_intensity());
}

TEST(PlyCloud, GraphsAndMeshesAreNotClouds) {
  const std::string graph =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
      "property float radius\nelement edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
      "0 0 0 0.1\n0 0 1 0.1\n0 1\n";
  const std::string path = write_file("graph.ply", graph);
  EXPECT_FALSE(is_point_cloud(path));
  EXPECT_EQ(read_trees(path).size(), 1u);  // the skeleton-graph reader keeps working
  EXPECT_EQ(input_error([&] { read_point_cloud(path); }),
            path + ":8: not a point cloud: it has 1 edges (a skeleton graph: `arbormesh mesh` and `check` read it)");
  const std::string bad = write_file("bad.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                                                "property float y\nproperty float z\nend_header\n0 0 0\n1 nan 1\n");
  EXPECT_EQ(input_error([&] { read_point_cloud(bad); }), bad + ":9: vertex 1: a coordinate is not a finite number");
  const std::string cut = write_file("cut.ply", ply_cloud("binary_little_endian", "double", false, helix(4)).substr(0, 220));
  EXPECT_CONTAINS(input_error([&] { read_point_cloud(cut); }), "cut.ply:4: element vertex has 4 items, more than the rest");
}

TEST(PlyCloud, WriterRoundTripsWithLabels) {
  PointCloud c;
  c.points = helix(30);
  c.origin = {512000, 5412000, 800};
  c.unit = "m";
  for (int i = 0; i < 30; ++i) c.intensity.push_back(static_cast<float>(i) * 1.5f);
  c.intensity_name = "intensity";
  std::vector<PointProperty> props = {{"tree", false, {}}, {"wood", false, {}}, {"distance", true, {}}};
  for (int i = 0; i < 30; ++i) {
    props[0].values.push_back(i % 3 - 1);
    props[1].values.push_back(i % 2);
    props[2].values.push_back(0.25 * i);
  }
  const std::string path = scratch("classified.ply");
  write_point_cloud_ply(path, c, props);
  const PointCloud back = read_point_cloud(path);
  EXPECT_EQ(back.origin, c.origin);
  EXPECT_EQ(back.points, c.points);
  EXPECT_EQ(back.intensity, c.intensity);
  EXPECT_EQ(back.unit, "m");
  CloudReadOptions o;
  o.intensity_field = "tree";
  EXPECT_EQ(read_point_cloud(path, o).intensity[0], -1.0f);
  o.intensity_field = "distance";
  EXPECT_EQ(read_point_cloud(path, o).intensity[29], 7.25f);
  props[1].values.pop_back();
  EXPECT_THROW(write_point_cloud_ply(scratch("short.ply"), c, props), core::LogicError);
  EXPECT_FALSE(std::filesystem::exists(scratch("short.ply")));
}

// ---------------------------------------------------------------------------------------------
// Which files are clouds

TEST(CloudFormat, TextTablesAreToldApart) {
  EXPECT_EQ(point_cloud_format(write_file("cloud.txt", "0.1 0.2 0.3\n0.4 0.5 0.6\n")), "text");
  EXPECT_EQ(point_cloud_format(write_file("cloud_header.csv", "X,Y,Z\n0.1,0.2,0.3\n")), "text");
  // A QSM cylinder CSV, a treetools file, an SWC-like 7-column table, TreeQSM's 9+ columns.
  EXPECT_EQ(point_cloud_format(std::string(ARBORMESH_SOURCE_DIR) + "/tests/data/archi_qsm.csv"), "");
  EXPECT_EQ(point_cloud_format(write_file("tree.txt", "x,y,z,radius,parent_id\n0,0,0,0.1,-1, 0,0,1,0.1,0\n")), "");
  EXPECT_EQ(point_cloud_format(write_file("swc.txt", "1 1 0 0 0 0.1 -1\n2 1 0 0 1 0.1 1\n")), "");
  EXPECT_EQ(point_cloud_format(write_file("qsm.txt", "0.1\t1\t0\t0\t0\t0\t0\t1\t0\t0\t0\t0.1\t1\t0\t1\n")), "");
  EXPECT_EQ(point_cloud_format(write_file("words.txt", "hello world again\n")), "");
  EXPECT_EQ(point_cloud_format(scratch("missing.las")), "");
  EXPECT_EQ(point_cloud_format(write_file("tree.swc", "1 1 0 0 0 0.1 -1\n")), "");
  EXPECT_EQ(input_error([&] { read_point_cloud(scratch("missing.xyz")); }), scratch("missing.xyz") + ": no such file");
}

// ---------------------------------------------------------------------------------------------
// The real clouds of ../shared/data/clouds, one test each.

struct RealCloud {
  const char* file;
  std::size_t points;  ///< 0: rejected
  bool intensity;
};

void PrintTo(const RealCloud& r, std::ostream* out) { *out << r.file; }

// clang-format off
const RealCloud kRealClouds[] = {
  {"clouds/aRchi_Tree_1_point_cloud.las", 20198, false},  // intensity all 0: read as none
  {"clouds/arbor_slice_buttress.las",     12219, true},
  {"clouds/rlas_example.las",             30,    true},
  {"clouds/AdTree_tree1.xyz",             11855, false},
  {"clouds/rTwig_cloud.txt",              14667, false},
  {"clouds/TreeLS_pine.laz",              0,     false},
};
// clang-format on

/// Lines holding data in a text cloud, counted independently of the reader.
std::size_t data_lines(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line))
    if (line.find_first_of("0123456789") != std::string::npos && line[0] != '#' && line[0] != '/') ++n;
  return n;
}

class RealClouds : public ::testing::TestWithParam<RealCloud> {};

TEST_P(RealClouds, CountsAndBoundsMatchTheFile) {
  const RealCloud& r = GetParam();
  AM_REQUIRE_DATA(path, r.file);
  EXPECT_TRUE(is_point_cloud(path));
  if (r.points == 0) {
    EXPECT_EQ(input_error([&] { read_point_cloud(path); }),
              path + ": LAZ (compressed LAS) cannot be read; convert it first: pdal translate " + path +
                  " out.las  (or laszip -i " + path + " -o out.las)");
    return;
  }
  const PointCloud c = read_point_cloud(path);
  EXPECT_EQ(c.size(), r.points);
  EXPECT_EQ(c.has_intensity(), r.intensity);
  for (const auto& p : c.points) ASSERT_TRUE(p.allFinite());
  if (std::filesystem::path(path).extension() == ".las") {
    const LasHeader h = read_las_header(path);
    EXPECT_EQ(c.size(), h.point_count);
    for (const auto& p : c.points) {
      const Eigen::Vector3d q = p + c.origin;
      for (int k = 0; k < 3; ++k) {
        const double tol = 2 * h.scale[k] + 1e-6 * std::max(1.0, std::fabs(h.max[k]));
        ASSERT_GE(q[k], h.min[k] - tol);
        ASSERT_LE(q[k], h.max[k] + tol);
      }
    }
    // Near-zero files keep their coordinates; far-away ones get a whole-unit origin near them.
    if (h.max.cwiseAbs().maxCoeff() > 1e4) {
      EXPECT_LE((c.origin - h.min).cwiseAbs().maxCoeff(), 1.0);
    } else {
      EXPECT_EQ(c.origin, Eigen::Vector3d::Zero());
    }
  } else {
    EXPECT_EQ(c.size(), data_lines(path));
  }
}

INSTANTIATE_TEST_SUITE_P(Files, RealClouds, ::testing::ValuesIn(kRealClouds),
                         [](const ::testing::TestParamInfo<RealCloud>& info) {
                           std::string n = std::filesystem::path(info.param.file).filename().string();
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

TEST(RealCloudsTable, CoversEveryFile) {
  const std::string dir = test::shared_data_dir();
  if (dir.empty() || !std::filesystem::is_directory(std::filesystem::path(dir) / "clouds"))
    GTEST_SKIP() << "../shared/data/clouds not found (checkout outside the project's machines)";
  std::set<std::string> listed;
  for (const auto& r : kRealClouds) listed.insert(r.file);
  for (const auto& f : std::filesystem::directory_iterator(std::filesystem::path(dir) / "clouds"))
    EXPECT_TRUE(listed.count("clouds/" + f.path().filename().string())) << f.path() << " is not in kRealClouds";
}

}  // namespace
}  // namespace arbormesh::skeleton
