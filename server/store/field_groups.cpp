#include "server/store/field_groups.hpp"

#include <algorithm>

#include "server/store/store_error.hpp"

namespace krhr::store {

namespace {
constexpr FieldColumn kP[] = {{"p_x", "m"}, {"p_y", "m"}, {"p_z", "m"}};
constexpr FieldColumn kQ[] = {{"q_w", "1"}, {"q_x", "1"}, {"q_y", "1"}, {"q_z", "1"}};
constexpr FieldColumn kTheta[] = {{"theta_1", "rad"}, {"theta_2", "rad"}, {"theta_3", "rad"},
                                  {"theta_4", "rad"}, {"theta_5", "rad"}, {"theta_6", "rad"},
                                  {"theta_7", "rad"}, {"theta_8", "rad"}, {"theta_9", "rad"}};
constexpr FieldColumn kThetaDot[] = {
    {"theta_dot_1", "rad/s"}, {"theta_dot_2", "rad/s"}, {"theta_dot_3", "rad/s"},
    {"theta_dot_4", "rad/s"}, {"theta_dot_5", "rad/s"}, {"theta_dot_6", "rad/s"},
    {"theta_dot_7", "rad/s"}, {"theta_dot_8", "rad/s"}, {"theta_dot_9", "rad/s"}};
constexpr FieldColumn kTorque[] = {{"torque_1", "N m"}, {"torque_2", "N m"}, {"torque_3", "N m"},
                                   {"torque_4", "N m"}, {"torque_5", "N m"}, {"torque_6", "N m"},
                                   {"torque_7", "N m"}, {"torque_8", "N m"}, {"torque_9", "N m"}};
constexpr FieldColumn kGripper[] = {{"gripper_opening", "m"}, {"gripper_offset", "m"}};
constexpr FieldColumn kBeta[] = {{"beta_1", "rad"}, {"beta_2", "rad"}, {"beta_3", "rad"}};
constexpr FieldColumn kMargins[] = {{"platform_inv_cond", "1"}, {"platform_sigma_min", "1"},
                                    {"leg1_I1", "1"},           {"leg1_I2", "1"},
                                    {"leg1_I3", "1"},           {"leg1_II", "1"},
                                    {"leg2_I1", "1"},           {"leg2_I2", "1"},
                                    {"leg2_I3", "1"},           {"leg2_II", "1"},
                                    {"leg3_I1", "1"},           {"leg3_I2", "1"},
                                    {"leg3_I3", "1"},           {"leg3_II", "1"}};
constexpr FieldColumn kTiming[] = {{"latency_us", "us"}, {"compute_us", "us"}};
constexpr FieldColumn kMode[] = {{"mode", ""}};

constexpr FieldGroup kGroups[] = {{"p", kP},           {"q", kQ},
                                  {"theta", kTheta},   {"theta_dot", kThetaDot},
                                  {"torque", kTorque}, {"gripper", kGripper},
                                  {"beta", kBeta},     {"margins", kMargins},
                                  {"timing", kTiming}, {"mode", kMode, true}};

std::string allowed_names() {
  std::string list;
  for (const FieldGroup& g : kGroups)
    list.append(list.empty() ? "" : ", ").append(g.name);
  return list;
}
}  // namespace

std::span<const FieldGroup> field_groups() noexcept {
  return kGroups;
}

std::vector<const FieldGroup*> resolve_field_groups(std::span<const std::string> names) {
  std::vector<const FieldGroup*> groups;
  if (names.empty()) {
    for (const FieldGroup& g : kGroups)
      groups.push_back(&g);
    return groups;
  }
  for (const std::string& name : names) {
    const auto* found = std::find_if(std::begin(kGroups), std::end(kGroups),
                                     [&](const FieldGroup& g) { return g.name == name; });
    if (found == std::end(kGroups)) {
      throw BadRequestError("unknown field '" + name + "'; allowed: " + allowed_names());
    }
    if (std::find(groups.begin(), groups.end(), found) == groups.end()) groups.push_back(found);
  }
  return groups;
}

std::vector<const FieldColumn*> resolve_columns(std::span<const std::string> names) {
  std::vector<const FieldColumn*> columns;
  const auto add = [&](const FieldColumn* c) {
    if (std::find(columns.begin(), columns.end(), c) == columns.end()) columns.push_back(c);
  };
  if (names.empty()) {
    for (const FieldGroup& g : kGroups)
      for (const FieldColumn& c : g.columns)
        add(&c);
    return columns;
  }
  for (const std::string& name : names) {
    const auto* group = std::find_if(std::begin(kGroups), std::end(kGroups),
                                     [&](const FieldGroup& g) { return g.name == name; });
    if (group != std::end(kGroups)) {
      for (const FieldColumn& c : group->columns)
        add(&c);
      continue;
    }
    const FieldColumn* column = nullptr;
    for (const FieldGroup& g : kGroups) {
      for (const FieldColumn& c : g.columns) {
        if (c.name == name) column = &c;
      }
    }
    if (column == nullptr) {
      throw BadRequestError("unknown field '" + name + "'; allowed: the groups " + allowed_names() +
                            ", or one of their columns (e.g. theta_4, leg2_I3)");
    }
    add(column);
  }
  return columns;
}

std::string column_label(const FieldColumn& column) {
  std::string label(column.name);
  if (!column.unit.empty()) label.append(" [").append(column.unit).append("]");
  return label;
}

}  // namespace krhr::store
