#include "server/store/sample_overview.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace krhr::store {
namespace {

constexpr std::size_t kColumns = kValueColumns.size();
constexpr std::size_t kFlagBytes = (kColumns + 7) / 8;
constexpr std::size_t kBlobBytes = 2 * kColumns * sizeof(double) + kFlagBytes;

static_assert(std::endian::native == std::endian::little,
              "the overview blob stores little-endian doubles as they are in memory");

}  // namespace

std::string OverviewBucket::encode_extremes() const {
  std::string blob(kBlobBytes, '\0');
  char* out = blob.data();
  for (std::size_t c = 0; c < kColumns; ++c) {
    std::memcpy(out, &min[c], sizeof(double));
    std::memcpy(out + sizeof(double), &max[c], sizeof(double));
    out += 2 * sizeof(double);
  }
  for (std::size_t c = 0; c < kColumns; ++c) {
    if (min_first[c]) out[c / 8] = static_cast<char>(out[c / 8] | (1 << (c % 8)));
  }
  return blob;
}

bool OverviewBucket::decode_extremes(std::string_view blob) {
  if (blob.size() != kBlobBytes) return false;
  const char* in = blob.data();
  for (std::size_t c = 0; c < kColumns; ++c) {
    std::memcpy(&min[c], in, sizeof(double));
    std::memcpy(&max[c], in + sizeof(double), sizeof(double));
    in += 2 * sizeof(double);
  }
  for (std::size_t c = 0; c < kColumns; ++c)
    min_first[c] = ((static_cast<unsigned char>(in[c / 8]) >> (c % 8)) & 1U) != 0;
  return true;
}

void OverviewBuilder::add(const rt::Sample& sample, std::vector<OverviewBucket>& done) {
  if (!std::isfinite(sample.t_s)) return;
  const auto bucket = static_cast<std::int64_t>(std::floor(sample.t_s / kOverviewBucket_s));
  if (open_ && open_->bucket != bucket) {
    done.push_back(std::move(*open_));
    open_.reset();
  }
  const std::string_view mode = controller::to_string(sample.mode);
  if (!open_) {
    open_.emplace();
    OverviewBucket& b = *open_;
    b.bucket = bucket;
    b.t_first = sample.t_s;
    b.mode_first = mode;
    b.min.fill(std::numeric_limits<double>::quiet_NaN());
    b.max.fill(std::numeric_limits<double>::quiet_NaN());
    min_at_.fill(0);
    max_at_.fill(0);
  }
  OverviewBucket& b = *open_;
  b.t_last = sample.t_s;
  b.mode_last = mode;
  const SampleValues values = sample_values(sample);
  for (std::size_t c = 0; c < kColumns; ++c) {
    const double v = values[c];
    if (std::isnan(v)) continue;
    if (std::isnan(b.min[c]) || v < b.min[c]) b.min[c] = v, min_at_[c] = b.rows;
    if (std::isnan(b.max[c]) || v > b.max[c]) b.max[c] = v, max_at_[c] = b.rows;
    b.min_first[c] = min_at_[c] <= max_at_[c];
  }
  ++b.rows;
}

}  // namespace krhr::store
