#pragma once

// A hand-written CANopen host for the simulated-drive tests: it encodes and decodes the
// CiA 301 frames itself, independently of the drive's code, and talks over a real VirtualBus.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "control/can/virtual_bus.hpp"
#include "control/sim/sim_drive.hpp"

namespace krhr::sim::test {

inline can::CanFrame frame(std::uint32_t id, std::vector<std::uint8_t> bytes) {
  can::CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(bytes.size());
  for (std::size_t i = 0; i < bytes.size(); ++i)
    f.data[i] = bytes[i];
  return f;
}

inline std::uint32_t le(const can::CanFrame& f, std::size_t at, std::size_t n) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < n; ++i)
    v |= static_cast<std::uint32_t>(f.data[at + i]) << (8 * i);
  return v;
}

struct SdoReply {
  std::uint32_t abort = 0;  // 0: success
  std::vector<std::uint8_t> data;
  [[nodiscard]] std::uint32_t value() const {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < data.size() && i < 4; ++i)
      v |= static_cast<std::uint32_t>(data[i]) << (8 * i);
    return v;
  }
};

// Statusword masks and values of CiA 402 (Table "state coding").
struct StatePattern {
  std::uint16_t mask;
  std::uint16_t value;
};
inline constexpr StatePattern kNotReadyToSwitchOn{0x004F, 0x0000};
inline constexpr StatePattern kSwitchOnDisabled{0x004F, 0x0040};
inline constexpr StatePattern kReadyToSwitchOn{0x006F, 0x0021};
inline constexpr StatePattern kSwitchedOn{0x006F, 0x0023};
inline constexpr StatePattern kOperationEnabled{0x006F, 0x0027};
inline constexpr StatePattern kQuickStopActive{0x006F, 0x0007};
inline constexpr StatePattern kFaultReactionActive{0x004F, 0x000F};
inline constexpr StatePattern kFault{0x004F, 0x0008};

inline bool matches(std::uint16_t statusword, StatePattern p) {
  return (statusword & p.mask) == p.value;
}

class DriveBench {
 public:
  explicit DriveBench(SimDriveConfig config = {})
      : bus_(can::VirtualBus::Options{}), port_(bus_.open_port()), drive_(config) {
    drive_.connect(bus_);
  }

  SimDrive& drive() { return drive_; }
  can::VirtualBus& bus() { return bus_; }
  [[nodiscard]] std::uint8_t id() const { return drive_.node_id(); }

  void send(const can::CanFrame& f) { ASSERT_EQ(port_.send(f), can::SendResult::kOk); }
  std::vector<can::CanFrame> drain() {
    std::vector<can::CanFrame> frames;
    can::CanFrame f;
    while (port_.receive(f))
      frames.push_back(f);
    return frames;
  }
  std::vector<can::CanFrame> drain(std::uint32_t id) {
    std::vector<can::CanFrame> out;
    for (const auto& f : drain()) {
      if (f.id == id) out.push_back(f);
    }
    return out;
  }

  void nmt(std::uint8_t command, std::optional<std::uint8_t> node = std::nullopt) {
    send(frame(0x000, {command, node.value_or(id())}));
  }
  void start() { nmt(0x01); }
  void sync() { send(frame(0x080, {})); }
  void advance(std::chrono::nanoseconds dt) { drive_.advance_time(dt); }

  // --- SDO client (CiA 301) -------------------------------------------------------------
  // Sends one request and returns the one answer (fails the test if there is none).
  can::CanFrame exchange(const can::CanFrame& request) {
    drain();
    send(request);
    const auto answers = drain(0x580u + id());
    EXPECT_EQ(answers.size(), 1u) << "SDO request without exactly one answer";
    return answers.empty() ? can::CanFrame{} : answers.front();
  }
  can::CanFrame sdo_request(std::uint8_t command, std::uint16_t index, std::uint8_t sub,
                            std::uint32_t data = 0) {
    return frame(0x600u + id(),
                 {command, static_cast<std::uint8_t>(index), static_cast<std::uint8_t>(index >> 8),
                  sub, static_cast<std::uint8_t>(data), static_cast<std::uint8_t>(data >> 8),
                  static_cast<std::uint8_t>(data >> 16), static_cast<std::uint8_t>(data >> 24)});
  }

