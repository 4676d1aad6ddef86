// `krhr kin`: the kinematics as a JSON Lines filter (one request per line on stdin, one reply
// per line on stdout), for checking the model against an outside reference and for scripting.
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "control/config/robot_config.hpp"
#include "control/kinematics/kinematics_state.hpp"
#include "control/kinematics/platform_kinematics.hpp"
#include "server/app/commands.hpp"

namespace krhr::app {
namespace {

using json = nlohmann::ordered_json;  // replies keep "ok" first

constexpr const char* kKinUsage =
    "usage: krhr kin --config FILE\n"
    "\n"
    "Reads JSON Lines requests on stdin and writes one JSON reply per line on stdout:\n"
    "  {\"op\":\"ik\",\"p\":[x,y,z],\"Q\":[[..],[..],[..]],\"beta\":[b1,b2,b3]}\n"
    "      (or \"gripper_opening\":g, optional \"gripper_offset\":o, \"beta3\":b instead of beta)\n"
    "  {\"op\":\"fk\",\"theta\":[9 values],\"seed\":{\"p\":[3],\"Q\":3x3}}   (seed optional)\n"
    "  {\"op\":\"ik_velocity\",\"p\":..,\"Q\":..,\"beta\":..,\"t\":[6],\"beta_dot\":[3]}\n"
    "Metres, radians, seconds; matrices are row-major nested lists. A failed request is\n"
    "answered with {\"ok\":false,\"error\":...} and the next line is processed.\n"
    "\n"
    "options:\n"
    "  --config FILE   robot configuration (e.g. config/robot.json)\n"
    "  --help          this text\n";

// A request error: the message becomes the "error" of the reply.
struct RequestError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

double number_at(const json& v, const std::string& name) {
  if (!v.is_number()) {
    throw RequestError("field '" + name + "' must be a finite number, got " + v.dump());
  }
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw RequestError("field '" + name + "' must be a finite number");
  return d;
}

const json& field(const json& obj, const char* name) {
  const auto it = obj.find(name);
  if (it == obj.end()) throw RequestError(std::string("missing field '") + name + "'");
  return *it;
}

template <int N>
Eigen::Matrix<double, N, 1> vector_at(const json& v, const std::string& name) {
  if (!v.is_array() || v.size() != static_cast<std::size_t>(N)) {
    throw RequestError("field '" + name + "' must be an array of " + std::to_string(N) +
                       " numbers, got " + v.dump());
  }
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) {
    out[i] = number_at(v[i], name + "[" + std::to_string(i) + "]");
  }
  return out;
}

template <int N>
Eigen::Matrix<double, N, 1> vector_field(const json& obj, const char* name) {
  return vector_at<N>(field(obj, name), name);
}

kin::Matrix3d matrix3_field(const json& obj, const char* name) {
  const json& v = field(obj, name);
  if (!v.is_array() || v.size() != 3) {
    throw RequestError(std::string("field '") + name +
                       "' must be a 3x3 matrix (3 rows of 3 numbers), got " + v.dump());
  }
  kin::Matrix3d Q;
  for (int r = 0; r < 3; ++r) {
    Q.row(r) = vector_at<3>(v[r], std::string(name) + "[" + std::to_string(r) + "]").transpose();
  }
  return Q;
}

json to_json(const kin::Vector3d& v) {
  return json::array({v[0], v[1], v[2]});
}

template <typename Derived>
json to_json(const Eigen::MatrixBase<Derived>& m) {
  if (m.cols() == 1) {
    json out = json::array();
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      out.push_back(m(i, 0));
    return out;
  }
  json out = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      row.push_back(m(r, c));
    out.push_back(std::move(row));
  }
  return out;
}

[[noreturn]] void kin_failure(kin::KinStatus status) {
  throw RequestError(std::string(kin::to_string(status)));
}

kin::Pose pose_fields(const json& req) {
  return kin::Pose{vector_field<3>(req, "p"), matrix3_field(req, "Q")};
}

