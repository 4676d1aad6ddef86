#include "control/canopen/sdo_abort.hpp"

namespace krhr::canopen {
namespace {
struct AbortText {
  std::uint32_t code;
  std::string_view text;
};
constexpr AbortText kAbortTexts[] = {
    {0x0503'0000u, "toggle bit not alternated"},
    {0x0504'0000u, "SDO protocol timed out"},
    {0x0504'0001u, "client/server command specifier not valid or unknown"},
    {0x0504'0002u, "invalid block size"},
    {0x0504'0003u, "invalid sequence number"},
    {0x0504'0004u, "CRC error"},
    {0x0504'0005u, "out of memory"},
    {0x0601'0000u, "unsupported access to an object"},
    {0x0601'0001u, "attempt to read a write only object"},
    {0x0601'0002u, "attempt to write a read only object"},
    {0x0602'0000u, "object does not exist in the object dictionary"},
    {0x0604'0041u, "object cannot be mapped to the PDO"},
    {0x0604'0042u, "the number and length of the objects to be mapped would exceed PDO length"},
    {0x0604'0043u, "general parameter incompatibility reason"},
    {0x0604'0047u, "general internal incompatibility in the device"},
    {0x0606'0000u, "access failed due to a hardware error"},
    {0x0607'0010u, "data type does not match, length of service parameter does not match"},
    {0x0607'0012u, "data type does not match, length of service parameter too high"},
    {0x0607'0013u, "data type does not match, length of service parameter too low"},
    {0x0609'0011u, "sub-index does not exist"},
    {0x0609'0030u, "invalid value for parameter (download only)"},
    {0x0609'0031u, "value of parameter written too high (download only)"},
    {0x0609'0032u, "value of parameter written too low (download only)"},
    {0x0609'0036u, "maximum value is less than minimum value"},
    {0x060A'0023u, "resource not available: SDO connection"},
    {0x0800'0000u, "general error"},
    {0x0800'0020u, "data cannot be transferred or stored to the application"},
    {0x0800'0021u,
     "data cannot be transferred or stored to the application because of local control"},
    {0x0800'0022u,
     "data cannot be transferred or stored to the application because of the present device state"},
    {0x0800'0023u, "object dictionary dynamic generation fails or no object dictionary is present"},
    {0x0800'0024u, "no data available"},
};
}  // namespace

std::string_view sdo_abort_text(std::uint32_t code) noexcept {
  for (const auto& entry : kAbortTexts) {
    if (entry.code == code) return entry.text;
  }
  return "unknown abort code";
}

}  // namespace krhr::canopen
