#include "control/config/robot_config.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace krhr::config {
namespace {

using nlohmann::json;

[[noreturn]] void fail(std::string_view source, std::string_view key, const std::string& value,
                       std::string_view allowed) {
  std::ostringstream out;
  out << source << ": geometry." << key << " = " << value << " is invalid: " << allowed;
  throw std::runtime_error(out.str());
}

std::string shown(const json& v) {
  std::string s = v.dump();
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

std::string shown(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

class GeometryReader {
 public:
  GeometryReader(const json& obj, std::string_view source) : obj_(obj), source_(source) {}

  const json& at(const char* key) {
    seen_.insert(key);
    const auto it = obj_.find(key);
    if (it == obj_.end()) fail(source_, key, "(missing)", "the key is required");
    return *it;
  }

  double number(const char* key, const json& v, std::string_view allowed) {
    if (!v.is_number())
      fail(source_, key, shown(v), std::string("expected a number; ") + std::string(allowed));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(source_, key, shown(v), "expected a finite number");
    return d;
  }

  double scalar(const char* key, std::string_view allowed) { return number(key, at(key), allowed); }

  double positive(const char* key) {
    const double d = scalar(key, "a length > 0 in metres");
    if (!(d > 0.0)) fail(source_, key, shown(d), "must be > 0 (metres)");
    return d;
  }

  double sign(const char* key) {
    const double d = scalar(key, "a sign in {-1, +1}");
    if (d != 1.0 && d != -1.0) fail(source_, key, shown(d), "must be -1 or +1");
    return d;
  }

  double fraction(const char* key) {
    const double d = scalar(key, "a threshold in [0, 1]");
    if (!(d >= 0.0 && d <= 1.0)) fail(source_, key, shown(d), "must be in [0, 1]");
    return d;
  }

  std::array<double, 3> triple(const char* key, std::string_view allowed) {
    const json& v = at(key);
    if (!v.is_array() || v.size() != 3) {
      fail(source_, key, shown(v),
           std::string("expected an array of 3 numbers (") + std::string(allowed) + ")");
    }
    std::array<double, 3> out{};
    for (std::size_t i = 0; i < 3; ++i)
      out[i] = number(key, v[i], allowed);
    return out;
  }

  kin::Range range(const char* key) {
    const json& v = at(key);
    if (!v.is_array() || v.size() != 2) {
      fail(source_, key, shown(v), "expected [min, max] in radians with min < max");
    }
    const kin::Range r{number(key, v[0], "radians"), number(key, v[1], "radians")};
    if (!(r.min < r.max)) fail(source_, key, shown(v), "expected [min, max] with min < max");
    return r;
  }

  void reject_unknown() {
    for (const auto& [key, value] : obj_.items()) {
      if (seen_.count(key) == 0) {
        fail(source_, key, shown(value),
             "unknown key (allowed: alpha, psi, R_p, l1..l7, kappa_E, kappa_F, sigma_G, beta_nom, "
             "beta_swing, grip_rho, grip_g0, grip_min, grip_max, L_char, lim_th1, lim_th2, "
             "lim_th3, lim_rel, thr_leg_I1, thr_leg_I23, thr_leg_II, thr_plat_II, home_p)");
      }
    }
  }

  std::string_view source() const { return source_; }

 private:
  const json& obj_;
  std::string_view source_;
  std::set<std::string> seen_;
};

json range_json(const kin::Range& r) {
  return json::array({r.min, r.max});
}

}  // namespace

kin::Geometry parse_geometry(const json& obj, std::string_view source) {
  if (!obj.is_object()) {
    throw std::runtime_error(std::string(source) + ": geometry = " + shown(obj) +
                             " is invalid: expected an object");
  }
  GeometryReader in(obj, source);
  kin::Geometry g;
  g.alpha = in.triple("alpha", "radians");
  g.psi = in.triple("psi", "radians");
  g.R_p = in.positive("R_p");
  g.l1 = in.positive("l1");
  g.l2 = in.positive("l2");
  g.l3 = in.positive("l3");
  g.l4 = in.positive("l4");
  g.l5 = in.positive("l5");
  g.l6 = in.positive("l6");
  g.l7 = in.positive("l7");
  g.kappa_E = in.sign("kappa_E");
  g.kappa_F = in.sign("kappa_F");
  g.sigma_G = in.sign("sigma_G");
  g.beta_nom = in.triple("beta_nom", "radians");
  g.beta_swing = in.scalar("beta_swing", "radians > 0");
  if (!(g.beta_swing > 0.0))
    fail(source, "beta_swing", shown(g.beta_swing), "must be > 0 (radians)");
  g.grip_rho = in.positive("grip_rho");
  g.grip_g0 = in.scalar("grip_g0", "metres");
  g.grip_min = in.scalar("grip_min", "metres >= 0");
  g.grip_max = in.scalar("grip_max", "metres > grip_min");
  if (!(g.grip_min >= 0.0)) fail(source, "grip_min", shown(g.grip_min), "must be >= 0 (metres)");
  if (!(g.grip_max > g.grip_min)) {
    fail(source, "grip_max", shown(g.grip_max), "must be > grip_min = " + shown(g.grip_min));
  }
  if (!(g.grip_g0 >= g.grip_min && g.grip_g0 <= g.grip_max)) {
    fail(source, "grip_g0", shown(g.grip_g0), "must be in [grip_min, grip_max]");
  }
  g.L_char = in.positive("L_char");
  g.lim_th1 = in.range("lim_th1");
  g.lim_th2 = in.range("lim_th2");
  g.lim_th3 = in.range("lim_th3");
  g.lim_rel = in.range("lim_rel");
  g.thr_leg_I1 = in.fraction("thr_leg_I1");
  g.thr_leg_I23 = in.fraction("thr_leg_I23");
  g.thr_leg_II = in.fraction("thr_leg_II");
  g.thr_plat_II = in.fraction("thr_plat_II");
  const std::array<double, 3> home = in.triple("home_p", "metres");
  g.home_p = kin::Vector3d(home[0], home[1], home[2]);
  in.reject_unknown();

  // The S centres can never be collinear (and eq. 17 never flips) only if l4 < 0.75 R_p.
  if (!(g.l4 < 0.75 * g.R_p)) {
    fail(source, "l4", shown(g.l4), "must be < 0.75 R_p = " + shown(0.75 * g.R_p));
  }
  kin::derive_constants(g);
  return g;
}

json geometry_to_json(const kin::Geometry& g) {
  json j;
  j["alpha"] = g.alpha;
  j["psi"] = g.psi;
  j["R_p"] = g.R_p;
  j["l1"] = g.l1;
  j["l2"] = g.l2;
  j["l3"] = g.l3;
  j["l4"] = g.l4;
  j["l5"] = g.l5;
  j["l6"] = g.l6;
  j["l7"] = g.l7;
  j["kappa_E"] = g.kappa_E;
  j["kappa_F"] = g.kappa_F;
  j["sigma_G"] = g.sigma_G;
  j["beta_nom"] = g.beta_nom;
  j["beta_swing"] = g.beta_swing;
  j["grip_rho"] = g.grip_rho;
  j["grip_g0"] = g.grip_g0;
  j["grip_min"] = g.grip_min;
  j["grip_max"] = g.grip_max;
  j["L_char"] = g.L_char;
  j["lim_th1"] = range_json(g.lim_th1);
  j["lim_th2"] = range_json(g.lim_th2);
  j["lim_th3"] = range_json(g.lim_th3);
  j["lim_rel"] = range_json(g.lim_rel);
  j["thr_leg_I1"] = g.thr_leg_I1;
  j["thr_leg_I23"] = g.thr_leg_I23;
  j["thr_leg_II"] = g.thr_leg_II;
  j["thr_plat_II"] = g.thr_plat_II;
  j["home_p"] = {g.home_p.x(), g.home_p.y(), g.home_p.z()};
  return j;
}

namespace {

// Deepest nesting of arrays and objects below `doc` (1 for a flat object), walked without
// recursion and stopping past `cap`.
int nesting_depth(const json& doc, int cap) {
  int deepest = 0;
  std::vector<std::pair<const json*, int>> stack{{&doc, 1}};
  while (!stack.empty()) {
    const auto [node, depth] = stack.back();
    stack.pop_back();
    if (!node->is_structured()) continue;
    deepest = std::max(deepest, depth);
    if (deepest > cap) return deepest;
    for (const json& child : *node)
      stack.emplace_back(&child, depth + 1);
  }
  return deepest;
}

[[noreturn]] void too_deep(std::string_view source) {
  throw std::runtime_error(std::string(source) + ": arrays and objects nested more than " +
                           std::to_string(kMaxConfigDepth) +
                           " deep; a robot configuration needs at most 4 levels");
}

}  // namespace

RobotConfig parse_robot_config(const json& doc, std::string_view source) {
  if (!doc.is_object()) {
    throw std::runtime_error(std::string(source) + ": expected a JSON object at the top level");
  }
  if (nesting_depth(doc, kMaxConfigDepth) > kMaxConfigDepth) too_deep(source);
  for (const auto& [key, value] : doc.items()) {
    if (std::find(kConfigSections.begin(), kConfigSections.end(), key) == kConfigSections.end()) {
      std::string allowed;
      for (const std::string_view name : kConfigSections)
        allowed.append(allowed.empty() ? "" : ", ").append(name);
      throw std::runtime_error(std::string(source) + ": unknown section '" + key +
                               "' (allowed: " + allowed + ")");
    }
  }
  const auto it = doc.find("geometry");
  if (it == doc.end()) {
    throw std::runtime_error(std::string(source) +
                             ": the object 'geometry' is missing (it is required)");
  }
  RobotConfig config;
  config.geometry = parse_geometry(*it, source);
  config.raw = doc;
  return config;
}

RobotConfig load_robot_config(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open the robot configuration");
  json doc;
  // The depth is checked while parsing, so a document nested a million deep is refused before
  // anything (printing it, copying it) recurses into it.
  const std::string source = path.string();
  const json::parser_callback_t depth_guard = [&source](int depth, json::parse_event_t event,
                                                        json&) {
    if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
        depth >= kMaxConfigDepth) {
      too_deep(source);
    }
    return true;
  };
  try {
    doc = json::parse(in, depth_guard);
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for a number beyond a double (1e400).
    throw std::runtime_error(source + ": not valid JSON: " + e.what());
  }
  return parse_robot_config(doc, source);
}

}  // namespace krhr::config
