#include "server/net/connection_limits.hpp"

#include <sys/resource.h>

#include <algorithm>

#include "server/api/peer_key.hpp"

namespace krhr::server {

struct ConnectionLimiter::State {
  std::mutex mutex;  // open and per_address
  std::size_t open = 0;
  std::unordered_map<std::string, std::size_t> per_address;
  std::atomic<std::uint64_t> accepted{0};
  std::atomic<std::uint64_t> refused_total{0};
  std::atomic<std::uint64_t> refused_per_address{0};
  std::atomic<std::uint64_t> refused_no_descriptor{0};
  std::atomic<std::uint64_t> accept_errors{0};
};

ConnectionLimiter::Slot& ConnectionLimiter::Slot::operator=(Slot&& other) noexcept {
  if (this != &other) {
    release();
    state_ = std::move(other.state_);
    key_ = std::move(other.key_);
  }
  return *this;
}

void ConnectionLimiter::Slot::release() noexcept {
  if (!state_) return;
  {
    std::lock_guard lock(state_->mutex);
    --state_->open;
    const auto it = state_->per_address.find(key_);
    if (it != state_->per_address.end() && --it->second == 0) state_->per_address.erase(it);
  }
  state_.reset();
}

ConnectionLimiter::ConnectionLimiter(ConnectionCaps caps)
    : caps_(caps), state_(std::make_shared<State>()) {}

ConnectionLimiter::Admission ConnectionLimiter::admit(const boost::asio::ip::address& peer) {
  std::string key = peer_key(peer);
  Admission a;
  {
    std::lock_guard lock(state_->mutex);
    if (state_->open >= caps_.total) {
      a.refusal = Refusal::kTotal;
    } else if (std::size_t& mine = state_->per_address[key]; mine >= caps_.per_address) {
      a.refusal = Refusal::kPerAddress;
    } else {
      ++mine;
      ++state_->open;
      a.slot.emplace(Slot(state_, std::move(key)));
    }
  }
  if (a.slot) {
    state_->accepted.fetch_add(1);
  } else if (a.refusal == Refusal::kTotal) {
    state_->refused_total.fetch_add(1);
  } else {
    state_->refused_per_address.fetch_add(1);
  }
  return a;
}

void ConnectionLimiter::count_accept_error() noexcept {
  state_->accept_errors.fetch_add(1);
}

void ConnectionLimiter::count_refused_no_descriptor() noexcept {
  state_->refused_no_descriptor.fetch_add(1);
}

ConnectionCounters ConnectionLimiter::counters() const {
  ConnectionCounters c;
  {
    std::lock_guard lock(state_->mutex);
    c.open = state_->open;
  }
  c.accepted = state_->accepted.load();
  c.refused_total = state_->refused_total.load();
  c.refused_per_address = state_->refused_per_address.load();
  c.refused_no_descriptor = state_->refused_no_descriptor.load();
  c.accept_errors = state_->accept_errors.load();
  return c;
}

DescriptorBudget fit_descriptor_budget(ConnectionCaps wanted) {
  DescriptorBudget b;
  b.caps = wanted;
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return b;
  if (limit.rlim_cur < limit.rlim_max) {
    rlimit raised = limit;
    raised.rlim_cur = limit.rlim_max;
    if (setrlimit(RLIMIT_NOFILE, &raised) == 0) limit = raised;
  }
  b.limit = limit.rlim_cur == RLIM_INFINITY ? UINT64_MAX : limit.rlim_cur;
  const std::uint64_t spare =
      b.limit > kDescriptorsBesideConnections ? b.limit - kDescriptorsBesideConnections : 0;
  const auto fit = static_cast<std::size_t>(std::max<std::uint64_t>(spare / 2, 1));
  if (wanted.total > fit) {
    b.caps.total = fit;
    b.lowered = true;
  }
  b.caps.per_address = std::min(b.caps.per_address, b.caps.total);
  return b;
}

}  // namespace krhr::server
