#pragma once

#include <chrono>
#include <concepts>
#include <cstdint>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "control/can/can_bus.hpp"
#include "control/canopen/byte_order.hpp"
#include "control/canopen/clock.hpp"

namespace krhr::canopen {

class SdoTransfer;

// An SDO transfer that failed: aborted by the server, aborted by us (timeout, protocol
// error), or not sendable. The message names the node, bus, object and the abort text.
class SdoError : public std::runtime_error {
 public:
  SdoError(const std::string& message, std::uint32_t abort_code)
      : std::runtime_error(message), abort_code_(abort_code) {}
  [[nodiscard]] std::uint32_t abort_code() const noexcept { return abort_code_; }

 private:
  std::uint32_t abort_code_;
};

// Blocking SDO client for set-up time, on any CanBus: sends a request, then polls the bus
// (wait_readable + receive) until the server answers or `timeout` passes without an answer
// (then it sends abort 0x05040000 and throws). Frames that are not this node's SDO responses
// go to the frame sink, so nothing (boot-up, EMCY, heartbeat) is lost silently.
class SdoClient {
 public:
  using FrameSink = std::function<void(const can::CanFrame&)>;

  SdoClient(can::CanBus& bus, std::uint8_t node_id, Clock& clock,
            std::chrono::nanoseconds timeout = std::chrono::milliseconds(200));

  [[nodiscard]] std::vector<std::uint8_t> upload(std::uint16_t index, std::uint8_t subindex);
  void download(std::uint16_t index, std::uint8_t subindex, std::span<const std::uint8_t> data);

  // Typed access for integer objects; the size the server reports must match sizeof(T).
  template <std::integral T>
  [[nodiscard]] T read(std::uint16_t index, std::uint8_t subindex) {
    const std::vector<std::uint8_t> bytes = upload(index, subindex);
    if (bytes.size() != sizeof(T)) throw_size_mismatch(index, subindex, bytes.size(), sizeof(T));
    return load_le<T>(bytes.data());
  }
  template <std::integral T>
  void write(std::uint16_t index, std::uint8_t subindex, T value) {
    std::uint8_t bytes[sizeof(T)];
    store_le<T>(bytes, value);
    download(index, subindex, bytes);
  }

  void set_frame_sink(FrameSink sink) { sink_ = std::move(sink); }

  [[nodiscard]] std::uint8_t node_id() const noexcept { return node_id_; }
  [[nodiscard]] can::CanBus& bus() const noexcept { return bus_; }
  // "node 3 on can0, object 0x6061:00": the prefix of every message about an object.
  [[nodiscard]] std::string describe(std::uint16_t index, std::uint8_t subindex) const;

 private:
  void run(SdoTransfer& transfer, const char* what);
  [[noreturn]] void throw_size_mismatch(std::uint16_t index, std::uint8_t subindex, std::size_t got,
                                        std::size_t expected) const;

  can::CanBus& bus_;
  std::uint8_t node_id_;
  Clock& clock_;
  std::chrono::nanoseconds timeout_;
  FrameSink sink_;
};

// "0x6061:00"
[[nodiscard]] std::string format_object(std::uint16_t index, std::uint8_t subindex);

}  // namespace krhr::canopen
