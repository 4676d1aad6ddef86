#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace krhr::controller {

// Live parameters of the controller. The names are an interface (WebSocket `set_param`,
// REST `/api/params`, the `param_changes` table): keep them.
enum class ParamId : std::uint8_t {
  kGuideDampingLinear,   // Cartesian damping in guide, translation
  kGuideDampingAngular,  // Cartesian damping in guide, rotation
  kGuideJointDamping,    // small joint damping in guide
  kGuideSpeedLimit,      // above this platform speed the damping grows steeply
  kGuideAngularSpeedLimit,
  kGuideStiffness,     // joint stiffness of the reference tracking in guide
  kRedundancyDamping,  // damping of the redundant motions (beta) in guide and stops
  kVelocityThreshold,  // reference update: follow while faster than this
  kPositionThreshold,  // reference update: at rest, adopt the rest position beyond this
  kHoldStiffness,
  kHoldDamping,
  kTorqueLimit,
  kTorqueRateLimit,
  kBeta3Mode,  // 0 = constant, 1 = maximise the platform margin
  kBeta3Target,
  kBeta3Rate,  // rate limit of the beta_3 target in max-margin mode
  kMarginWarn,
  kMarginStop,
  kContactTorque,
  kCollisionTorque,
  kTrackingErrorMax,
  kGripperSpeed,
  kJogSpeedLinear,  // largest jog speed of the platform origin
  kJogSpeedAngular,
  kPlaybackSpeedLinear,  // default and largest playback speed (speed scale 1)
  kPlaybackSpeedAngular,
  kPlaybackAccelLinear,  // acceleration limit of jog and playback
  kPlaybackAccelAngular,
  kMoveToStartScale,  // share of the playback limits used by move_to_start
  kCount
};

inline constexpr std::size_t kParamCount = static_cast<std::size_t>(ParamId::kCount);

struct ParamInfo {
  ParamId id;
  std::string_view name;
  std::string_view unit;
  double min;
  double max;
  double default_value;
  bool safety_relevant;  // the UI asks for confirmation before changing it
  std::string_view description;
};

// Descriptor of every parameter, in ParamId order.
[[nodiscard]] const std::array<ParamInfo, kParamCount>& param_table() noexcept;
[[nodiscard]] const ParamInfo& param_info(ParamId id) noexcept;
[[nodiscard]] std::optional<ParamId> param_from_name(std::string_view name) noexcept;

// Current values, indexed by ParamId. Trivially copyable.
struct ParamSet {
  std::array<double, kParamCount> values{};
  [[nodiscard]] double operator[](ParamId id) const noexcept {
    return values[static_cast<std::size_t>(id)];
  }
  double& operator[](ParamId id) noexcept { return values[static_cast<std::size_t>(id)]; }
};

[[nodiscard]] ParamSet default_params() noexcept;

enum class ParamCheck : std::uint8_t { kOk, kNotFinite, kOutOfRange, kNotAnInteger, kInconsistent };

// Whether `value` may be given to `id` when the others are `current` (e.g. the stop level must
// stay below the warn level; the mode is 0 or 1).
[[nodiscard]] ParamCheck check_param(const ParamSet& current, ParamId id, double value) noexcept;
[[nodiscard]] std::string_view to_string(ParamCheck check) noexcept;

}  // namespace krhr::controller
