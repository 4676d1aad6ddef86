#include "control/config/sim_config.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

namespace krhr::config {
namespace {

using nlohmann::json;

constexpr const char* kAllowedKeys =
    "platform_mass_kg, platform_com_m, platform_inertia_kgm2, jaw_mass_kg, rotor_inertia_kgm2, "
    "link_inertia_kgm2, viscous_Nms, coulomb_Nm, coulomb_smoothing_rad_s, gravity_m_s2, "
    "substeps, drive_sync_latency_us, hand_max_force_N, hand_max_torque_Nm";

std::string shown(const json& v) {
  std::string s = v.dump();
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

[[noreturn]] void fail(std::string_view source, std::string_view key, const json& value,
                       std::string_view allowed) {
  std::ostringstream out;
  out << source << ": sim." << key << " = " << shown(value) << " is invalid: " << allowed;
  throw std::runtime_error(out.str());
}

enum class Bound { kAny, kNonNegative, kPositive };

bool within(double d, Bound bound) {
  switch (bound) {
    case Bound::kAny:
      return true;
    case Bound::kNonNegative:
      return d >= 0.0;
    case Bound::kPositive:
      return d > 0.0;
  }
  return false;
}

// Reads the keys of one `sim` object; a missing key leaves the default in place.
class SimReader {
 public:
  SimReader(const json& obj, std::string_view source) : obj_(obj), source_(source) {}

  void number(const char* key, Bound bound, std::string_view allowed, double& out) {
    if (const json* v = find(key)) out = checked(key, *v, *v, bound, allowed);
  }

  void triple(const char* key, Bound bound, std::string_view allowed, kin::Vector3d& out) {
    const json* v = find(key);
    if (v == nullptr) return;
    const std::string what = "expected an array of 3 numbers, each " + std::string(allowed);
    if (!v->is_array() || v->size() != 3) fail(source_, key, *v, what);
    for (std::size_t i = 0; i < 3; ++i) {
      out[static_cast<Eigen::Index>(i)] = checked(key, *v, (*v)[i], bound, what);
    }
  }

  void integer(const char* key, int min, int max, int& out) {
    const json* v = find(key);
    if (v == nullptr) return;
    const std::string allowed =
        "expected an integer in " + std::to_string(min) + ".." + std::to_string(max);
    if (!v->is_number_integer()) fail(source_, key, *v, allowed);
    const auto i = v->get<long long>();
    if (i < min || i > max) fail(source_, key, *v, allowed);
    out = static_cast<int>(i);
  }

  void reject_unknown() const {
    for (const auto& [key, value] : obj_.items()) {
      if (seen_.count(key) == 0) {
        fail(source_, key, value, std::string("unknown key (allowed: ") + kAllowedKeys + ")");
      }
    }
  }

 private:
  const json* find(const char* key) {
    seen_.insert(key);
    const auto it = obj_.find(key);
    return it == obj_.end() ? nullptr : &*it;
  }

  double checked(const char* key, const json& whole, const json& v, Bound bound,
                 std::string_view allowed) const {
    if (!v.is_number()) fail(source_, key, whole, allowed);
    const double d = v.get<double>();
    if (!std::isfinite(d) || !within(d, bound)) fail(source_, key, whole, allowed);
    return d;
  }

  const json& obj_;
  std::string_view source_;
  std::set<std::string> seen_;
};

}  // namespace

sim::RobotDynamicsParams parse_sim_section(const json& obj, std::string_view source) {
  if (!obj.is_object()) {
    throw std::runtime_error(std::string(source) + ": sim = " + shown(obj) +
                             " is invalid: expected an object");
  }
  sim::RobotDynamicsParams p;
  SimReader r(obj, source);
  r.number("platform_mass_kg", Bound::kNonNegative, "a mass >= 0 in kg", p.platform_mass_kg);
  r.triple("platform_com_m", Bound::kAny, "a finite number in metres", p.platform_com_m);
  r.triple("platform_inertia_kgm2", Bound::kPositive, "> 0 in kg m^2", p.platform_inertia_kgm2);
  r.number("jaw_mass_kg", Bound::kNonNegative, "a mass >= 0 in kg", p.jaw_mass_kg);
  r.number("rotor_inertia_kgm2", Bound::kPositive, "an inertia > 0 in kg m^2",
           p.rotor_inertia_kgm2);
  kin::Vector3d link(p.link_inertia_kgm2[0], p.link_inertia_kgm2[1], p.link_inertia_kgm2[2]);
  r.triple("link_inertia_kgm2", Bound::kPositive, "> 0 in kg m^2", link);
  p.link_inertia_kgm2 = {link[0], link[1], link[2]};
  r.number("viscous_Nms", Bound::kNonNegative, "a coefficient >= 0 in N m s/rad", p.viscous_Nms);
  r.number("coulomb_Nm", Bound::kNonNegative, "a torque >= 0 in N m", p.coulomb_Nm);
  r.number("coulomb_smoothing_rad_s", Bound::kPositive, "a joint speed > 0 in rad/s",
           p.coulomb_smoothing_rad_s);
  r.number("gravity_m_s2", Bound::kNonNegative, "an acceleration >= 0 in m/s^2", p.gravity_m_s2);
  r.integer("substeps", 1, 64, p.substeps);
  int latency_us = 0;
  r.integer("drive_sync_latency_us", 0, 10'000, latency_us);  // parse_sim_timing keeps it
  r.number("hand_max_force_N", Bound::kPositive, "a force > 0 in N", p.hand_max_force_N);
  r.number("hand_max_torque_Nm", Bound::kPositive, "a torque > 0 in N m", p.hand_max_torque_Nm);
  r.reject_unknown();

  // Principal moments of a rigid body satisfy the triangle inequality.
  const kin::Vector3d& I = p.platform_inertia_kgm2;
  if (I[0] > I[1] + I[2] || I[1] > I[0] + I[2] || I[2] > I[0] + I[1]) {
    fail(source, "platform_inertia_kgm2", sim_params_to_json(p)["platform_inertia_kgm2"],
         "principal moments must satisfy I_a <= I_b + I_c (a rigid body)");
  }
  return p;
}

sim::RobotDynamicsParams sim_params_from_document(const json& doc, std::string_view source) {
  if (!doc.is_object()) {
    throw std::runtime_error(std::string(source) + ": the document is not a JSON object");
  }
  const auto it = doc.find("sim");
  return it == doc.end() ? sim::RobotDynamicsParams{} : parse_sim_section(*it, source);
}

sim::SimBusTiming parse_sim_timing(const json& obj, std::string_view source) {
  (void)parse_sim_section(obj, source);  // the whole object is checked, unknown keys refused
  sim::SimBusTiming t;
  if (const auto it = obj.find("drive_sync_latency_us"); it != obj.end())
    t.drive_sync_latency = std::chrono::microseconds(it->get<int>());
  return t;
}

sim::SimBusTiming sim_timing_from_document(const json& doc, std::string_view source) {
  if (!doc.is_object()) {
    throw std::runtime_error(std::string(source) + ": the document is not a JSON object");
  }
  const auto it = doc.find("sim");
  return it == doc.end() ? sim::SimBusTiming{} : parse_sim_timing(*it, source);
}

json sim_params_to_json(const sim::RobotDynamicsParams& p) {
  const auto vec = [](const kin::Vector3d& v) { return json::array({v[0], v[1], v[2]}); };
  return json{
      {"platform_mass_kg", p.platform_mass_kg},
      {"platform_com_m", vec(p.platform_com_m)},
      {"platform_inertia_kgm2", vec(p.platform_inertia_kgm2)},
      {"jaw_mass_kg", p.jaw_mass_kg},
      {"rotor_inertia_kgm2", p.rotor_inertia_kgm2},
      {"link_inertia_kgm2",
       json::array({p.link_inertia_kgm2[0], p.link_inertia_kgm2[1], p.link_inertia_kgm2[2]})},
      {"viscous_Nms", p.viscous_Nms},
      {"coulomb_Nm", p.coulomb_Nm},
      {"coulomb_smoothing_rad_s", p.coulomb_smoothing_rad_s},
      {"gravity_m_s2", p.gravity_m_s2},
      {"substeps", p.substeps},
      {"hand_max_force_N", p.hand_max_force_N},
      {"hand_max_torque_Nm", p.hand_max_torque_Nm},
  };
}

}  // namespace krhr::config
