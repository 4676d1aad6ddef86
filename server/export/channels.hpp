#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "control/rt/event.hpp"
#include "control/rt/sample.hpp"
#include "server/export/sample_groups.hpp"
#include "server/store/session_records.hpp"

namespace krhr::exporting {

// The channels krhr publishes: in the MCAP export of a session and on the live Foxglove
// WebSocket stream (/foxglove), with the same topics, schemas and message encoding, from this
// one table. Messages are JSON (`json`), described by a JSON Schema (`jsonschema`); where a
// Foxglove well-known schema fits, the data is also published in it (foxglove.FrameTransform of
// the platform, foxglove.Log of the events) so that Foxglove's 3D and Log panels work as they are.
inline constexpr std::string_view kMessageEncoding = "json";
inline constexpr std::string_view kSchemaEncoding = "jsonschema";
// Frames of /krhr/tf.
inline constexpr std::string_view kBaseFrame = "base";
inline constexpr std::string_view kPlatformFrame = "platform";

enum class ChannelKind : std::uint8_t {
  kSamples,         // one message per sample: {"t": s, <the fields of its groups>}
  kFrameTransform,  // foxglove.FrameTransform: the platform in the base frame, per sample
  kEvents,          // one message per event, as GET /api/sessions/{id}/events has it
  kLog,             // foxglove.Log: one line per event
  kParams,          // one message per parameter change
};

struct ChannelDef {
  std::string_view topic;
  std::string_view schema_name;
  ChannelKind kind;
  // kSamples: the field groups its messages carry, in order; kFrameTransform: the groups it
  // needs (all of them).
  std::span<const std::string_view> groups;
  std::string_view description;
};

// /krhr/joints, /krhr/pose, /krhr/gripper, /krhr/beta, /krhr/margins, /krhr/timing, /krhr/mode,
// /krhr/tf, /krhr/events, /krhr/log, /krhr/params.
[[nodiscard]] std::span<const ChannelDef> channel_defs() noexcept;

// A channel as published for a selection of field groups.
struct PublishedChannel {
  const ChannelDef* def = nullptr;
  std::vector<const SampleGroupCodec*> groups;  // kSamples: the selected ones, in def order
  std::string schema;                           // its JSON Schema
};

// ns since the Unix epoch of a session time: the session's start plus t (never below 0).
[[nodiscard]] std::uint64_t session_time_ns(std::int64_t start_unix_ns, double t_s) noexcept;

// The store's record of an event reported by the control thread, as the session writer stores
// it (the role from store::role_of); a parameter change's record likewise (unit = its text).
[[nodiscard]] store::EventRecord event_record(const rt::Event& e);
[[nodiscard]] store::ParamChangeRecord param_change_record(const rt::Event& e);

// The channels of a selection of field groups and the encoding of their messages.
//
// Selection (the `fields` of the CSV export; none = all): a sample channel is published when
// any of its groups is selected and carries just those; /krhr/tf when all of p and q are;
// the events, log and params channels always.
class ChannelSet {
 public:
  // store::BadRequestError for an unknown field (naming the allowed ones).
  explicit ChannelSet(std::span<const std::string> fields = {});

  [[nodiscard]] const std::vector<PublishedChannel>& channels() const noexcept { return channels_; }

  // Receives each message: the index of its channel in channels() and its JSON text (valid
  // until the callback returns).
  using Emit = std::function<void(std::size_t channel, std::string_view json)>;

  // The messages of one sample at session clock time `time_ns`: one per sample channel and the
  // frame transform (skipped when the pose is not finite).
  void sample_messages(const rt::Sample& s, std::uint64_t time_ns, const Emit& emit);
  // /krhr/events and /krhr/log.
  void event_messages(const store::EventRecord& e, std::uint64_t time_ns, const Emit& emit);
  // /krhr/params.
  void param_messages(const store::ParamChangeRecord& c, const Emit& emit);

 private:
  std::vector<PublishedChannel> channels_;
  std::string text_;  // the message being encoded
};

}  // namespace krhr::exporting
