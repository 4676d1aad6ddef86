#include "control/canopen/sdo_transfer.hpp"

#include <algorithm>
#include <utility>

#include "control/canopen/byte_order.hpp"
#include "control/canopen/cob_id.hpp"
#include "control/canopen/sdo_abort.hpp"

namespace krhr::canopen {
namespace {
// Command byte fields (CiA 301 SDO protocols).
constexpr std::uint8_t kSpecifierMask = 0xE0;
constexpr std::uint8_t kToggle = 0x10;
constexpr std::uint8_t kExpedited = 0x02;
constexpr std::uint8_t kSizeIndicated = 0x01;
constexpr std::uint8_t kLastSegment = 0x01;
constexpr std::uint8_t kAbortCommand = 0x80;

// Client command specifiers (ccs << 5).
constexpr std::uint8_t kCcsDownloadSegment = 0x00;
constexpr std::uint8_t kCcsInitiateDownload = 0x20;
constexpr std::uint8_t kCcsInitiateUpload = 0x40;
constexpr std::uint8_t kCcsUploadSegment = 0x60;
// Server command specifiers (scs << 5).
constexpr std::uint8_t kScsUploadSegment = 0x00;
constexpr std::uint8_t kScsDownloadSegment = 0x20;
constexpr std::uint8_t kScsInitiateUpload = 0x40;
constexpr std::uint8_t kScsInitiateDownload = 0x60;

constexpr std::size_t kSegmentBytes = 7;
}  // namespace

SdoTransfer::SdoTransfer(Direction direction, std::uint8_t node_id, std::uint16_t index,
                         std::uint8_t subindex)
    : direction_(direction), node_id_(node_id), index_(index), subindex_(subindex) {}

SdoTransfer SdoTransfer::upload(std::uint8_t node_id, std::uint16_t index, std::uint8_t subindex) {
  return SdoTransfer(Direction::kUpload, node_id, index, subindex);
}

SdoTransfer SdoTransfer::download(std::uint8_t node_id, std::uint16_t index, std::uint8_t subindex,
                                  std::vector<std::uint8_t> data) {
  SdoTransfer t(Direction::kDownload, node_id, index, subindex);
  t.data_ = std::move(data);
  t.segmented_ = t.data_.size() > 4 || t.data_.empty();
  return t;
}

can::CanFrame SdoTransfer::request_frame() const noexcept {
  can::CanFrame f;
  f.id = kSdoRxBase + node_id_;
  f.dlc = 8;
  return f;
}

can::CanFrame SdoTransfer::first_request() const noexcept {
  can::CanFrame f = request_frame();
  store_le<std::uint16_t>(&f.data[1], index_);
  f.data[3] = subindex_;
  if (direction_ == Direction::kUpload) {
    f.data[0] = kCcsInitiateUpload;
  } else if (!segmented_) {
    const auto n = static_cast<std::uint8_t>(4 - data_.size());
    f.data[0] =
        static_cast<std::uint8_t>(kCcsInitiateDownload | (n << 2) | kExpedited | kSizeIndicated);
    std::copy(data_.begin(), data_.end(), f.data.begin() + 4);
  } else {
    f.data[0] = kCcsInitiateDownload | kSizeIndicated;
    store_le<std::uint32_t>(&f.data[4], static_cast<std::uint32_t>(data_.size()));
  }
  return f;
}

can::CanFrame SdoTransfer::abort_frame(std::uint32_t code) const noexcept {
  can::CanFrame f = request_frame();
  f.data[0] = kAbortCommand;
  store_le<std::uint16_t>(&f.data[1], index_);
  f.data[3] = subindex_;
  store_le<std::uint32_t>(&f.data[4], code);
  return f;
}

SdoStep SdoTransfer::abort_step(std::uint32_t code) const noexcept {
  SdoStep s;
  s.kind = SdoStep::Kind::kAborted;
  s.abort_code = code;
  s.frame = abort_frame(code);
  return s;
}

SdoStep SdoTransfer::send_step(const can::CanFrame& frame) const noexcept {
  SdoStep s;
  s.kind = SdoStep::Kind::kSend;
  s.frame = frame;
  return s;
}

bool SdoTransfer::multiplexer_matches(const can::CanFrame& response) const noexcept {
  return load_le<std::uint16_t>(&response.data[1]) == index_ && response.data[3] == subindex_;
}

SdoStep SdoTransfer::on_response(const can::CanFrame& response) {
  if (response.dlc != 8) return abort_step(kAbortCommandSpecifier);
  if (response.data[0] == kAbortCommand) {
    SdoStep s;
    s.kind = SdoStep::Kind::kAborted;
    s.abort_code = load_le<std::uint32_t>(&response.data[4]);
    s.aborted_by_server = true;
    return s;
  }
  return direction_ == Direction::kUpload ? on_upload_response(response)
                                          : on_download_response(response);
}

can::CanFrame SdoTransfer::next_download_segment() noexcept {
  can::CanFrame f = request_frame();
  const std::size_t n = std::min(kSegmentBytes, data_.size() - offset_);
  std::copy_n(data_.begin() + static_cast<std::ptrdiff_t>(offset_), n, f.data.begin() + 1);
  offset_ += n;
  last_segment_sent_ = offset_ == data_.size();
  const auto unused = static_cast<std::uint8_t>(kSegmentBytes - n);
  f.data[0] = static_cast<std::uint8_t>(kCcsDownloadSegment | (toggle_ ? kToggle : 0) |
                                        (unused << 1) | (last_segment_sent_ ? kLastSegment : 0));
  return f;
}

SdoStep SdoTransfer::on_download_response(const can::CanFrame& response) {
  const std::uint8_t cmd = response.data[0];
  if (!initiated_) {
    if ((cmd & kSpecifierMask) != kScsInitiateDownload) return abort_step(kAbortCommandSpecifier);
    if (!multiplexer_matches(response)) return abort_step(kAbortGeneral);
    initiated_ = true;
    if (!segmented_) return SdoStep{};
    toggle_ = false;
    return send_step(next_download_segment());
  }
  if ((cmd & kSpecifierMask) != kScsDownloadSegment) return abort_step(kAbortCommandSpecifier);
  if (((cmd & kToggle) != 0) != toggle_) return abort_step(kAbortToggleBit);
  if (last_segment_sent_) return SdoStep{};
  toggle_ = !toggle_;
  return send_step(next_download_segment());
}

SdoStep SdoTransfer::on_upload_response(const can::CanFrame& response) {
  const std::uint8_t cmd = response.data[0];
  if (!initiated_) {
    if ((cmd & kSpecifierMask) != kScsInitiateUpload) return abort_step(kAbortCommandSpecifier);
    if (!multiplexer_matches(response)) return abort_step(kAbortGeneral);
    initiated_ = true;
    if ((cmd & kExpedited) != 0) {
      size_indicated_ = (cmd & kSizeIndicated) != 0;
      const std::size_t n = size_indicated_ ? 4u - ((cmd >> 2) & 0x3u) : 4u;
      data_.assign(response.data.begin() + 4, response.data.begin() + 4 + n);
      return SdoStep{};
    }
    segmented_ = true;
    size_indicated_ = (cmd & kSizeIndicated) != 0;
    indicated_size_ = load_le<std::uint32_t>(&response.data[4]);
    if (size_indicated_ && indicated_size_ > kMaxUploadBytes) return abort_step(kAbortOutOfMemory);
    toggle_ = false;
  } else {
    if ((cmd & kSpecifierMask) != kScsUploadSegment) return abort_step(kAbortCommandSpecifier);
    if (((cmd & kToggle) != 0) != toggle_) return abort_step(kAbortToggleBit);
    const std::size_t n = kSegmentBytes - ((cmd >> 1) & 0x7u);
    if (data_.size() + n > kMaxUploadBytes) return abort_step(kAbortOutOfMemory);
    data_.insert(data_.end(), response.data.begin() + 1, response.data.begin() + 1 + n);
    if ((cmd & kLastSegment) != 0) {
      if (size_indicated_ && data_.size() != indicated_size_) {
        return abort_step(kAbortLengthMismatch);
      }
      return SdoStep{};
    }
    toggle_ = !toggle_;
  }
  can::CanFrame f = request_frame();
  f.data[0] = static_cast<std::uint8_t>(kCcsUploadSegment | (toggle_ ? kToggle : 0));
  return send_step(f);
}

}  // namespace krhr::canopen
