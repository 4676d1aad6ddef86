#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl/context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <memory>

#include "server/net/connection_limits.hpp"
#include "server/net/session_host.hpp"

namespace krhr::server {

// Accepts connections on one port (address reuse on) and starts a session on its own strand
// for each, with Nagle off and a small kernel send buffer (see WebSocketSession): an
// HttpSession, or with TLS a TlsDetector first (TLS and plain HTTP on the same port).
//
// A connection beyond the caps of the ConnectionLimiter is answered 503 and closed at once.
// When accept() fails because the process is out of descriptors (EMFILE, ENFILE), the listener
// closes its reserve descriptor, accepts the waiting connection, answers 503, closes it and
// reopens the reserve: the backlog drains instead of the accept loop spinning on the same
// error, and every client gets an answer; with none waiting it waits for the next. Other
// accept errors, and running out with no reserve, wait 10 ms (doubling to 1 s while they
// last) before accepting again.
class Listener : public std::enable_shared_from_this<Listener> {
 public:
  // Binds and listens; throws std::runtime_error naming the address when that fails. `tls`:
  // null for plain HTTP only.
  Listener(boost::asio::io_context& ioc, const boost::asio::ip::tcp::endpoint& endpoint,
           SessionHost& host, int send_buffer_bytes, std::shared_ptr<ConnectionLimiter> limiter,
           std::shared_ptr<boost::asio::ssl::context> tls);
  ~Listener();
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;

  void run();
  void stop();  // any thread
  [[nodiscard]] unsigned short port() const noexcept { return port_; }

 private:
  void do_accept();
  void on_accept(boost::system::error_code ec, boost::asio::ip::tcp::socket socket);
  void on_accept_error(const boost::system::error_code& ec);
  enum class Drain : std::uint8_t { kDrained, kNoneWaiting, kNoReserve };
  Drain drain_with_reserve();
  void refuse(boost::asio::ip::tcp::socket& socket, std::string_view why);
  void start_session(boost::asio::ip::tcp::socket&& socket, ConnectionLimiter::Slot slot,
                     const boost::asio::ip::tcp::endpoint& peer);

  boost::asio::io_context& ioc_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer retry_timer_;
  SessionHost& host_;
  int send_buffer_bytes_;
  std::shared_ptr<ConnectionLimiter> limiter_;
  std::shared_ptr<boost::asio::ssl::context> tls_;
  int reserve_fd_ = -1;
  std::chrono::milliseconds backoff_{0};
  unsigned short port_ = 0;
};

}  // namespace krhr::server
