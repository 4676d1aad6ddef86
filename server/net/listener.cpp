#include "server/net/listener.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <cerrno>
#include <stdexcept>
#include <string>

#include "server/net/http_session.hpp"
#include "server/net/tls_detector.hpp"

namespace krhr::server {
namespace {

namespace net = boost::asio;
using tcp = net::ip::tcp;

constexpr std::chrono::milliseconds kFirstBackoff{10};
constexpr std::chrono::milliseconds kMaxBackoff{1000};

void check(const boost::system::error_code& ec, const char* what, const tcp::endpoint& ep) {
  if (ec) {
    throw std::runtime_error(std::string("server: cannot ") + what + " " +
                             ep.address().to_string() + ":" + std::to_string(ep.port()) + ": " +
                             ec.message());
  }
}

int open_reserve() {
  return ::open("/dev/null", O_RDONLY | O_CLOEXEC);
}

bool out_of_descriptors(const boost::system::error_code& ec) {
  if (ec.category() != boost::system::system_category()) return false;
  const int e = ec.value();
  return e == EMFILE || e == ENFILE || e == ENOBUFS || e == ENOMEM;
}

}  // namespace

Listener::Listener(net::io_context& ioc, const tcp::endpoint& endpoint, SessionHost& host,
                   int send_buffer_bytes, std::shared_ptr<ConnectionLimiter> limiter,
                   std::shared_ptr<net::ssl::context> tls)
    : ioc_(ioc),
      acceptor_(net::make_strand(ioc)),
      retry_timer_(acceptor_.get_executor()),
      host_(host),
      send_buffer_bytes_(send_buffer_bytes),
      limiter_(std::move(limiter)),
      tls_(std::move(tls)),
      reserve_fd_(open_reserve()) {
  boost::system::error_code ec;
  acceptor_.open(endpoint.protocol(), ec);
  check(ec, "open a socket for", endpoint);
  acceptor_.set_option(net::socket_base::reuse_address(true), ec);
  check(ec, "set SO_REUSEADDR on", endpoint);
  acceptor_.bind(endpoint, ec);
  check(ec, "bind", endpoint);
  acceptor_.listen(net::socket_base::max_listen_connections, ec);
  check(ec, "listen on", endpoint);
  // The reserve's accept must never wait: a synchronous accept answers would_block instead.
  acceptor_.non_blocking(true, ec);
  check(ec, "make non-blocking the socket of", endpoint);
  port_ = acceptor_.local_endpoint().port();
}

Listener::~Listener() {
  if (reserve_fd_ >= 0) ::close(reserve_fd_);
}

void Listener::run() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] { self->do_accept(); });
}

void Listener::stop() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] {
    boost::system::error_code ignored;
    self->acceptor_.close(ignored);
    self->retry_timer_.cancel();
  });
}

void Listener::do_accept() {
  if (!acceptor_.is_open()) return;
  acceptor_.async_accept(net::make_strand(ioc_),
                         [self = shared_from_this()](boost::system::error_code ec, tcp::socket s) {
                           self->on_accept(ec, std::move(s));
                         });
}

void Listener::on_accept(boost::system::error_code ec, tcp::socket socket) {
  if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
  if (ec) return on_accept_error(ec);
  backoff_ = std::chrono::milliseconds(0);
  const tcp::endpoint peer = socket.remote_endpoint(ec);
  if (!ec) {
    ConnectionLimiter::Admission admission = limiter_->admit(peer.address());
    if (admission.slot) {
      start_session(std::move(socket), std::move(*admission.slot), peer);
    } else {
      refuse(socket, admission.refusal == ConnectionLimiter::Refusal::kTotal
                         ? "the station holds as many connections as it serves"
                         : "this address holds as many connections as one address may");
    }
  }
  do_accept();
}

void Listener::on_accept_error(const boost::system::error_code& ec) {
  limiter_->count_accept_error();
  if (out_of_descriptors(ec)) {
    switch (drain_with_reserve()) {
      case Drain::kDrained:  // the next may be waiting too
        return do_accept();
      case Drain::kNoneWaiting:
        // Linux fails accept() with EMFILE before it looks at the queue: accepting again at
        // once would fail at once. Wait until a connection is there.
        return acceptor_.async_wait(tcp::acceptor::wait_read,
                                    [self = shared_from_this()](boost::system::error_code wait_ec) {
                                      if (!wait_ec) self->do_accept();
                                    });
      case Drain::kNoReserve:
        break;
    }
  }
  backoff_ = std::clamp(2 * backoff_, kFirstBackoff, kMaxBackoff);
  retry_timer_.expires_after(backoff_);
  retry_timer_.async_wait([self = shared_from_this()](boost::system::error_code wait_ec) {
    if (!wait_ec) self->do_accept();
  });
}

// Frees one descriptor (the reserve) to accept the waiting connection, answers it 503 and
// closes it, then takes the reserve again.
Listener::Drain Listener::drain_with_reserve() {
  if (reserve_fd_ < 0) reserve_fd_ = open_reserve();
  if (reserve_fd_ < 0) return Drain::kNoReserve;
  ::close(reserve_fd_);
  reserve_fd_ = -1;
  tcp::socket socket(ioc_);
  boost::system::error_code ec;
  acceptor_.accept(socket, ec);
  if (!ec) {
    limiter_->count_refused_no_descriptor();
    refuse(socket, "the station is out of file descriptors");
  }
  reserve_fd_ = open_reserve();
  if (!ec) return Drain::kDrained;
  return ec == net::error::would_block || ec == net::error::try_again ? Drain::kNoneWaiting
                                                                      : Drain::kNoReserve;
}

// Answers 503 (plain HTTP only: a TLS client could not read it) and closes: a refused
// connection is never held.
void Listener::refuse(tcp::socket& socket, std::string_view why) {
  boost::system::error_code ec;
  if (!tls_) {
    const std::string body = "Service Unavailable: " + std::string(why) + "; retry later\n";
    const std::string response =
        "HTTP/1.1 503 Service Unavailable\r\nContent-Type: text/plain; charset=utf-8\r\n"
        "Retry-After: 5\r\nConnection: close\r\nContent-Length: " +
        std::to_string(body.size()) + "\r\n\r\n" + body;
    socket.non_blocking(true, ec);
    if (!ec) (void)socket.send(net::buffer(response), 0, ec);
  }
  socket.shutdown(tcp::socket::shutdown_both, ec);
  socket.close(ec);
}

void Listener::start_session(tcp::socket&& socket, ConnectionLimiter::Slot slot,
                             const tcp::endpoint& peer) {
  boost::system::error_code ignored;
  socket.set_option(tcp::no_delay(true), ignored);
  if (send_buffer_bytes_ > 0) {
    socket.set_option(net::socket_base::send_buffer_size(send_buffer_bytes_), ignored);
  }
  if (tls_) {
    std::make_shared<TlsDetector>(PlainStream(std::move(socket)), std::move(slot), peer, tls_,
                                  host_)
        ->run();
  } else {
    std::make_shared<HttpSession>(ByteStream(PlainStream(std::move(socket)), std::move(slot), peer),
                                  host_, beast::flat_buffer())
        ->run();
  }
}

}  // namespace krhr::server
