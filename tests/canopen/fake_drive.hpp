#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "control/canopen/byte_order.hpp"
#include "control/canopen/cob_id.hpp"
#include "control/canopen/nmt.hpp"
#include "tests/canopen/fake_can_bus.hpp"

namespace krhr::canopen::test {

// A small CANopen node standing in for a CiA 402 drive in tests: expedited SDO server over a
// map object dictionary, NMT, boot-up and heartbeat on demand, TPDO1 on every SYNC and TPDO2
// every Nth SYNC while operational, and a minimal CiA 402 state machine driven by RPDO1
// (applied on the next SYNC, like a synchronous RPDO). Independent of the code under test:
// it implements the standard from its tables, not from krhr's helpers.
class FakeDrive final : public FakeNode {
 public:
  struct Entry {
    std::uint32_t value = 0;
    std::uint8_t size = 4;
    bool writable = true;
    bool sticky = false;  // accepts writes but keeps its value (a read-back mismatch)
  };

  explicit FakeDrive(std::uint8_t node_id) : node_(node_id) {
    set(0x1000, 0, 4, 0x0002'0192, false);  // servo drive, CiA 402
    set(0x1016, 1, 4, 0);
    set(0x1017, 0, 2, 0);
    // As on an EPOS4: four RPDOs and four TPDOs, all valid at power-up.
    for (std::uint16_t n = 0; n < 4; ++n) {
      set(0x1400 + n, 1, 4, (0x200u + 0x100u * n) + node_id);
      set(0x1400 + n, 2, 1, 255);
      set(0x1600 + n, 0, 1, 0);
      for (std::uint8_t s = 1; s <= 8; ++s)
        set(0x1600 + n, s, 4, 0);
    }
    for (std::uint16_t n = 0; n < 4; ++n) {
      set(0x1800 + n, 1, 4, 0x4000'0000u | ((0x180u + 0x100u * n) + node_id));
      set(0x1800 + n, 2, 1, 255);
      set(0x1800 + n, 3, 2, 0);
      set(0x1A00 + n, 0, 1, 0);
      for (std::uint8_t s = 1; s <= 8; ++s)
        set(0x1A00 + n, s, 4, 0);
    }
    set(0x6007, 0, 2, 1);
    set(0x605A, 0, 2, 2);
    set(0x6060, 0, 1, 0);
    set(0x6061, 0, 1, 0, false);
    set(0x6076, 0, 4, 513, false);
    set(0x60A9, 0, 4, 0x00B4'4700);
    set(0x60C2, 1, 1, 1);
    set(0x60C2, 2, 1, 0xFD);
  }

  // Behaviours of real drives the host must cope with.
  bool rpdo_cob_id_bit30 = false;     // RPDO COB-IDs read back with the reserved bit 30 set
  int mode_display_lag_reads = 0;     // 0x6061 shows a new 0x6060 only after this many reads
  bool unsized_expedited = false;     // expedited uploads without the size bit (4 bytes sent)
  std::uint32_t abort_upload_of = 0;  // (index << 8 | sub) answered with abort 0x08000000

  void set(std::uint16_t index, std::uint8_t sub, std::uint8_t size, std::uint32_t value,
           bool writable = true) {
    od[key(index, sub)] = Entry{value, size, writable, false};
  }
  [[nodiscard]] std::uint32_t get(std::uint16_t index, std::uint8_t sub) const {
    return od.at(key(index, sub)).value;
  }
  static std::uint32_t key(std::uint16_t index, std::uint8_t sub) {
    return (std::uint32_t{index} << 8) | sub;
  }

  void on_frame(FakeCanBus& bus, const can::CanFrame& f) override {
    if (f.id == 0x000 && f.dlc == 2 && (f.data[1] == 0 || f.data[1] == node_)) {
      on_nmt(bus, f.data[0]);
    } else if (f.id == 0x080 && f.dlc == 0) {
      on_sync(bus);
    } else if (f.id == 0x600u + node_) {
      on_sdo(bus, f);
    } else if (f.id == 0x200u + node_ && f.dlc == 4) {
      pending_cw = load_le<std::uint16_t>(&f.data[0]);
      last_torque = load_le<std::int16_t>(&f.data[2]);
      ++rpdos;
    }
  }

  void emit_heartbeat(FakeCanBus& bus) const {
    bus.push_rx(frame(0x700u + node_, {static_cast<std::uint8_t>(nmt)}));
  }

  void fault(std::uint16_t statusword_fault = 0x0008) { statusword = statusword_fault; }

  std::map<std::uint32_t, Entry> od;
  std::vector<std::pair<std::uint16_t, std::uint8_t>> writes;  // SDO downloads in order
  NmtState nmt = NmtState::kPreOperational;
  bool boot_on_reset = true;
  bool heartbeat_on_nmt = true;  // a heartbeat right after each NMT state change
  bool send_tpdo1 = true;
  bool send_tpdo2 = true;
  std::uint16_t statusword = 0x0040;  // switch on disabled
  std::uint16_t pending_cw = 0;
  std::uint16_t applied_cw = 0;
  std::int16_t last_torque = 0;
  std::int32_t position = 0;
  std::int32_t velocity = 0;
  std::int16_t torque_actual = 0;
  std::uint64_t syncs = 0;  // SYNCs seen while operational
  std::uint64_t all_syncs = 0;
  std::uint64_t rpdos = 0;
  std::uint32_t heartbeat_every_syncs = 0;  // 0: heartbeats only on NMT changes

 private:
  void on_nmt(FakeCanBus& bus, std::uint8_t cs) {
    switch (cs) {
      case 0x01:
        nmt = NmtState::kOperational;
        break;
      case 0x02:
        nmt = NmtState::kStopped;
        break;
      case 0x80:
        nmt = NmtState::kPreOperational;
        break;
      case 0x81:
      case 0x82:
        if (!boot_on_reset) return;
        bus.push_rx(frame(0x700u + node_, {0x00}));
        nmt = NmtState::kPreOperational;
        syncs = 0;
        return;
      default:
        return;
    }
    if (heartbeat_on_nmt) emit_heartbeat(bus);
  }

  void on_sync(FakeCanBus& bus) {
    ++all_syncs;
    if (heartbeat_every_syncs != 0 && all_syncs % heartbeat_every_syncs == 0) emit_heartbeat(bus);
    if (nmt != NmtState::kOperational) return;
    apply_controlword(pending_cw);
    ++syncs;
    if (send_tpdo1) {
      can::CanFrame t;
      t.id = 0x180u + node_;
      t.dlc = 8;
      store_le<std::int32_t>(&t.data[0], position);
      store_le<std::int32_t>(&t.data[4], velocity);
      bus.push_rx(t);
    }
    const std::uint32_t every = od.at(key(0x1801, 2)).value;
    if (send_tpdo2 && every >= 1 && every <= 240 && syncs % every == 0) {
      can::CanFrame t;
      t.id = 0x280u + node_;
      t.dlc = 4;
      store_le<std::uint16_t>(&t.data[0], statusword);
      store_le<std::int16_t>(&t.data[2], torque_actual);
      bus.push_rx(t);
    }
  }

  // CiA 402 state machine (statusword values per the state coding table).
  void apply_controlword(std::uint16_t cw) {
    const std::uint16_t s = statusword & 0x6F;
    const bool fault = (statusword & 0x4F) == 0x08;
    const bool rising_reset = (cw & 0x80) != 0 && (applied_cw & 0x80) == 0;
    applied_cw = cw;
    if (fault) {
      if (rising_reset) statusword = 0x0040;
      return;
    }
    if ((statusword & 0x4F) == 0x0F) return;  // fault reaction: wait
    if ((cw & 0x02) == 0) {
      statusword = 0x0040;
    } else if ((cw & 0x04) == 0) {
      statusword = s == 0x27 ? 0x0007 : 0x0040;
    } else if ((cw & 0x01) == 0) {
      if ((statusword & 0x4F) == 0x40 || s == 0x23 || s == 0x27) statusword = 0x0021;
    } else if ((cw & 0x08) == 0) {
      if (s == 0x21 || s == 0x27) statusword = 0x0023;
    } else {
      if (s == 0x23 || s == 0x07) statusword = 0x0027;
    }
  }

  void on_sdo(FakeCanBus& bus, const can::CanFrame& f) {
    const std::uint16_t index = load_le<std::uint16_t>(&f.data[1]);
    const std::uint8_t sub = f.data[3];
    can::CanFrame r;
    r.id = 0x580u + node_;
    r.dlc = 8;
    r.data[1] = f.data[1];
    r.data[2] = f.data[2];
    r.data[3] = sub;
    const auto abort = [&](std::uint32_t code) {
      r.data[0] = 0x80;
      store_le<std::uint32_t>(&r.data[4], code);
      bus.push_rx(r);
    };
    const auto it = od.find(key(index, sub));
    if (f.data[0] == 0x40) {  // initiate upload
      if (it == od.end()) return abort(0x0602'0000);
      if (abort_upload_of == key(index, sub)) return abort(0x0800'0000);
      std::uint32_t value = it->second.value;
      if (rpdo_cob_id_bit30 && index >= 0x1400 && index < 0x1600 && sub == 1) value |= 0x4000'0000u;
      if (index == 0x6061 && displayed_reads_ < mode_display_lag_reads) {
        ++displayed_reads_;
        value = displayed_mode_;
      }
      r.data[0] = unsized_expedited
                      ? std::uint8_t{0x42}
                      : static_cast<std::uint8_t>(0x43 | ((4 - it->second.size) << 2));
      store_le<std::uint32_t>(&r.data[4], value);
      bus.push_rx(r);
    } else if ((f.data[0] & 0xE3) == 0x23) {  // expedited download with size
      if (it == od.end()) return abort(0x0602'0000);
      const std::uint8_t n = static_cast<std::uint8_t>(4 - ((f.data[0] >> 2) & 3));
      if (n != it->second.size) return abort(0x0607'0010);
      if (!it->second.writable) return abort(0x0601'0002);
      writes.emplace_back(index, sub);
      std::uint32_t v = 0;
      for (std::uint8_t i = 0; i < n; ++i)
        v |= std::uint32_t{f.data[4 + i]} << (8 * i);
      const bool rpdo_cob_id = index >= 0x1400 && index <= 0x1403 && sub == 1;
      if (rpdo_cob_id && rpdo_cob_id_bit30) v &= ~0x4000'0000u;  // reserved: not kept
      if (index == 0x6060) {
        displayed_mode_ = od[key(0x6061, 0)].value;
        displayed_reads_ = 0;
      }
      if (!it->second.sticky) it->second.value = v;
      if (index == 0x6060) od[key(0x6061, 0)].value = v;
      r.data[0] = 0x60;
      bus.push_rx(r);
    } else if (f.data[0] != 0x80) {
      abort(0x0504'0001);
    }
  }

  std::uint8_t node_;
  std::uint32_t displayed_mode_ = 0;
  int displayed_reads_ = 0;
};

// The default drive plan made of FakeDrives: buses can0..can2, nodes 1..3 on each.
struct FakeNetwork {
  explicit FakeNetwork(ManualClock& clock) {
    for (int b = 0; b < 3; ++b) {
      buses.push_back(std::make_unique<FakeCanBus>("can" + std::to_string(b), clock));
      for (std::uint8_t n = 1; n <= 3; ++n) {
        drives.push_back(std::make_unique<FakeDrive>(n));
        buses.back()->nodes.push_back(drives.back().get());
      }
      bus_ptrs.push_back(buses.back().get());
    }
  }
  std::vector<std::unique_ptr<FakeCanBus>> buses;
  std::vector<std::unique_ptr<FakeDrive>> drives;
  std::vector<can::CanBus*> bus_ptrs;
};

}  // namespace krhr::canopen::test
