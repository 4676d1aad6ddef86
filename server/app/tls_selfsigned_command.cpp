// `krhr tls-selfsigned DIR`: a key and a self-signed certificate for a station in a lab, with
// the fingerprint to compare when the browser asks whether to trust it.
#include <charconv>
#include <ctime>
#include <iostream>
#include <string>

#include "server/app/commands.hpp"
#include "server/net/self_signed_certificate.hpp"

namespace krhr::app {
namespace {

constexpr const char* kUsage =
    "usage: krhr tls-selfsigned DIR [--name NAME]... [--ip ADDRESS]... [--days N] [--force]\n"
    "\n"
    "Writes DIR/krhr.key (a P-256 private key, mode 0600) and DIR/krhr.crt (a self-signed\n"
    "certificate for those names and addresses) for `krhr --tls-cert DIR/krhr.crt --tls-key\n"
    "DIR/krhr.key`, and prints the certificate's SHA-256 fingerprint: the browser warns that\n"
    "nobody vouches for it; compare the fingerprint it shows before you accept it.\n"
    "\n"
    "options:\n"
    "  --name NAME     a host name the browser will use (repeatable)\n"
    "  --ip ADDRESS    an IPv4 or IPv6 address the browser will use (repeatable)\n"
    "                  without --name and --ip: this host's name, NAME.local, localhost, and\n"
    "                  the addresses of its interfaces\n"
    "  --days N        validity (1..3650, default 825)\n"
    "  --force         replace existing files\n"
    "  --help          this text\n";

int usage_error(const std::string& message) {
  std::cerr << "krhr tls-selfsigned: " << message << "\n\n" << kUsage;
  return 2;
}

std::string date_text(std::chrono::system_clock::time_point t) {
  const std::time_t time = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&time, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d", &tm);
  return text;
}

}  // namespace

int run_tls_selfsigned(std::span<const std::string_view> args) {
  std::string dir;
  server::CertificateSubject given;
  bool force = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view a = args[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if ((a == "--name" || a == "--ip" || a == "--days") && i + 1 >= args.size()) {
      return usage_error(std::string(a) + " needs a value");
    }
    if (a == "--name") {
      given.dns_names.emplace_back(args[++i]);
    } else if (a == "--ip") {
      given.ip_addresses.emplace_back(args[++i]);
    } else if (a == "--days") {
      const std::string_view v = args[++i];
      const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), given.days);
      if (ec != std::errc() || ptr != v.data() + v.size()) {
        return usage_error("--days needs a whole number, got '" + std::string(v) + "'");
      }
    } else if (a == "--force") {
      force = true;
    } else if (a.starts_with("-")) {
      return usage_error("unknown option '" + std::string(a) + "'");
    } else if (dir.empty()) {
      dir = a;
    } else {
      return usage_error("one folder only, not also '" + std::string(a) + "'");
    }
  }
  if (dir.empty()) return usage_error("give the folder to write the key and certificate into");
  server::CertificateSubject subject = given;
  if (given.dns_names.empty() && given.ip_addresses.empty()) {
    subject = server::detect_host_subject();
    subject.days = given.days;
  }
  server::WrittenCertificate w;
  try {
    w = server::write_self_signed_certificate(dir, subject, force);
  } catch (const std::exception& e) {
    std::cerr << "krhr tls-selfsigned: " << e.what() << "\n";
    return 1;
  }
  std::cout << "krhr: wrote " << w.certificate.string() << " (certificate, valid until "
            << date_text(w.not_after) << ") and " << w.key.string()
            << " (private key, mode 0600)\n  for:";
  for (const auto& n : subject.dns_names)
    std::cout << " " << n;
  for (const auto& a : subject.ip_addresses)
    std::cout << " " << a;
  std::cout << "\n  SHA-256 fingerprint: " << w.fingerprint_sha256
            << "\n  The browser will warn that nobody vouches for this certificate: compare the "
               "fingerprint it shows\n  (certificate details) with this one before you accept "
               "it.\n  Start the station with: krhr --tls-cert "
            << w.certificate.string() << " --tls-key " << w.key.string() << " --bind 0.0.0.0\n";
  return 0;
}

}  // namespace krhr::app
