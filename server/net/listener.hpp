#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <memory>

#include "server/net/session_host.hpp"

namespace krhr::server {

// Accepts connections on one port (address reuse on) and starts an HttpSession on its own
// strand for each, with Nagle off and a small kernel send buffer (see WebSocketSession).
class Listener : public std::enable_shared_from_this<Listener> {
 public:
  // Binds and listens; throws std::runtime_error naming the address when that fails.
  Listener(boost::asio::io_context& ioc, const boost::asio::ip::tcp::endpoint& endpoint,
           SessionHost& host, int send_buffer_bytes);

  void run();
  void stop();  // any thread
  [[nodiscard]] unsigned short port() const noexcept { return port_; }

 private:
  void do_accept();

  boost::asio::io_context& ioc_;
  boost::asio::ip::tcp::acceptor acceptor_;
  SessionHost& host_;
  int send_buffer_bytes_;
  unsigned short port_ = 0;
};

}  // namespace krhr::server