// beta, or the gripper form (gripper_opening [, gripper_offset] [, beta3]).
kin::Beta beta_fields(const kin::Geometry& g, const json& req) {
  const bool has_beta = req.contains("beta");
  const bool has_gripper = req.contains("gripper_opening");
  if (has_beta && has_gripper) {
    throw RequestError("give either 'beta' or 'gripper_opening', not both");
  }
  if (has_beta) return vector_field<3>(req, "beta");
  if (!has_gripper) throw RequestError("missing field 'beta' (or 'gripper_opening')");
  const double opening = number_at(req["gripper_opening"], "gripper_opening");
  const double offset =
      req.contains("gripper_offset") ? number_at(req["gripper_offset"], "gripper_offset") : 0.0;
  const double beta3 = req.contains("beta3") ? number_at(req["beta3"], "beta3") : g.beta_nom[2];
  return kin::beta_from_gripper(g, opening, offset, beta3);
}

json margins_json(const kin::LegMargins& m) {
  return {{"I1", m.I1}, {"I2", m.I2}, {"I3", m.I3}, {"I", m.I}, {"II", m.II}};
}

json leg_json(const kin::LegState& leg) {
  return {{"theta", to_json(leg.theta)},
          {"r", to_json(leg.r)},
          {"O", to_json(leg.O)},
          {"E", to_json(leg.E)},
          {"F", to_json(leg.F)},
          {"G", to_json(leg.G)},
          {"e1", to_json(leg.e1)},
          {"e2", to_json(leg.e2)},
          {"J_leg", to_json(leg.J)},
          {"W_leg", to_json(leg.W)},
          {"M_leg", to_json(leg.M)},
          {"margins", margins_json(leg.margins)},
          {"branch",
           {{"eta_positive", leg.branch.eta_positive},
            {"sE", leg.branch.sE},
            {"sF", leg.branch.sF},
            {"sG", leg.branch.sG}}},
          {"branch_ok", leg.branch.ok},
          {"limits_ok", leg.limits_ok}};
}

json platform_margin_json(const kin::PlatformMargin& m) {
  return {{"inv_cond", m.inv_cond}, {"sigma_min", m.sigma_min}, {"sigma_max", m.sigma_max}};
}

// A status that still leaves the positions meaningful (velocity maps undefined).
bool singular_only(kin::KinStatus st) {
  return st == kin::KinStatus::kLegSingular || st == kin::KinStatus::kPlatformSingular;
}

json op_ik(const kin::Geometry& g, const json& req, kin::KinematicsState& s) {
  const kin::Pose pose = pose_fields(req);
  const kin::Beta beta = beta_fields(g, req);
  const kin::KinStatus st = kin::solve_ik(g, pose, beta, s);
  if (st != kin::KinStatus::kOk && !singular_only(st)) kin_failure(st);
  json legs = json::array();
  for (const kin::LegState& leg : s.legs)
    legs.push_back(leg_json(leg));
  json out = {{"ok", true},
              {"theta", to_json(s.theta)},
              {"legs", std::move(legs)},
              {"beta", to_json(s.beta)},
              {"gripper_opening", s.gripper.opening_m},
              {"gripper_offset", s.gripper.offset_m},
              {"platform_margin", platform_margin_json(s.platform_margin)},
              {"J", to_json(s.J)},
              {"J_normalized", to_json(s.J_n)},
              {"K", to_json(s.K)},
              {"forward_velocity_map", to_json(s.forward_velocity_map)},
              {"valid", s.valid}};
  if (st != kin::KinStatus::kOk) {
    out["forward_velocity_map"] = nullptr;
    out["warning"] = std::string(kin::to_string(st));
  }
  return out;
}

json op_fk(const kin::Geometry& g, const json& req, kin::KinematicsState& s) {
  const kin::Theta theta = vector_field<9>(req, "theta");
  s.tracking = false;
  if (req.contains("seed") && !req["seed"].is_null()) {
    const json& seed = req["seed"];
    if (!seed.is_object()) throw RequestError("field 'seed' must be an object {p, Q}");
    s.pose = kin::Pose{vector_at<3>(field(seed, "p"), "seed.p"), matrix3_field(seed, "Q")};
    s.tracking = true;
  }
  const kin::KinStatus st = kin::update_from_joints(g, theta, s);
  if (st != kin::KinStatus::kOk && !singular_only(st)) kin_failure(st);
  json legs = json::array();
  for (const kin::LegState& leg : s.legs)
    legs.push_back(leg_json(leg));
  return {{"ok", true},
          {"p", to_json(s.pose.p)},
          {"Q", to_json(s.pose.Q)},
          {"quat_wxyz", to_json(kin::quat_wxyz(s.pose.Q))},
          {"beta", to_json(s.beta)},
          {"gripper_opening", s.gripper.opening_m},
          {"gripper_offset", s.gripper.offset_m},
          {"iterations", s.fk_iterations},
          {"cold_start", s.fk_cold_start},
          {"legs", std::move(legs)},
          {"platform_margin", platform_margin_json(s.platform_margin)},
          {"valid", s.valid}};
}

