#pragma once

#include <cstdint>
#include <vector>

#include "control/can/can_frame.hpp"

namespace krhr::canopen {

// What the client does after a server response.
struct SdoStep {
  enum class Kind : std::uint8_t {
    kSend,     // send `frame` (the next segment request) and wait for the answer
    kDone,     // the transfer is complete
    kAborted,  // the transfer failed with `abort_code`
  };
  Kind kind = Kind::kDone;
  can::CanFrame frame{};
  std::uint32_t abort_code = 0;
  // kAborted: true when the server sent the abort; otherwise the client must send `frame`
  // (an abort transfer request) to tell the server.
  bool aborted_by_server = false;
};

// The CiA 301 SDO client protocol for one transfer (expedited or segmented upload and
// download), without any I/O: first_request() starts it, on_response() consumes each answer of
// the server (COB-ID 0x580 + node) and says what to do next. Set-up time only (allocates).
class SdoTransfer {
 public:
  enum class Direction : std::uint8_t { kUpload, kDownload };

  static SdoTransfer upload(std::uint8_t node_id, std::uint16_t index, std::uint8_t subindex);
  static SdoTransfer download(std::uint8_t node_id, std::uint16_t index, std::uint8_t subindex,
                              std::vector<std::uint8_t> data);

  [[nodiscard]] can::CanFrame first_request() const noexcept;
  [[nodiscard]] SdoStep on_response(const can::CanFrame& response);
  // Abort transfer request (client -> server) with `code`.
  [[nodiscard]] can::CanFrame abort_frame(std::uint32_t code) const noexcept;

  // The uploaded value once an upload is done.
  [[nodiscard]] const std::vector<std::uint8_t>& data() const noexcept { return data_; }
  [[nodiscard]] Direction direction() const noexcept { return direction_; }
  [[nodiscard]] bool segmented() const noexcept { return segmented_; }
  // Upload: whether the server stated the size (an expedited answer may leave it open: then
  // data() holds all 4 bytes and the object's type decides).
  [[nodiscard]] bool size_indicated() const noexcept { return size_indicated_; }

  // Largest value an upload accepts (more is aborted with "out of memory").
  static constexpr std::size_t kMaxUploadBytes = 4096;

 private:
  SdoTransfer(Direction direction, std::uint8_t node_id, std::uint16_t index,
              std::uint8_t subindex);
  [[nodiscard]] can::CanFrame request_frame() const noexcept;
  [[nodiscard]] SdoStep abort_step(std::uint32_t code) const noexcept;
  [[nodiscard]] SdoStep send_step(const can::CanFrame& frame) const noexcept;
  [[nodiscard]] bool multiplexer_matches(const can::CanFrame& response) const noexcept;
  [[nodiscard]] can::CanFrame next_download_segment() noexcept;
  [[nodiscard]] SdoStep on_upload_response(const can::CanFrame& response);
  [[nodiscard]] SdoStep on_download_response(const can::CanFrame& response);

  Direction direction_;
  std::uint8_t node_id_;
  std::uint16_t index_;
  std::uint8_t subindex_;
  std::vector<std::uint8_t> data_;  // download: what to send; upload: what arrived
  bool segmented_ = false;
  bool initiated_ = false;  // the initiate response has been received
  bool toggle_ = false;     // toggle bit of the segment in flight
  std::size_t offset_ = 0;  // download: bytes already sent in segments
  bool last_segment_sent_ = false;
  bool size_indicated_ = false;
  std::uint32_t indicated_size_ = 0;
};

}  // namespace krhr::canopen
