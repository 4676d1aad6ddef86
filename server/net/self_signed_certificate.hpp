#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace krhr::server {

// What a lab certificate is for: the names and addresses a browser may use to reach the
// station (its subjectAltName entries), and how long it is valid.
struct CertificateSubject {
  std::vector<std::string> dns_names;
  std::vector<std::string> ip_addresses;
  int days = 825;  // the longest validity browsers accept for a certificate a user trusts
};

// This host's names (its host name, that name + ".local", localhost) and addresses (loopback
// and every interface's address, without IPv6 link-local ones, which need a zone).
[[nodiscard]] CertificateSubject detect_host_subject();

struct WrittenCertificate {
  std::filesystem::path certificate;  // <dir>/krhr.crt, PEM
  std::filesystem::path key;          // <dir>/krhr.key, PEM, mode 0600
  std::string fingerprint_sha256;     // "AB:CD:..."
  std::chrono::system_clock::time_point not_after;
};

// Makes a P-256 key and a self-signed X.509 v3 server certificate for `subject` (CN = its first
// name; SAN = all of them; CA:FALSE, key usage digitalSignature, extended key usage serverAuth,
// a random 128-bit serial, valid from an hour ago) with OpenSSL, and writes both into `dir`
// (created if missing). Throws std::runtime_error naming what failed: an invalid name or
// address, existing files without `overwrite`, a file that cannot be written.
WrittenCertificate write_self_signed_certificate(const std::filesystem::path& dir,
                                                 const CertificateSubject& subject, bool overwrite);

}  // namespace krhr::server
