#include "control/canopen/emcy.hpp"

#include "control/canopen/byte_order.hpp"
#include "control/canopen/cob_id.hpp"

namespace krhr::canopen {
namespace {
struct CodeText {
  std::uint16_t code;
  std::uint16_t mask;  // 0xFFFF exact code, 0xFF00 or 0xF000 a class
  std::string_view text;
};

// Most specific first: exact codes (CiA 301 + the common CiA 402 ones), then the classes.
constexpr CodeText kCodes[] = {
    {0x0000, 0xFFFF, "error reset or no error"},
    {0x1000, 0xFFFF, "generic error"},
    {0x2310, 0xFFFF, "continuous overcurrent (device output side)"},
    {0x2320, 0xFFFF, "short circuit or earth leakage (device output side)"},
    {0x3210, 0xFFFF, "DC link overvoltage"},
    {0x3220, 0xFFFF, "DC link undervoltage"},
    {0x4210, 0xFFFF, "excess temperature of the device"},
    {0x4310, 0xFFFF, "excess temperature of the drive (motor)"},
    {0x5113, 0xFFFF, "supply low voltage (logic supply)"},
    {0x5530, 0xFFFF, "data storage: non-volatile memory (EEPROM) error"},
    {0x6320, 0xFFFF, "parameter error"},
    {0x7300, 0xFFFF, "sensor error"},
    {0x7305, 0xFFFF, "incremental sensor 1 fault (encoder)"},
    {0x8110, 0xFFFF, "CAN overrun (objects lost)"},
    {0x8120, 0xFFFF, "CAN in error passive mode"},
    {0x8130, 0xFFFF, "life guard or heartbeat error"},
    {0x8140, 0xFFFF, "recovered from bus-off"},
    {0x8150, 0xFFFF, "CAN-ID collision"},
    {0x8210, 0xFFFF, "PDO not processed due to length error"},
    {0x8220, 0xFFFF, "PDO length exceeded"},
    {0x8240, 0xFFFF, "unexpected SYNC data length"},
    {0x8250, 0xFFFF, "RPDO timeout"},
    {0x8400, 0xFFFF, "velocity (speed) controller error"},
    {0x8500, 0xFFFF, "position controller error"},
    {0x8611, 0xFFFF, "following error"},
    {0x8612, 0xFFFF, "reference limit"},
    {0xFF00, 0xFFFF, "device specific error"},
    {0x2100, 0xFF00, "current, device input side"},
    {0x2200, 0xFF00, "current inside the device"},
    {0x2300, 0xFF00, "current, device output side"},
    {0x3100, 0xFF00, "mains voltage"},
    {0x3200, 0xFF00, "voltage inside the device"},
    {0x3300, 0xFF00, "output voltage"},
    {0x4100, 0xFF00, "ambient temperature"},
    {0x4200, 0xFF00, "device temperature"},
    {0x6100, 0xFF00, "internal software"},
    {0x6200, 0xFF00, "user software"},
    {0x6300, 0xFF00, "data set"},
    {0x8100, 0xFF00, "communication"},
    {0x8200, 0xFF00, "protocol error"},
    {0x0000, 0xFF00, "error reset or no error"},
    {0x1000, 0xFF00, "generic error"},
    {0xFF00, 0xFF00, "device specific"},
    {0x2000, 0xF000, "current"},
    {0x3000, 0xF000, "voltage"},
    {0x4000, 0xF000, "temperature"},
    {0x5000, 0xF000, "device hardware"},
    {0x6000, 0xF000, "device software"},
    {0x7000, 0xF000, "additional modules"},
    {0x8000, 0xF000, "monitoring"},
    {0x9000, 0xF000, "external error"},
    {0xF000, 0xFF00, "additional functions"},
};
}  // namespace

bool is_emcy_cob_id(const can::CanFrame& frame) noexcept {
  return !frame.rtr && frame.id <= can::kMaxStandardId && function_code(frame.id) == kEmcyBase &&
         is_valid_node_id(node_of(frame.id));
}

std::optional<Emcy> decode_emcy(const can::CanFrame& frame) noexcept {
  if (!is_emcy_cob_id(frame) || frame.dlc != kEmcyBytes) return std::nullopt;
  Emcy e;
  e.node_id = node_of(frame.id);
  e.error_code = load_le<std::uint16_t>(&frame.data[0]);
  e.error_register = frame.data[2];
  for (std::size_t i = 0; i < e.manufacturer.size(); ++i)
    e.manufacturer[i] = frame.data[3 + i];
  return e;
}

std::string_view emcy_code_text(std::uint16_t error_code) noexcept {
  for (const CodeText& c : kCodes) {
    if ((error_code & c.mask) == (c.code & c.mask)) return c.text;
  }
  return "unknown error code";
}

std::string_view error_register_text(std::uint8_t error_register) noexcept {
  constexpr std::string_view kBits[8] = {"generic error",
                                         "current",
                                         "voltage",
                                         "temperature",
                                         "communication error",
                                         "device profile specific",
                                         "reserved",
                                         "manufacturer specific"};
  for (int bit = 0; bit < 8; ++bit) {
    if ((error_register >> bit) & 1u) return kBits[bit];
  }
  return "no error";
}

}  // namespace krhr::canopen
