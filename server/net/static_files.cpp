#include "server/net/static_files.hpp"

#include <algorithm>
#include <array>
#include <system_error>
#include <utility>

#include "server/api/router.hpp"

namespace krhr::server {
namespace {

bool ends_with_ci(std::string_view s, std::string_view suffix) noexcept {
  if (s.size() < suffix.size()) return false;
  return std::equal(suffix.begin(), suffix.end(),
                    s.end() - static_cast<std::ptrdiff_t>(suffix.size()), [](char a, char b) {
                      return a == (b >= 'A' && b <= 'Z' ? static_cast<char>(b - 'A' + 'a') : b);
                    });
}

bool is_under(const std::filesystem::path& root, const std::filesystem::path& p) {
  auto r = root.begin();
  auto q = p.begin();
  for (; r != root.end(); ++r, ++q) {
    if (q == p.end() || *r != *q) return false;
  }
  return true;
}

}  // namespace

std::string_view mime_type(std::string_view path) noexcept {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 22> kTypes{{
      {".html", "text/html; charset=utf-8"},
      {".htm", "text/html; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".wasm", "application/wasm"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},
      {".gif", "image/gif"},
      {".ico", "image/vnd.microsoft.icon"},
      {".webp", "image/webp"},
      {".txt", "text/plain; charset=utf-8"},
      {".csv", "text/csv; charset=utf-8"},
      {".woff", "font/woff"},
      {".woff2", "font/woff2"},
      {".glb", "model/gltf-binary"},
      {".gltf", "model/gltf+json"},
      {".stl", "model/stl"},
  }};
  for (const auto& [ext, type] : kTypes) {
    if (ends_with_ci(path, ext)) return type;
  }
  return "application/octet-stream";
}

std::string_view cache_control(std::string_view path) noexcept {
  if (ends_with_ci(path, ".html") || ends_with_ci(path, ".htm")) return "no-cache";
  return "public, max-age=300";
}

std::optional<std::filesystem::path> resolve_static_file(const std::filesystem::path& web_root,
                                                         std::string_view url_path) {
  namespace fs = std::filesystem;
  const std::string decoded = percent_decode(url_path, false);
  if (decoded.empty() || decoded.front() != '/') return std::nullopt;
  if (decoded.find('\0') != std::string::npos || decoded.find('\\') != std::string::npos) {
    return std::nullopt;
  }
  // Reject any ".." segment outright, then check the canonical path as well (symlinks).
  for (std::size_t start = 0; start <= decoded.size();) {
    const std::size_t end = std::min(decoded.find('/', start), decoded.size());
    if (decoded.compare(start, end - start, "..") == 0) return std::nullopt;
    start = end + 1;
  }
  fs::path candidate = web_root / fs::path(decoded.substr(1));
  std::error_code ec;
  if (fs::is_directory(candidate, ec)) candidate /= "index.html";
  const fs::path canonical = fs::canonical(candidate, ec);
  if (ec || !is_under(web_root, canonical)) return std::nullopt;
  if (!fs::is_regular_file(canonical, ec)) return std::nullopt;
  return canonical;
}

}  // namespace krhr::server
