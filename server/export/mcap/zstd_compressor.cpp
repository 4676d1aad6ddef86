#include "server/export/mcap/zstd_compressor.hpp"

#include <zstd.h>

#include <new>
#include <stdexcept>

namespace krhr::mcap {

ZstdCompressor::ZstdCompressor(int level) : context_(ZSTD_createCCtx()), level_(level) {
  if (context_ == nullptr) throw std::bad_alloc();
  if (level < 1 || level > ZSTD_maxCLevel()) {
    ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(context_));
    throw std::invalid_argument("zstd level " + std::to_string(level) + " outside 1.." +
                                std::to_string(ZSTD_maxCLevel()));
  }
}

ZstdCompressor::~ZstdCompressor() {
  ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(context_));
}

void ZstdCompressor::compress(std::string_view input, std::string& out) {
  out.resize(ZSTD_compressBound(input.size()));
  const std::size_t n = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(context_), out.data(), out.size(),
                                          input.data(), input.size(), level_);
  if (ZSTD_isError(n) != 0) {
    throw std::runtime_error(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
  }
  out.resize(n);
}

}  // namespace krhr::mcap
