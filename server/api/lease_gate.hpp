#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "server/api/router.hpp"

namespace krhr::server {

// The request header that carries the operator lease's key on a REST write.
inline constexpr std::string_view kLeaseHeader = "X-Krhr-Lease";

// Who holds the operator lease, as a refusal names it.
struct LeaseHolder {
  std::uint64_t client = 0;  // WebSocket client id
  std::string remote;        // its address:port
};

// The one authority over the robot (issue 13): the operator lease, held by one WebSocket
// client at a time, whose random key only that client learns (in its hello, the ack of
// take_control and the lease events sent to it). Implemented by the station server.
class LeaseAuthority {
 public:
  virtual ~LeaseAuthority() = default;
  // Whether `bearer` is the operator token (constant-time).
  [[nodiscard]] virtual bool is_operator_token(std::string_view bearer) const = 0;
  // True if `key` is the current lease's key (never for an empty one). Otherwise `holder` says
  // who holds the lease (nothing: nobody).
  [[nodiscard]] virtual bool lease_key_valid(std::string_view key,
                                             std::optional<LeaseHolder>& holder) const = 0;
};

// The check every REST write that changes the robot's behaviour makes first: the operator
// token (401 without, 403 wrong) and the lease (409 `not_operator`, naming the holder and how
// to get the lease). Nothing when the request may go on. `action` says what was asked
// ("changing a parameter").
[[nodiscard]] std::optional<HttpResponse> refuse_without_lease(const HttpRequest& req,
                                                               const LeaseAuthority& authority,
                                                               std::string_view action);

}  // namespace krhr::server
