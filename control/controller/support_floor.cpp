#include "control/controller/support_floor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace krhr::controller {
namespace {

constexpr double kGravity_m_s2 = 9.81;

double catch_time_s() noexcept {
  return std::sqrt(2.0 * kCatchDrop_m / kGravity_m_s2);
}

}  // namespace

double support_need_Nm(const kin::Theta& gravity_Nm) noexcept {
  return gravity_Nm.allFinite() ? gravity_Nm.cwiseAbs().maxCoeff() : 0.0;
}

SupportFloors support_floors(double need_Nm) noexcept {
  SupportFloors f;
  f.need_Nm = need_Nm;
  f.torque_limit_Nm = kTorqueHeadroom * need_Nm;
  f.torque_rate_Nm_s = kTorqueHeadroom * need_Nm / catch_time_s();
  f.stiffness_Nm_rad = (kTorqueHeadroom - 1.0) * need_Nm / kSagMax_rad;
  return f;
}

bool support_allows(const SupportFloors& f, ParamId id, double value, char* message,
                    std::size_t size) noexcept {
  const char* what = nullptr;
  double floor = 0;
  switch (id) {
    case ParamId::kTorqueLimit:
      floor = f.torque_limit_Nm;
      what = "is 1.1 x the %.3g N m carrying the payload here";
      break;
    case ParamId::kTorqueRateLimit:
      floor = f.torque_rate_Nm_s;
      what = "reaches 1.1 x the %.3g N m carrying it before it falls 2 mm";
      break;
    case ParamId::kHoldStiffness:
    case ParamId::kGuideStiffness:
      floor = f.stiffness_Nm_rad;
      what = "carries 10 %% of the %.3g N m gravity torque within 0.01 rad";
      break;
    default:
      return true;
  }
  // NaN never passes; -0.0 and denormals are below any positive floor.
  if (value >= floor && floor == floor) return true;
  const ParamInfo& info = param_info(id);
  char reason[96];
  std::snprintf(reason, sizeof reason, what, f.need_Nm);
  std::snprintf(message, size, "%s %.3g is below %.3g %s, which %s", info.name.data(), value, floor,
                info.unit.data(), reason);
  return false;
}

ParamId first_unsupported(const SupportFloors& f, const ParamSet& params, char* message,
                          std::size_t size) noexcept {
  for (const ParamId id : {ParamId::kTorqueLimit, ParamId::kTorqueRateLimit,
                           ParamId::kHoldStiffness, ParamId::kGuideStiffness}) {
    if (!support_allows(f, id, params[id], message, size)) return id;
  }
  return ParamId::kCount;
}

double support_clamp_Nm(double torque_limit_Nm, double gravity_Nm, double ceiling_Nm) noexcept {
  const double carry = std::isfinite(gravity_Nm) ? kTorqueHeadroom * std::abs(gravity_Nm) : 0.0;
  return std::min(std::max(torque_limit_Nm, carry), ceiling_Nm);
}

}  // namespace krhr::controller
