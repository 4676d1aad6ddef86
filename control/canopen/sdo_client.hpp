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

  // `size_known` (when given) is false for an expedited answer without the size bit: it
  // carries 4 bytes, of which the object's type decides how many count (CiA 301 allows it).
  [[nodiscard]] std::vector<std::uint8_t> upload(std::uint16_t index, std::uint8_t subindex,
                                                 bool* size_known = nullptr);
  void download(std::uint16_t index, std::uint8_t subindex, std::span<const std::uint8_t> data);

  // Typed access for integer objects: the size the server reports must match sizeof(T); an
  // expedited answer without the size bit is read as the type's sizeof(T) first bytes.
  template <std::integral T>
  [[nodiscard]] T read(std::uint16_t index, std::uint8_t subindex) {
    bool size_known = true;
    const std::vector<std::uint8_t> bytes = upload(index, subindex, &size_known);
    if (bytes.size() != sizeof(T) && !(!size_known && sizeof(T) < bytes.size())) {
      throw_size_mismatch(index, subindex, bytes.size(), sizeof(T));
    }
    return load_le<T>(bytes.data());
  }
  template <std::integral T>
  void write(std::uint16_t index, std::uint8_t subindex, T value) {
    std::uint8_t bytes[sizeof(T)];
    store_le<T>(bytes, value);
    download(index, subindex, bytes);
  }

  void set_frame_sink(FrameSink sink) { sink_ = std::move(sink); }
  // Called before every request and at least every `period` while an answer is awaited: set-up
  // code that must keep the host's heartbeat going while it talks SDO (shutdown).
  void set_keep_alive(std::function<void()> hook, std::chrono::nanoseconds period) {
    keep_alive_ = std::move(hook);
    keep_alive_period_ = period;
  }

  [[nodiscard]] std::uint8_t node_id() const noexcept { return node_id_; }
  [[nodiscard]] can::CanBus& bus() const noexcept { return bus_; }
  [[nodiscard]] Clock& clock() const noexcept { return clock_; }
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
  std::function<void()> keep_alive_;
  std::chrono::nanoseconds keep_alive_period_{0};
};

// "0x6061:00"
[[nodiscard]] std::string format_object(std::uint16_t index, std::uint8_t subindex);

}  // namespace krhr::canopen
