#pragma once

#include <string>
#include <vector>

#include "control/kinematics/geometry.hpp"
#include "control/kinematics/kin_status.hpp"
#include "control/kinematics/types.hpp"

namespace krhr::kin {

// IK + validity of one pose (GEOMETRY.md section 8). Allocation-free.
[[nodiscard]] bool pose_valid(const Geometry& g, const Pose& pose, const Beta& beta) noexcept;

// The orientation-workspace evaluation of GEOMETRY.md section 7.
struct WorkspaceGrid {
  Vector3d min = Vector3d(-0.08, -0.08, 0.17);
  Vector3d max = Vector3d(0.08, 0.08, 0.33);
  int points_per_axis = 9;  // 9 x 9 x 9, 2 cm step
  double opening_m = 0.04;  // gripper opening (offset 0, beta_3 = beta_nom_3)
};

struct WorkspaceOrientation {
  std::string name;  // "identity", "+90x", "-90x", "+90y", "-90y", "+90z", "-90z"
  Matrix3d Q = Matrix3d::Identity();
  int valid_points = 0;
  double fraction = 0;         // valid_points / points
  bool valid_at_home = false;  // at geometry.home_p
};

struct WorkspaceTable {
  int points = 0;                                  // grid points evaluated
  std::vector<WorkspaceOrientation> orientations;  // identity, then +/-90 about x, y, z
  int all_valid_points = 0;                        // points where all orientations are valid
  double all_fraction = 0;
};

[[nodiscard]] WorkspaceTable orientation_workspace(const Geometry& g,
                                                   const WorkspaceGrid& grid = {});

}  // namespace krhr::kin