  // Upload, expedited or segmented as the server chooses.
  SdoReply upload(std::uint16_t index, std::uint8_t sub) {
    SdoReply reply;
    can::CanFrame r = exchange(sdo_request(0x40, index, sub));
    if (r.data[0] == 0x80) {
      reply.abort = le(r, 4, 4);
      return reply;
    }
    EXPECT_EQ(r.data[0] & 0xE0, 0x40) << "not an initiate upload response";
    EXPECT_EQ(le(r, 1, 2), index);
    EXPECT_EQ(r.data[3], sub);
    if ((r.data[0] & 0x02) != 0) {  // expedited
      const std::size_t n = (r.data[0] & 0x01) != 0 ? 4 - ((r.data[0] >> 2) & 0x03) : 4;
      reply.data.assign(r.data.begin() + 4, r.data.begin() + 4 + static_cast<std::ptrdiff_t>(n));
      return reply;
    }
    const std::uint32_t size = le(r, 4, 4);
    bool toggle = false;
    for (int guard = 0; guard < 64; ++guard) {
      can::CanFrame s =
          exchange(frame(0x600u + id(), {static_cast<std::uint8_t>(0x60 | (toggle ? 0x10 : 0)), 0,
                                         0, 0, 0, 0, 0, 0}));
      if (s.data[0] == 0x80) {
        reply.abort = le(s, 4, 4);
        return reply;
      }
      EXPECT_EQ(s.data[0] & 0xE0, 0x00) << "not an upload segment response";
      EXPECT_EQ((s.data[0] & 0x10) != 0, toggle) << "toggle bit";
      const std::size_t n = 7 - ((s.data[0] >> 1) & 0x07);
      reply.data.insert(reply.data.end(), s.data.begin() + 1,
                        s.data.begin() + 1 + static_cast<std::ptrdiff_t>(n));
      toggle = !toggle;
      if ((s.data[0] & 0x01) != 0) break;
    }
    EXPECT_EQ(reply.data.size(), size);
    return reply;
  }

  // Expedited download with the size indicated; returns the abort code (0: success).
  std::uint32_t download(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                         std::size_t size) {
    const auto command = static_cast<std::uint8_t>(0x23 | ((4 - size) << 2));
    can::CanFrame r = exchange(sdo_request(command, index, sub, value));
    if (r.data[0] == 0x80) return le(r, 4, 4);
    EXPECT_EQ(r.data[0], 0x60) << "not an initiate download response";
    EXPECT_EQ(le(r, 1, 2), index);
    EXPECT_EQ(r.data[3], sub);
    return 0;
  }
  std::uint32_t write_u8(std::uint16_t i, std::uint8_t s, std::uint32_t v) {
    return download(i, s, v, 1);
  }
  std::uint32_t write_u16(std::uint16_t i, std::uint8_t s, std::uint32_t v) {
    return download(i, s, v, 2);
  }
  std::uint32_t write_u32(std::uint16_t i, std::uint8_t s, std::uint32_t v) {
    return download(i, s, v, 4);
  }

  // Reads a value that must upload without abort.
  std::uint32_t read(std::uint16_t index, std::uint8_t sub = 0) {
    const SdoReply r = upload(index, sub);
    EXPECT_EQ(r.abort, 0u) << std::hex << "reading 0x" << index << " sub " << int{sub};
    return r.value();
  }
  std::uint16_t statusword() { return static_cast<std::uint16_t>(read(0x6041)); }
  void controlword(std::uint16_t cw) { ASSERT_EQ(write_u16(0x6040, 0, cw), 0u); }

  // RPDO1 with the default mapping: controlword, target torque.
  void rpdo1(std::uint16_t cw, std::int16_t torque_permille) {
    const auto t = static_cast<std::uint16_t>(torque_permille);
    send(frame(0x200u + id(), {static_cast<std::uint8_t>(cw), static_cast<std::uint8_t>(cw >> 8),
                               static_cast<std::uint8_t>(t), static_cast<std::uint8_t>(t >> 8)}));
  }

  // Pre-operational -> operational, cst mode, operation enabled (all by SDO), drained.
  // Like a host that uses only RPDO1, TPDO1 and TPDO2: the drive powers up with all four of
  // each valid (as an EPOS4 does), so the others are switched off first.
  void disable_unused_pdos() {
    for (std::uint16_t n = 1; n < 4; ++n)
      ASSERT_EQ(write_u32(0x1400 + n, 1, 0x80000000u | ((0x200u + 0x100u * n) + id())), 0u);
    for (std::uint16_t n = 2; n < 4; ++n)
      ASSERT_EQ(write_u32(0x1800 + n, 1, 0x80000000u | ((0x180u + 0x100u * n) + id())), 0u);
  }

  void enable_torque_mode() {
    disable_unused_pdos();
    ASSERT_EQ(write_u8(0x6060, 0, 10), 0u);
    controlword(0x06);
    controlword(0x07);
    controlword(0x0F);
    start();
    drain();
  }

 private:
  can::VirtualBus bus_;
  can::CanBus& port_;
  SimDrive drive_;
};

// The config the tests use unless they say otherwise: no velocity noise, so values are exact.
inline SimDriveConfig quiet_config() {
  SimDriveConfig c;
  c.velocity_noise_rad_s = 0.0;
  return c;
}

}  // namespace krhr::sim::test
