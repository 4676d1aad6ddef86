#include "control/kinematics/workspace.hpp"

#include "control/kinematics/kinematics_state.hpp"

namespace krhr::kin {

bool pose_valid(const Geometry& g, const Pose& pose, const Beta& beta) noexcept {
  KinematicsState state;
  const KinStatus st = solve_ik(g, pose, beta, state);
  return (st == KinStatus::kOk) && state.valid;
}

namespace {

// Exact quarter turns (no cos(pi/2) rounding).
Matrix3d quarter_turn(int axis, int sign) {
  Matrix3d Q = Matrix3d::Identity();
  const int a = (axis + 1) % 3;
  const int b = (axis + 2) % 3;
  Q(a, a) = 0.0;
  Q(b, b) = 0.0;
  Q(b, a) = sign;
  Q(a, b) = -sign;
  return Q;
}

}  // namespace

WorkspaceTable orientation_workspace(const Geometry& g, const WorkspaceGrid& grid) {
  WorkspaceTable table;
  table.orientations.push_back({"identity", Matrix3d::Identity()});
  const char* axes = "xyz";
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {+1, -1}) {
      table.orientations.push_back(
          {std::string(sign > 0 ? "+90" : "-90") + axes[axis], quarter_turn(axis, sign)});
    }
  }
  const Beta beta = beta_from_gripper(g, grid.opening_m, 0.0, g.beta_nom[2]);
  const int n = grid.points_per_axis;
  auto coordinate = [&](int axis, int k) {
    return n > 1 ? grid.min[axis] + (grid.max[axis] - grid.min[axis]) * k / (n - 1)
                 : grid.min[axis];
  };
  for (int ix = 0; ix < n; ++ix) {
    for (int iy = 0; iy < n; ++iy) {
      for (int iz = 0; iz < n; ++iz) {
        const Vector3d p(coordinate(0, ix), coordinate(1, iy), coordinate(2, iz));
        bool all = true;
        for (WorkspaceOrientation& o : table.orientations) {
          const bool ok = pose_valid(g, Pose{p, o.Q}, beta);
          o.valid_points += ok ? 1 : 0;
          all = all && ok;
        }
        table.all_valid_points += all ? 1 : 0;
        ++table.points;
      }
    }
  }
  for (WorkspaceOrientation& o : table.orientations) {
    o.fraction = table.points > 0 ? static_cast<double>(o.valid_points) / table.points : 0.0;
    o.valid_at_home = pose_valid(g, Pose{g.home_p, o.Q}, beta);
  }
  table.all_fraction =
      table.points > 0 ? static_cast<double>(table.all_valid_points) / table.points : 0.0;
  return table;
}

}  // namespace krhr::kin
