#pragma once

#include <cstdint>
#include <optional>

namespace krhr::server {

using ClientId = std::uint64_t;

// Who may command the robot: at most one client at a time. A client that presented the
// operator token gets the lease when it is free; otherwise it is a viewer until it asks for it
// (take_control), which moves the lease. Not thread-safe: the server guards it.
class OperatorLease {
 public:
  // Gives the lease to `client` if nobody holds it; true if `client` holds it afterwards.
  bool acquire_if_free(ClientId client) noexcept;
  // Moves the lease to `client`; returns the previous holder (if another client held it).
  std::optional<ClientId> take(ClientId client) noexcept;
  // Frees the lease if `client` holds it; true if it did.
  bool release(ClientId client) noexcept;

  [[nodiscard]] std::optional<ClientId> holder() const noexcept { return holder_; }
  [[nodiscard]] bool held_by(ClientId client) const noexcept { return holder_ == client; }

 private:
  std::optional<ClientId> holder_;
};

}  // namespace krhr::server
