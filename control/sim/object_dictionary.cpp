#include "control/sim/object_dictionary.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace krhr::sim {
namespace {

constexpr std::uint32_t key_of(std::uint16_t index, std::uint8_t subindex) noexcept {
  return (static_cast<std::uint32_t>(index) << 8) | subindex;
}

std::string name_of(std::uint16_t index, std::uint8_t subindex) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "0x%04X sub %u", index, static_cast<unsigned>(subindex));
  return buffer;
}

// Bits a numeric type keeps; stored values carry no bits above their size.
constexpr std::uint32_t mask_of(DataType type) noexcept {
  const std::size_t n = size_of(type);
  return n >= 4 ? 0xFFFFFFFFu : (1u << (8 * n)) - 1u;
}

}  // namespace

ObjectDictionary::ObjectDictionary(std::span<const ObjectEntry> entries) {
  slots_.reserve(entries.size());
  for (const ObjectEntry& e : entries) {
    Slot slot;
    slot.meta = e;
    slot.meta.default_text = {};
    if (e.type == DataType::kVisibleString) {
      if (e.default_text.size() > kMaxTextBytes) {
        throw std::invalid_argument("object dictionary: text of " + name_of(e.index, e.subindex) +
                                    " is " + std::to_string(e.default_text.size()) +
                                    " bytes, at most " + std::to_string(kMaxTextBytes) +
                                    " allowed");
      }
      slot.text.reserve(kMaxTextBytes);  // a writable text changes without allocating
      slot.text = std::string(e.default_text);
      slot.default_text = slot.text;
    } else {
      slot.meta.default_value = e.default_value & mask_of(e.type);
      const std::int64_t v = numeric_value(e.type, slot.meta.default_value);
      if (e.access == Access::kRw && (v < e.min || v > e.max)) {
        throw std::invalid_argument("object dictionary: default " + std::to_string(v) + " of " +
                                    name_of(e.index, e.subindex) + " outside [" +
                                    std::to_string(e.min) + ", " + std::to_string(e.max) + "]");
      }
      slot.value = slot.meta.default_value;
    }
    slots_.push_back(std::move(slot));
  }
  std::sort(slots_.begin(), slots_.end(), [](const Slot& a, const Slot& b) {
    return key_of(a.meta.index, a.meta.subindex) < key_of(b.meta.index, b.meta.subindex);
  });
  for (std::size_t i = 1; i < slots_.size(); ++i) {
    const auto& m = slots_[i].meta;
    if (key_of(m.index, m.subindex) ==
        key_of(slots_[i - 1].meta.index, slots_[i - 1].meta.subindex))
      throw std::invalid_argument("object dictionary: " + name_of(m.index, m.subindex) +
                                  " defined twice");
  }
  if (slots_.size() >= kNoEntry) {
    throw std::invalid_argument("object dictionary: " + std::to_string(slots_.size()) +
                                " entries, at most " + std::to_string(kNoEntry - 1) + " allowed");
  }
}

