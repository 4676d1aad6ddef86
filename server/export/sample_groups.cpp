#include "server/export/sample_groups.hpp"

#include <stdexcept>
#include <string>

#include "control/controller/mode.hpp"

namespace krhr::exporting {

namespace {

using nlohmann::ordered_json;

// Foxglove reads a field's type from "type" and accepts only one type there, so a value that
// was NaN when it was logged (stored as NULL) is null in a message while its schema says
// "number"; the descriptions say so.
constexpr std::string_view kNullNote = " (null: not a number when logged)";

ordered_json number(std::string_view description, std::string_view unit) {
  ordered_json n = {{"type", "number"},
                    {"description",
                     std::string(description) + ", " + std::string(unit) + std::string(kNullNote)}};
  return n;
}

ordered_json numbers(std::size_t n, std::string_view description, std::string_view unit) {
  return {
      {"type", "array"},
      {"description", std::string(description) + ", " + std::string(unit) + std::string(kNullNote)},
      {"items", {{"type", "number"}}},
      {"minItems", n},
      {"maxItems", n}};
}

template <std::size_t N>
void write_array(JsonText& json, std::string_view key, const std::array<double, N>& values) {
  json.key(key).begin_array();
  for (const double v : values)
    json.number(v);
  json.end_array();
}

constexpr std::string_view kJointOrder =
    "th_11, th_12, th_13, th_21, ..., th_33 (leg, joint of the leg)";

const SampleGroupCodec kCodecs[] = {
    {"p",
     [](ordered_json& p) {
       p["p"] = numbers(3, "platform position [x, y, z] in the base frame", "m");
     },
     [](JsonText& j, const rt::Sample& s) { write_array(j, "p", s.p_m); }},
    {"q",
     [](ordered_json& p) {
       p["quat_wxyz"] =
           numbers(4, "platform orientation in the base frame, unit quaternion [w, x, y, z]", "1");
     },
     [](JsonText& j, const rt::Sample& s) { write_array(j, "quat_wxyz", s.quat_wxyz); }},
    {"theta",
     [](ordered_json& p) {
       p["theta"] = numbers(9, "measured joint angles " + std::string(kJointOrder), "rad");
     },
     [](JsonText& j, const rt::Sample& s) { write_array(j, "theta", s.theta_rad); }},
    {"theta_dot",
     [](ordered_json& p) {
       p["theta_dot"] = numbers(9, "measured joint velocities, same order", "rad/s");
     },
     [](JsonText& j, const rt::Sample& s) { write_array(j, "theta_dot", s.theta_dot_rad_s); }},
    {"torque",
     [](ordered_json& p) {
       p["torque"] = numbers(9, "commanded motor torques, same order", "N m");
     },
     [](JsonText& j, const rt::Sample& s) { write_array(j, "torque", s.torque_Nm); }},
    {"gripper",
     [](ordered_json& p) {
       p["opening"] = number("gripper opening (distance between the jaws)", "m");
       p["offset"] = number("offset of the jaws' centre from the platform centre", "m");
     },
     [](JsonText& j, const rt::Sample& s) {
       j.key("opening").number(s.gripper_opening_m);
       j.key("offset").number(s.gripper_offset_m);
     }},
    {"beta",
     [](ordered_json& p) {
       p["beta"] = numbers(3, "redundant angles beta_1..beta_3 of the legs", "rad");
     },
     [](JsonText& j, const rt::Sample& s) { write_array(j, "beta", s.beta_rad); }},
    {"margins",
     [](ordered_json& p) {
       p["platform"] = {
           {"type", "object"},
           {"description", "singularity margins of the platform (type II)"},
           {"properties",
            {{"inv_cond", number("inverse condition number of the platform Jacobian", "1")},
             {"sigma_min", number("smallest singular value, scaled", "1")}}}};
       ordered_json leg = {{"type", "object"},
                           {"properties",
                            {{"I1", number("type I margin of joint 1", "1")},
                             {"I2", number("type I margin of joint 2", "1")},
                             {"I3", number("type I margin of joint 3", "1")},
                             {"II", number("type II margin of the leg", "1")}}}};
       p["legs"] = {{"type", "array"},
                    {"description", "singularity margins of legs 1, 2, 3"},
                    {"items", std::move(leg)},
                    {"minItems", 3},
                    {"maxItems", 3}};
     },
     [](JsonText& j, const rt::Sample& s) {
       j.key("platform").begin_object();
       j.key("inv_cond").number(s.platform_inv_cond);
       j.key("sigma_min").number(s.platform_sigma_min);
       j.end_object();
       j.key("legs").begin_array();
       for (const rt::LegMarginsSample& l : s.leg_margins) {
         j.begin_object();
         j.key("I1").number(l.I1).key("I2").number(l.I2).key("I3").number(l.I3);
         j.key("II").number(l.II);
         j.end_object();
       }
       j.end_array();
     }},
    {"timing",
     [](ordered_json& p) {
       p["latency_us"] = number("wake-up latency of the control cycle", "us");
       p["compute_us"] = number("compute time of the control cycle", "us");
     },
     [](JsonText& j, const rt::Sample& s) {
       j.key("latency_us").number(s.latency_us);
       j.key("compute_us").number(s.compute_us);
     }},
    {"mode",
     [](ordered_json& p) {
       ordered_json names = ordered_json::array();
       for (const controller::Mode m : controller::kAllModes)
         names.push_back(controller::to_string(m));
       p["mode"] = {{"type", "string"},
                    {"description", "operating mode of the controller"},
                    {"enum", std::move(names)}};
     },
     [](JsonText& j, const rt::Sample& s) { j.key("mode").string(controller::to_string(s.mode)); }},
};

}  // namespace

std::span<const SampleGroupCodec> sample_group_codecs() noexcept {
  return kCodecs;
}

const SampleGroupCodec& sample_group_codec(std::string_view name) {
  for (const SampleGroupCodec& c : kCodecs) {
    if (c.name == name) return c;
  }
  throw std::out_of_range("no sample group '" + std::string(name) + "'");
}

}  // namespace krhr::exporting
