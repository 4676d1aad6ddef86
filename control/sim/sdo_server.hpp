#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>

#include "control/can/can_frame.hpp"
#include "control/sim/object_dictionary.hpp"

namespace krhr::sim {

// CiA 301 SDO server (expedited and segmented upload and download; block transfers are
// refused with kCommandSpecifier). It works on frame payloads only: the owner routes the
// client->server frames (0x600 + node) in and sends the answers (0x580 + node) out.
// Allocation-free and noexcept.
class SdoServer {
 public:
  static constexpr std::size_t kMaxTransferBytes = ObjectDictionary::kMaxTextBytes;

  explicit SdoServer(ObjectDictionary& dictionary) noexcept : od_(dictionary) {}

  // Handles one request. Returns true when `response` (dlc 8, id left 0) must be sent.
  [[nodiscard]] bool handle(const can::CanFrame& request, can::CanFrame& response) noexcept;

  // A segmented transfer idle for longer than the timeout is aborted with kTimeout:
  // returns true and fills `response` with that abort.
  [[nodiscard]] bool advance_time(std::chrono::nanoseconds dt, can::CanFrame& response) noexcept;
  void set_timeout(std::chrono::nanoseconds timeout) noexcept { timeout_ = timeout; }

  // Drops any transfer in progress without answering (NMT reset, stop).
  void reset() noexcept { state_ = State::kIdle; }
  [[nodiscard]] bool transfer_in_progress() const noexcept { return state_ != State::kIdle; }

 private:
  enum class State : std::uint8_t { kIdle, kUploading, kDownloading };

  bool initiate_upload(can::CanFrame& response) noexcept;
  bool upload_segment(const can::CanFrame& request, can::CanFrame& response) noexcept;
  bool initiate_download(const can::CanFrame& request, can::CanFrame& response) noexcept;
  bool download_segment(const can::CanFrame& request, can::CanFrame& response) noexcept;
  bool abort(SdoAbort code, can::CanFrame& response) noexcept;

  ObjectDictionary& od_;
  State state_ = State::kIdle;
  std::uint16_t index_ = 0;
  std::uint8_t subindex_ = 0;
  EntryId entry_ = kNoEntry;
  bool toggle_ = false;
  bool size_indicated_ = false;
  std::size_t size_ = 0;    // bytes of the whole transfer (download: as indicated)
  std::size_t offset_ = 0;  // bytes transferred so far
  std::array<std::uint8_t, kMaxTransferBytes> buffer_{};
  std::chrono::nanoseconds timeout_ = std::chrono::seconds(1);
  std::chrono::nanoseconds idle_{0};
};

}  // namespace krhr::sim