std::size_t ObjectDictionary::lower_bound(std::uint32_t key) const noexcept {
  std::size_t lo = 0;
  std::size_t hi = slots_.size();
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (key_of(slots_[mid].meta.index, slots_[mid].meta.subindex) < key)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

EntryId ObjectDictionary::find(std::uint16_t index, std::uint8_t subindex) const noexcept {
  const std::uint32_t key = key_of(index, subindex);
  const std::size_t i = lower_bound(key);
  if (i < slots_.size() && key_of(slots_[i].meta.index, slots_[i].meta.subindex) == key)
    return static_cast<EntryId>(i);
  return kNoEntry;
}

EntryId ObjectDictionary::require(std::uint16_t index, std::uint8_t subindex) const {
  const EntryId id = find(index, subindex);
  if (id == kNoEntry)
    throw std::out_of_range("object dictionary: no object " + name_of(index, subindex));
  return id;
}

SdoAbort ObjectDictionary::locate(std::uint16_t index, std::uint8_t subindex,
                                  EntryId& id) const noexcept {
  id = find(index, subindex);
  if (id != kNoEntry) return SdoAbort::kNone;
  const std::size_t i = lower_bound(key_of(index, 0));
  const bool index_exists = i < slots_.size() && slots_[i].meta.index == index;
  return index_exists ? SdoAbort::kNoSubindex : SdoAbort::kNoObject;
}

std::size_t ObjectDictionary::size_bytes(EntryId id) const noexcept {
  const Slot& s = slots_[id];
  return s.meta.type == DataType::kVisibleString ? s.text.size() : size_of(s.meta.type);
}

std::int64_t ObjectDictionary::numeric(EntryId id) const noexcept {
  return numeric_value(slots_[id].meta.type, slots_[id].value);
}

SdoAbort ObjectDictionary::read(EntryId id, std::span<std::uint8_t> out,
                                std::size_t& size) noexcept {
  if (hooks_ != nullptr) hooks_->before_read(id);
  const Slot& s = slots_[id];
  size = size_bytes(id);
  if (out.size() < size) return SdoAbort::kGeneral;
  if (s.meta.type == DataType::kVisibleString) {
    std::copy(s.text.begin(), s.text.end(), out.begin());
  } else {
    for (std::size_t i = 0; i < size; ++i)
      out[i] = static_cast<std::uint8_t>(s.value >> (8 * i));
  }
  return SdoAbort::kNone;
}

SdoAbort ObjectDictionary::check_download(EntryId id, std::size_t size) const noexcept {
  const ObjectEntry& m = slots_[id].meta;
  if (m.access != Access::kRw) return SdoAbort::kReadOnly;
  if (m.type == DataType::kVisibleString) {
    return size > kMaxTextBytes ? SdoAbort::kLengthTooHigh : SdoAbort::kNone;
  }
  if (size != 0 && size != size_of(m.type)) {
    return size > size_of(m.type) ? SdoAbort::kLengthTooHigh : SdoAbort::kLengthTooLow;
  }
  return SdoAbort::kNone;
}

SdoAbort ObjectDictionary::write(EntryId id, std::span<const std::uint8_t> data) noexcept {
  Slot& s = slots_[id];
  const ObjectEntry& m = s.meta;
  if (m.access != Access::kRw) return SdoAbort::kReadOnly;
  if (m.type == DataType::kVisibleString) {
    if (data.size() > kMaxTextBytes) return SdoAbort::kLengthTooHigh;
    s.text.assign(data.begin(), data.end());  // within the reserved capacity
    if (hooks_ != nullptr) hooks_->after_write(id);
    return SdoAbort::kNone;
  }
  if (data.size() != size_of(m.type)) return SdoAbort::kLengthMismatch;
  std::uint32_t raw = 0;
  for (std::size_t i = 0; i < data.size(); ++i)
    raw |= static_cast<std::uint32_t>(data[i]) << (8 * i);
  const std::int64_t v = numeric_value(m.type, raw);
  if (v > m.max) return SdoAbort::kValueTooHigh;
  if (v < m.min) return SdoAbort::kValueTooLow;
  if (hooks_ != nullptr) {
    const SdoAbort verdict = hooks_->validate_write(id, raw);
    if (verdict != SdoAbort::kNone) return verdict;
  }
  s.value = raw;
  if (hooks_ != nullptr) hooks_->after_write(id);
  return SdoAbort::kNone;
}

void ObjectDictionary::restore_defaults(std::uint16_t first_index,
                                        std::uint16_t last_index) noexcept {
  for (Slot& s : slots_) {
    if (s.meta.index < first_index || s.meta.index > last_index) continue;
    s.value = s.meta.default_value;
    if (s.meta.type == DataType::kVisibleString) s.text.assign(s.default_text);
  }
}

}  // namespace krhr::sim
