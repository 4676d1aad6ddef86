#pragma once

#include <cstdint>

namespace krhr::sim {

// CiA 301 SDO abort codes the simulated drive produces (kNone: success).
enum class SdoAbort : std::uint32_t {
  kNone = 0,
  kToggleBit = 0x05030000,          // toggle bit not alternated
  kTimeout = 0x05040000,            // SDO protocol timed out
  kCommandSpecifier = 0x05040001,   // client/server command specifier not valid or unknown
  kUnsupportedAccess = 0x06010000,  // e.g. PDO mapping changed while the PDO is valid
  kWriteOnly = 0x06010001,          // attempt to read a write-only object
  kReadOnly = 0x06010002,           // attempt to write a read-only object
  kNoObject = 0x06020000,           // object does not exist in the dictionary
  kNotMappable = 0x06040041,        // object cannot be mapped to the PDO
  kMappingTooLong = 0x06040042,     // mapped objects would exceed the PDO length (64 bits)
  kParameterIncompatible = 0x06040043,
  kLengthMismatch = 0x06070010,  // data type / length of service parameter does not match
  kLengthTooHigh = 0x06070012,
  kLengthTooLow = 0x06070013,
  kNoSubindex = 0x06090011,    // sub-index does not exist
  kInvalidValue = 0x06090030,  // value range of parameter exceeded / value not supported
  kValueTooHigh = 0x06090031,
  kValueTooLow = 0x06090032,
  kGeneral = 0x08000000,
  kDeviceState = 0x08000022,  // not possible in the present device state
};

}  // namespace krhr::sim
