#pragma once

// A minimal HTTP/1.1 GET over loopback for the benchmarks: the body is counted (bytes and
// lines) as it arrives and never kept, chunked transfer encoding decoded, so that a download
// of any size measures the server, not the client's memory.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace krhr::bench {

struct Download {
  int status = 0;
  std::string headers;  // the status line and the header fields, as received
  double bytes = 0;     // of the body, chunk framing excluded
  std::size_t lines = 0;
};

// The value of header field `name` (lower case) in `headers`, or "".
inline std::string header_value(const std::string& headers, std::string_view name) {
  std::string lower(headers);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const std::string key = "\r\n" + std::string(name) + ":";
  const std::size_t at = lower.find(key);
  if (at == std::string::npos) return {};
  std::size_t from = at + key.size();
  const std::size_t end = headers.find("\r\n", from);
  while (from < end && headers[from] == ' ')
    ++from;
  return headers.substr(from, end - from);
}

// GET `target` from 127.0.0.1:`port` on a fresh connection (Connection: close).
inline Download http_get(unsigned short port, const std::string& target) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("socket() failed");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    throw std::runtime_error("cannot connect to 127.0.0.1:" + std::to_string(port));
  }
  const std::string request = "GET " + target +
                              " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                              "\r\nConnection: close\r\n\r\n";
  if (::send(fd, request.data(), request.size(), MSG_NOSIGNAL) !=
      static_cast<ssize_t>(request.size())) {
    throw std::runtime_error("cannot send the request");
  }

  Download out;
  std::vector<char> buffer(256 * 1024);
  std::string pending;  // received, not yet decoded
  bool in_body = false, chunked = false, done = false;
  std::size_t chunk_left = 0;  // body bytes left of the current chunk
  bool need_size = true;       // chunked: a size line comes next
  const auto body = [&](const char* data, std::size_t n) {
    out.bytes += static_cast<double>(n);
    out.lines += static_cast<std::size_t>(std::count(data, data + n, '\n'));
  };
  while (!done) {
    const ssize_t n = ::recv(fd, buffer.data(), buffer.size(), 0);
    if (n < 0) throw std::runtime_error("recv() failed");
    if (n == 0) break;
    if (in_body && !chunked) {
      body(buffer.data(), static_cast<std::size_t>(n));
      continue;
    }
    pending.append(buffer.data(), static_cast<std::size_t>(n));
    if (!in_body) {
      const std::size_t end = pending.find("\r\n\r\n");
      if (end == std::string::npos) continue;
      out.headers = pending.substr(0, end + 2);
      out.status = std::atoi(out.headers.c_str() + 9);  // "HTTP/1.1 200"
      chunked = header_value(out.headers, "transfer-encoding") == "chunked";
      pending.erase(0, end + 4);
      in_body = true;
      if (!chunked) {
        body(pending.data(), pending.size());
        pending.clear();
        continue;
      }
    }
    std::size_t at = 0;  // decode what is complete of `pending`
    while (at < pending.size()) {
      if (need_size) {
        const std::size_t eol = pending.find("\r\n", at);
        if (eol == std::string::npos) break;
        chunk_left = std::strtoull(pending.c_str() + at, nullptr, 16);
        at = eol + 2;
        need_size = false;
        if (chunk_left == 0) {
          done = true;  // the last chunk (no trailers are sent)
          break;
        }
      }
      const std::size_t take = std::min(chunk_left, pending.size() - at);
      body(pending.data() + at, take);
      at += take;
      chunk_left -= take;
      if (chunk_left > 0) break;
      if (pending.size() - at < 2) break;  // the CRLF after the chunk is not here yet
      at += 2;
      need_size = true;
    }
    pending.erase(0, at);
  }
  if (out.status == 0) throw std::runtime_error("no HTTP response for " + target);
  return out;
}

}  // namespace krhr::bench
