#include "server/api/operator_lease.hpp"

namespace krhr::server {

bool OperatorLease::acquire_if_free(ClientId client) noexcept {
  if (!holder_) holder_ = client;
  return holder_ == client;
}

std::optional<ClientId> OperatorLease::take(ClientId client) noexcept {
  const std::optional<ClientId> previous = holder_;
  holder_ = client;
  if (previous == client) return std::nullopt;
  return previous;
}

bool OperatorLease::release(ClientId client) noexcept {
  if (holder_ != client) return false;
  holder_.reset();
  return true;
}

}  // namespace krhr::server
