#include <gtest/gtest.h>

#include "spacehil/model/builtin.hpp"

TEST(Builtin, PaperSystemValidates) {
  const auto m = spacehil::builtin::paper_system();
  EXPECT_EQ(m.arm.n, 7);
}
