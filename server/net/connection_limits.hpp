#pragma once

#include <atomic>
#include <boost/asio/ip/address.hpp>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

namespace krhr::server {

// Connections the server holds at once: in total and per client address (peer_key(): an IPv4
// address or an IPv6 /64). One address cannot take the whole server; a connection beyond a cap
// is answered 503 and closed at once, never held.
struct ConnectionCaps {
  std::size_t total = 256;
  std::size_t per_address = 32;
};

struct ConnectionCounters {
  std::uint64_t open = 0;
  std::uint64_t accepted = 0;               // admitted since start
  std::uint64_t refused_total = 0;          // beyond the total cap
  std::uint64_t refused_per_address = 0;    // beyond the cap of their address
  std::uint64_t refused_no_descriptor = 0;  // accepted with the reserve descriptor, then closed
  std::uint64_t accept_errors = 0;          // accept() failures (EMFILE, ENFILE, ENOBUFS, ...)
};

// Counts the open connections. Thread-safe; the slots it hands out may outlive it.
class ConnectionLimiter {
  struct State;

 public:
  // Held by a connection for as long as it lives (moves with it from HTTP to WebSocket).
  class Slot {
   public:
    Slot() = default;
    Slot(Slot&& other) noexcept = default;
    Slot& operator=(Slot&& other) noexcept;
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;
    ~Slot() { release(); }

   private:
    friend class ConnectionLimiter;
    Slot(std::shared_ptr<State> state, std::string key)
        : state_(std::move(state)), key_(std::move(key)) {}
    void release() noexcept;
    std::shared_ptr<State> state_;
    std::string key_;
  };

  enum class Refusal : std::uint8_t { kTotal, kPerAddress };
  struct Admission {
    std::optional<Slot> slot;  // empty: refused
    Refusal refusal = Refusal::kTotal;
  };

  explicit ConnectionLimiter(ConnectionCaps caps);

  [[nodiscard]] Admission admit(const boost::asio::ip::address& peer);
  void count_accept_error() noexcept;
  void count_refused_no_descriptor() noexcept;
  [[nodiscard]] ConnectionCounters counters() const;
  [[nodiscard]] const ConnectionCaps& caps() const noexcept { return caps_; }

 private:
  ConnectionCaps caps_;
  std::shared_ptr<State> state_;
};

// File descriptors: the caps must fit below RLIMIT_NOFILE, or accept() fails with EMFILE.
struct DescriptorBudget {
  std::uint64_t limit = 0;  // the soft RLIMIT_NOFILE in force (after raising it)
  ConnectionCaps caps;      // the caps, lowered to fit when they did not
  bool lowered = false;
};
// Descriptors besides the connections: the session store's and program store's SQLite files
// (with WAL and shared memory), CAN sockets, a CAN trace, epoll, timers, the reserve.
inline constexpr std::uint64_t kDescriptorsBesideConnections = 64;
// Raises the soft RLIMIT_NOFILE to the hard limit (allowed without privileges), then fits the
// caps below it: each connection may hold two descriptors (its socket and a file it serves).
[[nodiscard]] DescriptorBudget fit_descriptor_budget(ConnectionCaps wanted);

}  // namespace krhr::server
