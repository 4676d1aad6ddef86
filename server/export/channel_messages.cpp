// The messages of the channels (channels.hpp): JSON text per channel kind.
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "server/export/channels.hpp"
#include "server/export/json_text.hpp"

namespace krhr::exporting {

namespace {

void write_time(JsonText& j, std::uint64_t time_ns) {
  j.key("timestamp").begin_object();
  j.key("sec").unsigned_integer(time_ns / 1'000'000'000u);
  j.key("nsec").unsigned_integer(time_ns % 1'000'000'000u);
  j.end_object();
}

void write_optional(JsonText& j, std::string_view key, const std::optional<double>& v) {
  j.key(key);
  if (v) {
    j.number(*v);
  } else {
    j.null();
  }
}

bool finite_pose(const rt::Sample& s) {
  for (const double v : s.p_m) {
    if (!std::isfinite(v)) return false;
  }
  for (const double v : s.quat_wxyz) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// foxglove.LogLevel
enum class LogLevel : int { kInfo = 2, kWarning = 3, kError = 4 };

LogLevel log_level(std::string_view kind) {
  if (kind == "fault") return LogLevel::kError;
  if (kind == "emcy" || kind == "warning" || kind == "data_gap" || kind == "contact") {
    return LogLevel::kWarning;
  }
  return LogLevel::kInfo;
}

std::string value_text(const std::optional<double>& v) {
  if (!v) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", *v);
  return text;
}

std::string log_line(const store::EventRecord& e) {
  if (e.kind == "param_change") {
    return e.name + ": " + value_text(e.old_value) + " -> " + value_text(e.new_value) +
           (e.text.empty() ? "" : " " + e.text) + " (" + e.role + ")";
  }
  const std::string& what = e.text.empty() ? e.name : e.text;
  if (e.kind == "fault") return "fault " + std::to_string(e.code) + ": " + what;
  if (e.kind == "emcy") {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04llX", static_cast<unsigned long long>(e.code & 0xFFFF));
    return std::string("EMCY ") + code + " from node " + std::to_string(e.detail) + ": " + what;
  }
  if (e.role == "operator") return what + " (operator)";
  return what;
}

}  // namespace

void ChannelSet::sample_messages(const rt::Sample& s, std::uint64_t time_ns, const Emit& emit) {
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    const PublishedChannel& channel = channels_[c];
    text_.clear();
    JsonText j(text_);
    if (channel.def->kind == ChannelKind::kSamples) {
      j.begin_object();
      j.key("t").number(s.t_s);
      for (const SampleGroupCodec* g : channel.groups)
        g->write(j, s);
      j.end_object();
    } else if (channel.def->kind == ChannelKind::kFrameTransform && finite_pose(s)) {
      j.begin_object();
      write_time(j, time_ns);
      j.key("parent_frame_id").string(kBaseFrame);
      j.key("child_frame_id").string(kPlatformFrame);
      j.key("translation").begin_object();
      j.key("x").number(s.p_m[0]).key("y").number(s.p_m[1]).key("z").number(s.p_m[2]);
      j.end_object();
      j.key("rotation").begin_object();
      j.key("x").number(s.quat_wxyz[1]).key("y").number(s.quat_wxyz[2]);
      j.key("z").number(s.quat_wxyz[3]).key("w").number(s.quat_wxyz[0]);
      j.end_object();
      j.end_object();
    } else {
      continue;
    }
    emit(c, text_);
  }
}

void ChannelSet::event_messages(const store::EventRecord& e, std::uint64_t time_ns,
                                const Emit& emit) {
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    const ChannelKind kind = channels_[c].def->kind;
    text_.clear();
    JsonText j(text_);
    if (kind == ChannelKind::kEvents) {
      j.begin_object();
      j.key("t").number(e.t_s);
      j.key("kind").string(e.kind);
      j.key("code").integer(e.code);
      j.key("detail").integer(e.detail);
      j.key("name").string(e.name);
      j.key("text").string(e.text);
      j.key("role").string(e.role);
      write_optional(j, "old_value", e.old_value);
      write_optional(j, "new_value", e.new_value);
      j.end_object();
    } else if (kind == ChannelKind::kLog) {
      j.begin_object();
      write_time(j, time_ns);
      j.key("level").integer(static_cast<int>(log_level(e.kind)));
      j.key("message").string(log_line(e));
      j.key("name").string(e.kind);
      j.key("file").string("");
      j.key("line").integer(0);
      j.end_object();
    } else {
      continue;
    }
    emit(c, text_);
  }
}

void ChannelSet::param_messages(const store::ParamChangeRecord& p, const Emit& emit) {
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    if (channels_[c].def->kind != ChannelKind::kParams) continue;
    text_.clear();
    JsonText j(text_);
    j.begin_object();
    j.key("t").number(p.t_s);
    j.key("name").string(p.name);
    write_optional(j, "old_value", p.old_value);
    write_optional(j, "new_value", p.new_value);
    j.key("unit").string(p.unit);
    j.key("role").string(p.role);
    j.end_object();
    emit(c, text_);
  }
}

}  // namespace krhr::exporting
