#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace krhr::store {

// A column of the samples table as the review API and the CSV export name it.
struct FieldColumn {
  std::string_view name;  // the SQL column
  std::string_view unit;  // "m", "rad", "N m", "1" for dimensionless, "" for text
};

// A named group of sample columns that a query selects as one: `p` is p_x, p_y, p_z.
struct FieldGroup {
  std::string_view name;
  std::span<const FieldColumn> columns;
  bool is_text = false;  // `mode`: text, not numbers
};

// The time column every query returns first.
inline constexpr FieldColumn kTimeColumn{"t", "s"};

// Every group, in the order of the table: p, q, theta, theta_dot, torque, gripper, beta,
// margins, timing, mode.
[[nodiscard]] std::span<const FieldGroup> field_groups() noexcept;

// The groups named, in the order given, duplicates dropped; no names = every group.
// An unknown name is a BadRequestError naming it and listing the allowed ones.
[[nodiscard]] std::vector<const FieldGroup*> resolve_field_groups(
    std::span<const std::string> names);

// The columns named, each name a group (all its columns) or a single column of a group
// ("theta_4"), in the order given, duplicates dropped; no names = every column of every group.
// An unknown name is a BadRequestError naming it and listing the allowed ones.
[[nodiscard]] std::vector<const FieldColumn*> resolve_columns(std::span<const std::string> names);

// "p_x [m]"; a text column is just its name.
[[nodiscard]] std::string column_label(const FieldColumn& column);

}  // namespace krhr::store
