#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "control/kinematics/types.hpp"

namespace krhr::controller {

// What the drive layer tells the controller each cycle about the whole robot: the nine joints
// and the state of their drives and buses (one drive's own reading is canopen::DriveFeedback).
// Real CANopen drives and simulated ones look the same from here.
struct RobotFeedback {
  kin::Theta theta = kin::Theta::Zero();        // joint angles [rad]
  kin::Theta theta_dot = kin::Theta::Zero();    // joint rates [rad/s]
  std::array<bool, 9> fresh{};                  // feedback of this cycle arrived
  std::array<bool, 9> enabled{};                // CiA 402 operation enabled
  std::array<bool, 9> faulted{};                // CiA 402 fault or fault reaction active
  std::array<std::uint16_t, 9> emcy_code{};     // the drive's latest EMCY (0: none or reset)
  std::array<std::string_view, 9> emcy_text{};  // its CiA 301 text (static storage)
  bool positions_known = true;                  // joint offsets set (parking pose or homing)
  bool silent = false;                          // a drive missed more cycles than allowed
  std::array<bool, 9> lost{};                   // which: a host-side fault (feedback lost, ...)
  bool bus_fault = false;             // bus-off or another bus condition that stops traffic
  std::string_view bus_fault_name{};  // the bus that is off (static for the loop's life)
  std::uint64_t overruns = 0;         // control periods missed so far (from the loop)
};

enum class DriveRequest : std::uint8_t {
  kDisable,     // power stage off
  kEnable,      // operation enabled, torque applied
  kFaultReset,  // clear drive faults (then disabled)
};

struct ControllerOutput {
  kin::Theta torque_Nm = kin::Theta::Zero();
  DriveRequest drives = DriveRequest::kDisable;
};

}  // namespace krhr::controller
