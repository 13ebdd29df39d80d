#include "text_file.h"

#include <gtest/gtest.h>

#include <fstream>

#include "arbormesh/core/error.h"
#include "test_helpers.h"

using namespace arbormesh::skeleton::detail;

TEST(TextFile, SplitLinesDropsCarriageReturns) {
  const auto lines = split_lines("a\r\nb\n\r\nc");
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "a");
  EXPECT_EQ(lines[1], "b");
  EXPECT_EQ(lines[2], "");
  EXPECT_EQ(lines[3], "c");
  EXPECT_EQ(split_lines("x\n").size(), 1u);
  EXPECT_TRUE(split_lines("").empty());
}

TEST(TextFile, SplitKeepsEmptyFields) {
  const auto f = split("a\t\tb\t", '\t');
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[1], "");
  EXPECT_EQ(f[3], "");
  EXPECT_EQ(split_ws("  a \t b  ").size(), 2u);
}

TEST(TextFile, ParsesNumbersAsWrittenInTheWild) {
  double v = 0;
  EXPECT_TRUE(parse_double(" 2.2903e+00 ", v));
  EXPECT_DOUBLE_EQ(v, 2.2903);
  EXPECT_TRUE(parse_double("-5.4124e-005", v));
  EXPECT_DOUBLE_EQ(v, -5.4124e-5);
  EXPECT_TRUE(parse_double("-79.699997", v));
  EXPECT_FALSE(parse_double("1.5abc", v));
  EXPECT_FALSE(parse_double("", v));
  EXPECT_FALSE(parse_double("0x10", v));
  long long i = 0;
  EXPECT_TRUE(parse_int("-12", i));
  EXPECT_EQ(i, -12);
  EXPECT_FALSE(parse_int("1.5", i));
  EXPECT_FALSE(parse_int("99999999999999999999999", i));
}

TEST(TextFile, RequireNumberNamesFileLineAndField) {
  try {
    require_double("abc", "t.swc", 4, "radius");
    FAIL();
  } catch (const arbormesh::core::InputError& e) {
    EXPECT_STREQ(e.what(), "t.swc:4: radius: expected a number, found 'abc'");
  }
}

TEST(TextFile, Latin1IsConvertedToUtf8) {
  const auto dir = arbormesh::test::scratch_dir("TextFileLatin1");
  const auto p = (dir / "latin1.txt").string();
  {
    std::ofstream out(p, std::ios::binary);
    out << "caf\xE9\n";  // Latin-1 e-acute
  }
  EXPECT_EQ(read_text_file(p), "caf\xC3\xA9\n");
  {
    std::ofstream out(p, std::ios::binary);
    out << "ok\n" << std::string(1, '\0') << "\n";
  }
  try {
    read_text_file(p);
    FAIL() << "a NUL byte must be rejected";
  } catch (const arbormesh::core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":2: binary data"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_text_file((dir / "missing.txt").string()), arbormesh::core::InputError);
}
