#include "control/sim/sdo_server.hpp"

#include <algorithm>
#include <span>

namespace krhr::sim {
namespace {

// Command specifiers (bits 5..7 of byte 0).
constexpr std::uint8_t kCcsDownloadSegment = 0;
constexpr std::uint8_t kCcsInitiateDownload = 1;
constexpr std::uint8_t kCcsInitiateUpload = 2;
constexpr std::uint8_t kCcsUploadSegment = 3;
constexpr std::uint8_t kCcsAbort = 4;

constexpr std::uint8_t kScsUploadSegment = 0 << 5;
constexpr std::uint8_t kScsDownloadSegment = 1 << 5;
constexpr std::uint8_t kScsInitiateUpload = 2 << 5;
constexpr std::uint8_t kScsInitiateDownload = 3 << 5;
constexpr std::uint8_t kScsAbort = 4 << 5;

constexpr std::uint8_t kToggleBit = 0x10;
constexpr std::size_t kSegmentBytes = 7;

void start_response(can::CanFrame& response, std::uint8_t command) noexcept {
  response = can::CanFrame{};
  response.dlc = 8;
  response.data[0] = command;
}

void put_multiplexer(can::CanFrame& response, std::uint16_t index, std::uint8_t sub) noexcept {
  response.data[1] = static_cast<std::uint8_t>(index & 0xFF);
  response.data[2] = static_cast<std::uint8_t>(index >> 8);
  response.data[3] = sub;
}

void put_u32(can::CanFrame& frame, std::size_t at, std::uint32_t v) noexcept {
  for (std::size_t i = 0; i < 4; ++i)
    frame.data[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

std::uint32_t get_u32(const can::CanFrame& frame, std::size_t at) noexcept {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i)
    v |= static_cast<std::uint32_t>(frame.data[at + i]) << (8 * i);
  return v;
}

}  // namespace

bool SdoServer::handle(const can::CanFrame& request, can::CanFrame& response) noexcept {
  idle_ = std::chrono::nanoseconds{0};
  const std::uint8_t ccs = request.data[0] >> 5;
  if (ccs == kCcsAbort) {
    state_ = State::kIdle;
    return false;
  }
  if (ccs == kCcsInitiateUpload || ccs == kCcsInitiateDownload) {
    // A new initiate replaces any transfer in progress.
    state_ = State::kIdle;
    index_ = static_cast<std::uint16_t>(request.data[1] | (request.data[2] << 8));
    subindex_ = request.data[3];
  }
  if (request.dlc != 8) return abort(SdoAbort::kCommandSpecifier, response);
  switch (ccs) {
    case kCcsInitiateUpload:
      return initiate_upload(response);
    case kCcsUploadSegment:
      return upload_segment(request, response);
    case kCcsInitiateDownload:
      return initiate_download(request, response);
    case kCcsDownloadSegment:
      return download_segment(request, response);
    default:  // block transfers and reserved specifiers
      return abort(SdoAbort::kCommandSpecifier, response);
  }
}

bool SdoServer::advance_time(std::chrono::nanoseconds dt, can::CanFrame& response) noexcept {
  if (state_ == State::kIdle) return false;
  idle_ += dt;
  if (idle_ <= timeout_) return false;
  return abort(SdoAbort::kTimeout, response);
}

bool SdoServer::abort(SdoAbort code, can::CanFrame& response) noexcept {
  state_ = State::kIdle;
  start_response(response, kScsAbort);
  put_multiplexer(response, index_, subindex_);
  put_u32(response, 4, static_cast<std::uint32_t>(code));
  return true;
}

bool SdoServer::initiate_upload(can::CanFrame& response) noexcept {
  EntryId id = kNoEntry;
  SdoAbort verdict = od_.locate(index_, subindex_, id);
  if (verdict != SdoAbort::kNone) return abort(verdict, response);
  std::size_t size = 0;
  verdict = od_.read(id, buffer_, size);
  if (verdict != SdoAbort::kNone) return abort(verdict, response);

  if (size > 0 && size <= 4) {
    // Expedited, size indicated: n = 4 - size bytes carry no data.
    start_response(response,
                   static_cast<std::uint8_t>(kScsInitiateUpload | ((4 - size) << 2) | 0x02 | 0x01));
    put_multiplexer(response, index_, subindex_);
    std::copy_n(buffer_.begin(), size, response.data.begin() + 4);
    return true;
  }
  start_response(response, kScsInitiateUpload | 0x01);
  put_multiplexer(response, index_, subindex_);
  put_u32(response, 4, static_cast<std::uint32_t>(size));
  state_ = State::kUploading;
  entry_ = id;
  size_ = size;
  offset_ = 0;
  toggle_ = false;
  return true;
}

bool SdoServer::upload_segment(const can::CanFrame& request, can::CanFrame& response) noexcept {
  if (state_ != State::kUploading) return abort(SdoAbort::kCommandSpecifier, response);
  const bool toggle = (request.data[0] & kToggleBit) != 0;
  if (toggle != toggle_) return abort(SdoAbort::kToggleBit, response);

  const std::size_t n = std::min(kSegmentBytes, size_ - offset_);
  const bool last = offset_ + n == size_;
  start_response(response, static_cast<std::uint8_t>(kScsUploadSegment | (toggle ? kToggleBit : 0) |
                                                     ((kSegmentBytes - n) << 1) | (last ? 1 : 0)));
  std::copy_n(buffer_.begin() + static_cast<std::ptrdiff_t>(offset_), n, response.data.begin() + 1);
  offset_ += n;
  toggle_ = !toggle_;
  if (last) state_ = State::kIdle;
  return true;
}

bool SdoServer::initiate_download(const can::CanFrame& request, can::CanFrame& response) noexcept {
  EntryId id = kNoEntry;
  SdoAbort verdict = od_.locate(index_, subindex_, id);
  if (verdict != SdoAbort::kNone) return abort(verdict, response);

  const std::uint8_t command = request.data[0];
  const bool expedited = (command & 0x02) != 0;
  const bool size_indicated = (command & 0x01) != 0;
  if (expedited) {
    const std::size_t object_size = od_.size_bytes(id);
    std::size_t size = size_indicated ? 4 - ((command >> 2) & 0x03) : object_size;
    if (od_.entry(id).access != Access::kRw) return abort(SdoAbort::kReadOnly, response);
    const bool text = od_.entry(id).type == DataType::kVisibleString;
    if (size == 0 || size > 4 || (!text && size != object_size))
      return abort(SdoAbort::kLengthMismatch, response);
    verdict = od_.write(id, std::span<const std::uint8_t>(request.data.data() + 4, size));
    if (verdict != SdoAbort::kNone) return abort(verdict, response);
    start_response(response, kScsInitiateDownload);
    put_multiplexer(response, index_, subindex_);
    return true;
  }

  const std::size_t size = size_indicated ? get_u32(request, 4) : 0;
  verdict = od_.check_download(id, size);
  if (verdict != SdoAbort::kNone) return abort(verdict, response);
  if (size > kMaxTransferBytes) return abort(SdoAbort::kLengthTooHigh, response);
  state_ = State::kDownloading;
  entry_ = id;
  size_indicated_ = size_indicated;
  size_ = size;
  offset_ = 0;
  toggle_ = false;
  start_response(response, kScsInitiateDownload);
  put_multiplexer(response, index_, subindex_);
  return true;
}

bool SdoServer::download_segment(const can::CanFrame& request, can::CanFrame& response) noexcept {
  if (state_ != State::kDownloading) return abort(SdoAbort::kCommandSpecifier, response);
  const std::uint8_t command = request.data[0];
  const bool toggle = (command & kToggleBit) != 0;
  if (toggle != toggle_) return abort(SdoAbort::kToggleBit, response);
  const std::size_t n = kSegmentBytes - ((command >> 1) & 0x07);
  const bool last = (command & 0x01) != 0;
  const std::size_t limit = size_indicated_ ? size_ : kMaxTransferBytes;
  if (offset_ + n > limit) return abort(SdoAbort::kLengthTooHigh, response);
  std::copy_n(request.data.begin() + 1, n, buffer_.begin() + static_cast<std::ptrdiff_t>(offset_));
  offset_ += n;

  if (last) {
    if (size_indicated_ && offset_ != size_) return abort(SdoAbort::kLengthTooLow, response);
    const SdoAbort verdict =
        od_.write(entry_, std::span<const std::uint8_t>(buffer_.data(), offset_));
    if (verdict != SdoAbort::kNone) return abort(verdict, response);
    state_ = State::kIdle;
  }
  start_response(response,
                 static_cast<std::uint8_t>(kScsDownloadSegment | (toggle ? kToggleBit : 0)));
  toggle_ = !toggle_;
  return true;
}

}  // namespace krhr::sim
