#include "arbormesh/core/error.h"

#include <gtest/gtest.h>

#include "arbormesh/core/log.h"

using namespace arbormesh::core;

TEST(Error, InputErrorNamesFileAndLine) {
  const InputError e("tree.mtg", 17, "negative radius -2 at node E3");
  EXPECT_STREQ(e.what(), "tree.mtg:17: negative radius -2 at node E3");
  EXPECT_EQ(e.file, "tree.mtg");
  EXPECT_EQ(e.line, 17);
}

TEST(Error, InputErrorWithoutLine) {
  EXPECT_STREQ(InputError("tree.mtg", 0, "no coordinates").what(), "tree.mtg: no coordinates");
  EXPECT_STREQ(InputError("", 0, "bad option").what(), "bad option");
}

TEST(Error, AssertThrowsLogicErrorWithLocation) {
  try {
    AM_ASSERT(1 + 1 == 3, "arithmetic broke");
    FAIL() << "AM_ASSERT did not throw";
  } catch (const LogicError& e) {
    EXPECT_NE(std::string(e.what()).find("error_test.cpp"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("arithmetic broke"), std::string::npos);
  }
}

TEST(Log, SinkReceivesMessagesAtOrAboveLevel) {
  std::vector<std::string> got;
  set_log_sink([&](LogLevel, const std::string& tag, const std::string& m) { got.push_back(tag + ":" + m); });
  set_log_level(LogLevel::warning);
  log_info("t", "hidden");
  log_warning("t", "shown");
  set_log_level(LogLevel::debug);
  log_debug("t", "debug shown");
  set_log_sink(nullptr);
  log_warning("t", "no sink, no crash");
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], "t:shown");
  EXPECT_EQ(got[1], "t:debug shown");
  set_log_level(LogLevel::warning);
}

TEST(NodeList, ShowsTheFirstIdsThenAnEllipsis) {
  EXPECT_EQ(arbormesh::core::node_list({}, 6), "");
  EXPECT_EQ(arbormesh::core::node_list({3, 4, 5}, 6), " 3 4 5");
  EXPECT_EQ(arbormesh::core::node_list({1, 2, 3, 4}, 3), " 1 2 3 ...");
}
