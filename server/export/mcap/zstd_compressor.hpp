#pragma once

#include <string>
#include <string_view>

namespace krhr::mcap {

// One zstd compression context, reused for every chunk (libzstd from Debian).
class ZstdCompressor {
 public:
  // level: 1 (fastest) .. 19 (smallest); 3 is zstd's default.
  explicit ZstdCompressor(int level);
  ~ZstdCompressor();
  ZstdCompressor(const ZstdCompressor&) = delete;
  ZstdCompressor& operator=(const ZstdCompressor&) = delete;

  // One zstd frame of `input` (its size recorded in the frame header) into `out`, replacing it.
  void compress(std::string_view input, std::string& out);

 private:
  void* context_;  // ZSTD_CCtx
  int level_;
};

}  // namespace krhr::mcap
