#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "control/rt/sample.hpp"

namespace krhr::store {

class Statement;

// The columns of the `samples` and `black_box_samples` tables after the owner id: `t`, `seq`,
// `mode`, then the value columns below, in table order. This list, the migrations and
// rt::Sample must agree (tests check the first two against each other).
// clang-format off
inline constexpr std::array<std::string_view, 55> kValueColumns = {
    "theta_1", "theta_2", "theta_3", "theta_4", "theta_5", "theta_6", "theta_7", "theta_8",
    "theta_9",
    "theta_dot_1", "theta_dot_2", "theta_dot_3", "theta_dot_4", "theta_dot_5", "theta_dot_6",
    "theta_dot_7", "theta_dot_8", "theta_dot_9",
    "torque_1", "torque_2", "torque_3", "torque_4", "torque_5", "torque_6", "torque_7",
    "torque_8", "torque_9",
    "p_x", "p_y", "p_z",
    "q_w", "q_x", "q_y", "q_z",
    "gripper_opening", "gripper_offset",
    "beta_1", "beta_2", "beta_3",
    "platform_inv_cond", "platform_sigma_min",
    "leg1_I1", "leg1_I2", "leg1_I3", "leg1_II",
    "leg2_I1", "leg2_I2", "leg2_I3", "leg2_II",
    "leg3_I1", "leg3_I2", "leg3_I3", "leg3_II",
    "latency_us", "compute_us"};
// clang-format on

using SampleValues = std::array<double, kValueColumns.size()>;

// The values of a sample in kValueColumns order, and back.
[[nodiscard]] SampleValues sample_values(const rt::Sample& sample) noexcept;
void set_sample_values(rt::Sample& sample, const SampleValues& values) noexcept;

// "INSERT INTO <table> (<owner_column>, t, seq, mode, theta_1, ...) VALUES (?, ...)".
[[nodiscard]] std::string sample_insert_sql(std::string_view table, std::string_view owner_column);
// "t, seq, mode, theta_1, ..." for SELECTs that read_sample() decodes.
[[nodiscard]] std::string sample_select_list();

// Binds t, seq, mode and the values as parameters first_parameter, first_parameter + 1, ...
void bind_sample(Statement& statement, int first_parameter, const rt::Sample& sample);
// Decodes the columns of sample_select_list() starting at first_column.
[[nodiscard]] rt::Sample read_sample(const Statement& statement, int first_column);

}  // namespace krhr::store
