#include "control/config/drives_config.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

namespace krhr::config {
namespace {

using nlohmann::json;

std::string shown(const json& v) {
  std::string s = v.dump();
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

[[noreturn]] void fail(std::string_view source, const std::string& key, const std::string& value,
                       std::string_view allowed) {
  std::ostringstream out;
  out << source << ": drives." << key << " = " << value << " is invalid: " << allowed;
  throw std::runtime_error(out.str());
}

// Reads the keys of one JSON object, remembering which were read so that the rest can be
// refused as unknown.
class ObjectReader {
 public:
  ObjectReader(const json& obj, std::string_view source, std::string prefix)
      : obj_(obj), source_(source), prefix_(std::move(prefix)) {
    if (!obj_.is_object()) fail(source_, chop(prefix_), shown(obj_), "expected an object");
  }

  const json* find(const char* key) {
    known_.insert(key);
    const auto it = obj_.find(key);
    return it == obj_.end() ? nullptr : &*it;
  }

  template <typename Int>
  void integer(const char* key, Int& out, long long lo, long long hi) {
    if (const json* v = find(key)) out = static_cast<Int>(integer_value(*v, prefix_ + key, lo, hi));
  }

  void number(const char* key, double& out, double lo, double hi, std::string_view unit) {
    if (const json* v = find(key)) {
      if (!v->is_number() || !std::isfinite(v->get<double>()) || v->get<double>() < lo ||
          v->get<double>() > hi) {
        std::ostringstream allowed;
        allowed << "a number in [" << lo << ", " << hi << "] " << unit;
        fail(source_, prefix_ + key, shown(*v), allowed.str());
      }
      out = v->get<double>();
    }
  }

  long long integer_value(const json& v, const std::string& key, long long lo, long long hi) {
    std::ostringstream allowed;
    allowed << "an integer in [" << lo << ", " << hi << "]";
    if (!v.is_number_integer()) fail(source_, key, shown(v), allowed.str());
    if (v.is_number_unsigned() &&
        v.get<unsigned long long>() > static_cast<unsigned long long>(hi)) {
      fail(source_, key, shown(v), allowed.str());
    }
    const long long x = v.get<long long>();
    if (x < lo || x > hi) fail(source_, key, shown(v), allowed.str());
    return x;
  }

  void refuse_unknown() const {
    for (const auto& [key, value] : obj_.items()) {
      if (known_.count(key) == 0) {
        std::string allowed = "unknown key; allowed:";
        for (const auto& k : known_)
          allowed += " " + k;
        fail(source_, prefix_ + key, shown(value), allowed);
      }
    }
  }

  [[nodiscard]] std::string_view source() const { return source_; }
  [[nodiscard]] const std::string& prefix() const { return prefix_; }

 private:
  static std::string chop(const std::string& prefix) {
    return prefix.empty() ? std::string("(section)") : prefix.substr(0, prefix.size() - 1);
  }

  const json& obj_;
  std::string_view source_;
  std::string prefix_;
  std::set<std::string> known_;
};

DriveBusConfig parse_bus(const json& v, std::string_view source, std::size_t i) {
  ObjectReader r(v, source, "buses[" + std::to_string(i) + "].");
  DriveBusConfig bus;
  const json* name = r.find("name");
  if (name == nullptr || !name->is_string() || name->get<std::string>().empty()) {
    fail(source, r.prefix() + "name", name ? shown(*name) : "(missing)",
         "a non-empty string naming the CAN interface (\"can0\")");
  }
  bus.name = name->get<std::string>();
  r.integer("bitrate", bus.bitrate_bit_s, 10'000, 1'000'000);
  const json* nodes = r.find("nodes");
  if (nodes == nullptr || !nodes->is_array() || nodes->empty()) {
    fail(source, r.prefix() + "nodes", nodes ? shown(*nodes) : "(missing)",
         "a non-empty array of CANopen node ids 1..127");
  }
  std::set<long long> seen;
  for (std::size_t k = 0; k < nodes->size(); ++k) {
    const std::string key = r.prefix() + "nodes[" + std::to_string(k) + "]";
    const long long id = r.integer_value((*nodes)[k], key, 1, 127);
    if (!seen.insert(id).second)
      fail(source, key, shown((*nodes)[k]), "node ids must be unique on a bus");
    bus.nodes.push_back(static_cast<std::uint8_t>(id));
  }
  r.refuse_unknown();
  return bus;
}

}  // namespace

std::size_t DrivesConfig::drive_count() const noexcept {
  std::size_t n = 0;
  for (const auto& b : buses)
    n += b.nodes.size();
  return n;
}

std::uint64_t DrivesConfig::rated_torque_counts() const noexcept {
  return std::uint64_t{rated_torque_mNm} * (rated_torque_unit == TorqueUnit::kMicroNm ? 1000 : 1);
}

std::string_view to_string(TorqueUnit unit) noexcept {
  return unit == TorqueUnit::kMicroNm ? "uNm" : "mNm";
}

std::vector<DriveBusConfig> DrivesConfig::default_buses() {
  return {{"can0", 1'000'000, {1, 2, 3}},
          {"can1", 1'000'000, {1, 2, 3}},
          {"can2", 1'000'000, {1, 2, 3}}};
}

std::vector<double> DrivesConfig::default_parking_pose_rad() {
  const double leg[3] = {-0.13909594, 1.22193054, -0.20920769};
  std::vector<double> pose;
  for (int i = 0; i < 3; ++i)
    pose.insert(pose.end(), leg, leg + 3);
  return pose;
}

void validate_drives_config(const DrivesConfig& c, std::string_view source) {
  const auto num = [](auto v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  if (!(c.rate_hz >= kMinRate_Hz && c.rate_hz <= kMaxRate_Hz)) {
    fail(source, "rate_hz", num(c.rate_hz), "a control rate in [250, 4000] Hz");
  }
  if (c.buses.empty()) fail(source, "buses", "[]", "at least one bus");
  std::set<std::string> names;
  for (std::size_t i = 0; i < c.buses.size(); ++i) {
    const auto& b = c.buses[i];
    const std::string key = "buses[" + std::to_string(i) + "]";
    if (!names.insert(b.name).second) {
      fail(source, key + ".name", "\"" + b.name + "\"", "bus names must be unique");
    }
    if (b.nodes.empty()) fail(source, key + ".nodes", "[]", "at least one node id");
    for (std::size_t k = 0; k < b.nodes.size(); ++k) {
      if (b.nodes[k] == c.host_node_id) {
        fail(source, key + ".nodes[" + std::to_string(k) + "]", num(int{b.nodes[k]}),
             "a node id other than host_node_id (" + num(int{c.host_node_id}) + ")");
      }
    }
  }
  if (c.heartbeat_ms * c.heartbeat_loss_periods > 65535) {
    fail(source, "heartbeat_loss_periods", num(c.heartbeat_loss_periods),
         "heartbeat_ms x heartbeat_loss_periods must fit the 16-bit consumer time (<= 65535 ms)");
  }
  if (c.heartbeat_ms * 1e-3 < 1.0 / c.rate_hz) {
    fail(source, "heartbeat_ms", num(c.heartbeat_ms), "at least one control period");
  }
  if (c.rated_torque_counts() > 0xFFFF'FFFFu) {
    fail(source, "rated_torque_mNm", num(c.rated_torque_mNm),
         "with rated_torque_unit \"uNm\" at most 4294967 (0x6076 is 32 bits)");
  }
  if (c.position_reference == PositionReference::kParkingPose &&
      c.parking_pose_rad.size() != c.drive_count()) {
    fail(source, "parking_pose_rad", "(" + num(c.parking_pose_rad.size()) + " angles)",
         "one joint angle per drive (" + num(c.drive_count()) +
             "), in drive order; or position_reference \"homing\"");
  }
}

DrivesConfig parse_drives_config(const json& document, std::string_view source) {
  DrivesConfig c;
  if (!document.is_object()) {
    throw std::runtime_error(std::string(source) + ": the configuration must be a JSON object");
  }
  const auto it = document.find("drives");
  if (it == document.end()) {
    validate_drives_config(c, source);
    return c;
  }
  ObjectReader r(*it, source, "");
  r.number("rate_hz", c.rate_hz, kMinRate_Hz, kMaxRate_Hz, "Hz");
  if (const json* buses = r.find("buses")) {
    if (!buses->is_array() || buses->empty()) {
      fail(source, "buses", shown(*buses), "a non-empty array of {name, bitrate, nodes}");
    }
    c.buses.clear();
    for (std::size_t i = 0; i < buses->size(); ++i)
      c.buses.push_back(parse_bus((*buses)[i], source, i));
  }
  r.integer("tpdo2_every", c.tpdo2_every, 1, 240);
  r.integer("max_missed_cycles", c.max_missed_cycles, 1, 1000);
  r.integer("heartbeat_ms", c.heartbeat_ms, 1, 65535);
  r.integer("heartbeat_loss_periods", c.heartbeat_loss_periods, 1, 100);
  r.integer("host_node_id", c.host_node_id, 1, 127);
  r.integer("rated_torque_mNm", c.rated_torque_mNm, 1, 1'000'000);
  if (const json* unit = r.find("rated_torque_unit")) {
    if (*unit == "mNm") {
      c.rated_torque_unit = TorqueUnit::kMilliNm;
    } else if (*unit == "uNm") {
      c.rated_torque_unit = TorqueUnit::kMicroNm;
    } else {
      fail(source, "rated_torque_unit", shown(*unit),
           "\"mNm\" (0x6076 in mN m, CiA 402) or \"uNm\" (in uN m, as parts of the EPOS4 "
           "documentation read it)");
    }
  }
  r.integer("counts_per_turn", c.counts_per_turn, 4, 1 << 30);
  r.number("feedback_wait_fraction", c.feedback_wait_fraction, 0.05, 0.9, "of the period");
  r.integer("sdo_timeout_ms", c.sdo_timeout_ms, 1, 10'000);
  r.integer("boot_timeout_ms", c.boot_timeout_ms, 1, 60'000);
  r.integer("mode_timeout_ms", c.mode_timeout_ms, 1, 10'000);
  r.integer("abort_connection_option", c.abort_connection_option, 0, 3);
  r.integer("quick_stop_option", c.quick_stop_option, 0, 8);
  if (const json* ref = r.find("position_reference")) {
    if (*ref == "parking_pose") {
      c.position_reference = PositionReference::kParkingPose;
    } else if (*ref == "homing") {
      c.position_reference = PositionReference::kHoming;
      c.parking_pose_rad.assign(c.drive_count(), 0.0);
    } else {
      fail(source, "position_reference", shown(*ref), "\"parking_pose\" or \"homing\"");
    }
  }
  if (const json* pose = r.find("parking_pose_rad")) {
    if (!pose->is_array())
      fail(source, "parking_pose_rad", shown(*pose), "an array of angles [rad]");
    c.parking_pose_rad.clear();
    for (std::size_t k = 0; k < pose->size(); ++k) {
      const json& a = (*pose)[k];
      if (!a.is_number() || !std::isfinite(a.get<double>()) || std::abs(a.get<double>()) > 10.0) {
        fail(source, "parking_pose_rad[" + std::to_string(k) + "]", shown(a),
             "a finite joint angle in [-10, 10] rad");
      }
      c.parking_pose_rad.push_back(a.get<double>());
    }
  }
  r.refuse_unknown();
  validate_drives_config(c, source);
  return c;
}

DrivesConfig load_drives_config(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open the configuration file");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
  }
  return parse_drives_config(doc, path.string());
}

}  // namespace krhr::config
