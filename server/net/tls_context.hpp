#pragma once

#include <boost/asio/ssl/context.hpp>
#include <filesystem>
#include <memory>
#include <string>

namespace krhr::server {

// The server's TLS set-up from a PEM certificate (chain: the server's certificate first) and
// its PEM private key: TLS 1.2 and 1.3 only, OpenSSL's default ciphers (Debian: security level
// 2), no renegotiation. Throws std::runtime_error naming the file and what is wrong with it
// (missing, unreadable, not PEM, key and certificate not a pair).
[[nodiscard]] std::shared_ptr<boost::asio::ssl::context> make_tls_context(
    const std::filesystem::path& certificate_pem, const std::filesystem::path& private_key_pem);

// The reasons OpenSSL queued for its last failure, oldest first, "; "-separated ("" when none);
// the queue is emptied.
[[nodiscard]] std::string openssl_errors();

// The SHA-256 fingerprint of the first certificate in a PEM file, as browsers show it
// ("AB:CD:..."); throws std::runtime_error naming the file when it holds none.
[[nodiscard]] std::string certificate_sha256_fingerprint(const std::filesystem::path& pem);

}  // namespace krhr::server
