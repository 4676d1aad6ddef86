#include "server/net/tls_detector.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/beast/core/detect_ssl.hpp>

#include "server/net/http_session.hpp"

namespace krhr::server {

namespace net = boost::asio;

TlsDetector::TlsDetector(PlainStream&& stream, ConnectionLimiter::Slot slot,
                         const net::ip::tcp::endpoint& peer,
                         std::shared_ptr<net::ssl::context> context, SessionHost& host)
    : plain_(std::move(stream)),
      slot_(std::move(slot)),
      peer_(peer),
      context_(std::move(context)),
      host_(host) {}

void TlsDetector::run() {
  net::dispatch(plain_.get_executor(), [self = shared_from_this()] {
    self->plain_.expires_after(kHandshakeTimeout);
    beast::async_detect_ssl(self->plain_, self->buffer_,
                            [self](beast::error_code ec, bool tls) { self->on_detect(ec, tls); });
  });
}

void TlsDetector::on_detect(beast::error_code ec, bool tls) {
  if (ec) return;  // closed, or nothing arrived in time: the connection ends with this object
  if (!tls) {
    std::make_shared<HttpSession>(ByteStream(std::move(plain_), std::move(slot_), peer_), host_,
                                  std::move(buffer_))
        ->run();
    return;
  }
  tls_.emplace(std::move(plain_), *context_);
  tls_->async_handshake(net::ssl::stream_base::server, buffer_.data(),
                        [self = shared_from_this()](beast::error_code e, std::size_t used) {
                          self->on_handshake(e, used);
                        });
}

void TlsDetector::on_handshake(beast::error_code ec, std::size_t bytes_used) {
  if (ec) return;  // not TLS after all, no shared protocol or cipher, or a timeout
  buffer_.consume(bytes_used);
  std::make_shared<HttpSession>(ByteStream(std::move(*tls_), std::move(slot_), peer_), host_,
                                std::move(buffer_))
      ->run();
}

}  // namespace krhr::server
