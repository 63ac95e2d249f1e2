// The shipped example's test-bed arm (scenarios/robots/iiwa14_payload.urdf) is the ground-truth
// arm of these tests: the iiwa 14 of the paper with masses, CoMs and inertias changed by up to
// 20 % and a 1.5 kg payload on the flange. Regenerate with SPACEHIL_WRITE_EXAMPLE_ARM=1.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "ground_truth.hpp"
#include "spacehil/io/urdf.hpp"
#include "spacehil/io/urdf_writer.hpp"

namespace spacehil {
namespace {

TEST(ShippedExample, TestbedArmIsTheGroundTruthArm) {
  const std::string path = std::string(SPACEHIL_TEST_DATA_DIR) + "/../../scenarios/robots/iiwa14_payload.urdf";
  const Arm truth = test::true_arm(builtin::iiwa14_paper());
  if (std::getenv("SPACEHIL_WRITE_EXAMPLE_ARM")) {
    io::UrdfWriteOptions o;
    o.robot_name = "iiwa14_payload";
    o.comments = {"The iiwa 14 of the paper (Table 1 kinematics, Stuerz 2017 dynamics) with masses, CoMs and",
                  "inertias changed by up to 20 % and a 1.5 kg payload on the flange: the virtual test-bed's",
                  "'true' arm of the identification example (scenarios/identification_example.sh) and of",
                  "tests/identification (true_arm(seed 5)). Not a real robot."};
    std::ofstream(path) << io::urdf_from_arm(truth, o);
  }
  const Arm a = io::arm_from_urdf_file(path, "base_link", truth.end_effectors[0].name);
  ASSERT_EQ(a.n, truth.n);
  for (int i = 0; i < a.n; ++i) {
    EXPECT_NEAR(a.links[i].inertia.mass, truth.links[i].inertia.mass, 1e-12);
    EXPECT_LT((a.links[i].inertia.com_F - truth.links[i].inertia.com_F).norm(), 1e-12);
    EXPECT_LT((a.links[i].inertia.I_com_F - truth.links[i].inertia.I_com_F).norm(), 1e-12);
    EXPECT_LT((a.links[i].p_parent_link - truth.links[i].p_parent_link).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace spacehil
