#include "server/net/self_signed_certificate.hpp"

#include <fcntl.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/ip/host_name.hpp>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <stdexcept>

#include "server/net/tls_context.hpp"

namespace krhr::server {
namespace {

namespace ip = boost::asio::ip;

template <typename T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const noexcept { Free(p); }
};
using PkeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using ExtPtr = std::unique_ptr<X509_EXTENSION, Deleter<X509_EXTENSION, X509_EXTENSION_free>>;
using BnPtr = std::unique_ptr<BIGNUM, Deleter<BIGNUM, BN_free>>;

[[noreturn]] void fail(const std::string& what) {
  const std::string detail = openssl_errors();
  throw std::runtime_error(detail.empty() ? what : what + " (" + detail + ")");
}

void add_unique(std::vector<std::string>& list, std::string value) {
  if (std::find(list.begin(), list.end(), value) == list.end()) list.push_back(std::move(value));
}

std::string checked_dns_name(const std::string& name) {
  std::string_view rest = name;
  if (rest.starts_with("*.")) rest.remove_prefix(2);
  const bool ok = !rest.empty() && name.size() <= 253 &&
                  rest.find_first_not_of(
                      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                      "0123456789.-") == std::string_view::npos &&
                  !rest.starts_with('.') && !rest.starts_with('-') && !rest.ends_with('.');
  if (!ok) {
    throw std::runtime_error("'" + name +
                             "' is not a host name (letters, digits, '-' and '.', e.g. robot.lab)");
  }
  return name;
}

std::string checked_ip(const std::string& text) {
  boost::system::error_code ec;
  const ip::address a = ip::make_address(text, ec);
  if (ec) throw std::runtime_error("'" + text + "' is not an IPv4 or IPv6 address");
  return a.to_string();
}

void add_extension(X509* cert, int nid, const std::string& value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, cert, cert, nullptr, nullptr, 0);
  ExtPtr ext(X509V3_EXT_conf_nid(nullptr, &ctx, nid, value.c_str()));
  if (!ext) fail("cannot make the certificate extension " + value);
  if (X509_add_ext(cert, ext.get(), -1) != 1) fail("cannot add the extension " + value);
}

// Writes `path` through `write` into a new file of `mode`, renamed into place at the end
// (an existing file is replaced only when `overwrite`).
void write_pem(const std::filesystem::path& path, mode_t mode, bool overwrite,
               const std::function<int(std::FILE*)>& write) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  ::unlink(tmp.c_str());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) throw std::runtime_error("cannot create " + tmp.string());
  std::FILE* f = ::fdopen(fd, "w");
  if (f == nullptr) {
    ::close(fd);
    throw std::runtime_error("cannot write " + tmp.string());
  }
  const bool ok = write(f) == 1;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    ::unlink(tmp.c_str());
    fail("cannot write " + path.string());
  }
  if (!overwrite && std::filesystem::exists(path)) {
    ::unlink(tmp.c_str());
    throw std::runtime_error(path.string() + " exists (give --force to replace it)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot write " + path.string() + ": " + ec.message());
}

}  // namespace

CertificateSubject detect_host_subject() {
  CertificateSubject s;
  const std::string host = ip::host_name();
  if (!host.empty() && host != "localhost") {
    add_unique(s.dns_names, host);
    if (host.find('.') == std::string::npos) add_unique(s.dns_names, host + ".local");
  }
  add_unique(s.dns_names, "localhost");
  add_unique(s.ip_addresses, "127.0.0.1");
  add_unique(s.ip_addresses, "::1");
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) == 0) {
    for (const ifaddrs* i = list; i != nullptr; i = i->ifa_next) {
      if (i->ifa_addr == nullptr) continue;
      if (i->ifa_addr->sa_family == AF_INET) {
        const auto* in = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
        ip::address_v4::bytes_type b{};
        std::memcpy(b.data(), &in->sin_addr, b.size());
        add_unique(s.ip_addresses, ip::address_v4(b).to_string());
      } else if (i->ifa_addr->sa_family == AF_INET6) {
        const auto* in6 = reinterpret_cast<const sockaddr_in6*>(i->ifa_addr);
        ip::address_v6::bytes_type b{};
        std::memcpy(b.data(), &in6->sin6_addr, b.size());
        const ip::address_v6 a(b);
        if (!a.is_link_local()) add_unique(s.ip_addresses, a.to_string());
      }
    }
    freeifaddrs(list);
  }
  return s;
}

