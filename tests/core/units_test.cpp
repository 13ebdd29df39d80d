#include "arbormesh/core/units.h"

#include <gtest/gtest.h>

#include "arbormesh/core/error.h"

using namespace arbormesh::core;

TEST(Units, KnownUnits) {
  EXPECT_DOUBLE_EQ(*metres_per_unit("mm"), 0.001);
  EXPECT_DOUBLE_EQ(*metres_per_unit("CM"), 0.01);
  EXPECT_DOUBLE_EQ(*metres_per_unit("metres"), 1.0);
  EXPECT_DOUBLE_EQ(*metres_per_unit("in"), 0.0254);
  EXPECT_FALSE(metres_per_unit("furlong").has_value());
}

TEST(Units, ConversionFactor) {
  EXPECT_DOUBLE_EQ(unit_conversion_factor("mm", "cm"), 0.1);
  EXPECT_DOUBLE_EQ(unit_conversion_factor("m", "mm"), 1000.0);
  EXPECT_DOUBLE_EQ(unit_conversion_factor("", "mm"), 1.0);
  EXPECT_THROW(unit_conversion_factor("parsec", "m"), InputError);
}
