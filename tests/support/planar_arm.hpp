#pragma once
// A 3-link planar arm with a closed-form answer, as a URDF and as a DH table: joints about z,
// link k of length kPlanar3Length[k] along its x axis (the last one ends at the end effector),
// mass kPlanar3Mass[k] at its middle, inertia about z m l^2 / 12 + kPlanar3ExtraIzz.
#include <string>

namespace spacehil::test {

inline constexpr double kPlanar3Length[3] = {0.5, 0.4, 0.3};
inline constexpr double kPlanar3Mass[3] = {3, 2, 1};
inline constexpr double kPlanar3ExtraIzz = 0.001;

// Shortest decimal text that reads back as the same double.
std::string exact(double x);
// The URDF (base link "base", tip link "ee", robot "planar3").
std::string planar3_urdf();
// A scenario with the same arm as a standard DH table (robot "planar3_dh"), theta = 10, 20, 30
// deg, on the ideal test-bed.
std::string planar3_dh_scenario();
// The same scenario with the arm from `urdf_path` (relative to the scenario's folder).
std::string planar3_urdf_scenario(const std::string& urdf_path);

}  // namespace spacehil::test