WrittenCertificate write_self_signed_certificate(const std::filesystem::path& dir,
                                                 const CertificateSubject& subject,
                                                 bool overwrite) {
  if (subject.dns_names.empty() && subject.ip_addresses.empty()) {
    throw std::runtime_error("a certificate needs at least one host name or address");
  }
  if (subject.days < 1 || subject.days > 3650) {
    throw std::runtime_error("--days " + std::to_string(subject.days) + " is outside 1..3650");
  }
  std::string san;
  for (const std::string& n : subject.dns_names)
    san += (san.empty() ? "DNS:" : ",DNS:") + checked_dns_name(n);
  for (const std::string& a : subject.ip_addresses)
    san += (san.empty() ? "IP:" : ",IP:") + checked_ip(a);
  WrittenCertificate out;
  out.certificate = dir / "krhr.crt";
  out.key = dir / "krhr.key";
  if (!overwrite) {
    for (const auto& p : {out.certificate, out.key}) {
      if (std::filesystem::exists(p)) {
        throw std::runtime_error(p.string() + " exists (give --force to replace it)");
      }
    }
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());

  ERR_clear_error();
  PkeyPtr key(EVP_EC_gen("P-256"));
  if (!key) fail("cannot make a P-256 key");
  X509Ptr cert(X509_new());
  if (!cert || X509_set_version(cert.get(), X509_VERSION_3) != 1) fail("cannot make a certificate");
  BnPtr serial(BN_new());
  if (!serial || BN_rand(serial.get(), 128, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY) != 1 ||
      BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(cert.get())) == nullptr) {
    fail("cannot make a serial number");
  }
  X509_gmtime_adj(X509_getm_notBefore(cert.get()), -3600);  // tolerate a clock a bit behind
  X509_time_adj_ex(X509_getm_notAfter(cert.get()), subject.days, 0, nullptr);
  X509_NAME* name = X509_get_subject_name(cert.get());
  const std::string cn =
      subject.dns_names.empty() ? subject.ip_addresses.front() : subject.dns_names.front();
  X509_NAME_add_entry_by_txt(name, "O", MBSTRING_UTF8,
                             reinterpret_cast<const unsigned char*>("krhr station"), -1, -1, 0);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8,
                             reinterpret_cast<const unsigned char*>(cn.c_str()), -1, -1, 0);
  if (X509_set_issuer_name(cert.get(), name) != 1 || X509_set_pubkey(cert.get(), key.get()) != 1) {
    fail("cannot set the certificate's names or key");
  }
  add_extension(cert.get(), NID_basic_constraints, "critical,CA:FALSE");
  add_extension(cert.get(), NID_key_usage, "critical,digitalSignature");
  add_extension(cert.get(), NID_ext_key_usage, "serverAuth");
  add_extension(cert.get(), NID_subject_key_identifier, "hash");
  add_extension(cert.get(), NID_subject_alt_name, san);
  if (X509_sign(cert.get(), key.get(), EVP_sha256()) == 0) fail("cannot sign the certificate");

  write_pem(out.key, 0600, overwrite, [&](std::FILE* f) {
    return PEM_write_PrivateKey(f, key.get(), nullptr, nullptr, 0, nullptr, nullptr);
  });
  write_pem(out.certificate, 0644, overwrite,
            [&](std::FILE* f) { return PEM_write_X509(f, cert.get()); });
  out.fingerprint_sha256 = certificate_sha256_fingerprint(out.certificate);
  out.not_after = std::chrono::system_clock::now() + std::chrono::hours(24) * subject.days;
  return out;
}

}  // namespace krhr::server
