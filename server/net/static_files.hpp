#pragma once

#include <filesystem>
#include <optional>
#include <string_view>

namespace krhr::server {

// Content-Type for a file name (by extension; application/octet-stream when unknown).
[[nodiscard]] std::string_view mime_type(std::string_view path) noexcept;

// Cache-Control for a served file: HTML is revalidated on every load (the UI changes with the
// binary), other assets may be cached for a short while.
[[nodiscard]] std::string_view cache_control(std::string_view path) noexcept;

// The file under `web_root` (canonical) that the URL path names ("/" and directories give their
// index.html), or nothing when it does not exist, is not a regular file, or would leave the
// root (.., symlinks pointing outside, encoded separators, NUL).
[[nodiscard]] std::optional<std::filesystem::path> resolve_static_file(
    const std::filesystem::path& web_root, std::string_view url_path);

}  // namespace krhr::server
