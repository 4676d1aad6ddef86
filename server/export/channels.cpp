#include "server/export/channels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "server/store/field_groups.hpp"
#include "server/store/role.hpp"

namespace krhr::exporting {

namespace {

using nlohmann::ordered_json;

constexpr std::string_view kJointGroups[] = {"theta", "theta_dot", "torque"};
constexpr std::string_view kPoseGroups[] = {"p", "q"};
constexpr std::string_view kGripperGroups[] = {"gripper"};
constexpr std::string_view kBetaGroups[] = {"beta"};
constexpr std::string_view kMarginGroups[] = {"margins"};
constexpr std::string_view kTimingGroups[] = {"timing"};
constexpr std::string_view kModeGroups[] = {"mode"};

constexpr ChannelDef kDefs[] = {
    {"/krhr/joints", "krhr.Joints", ChannelKind::kSamples, kJointGroups,
     "The nine motors: measured angles and velocities, commanded torques"},
    {"/krhr/pose", "krhr.Pose", ChannelKind::kSamples, kPoseGroups,
     "Pose of the platform in the base frame (forward kinematics of the measured joints)"},
    {"/krhr/gripper", "krhr.Gripper", ChannelKind::kSamples, kGripperGroups,
     "The gripper: opening and offset of the jaws"},
    {"/krhr/beta", "krhr.Beta", ChannelKind::kSamples, kBetaGroups,
     "The redundant angles of the legs"},
    {"/krhr/margins", "krhr.Margins", ChannelKind::kSamples, kMarginGroups,
     "Singularity margins of the platform and of each leg (1: far, 0: singular)"},
    {"/krhr/timing", "krhr.Timing", ChannelKind::kSamples, kTimingGroups,
     "Timing of the control cycle"},
    {"/krhr/mode", "krhr.Mode", ChannelKind::kSamples, kModeGroups,
     "Operating mode of the controller"},
    {"/krhr/tf", "foxglove.FrameTransform", ChannelKind::kFrameTransform, kPoseGroups,
     "The platform frame in the base frame, for Foxglove's 3D panel"},
    {"/krhr/events",
     "krhr.Event",
     ChannelKind::kEvents,
     {},
     "Events of the session: mode changes, faults, EMCY, parameter changes, operator actions"},
    {"/krhr/log",
     "foxglove.Log",
     ChannelKind::kLog,
     {},
     "The events as log lines, for Foxglove's Log panel"},
    {"/krhr/params",
     "krhr.ParamChange",
     ChannelKind::kParams,
     {},
     "Changes of the live parameters"},
};

ordered_json typed(std::string_view type, std::string_view description) {
  return {{"type", type}, {"description", description}};
}

ordered_json time_schema(std::string_view description) {
  return {{"type", "object"},
          {"title", "time"},
          {"description", description},
          {"properties",
           {{"sec", {{"type", "integer"}, {"minimum", 0}}},
            {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}}}};
}

ordered_json xyz_schema(std::string_view title, std::string_view description, bool with_w) {
  ordered_json properties = {
      {"x", typed("number", "x")}, {"y", typed("number", "y")}, {"z", typed("number", "z")}};
  if (with_w) properties["w"] = typed("number", "w");
  return {{"title", title},
          {"description", description},
          {"type", "object"},
          {"properties", std::move(properties)}};
}

ordered_json object_schema(const ChannelDef& def, ordered_json properties, bool all_required) {
  ordered_json schema = {{"title", def.schema_name},
                         {"description", def.description},
                         {"type", "object"},
                         {"properties", properties}};
  if (all_required) {
    ordered_json required = ordered_json::array();
    for (const auto& [key, value] : properties.items())
      required.push_back(key);
    schema["required"] = std::move(required);
  }
  return schema;
}

ordered_json session_time() {
  return typed("number", "session time: seconds since the session started");
}

ordered_json role_schema(std::string_view description) {
  ordered_json roles = ordered_json::array();
  for (const store::Role r : {store::Role::kOperator, store::Role::kViewer, store::Role::kSystem})
    roles.push_back(store::to_string(r));
  ordered_json s = typed("string", description);
  s["enum"] = std::move(roles);
  return s;
}

ordered_json optional_number(std::string_view description) {
  return typed("number", std::string(description) + " (null when none)");
}

std::string schema_of(const ChannelDef& def, const std::vector<const SampleGroupCodec*>& groups) {
  switch (def.kind) {
    case ChannelKind::kSamples: {
      ordered_json properties = {{"t", session_time()}};
      for (const SampleGroupCodec* g : groups)
        g->schema(properties);
      return object_schema(def, std::move(properties), true).dump();
    }
    case ChannelKind::kFrameTransform:
      return object_schema(
                 def,
                 {{"timestamp", time_schema("Timestamp of the transform")},
                  {"parent_frame_id", typed("string", "Name of the parent frame")},
                  {"child_frame_id", typed("string", "Name of the child frame")},
                  {"translation", xyz_schema("foxglove.Vector3",
                                             "Translation component of the transform, m", false)},
                  {"rotation",
                   xyz_schema("foxglove.Quaternion", "Rotation component of the transform", true)}},
                 false)
          .dump();
    case ChannelKind::kLog: {
      ordered_json levels = ordered_json::array();
      int value = 0;
      for (const char* name : {"UNKNOWN", "DEBUG", "INFO", "WARNING", "ERROR", "FATAL"})
        levels.push_back({{"title", name}, {"const", value++}});
      return object_schema(
                 def,
                 {{"timestamp", time_schema("Timestamp of log message")},
                  {"level",
                   {{"title", "foxglove.LogLevel"},
                    {"description", "Log level"},
                    {"oneOf", std::move(levels)}}},
                  {"message", typed("string", "Log message")},
                  {"name", typed("string", "Process or node name")},
                  {"file", typed("string", "Filename")},
                  {"line", {{"type", "integer"}, {"minimum", 0}, {"description", "Line number"}}}},
                 false)
          .dump();
    }
    case ChannelKind::kEvents:
      return object_schema(
                 def,
                 {{"t", session_time()},
                  {"kind", typed("string",
                                 "mode_change, fault, fault_reset, param_change, emcy, contact, "
                                 "warning, operator_action, data_gap, drive")},
                  {"code", typed("integer", "fault code, EMCY error code, ...")},
                  {"detail", typed("integer", "node id, lost count, waypoint index, ...")},
                  {"name", typed("string", "new mode, parameter, action, ...")},
                  {"text", typed("string", "what happened, for people")},
                  {"role", role_schema("who did it")},
                  {"old_value", optional_number("value before (parameter changes)")},
                  {"new_value", optional_number("value after (parameter changes)")}},
                 true)
          .dump();
    case ChannelKind::kParams:
      return object_schema(def,
                           {{"t", session_time()},
                            {"name", typed("string", "the live parameter")},
                            {"old_value", optional_number("value before")},
                            {"new_value", optional_number("value after")},
                            {"unit", typed("string", "its unit")},
                            {"role", role_schema("who changed it")}},
                           true)
          .dump();
  }
  return "{}";
}

bool contains(const std::vector<const store::FieldGroup*>& selected, std::string_view name) {
  return std::any_of(selected.begin(), selected.end(),
                     [&](const store::FieldGroup* g) { return g->name == name; });
}

std::optional<double> finite_or_none(double v) {
  return std::isnan(v) ? std::nullopt : std::optional<double>(v);
}

}  // namespace

std::span<const ChannelDef> channel_defs() noexcept {
  return kDefs;
}

std::uint64_t session_time_ns(std::int64_t start_unix_ns, double t_s) noexcept {
  // The offset in whole nanoseconds added to the exact start: a double would hold the sum of an
  // epoch time and t only to about 0.25 us.
  const double offset = std::isfinite(t_s) ? std::clamp(std::round(t_s * 1e9), -9e18, 9e18) : 0.0;
  std::int64_t sum = 0;
  if (__builtin_add_overflow(start_unix_ns, static_cast<std::int64_t>(offset), &sum)) {
    return offset > 0 ? std::numeric_limits<std::uint64_t>::max() : 0;
  }
  return sum > 0 ? static_cast<std::uint64_t>(sum) : 0;
}

store::EventRecord event_record(const rt::Event& e) {
  store::EventRecord r;
  r.t_s = e.t_s;
  r.kind = rt::to_string(e.kind);
  r.code = e.code;
  r.detail = e.detail;
  r.name = e.name_view();
  r.text = e.text_view();
  r.role = store::to_string(store::role_of(e));
  r.old_value = finite_or_none(e.old_value);
  r.new_value = finite_or_none(e.new_value);
  return r;
}

store::ParamChangeRecord param_change_record(const rt::Event& e) {
  store::ParamChangeRecord r;
  r.t_s = e.t_s;
  r.name = e.name_view();
  r.old_value = finite_or_none(e.old_value);
  r.new_value = finite_or_none(e.new_value);
  r.unit = e.text_view();
  r.role = store::to_string(store::role_of(e));
  return r;
}

ChannelSet::ChannelSet(std::span<const std::string> fields) {
  const std::vector<const store::FieldGroup*> selected = store::resolve_field_groups(fields);
  for (const ChannelDef& def : kDefs) {
    PublishedChannel channel;
    channel.def = &def;
    if (def.kind == ChannelKind::kSamples) {
      for (std::string_view g : def.groups) {
        if (contains(selected, g)) channel.groups.push_back(&sample_group_codec(g));
      }
      if (channel.groups.empty()) continue;
    } else if (def.kind == ChannelKind::kFrameTransform) {
      if (!std::all_of(def.groups.begin(), def.groups.end(),
                       [&](std::string_view g) { return contains(selected, g); })) {
        continue;
      }
    }
    channel.schema = schema_of(def, channel.groups);
    channels_.push_back(std::move(channel));
  }
}

}  // namespace krhr::exporting