json op_ik_velocity(const kin::Geometry& g, const json& req, kin::KinematicsState& s) {
  const kin::Pose pose = pose_fields(req);
  const kin::Beta beta = beta_fields(g, req);
  const kin::Twist t = vector_field<6>(req, "t");
  const kin::Beta beta_dot = vector_field<3>(req, "beta_dot");
  const kin::KinStatus st = kin::solve_ik(g, pose, beta, s);
  if (st != kin::KinStatus::kOk && !singular_only(st)) kin_failure(st);
  kin::Theta theta_dot;
  const kin::KinStatus vst = kin::inverse_velocity(g, s, t, beta_dot, theta_dot);
  if (vst != kin::KinStatus::kOk) kin_failure(vst);
  return {{"ok", true}, {"theta_dot", to_json(theta_dot)}};
}

json handle_line(const kin::Geometry& g, const std::string& line, kin::KinematicsState& s) {
  json req;
  try {
    req = json::parse(line);
  } catch (const json::parse_error& e) {
    return {{"ok", false}, {"error", std::string("malformed JSON: ") + e.what()}};
  }
  json reply;
  try {
    if (!req.is_object()) throw RequestError("a request must be a JSON object");
    const json& op = field(req, "op");
    if (!op.is_string()) throw RequestError("field 'op' must be a string, got " + op.dump());
    const std::string name = op.get<std::string>();
    if (name == "ik") {
      reply = op_ik(g, req, s);
    } else if (name == "fk") {
      reply = op_fk(g, req, s);
    } else if (name == "ik_velocity") {
      reply = op_ik_velocity(g, req, s);
    } else {
      throw RequestError("unknown op '" + name + "' (allowed: ik, fk, ik_velocity)");
    }
  } catch (const RequestError& e) {
    reply = {{"ok", false}, {"error", e.what()}};
  } catch (const json::exception& e) {
    reply = {{"ok", false}, {"error", std::string("bad request: ") + e.what()}};
  }
  if (req.is_object() && req.contains("id")) reply["id"] = req["id"];
  return reply;
}

bool blank(const std::string& line) {
  return line.find_first_not_of(" \t\r\n") == std::string::npos;
}

}  // namespace

int run_kin(std::span<const std::string_view> args) {
  std::optional<std::string> config_path;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view a = args[i];
    if (a == "--help" || a == "-h") {
      std::cout << kKinUsage;
      return 0;
    }
    if (a == "--config" && i + 1 < args.size()) {
      config_path = std::string(args[++i]);
    } else if (a.starts_with("--config=")) {
      config_path = std::string(a.substr(9));
    } else {
      std::cerr << "krhr kin: unexpected argument '" << a << "'\n\n" << kKinUsage;
      return 2;
    }
  }
  if (!config_path) {
    std::cerr << "krhr kin: --config FILE is required\n\n" << kKinUsage;
    return 2;
  }
  config::RobotConfig config;
  try {
    config = config::load_robot_config(*config_path);
  } catch (const std::exception& e) {
    std::cerr << "krhr kin: " << e.what() << "\n";
    return 1;
  }
  const kin::Geometry& g = config.geometry;
  kin::KinematicsState state;
  std::string line;
  while (std::getline(std::cin, line)) {
    if (blank(line)) continue;
    std::cout << handle_line(g, line, state).dump(-1, ' ', false, json::error_handler_t::replace)
              << '\n'
              << std::flush;
  }
  return 0;
}

}  // namespace krhr::app
