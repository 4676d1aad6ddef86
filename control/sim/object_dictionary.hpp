#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "control/sim/object_dictionary_abort.hpp"
#include "control/sim/object_dictionary_entry.hpp"

namespace krhr::sim {

// Position of an entry in its dictionary; stable for the dictionary's lifetime.
using EntryId = std::uint16_t;
inline constexpr EntryId kNoEntry = 0xFFFF;

// Device-specific rules and side effects of the dictionary's objects.
class ObjectDictionaryHooks {
 public:
  // Called for a write that passed the generic checks (access, size, range); the value is
  // stored only when this returns kNone.
  [[nodiscard]] virtual SdoAbort validate_write(EntryId id, std::uint32_t value) noexcept = 0;
  virtual void after_write(EntryId id) noexcept = 0;
  // Lets the device refresh a live value before it is read.
  virtual void before_read(EntryId id) noexcept = 0;

 protected:
  ~ObjectDictionaryHooks() = default;
};

// A fixed set of objects with their metadata and current values. Built once (allocates);
// every lookup, read and write afterwards is allocation-free and noexcept. Access through
// read()/write() is what an SDO client or an RPDO gets: existence, access right, size, range,
// then the device's hooks. value()/set_value() are the device's own unchecked access.
class ObjectDictionary {
 public:
  static constexpr std::size_t kMaxTextBytes = 32;

  // Throws std::invalid_argument on duplicate keys, texts longer than kMaxTextBytes, or
  // defaults outside the entry's range.
  explicit ObjectDictionary(std::span<const ObjectEntry> entries);

  void set_hooks(ObjectDictionaryHooks* hooks) noexcept { hooks_ = hooks; }

  [[nodiscard]] EntryId find(std::uint16_t index, std::uint8_t subindex) const noexcept;
  // find() for set-up code: throws std::out_of_range naming the object when absent.
  [[nodiscard]] EntryId require(std::uint16_t index, std::uint8_t subindex) const;
  // kNoObject when the index is absent, kNoSubindex when only the sub-index is.
  [[nodiscard]] SdoAbort locate(std::uint16_t index, std::uint8_t subindex,
                                EntryId& id) const noexcept;

  [[nodiscard]] const ObjectEntry& entry(EntryId id) const noexcept { return slots_[id].meta; }
  [[nodiscard]] std::size_t size_bytes(EntryId id) const noexcept;
  [[nodiscard]] std::size_t entry_count() const noexcept { return slots_.size(); }

  // Copies the value (little-endian) into `out`; sets `size`. `out` must hold size_bytes(id).
  [[nodiscard]] SdoAbort read(EntryId id, std::span<std::uint8_t> out, std::size_t& size) noexcept;
  // The checks a download can make before it has the data (`size` 0: not yet known).
  [[nodiscard]] SdoAbort check_download(EntryId id, std::size_t size) const noexcept;
  [[nodiscard]] SdoAbort write(EntryId id, std::span<const std::uint8_t> data) noexcept;

  [[nodiscard]] std::uint32_t value(EntryId id) const noexcept { return slots_[id].value; }
  [[nodiscard]] std::int64_t numeric(EntryId id) const noexcept;
  void set_value(EntryId id, std::uint32_t value) noexcept { slots_[id].value = value; }

  // Restores every entry with first_index <= index <= last_index to its default.
  void restore_defaults(std::uint16_t first_index, std::uint16_t last_index) noexcept;

 private:
  struct Slot {
    ObjectEntry meta;
    std::uint32_t value = 0;
    std::string text;
    std::string default_text;
  };
  [[nodiscard]] std::size_t lower_bound(std::uint32_t key) const noexcept;

  std::vector<Slot> slots_;  // sorted by (index, subindex)
  ObjectDictionaryHooks* hooks_ = nullptr;
};

}  // namespace krhr::sim
