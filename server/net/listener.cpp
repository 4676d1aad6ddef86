#include "server/net/listener.hpp"

#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <stdexcept>
#include <string>

#include "server/net/http_session.hpp"

namespace krhr::server {
namespace {

namespace net = boost::asio;
using tcp = net::ip::tcp;

void check(const boost::system::error_code& ec, const char* what, const tcp::endpoint& ep) {
  if (ec) {
    throw std::runtime_error(std::string("server: cannot ") + what + " " +
                             ep.address().to_string() + ":" + std::to_string(ep.port()) + ": " +
                             ec.message());
  }
}

}  // namespace

Listener::Listener(net::io_context& ioc, const tcp::endpoint& endpoint, SessionHost& host,
                   int send_buffer_bytes)
    : ioc_(ioc),
      acceptor_(net::make_strand(ioc)),
      host_(host),
      send_buffer_bytes_(send_buffer_bytes) {
  boost::system::error_code ec;
  acceptor_.open(endpoint.protocol(), ec);
  check(ec, "open a socket for", endpoint);
  acceptor_.set_option(net::socket_base::reuse_address(true), ec);
  check(ec, "set SO_REUSEADDR on", endpoint);
  acceptor_.bind(endpoint, ec);
  check(ec, "bind", endpoint);
  acceptor_.listen(net::socket_base::max_listen_connections, ec);
  check(ec, "listen on", endpoint);
  port_ = acceptor_.local_endpoint().port();
}

void Listener::run() {
  do_accept();
}

void Listener::stop() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] {
    boost::system::error_code ignored;
    self->acceptor_.close(ignored);
  });
}

void Listener::do_accept() {
  acceptor_.async_accept(net::make_strand(ioc_), [self = shared_from_this()](
                                                     boost::system::error_code ec, tcp::socket s) {
    if (ec == net::error::operation_aborted || !self->acceptor_.is_open()) return;
    if (!ec) {
      boost::system::error_code ignored;
      s.set_option(tcp::no_delay(true), ignored);
      if (self->send_buffer_bytes_ > 0) {
        s.set_option(net::socket_base::send_buffer_size(self->send_buffer_bytes_), ignored);
      }
      std::make_shared<HttpSession>(std::move(s), self->host_)->run();
    }
    self->do_accept();
  });
}

}  // namespace krhr::server
