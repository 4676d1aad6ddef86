#include "server/net/tls_context.hpp"

#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace krhr::server {
namespace {

void require_readable(const std::filesystem::path& file, const char* what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw std::runtime_error(std::string(what) + " " + file.string() + ": no such file");
  }
  if (!std::ifstream(file).good()) {
    throw std::runtime_error(std::string(what) + " " + file.string() +
                             ": cannot be read (permissions?)");
  }
}

}  // namespace

std::string openssl_errors() {
  std::string out;
  while (const unsigned long e = ERR_get_error()) {
    char text[256];
    ERR_error_string_n(e, text, sizeof text);
    out += out.empty() ? "" : "; ";
    out += text;
  }
  return out;
}

std::shared_ptr<boost::asio::ssl::context> make_tls_context(
    const std::filesystem::path& certificate_pem, const std::filesystem::path& private_key_pem) {
  require_readable(certificate_pem, "--tls-cert");
  require_readable(private_key_pem, "--tls-key");
  auto ctx = std::make_shared<boost::asio::ssl::context>(boost::asio::ssl::context::tls_server);
  SSL_CTX* native = ctx->native_handle();
  ERR_clear_error();
  SSL_CTX_set_min_proto_version(native, TLS1_2_VERSION);
  SSL_CTX_set_options(native, SSL_OP_NO_RENEGOTIATION | SSL_OP_CIPHER_SERVER_PREFERENCE);
  if (SSL_CTX_use_certificate_chain_file(native, certificate_pem.c_str()) != 1) {
    throw std::runtime_error("--tls-cert " + certificate_pem.string() +
                             ": not a PEM certificate (" + openssl_errors() + ")");
  }
  std::FILE* key_file = std::fopen(private_key_pem.c_str(), "rb");
  EVP_PKEY* key =
      key_file == nullptr ? nullptr : PEM_read_PrivateKey(key_file, nullptr, nullptr, nullptr);
  if (key_file != nullptr) std::fclose(key_file);
  if (key == nullptr) {
    throw std::runtime_error("--tls-key " + private_key_pem.string() +
                             ": not an unencrypted PEM private key (" + openssl_errors() + ")");
  }
  const int used = SSL_CTX_use_PrivateKey(native, key);
  EVP_PKEY_free(key);
  if (used != 1 || SSL_CTX_check_private_key(native) != 1) {
    throw std::runtime_error("--tls-key " + private_key_pem.string() +
                             " is not the key of the certificate in --tls-cert " +
                             certificate_pem.string() + " (" + openssl_errors() + ")");
  }
  return ctx;
}

std::string certificate_sha256_fingerprint(const std::filesystem::path& pem) {
  std::FILE* f = std::fopen(pem.c_str(), "rb");
  if (f == nullptr) throw std::runtime_error(pem.string() + ": cannot be read");
  X509* cert = PEM_read_X509(f, nullptr, nullptr, nullptr);
  std::fclose(f);
  if (cert == nullptr) {
    ERR_clear_error();
    throw std::runtime_error(pem.string() + ": no PEM certificate in it");
  }
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int size = 0;
  const int ok = X509_digest(cert, EVP_sha256(), digest, &size);
  X509_free(cert);
  if (ok != 1) throw std::runtime_error(pem.string() + ": cannot compute the fingerprint");
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (unsigned int i = 0; i < size; ++i) {
    if (i > 0) out.push_back(':');
    out.push_back(kHex[digest[i] >> 4]);
    out.push_back(kHex[digest[i] & 0x0F]);
  }
  return out;
}

}  // namespace krhr::server
