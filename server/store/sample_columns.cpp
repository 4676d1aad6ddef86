#include "server/store/sample_columns.hpp"

#include "server/store/statement.hpp"
#include "server/store/store_error.hpp"

namespace krhr::store {

namespace {
// Visits the value fields of a (const or mutable) sample in kValueColumns order.
template <typename SampleT, typename F>
void visit_values(SampleT& s, F&& f) {
  for (auto& v : s.theta_rad)
    f(v);
  for (auto& v : s.theta_dot_rad_s)
    f(v);
  for (auto& v : s.torque_Nm)
    f(v);
  for (auto& v : s.p_m)
    f(v);
  for (auto& v : s.quat_wxyz)
    f(v);
  f(s.gripper_opening_m);
  f(s.gripper_offset_m);
  for (auto& v : s.beta_rad)
    f(v);
  f(s.platform_inv_cond);
  f(s.platform_sigma_min);
  for (auto& leg : s.leg_margins) {
    f(leg.I1);
    f(leg.I2);
    f(leg.I3);
    f(leg.II);
  }
  f(s.latency_us);
  f(s.compute_us);
}
}  // namespace

SampleValues sample_values(const rt::Sample& sample) noexcept {
  SampleValues values{};
  std::size_t i = 0;
  visit_values(sample, [&](double v) { values[i++] = v; });
  return values;
}

void set_sample_values(rt::Sample& sample, const SampleValues& values) noexcept {
  std::size_t i = 0;
  visit_values(sample, [&](double& v) { v = values[i++]; });
}

std::string sample_select_list() {
  std::string list = "t, seq, mode";
  for (std::string_view column : kValueColumns)
    list.append(", ").append(column);
  return list;
}

std::string sample_insert_sql(std::string_view table, std::string_view owner_column) {
  std::string sql = "INSERT INTO ";
  sql.append(table).append(" (").append(owner_column).append(", ").append(sample_select_list());
  sql.append(") VALUES (?");
  for (std::size_t i = 0; i < 3 + kValueColumns.size(); ++i)
    sql.append(", ?");
  return sql.append(")");
}

void bind_sample(Statement& statement, int first_parameter, const rt::Sample& sample) {
  int p = first_parameter;
  statement.bind(p++, sample.t_s);
  statement.bind(p++, static_cast<std::int64_t>(sample.seq));
  statement.bind_static(p++, controller::to_string(sample.mode));
  visit_values(sample, [&](double v) { statement.bind(p++, v); });
}

rt::Sample read_sample(const Statement& statement, int first_column) {
  rt::Sample sample;
  int c = first_column;
  sample.t_s = statement.column_double(c++);
  sample.seq = static_cast<std::uint64_t>(statement.column_int64(c++));
  const std::string mode = statement.column_text(c++);
  const auto parsed = controller::mode_from_string(mode);
  if (!parsed) throw StoreError("unknown mode '" + mode + "' in a stored sample");
  sample.mode = *parsed;
  visit_values(sample, [&](double& v) { v = statement.column_double(c++); });
  return sample;
}

}  // namespace krhr::store
