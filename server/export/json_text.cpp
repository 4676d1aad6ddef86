#include "server/export/json_text.hpp"

#include <charconv>
#include <cmath>

namespace krhr::exporting {

namespace {

// Length of the valid UTF-8 sequence at s[i], or 0 when it is not one (overlong forms,
// surrogates and code points above U+10FFFF are invalid).
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char b0 = byte(i);
  std::size_t n = 0;
  std::uint32_t cp = 0;
  if (b0 < 0x80) return 1;
  if ((b0 & 0xE0) == 0xC0) {
    n = 2;
    cp = b0 & 0x1Fu;
  } else if ((b0 & 0xF0) == 0xE0) {
    n = 3;
    cp = b0 & 0x0Fu;
  } else if ((b0 & 0xF8) == 0xF0) {
    n = 4;
    cp = b0 & 0x07u;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    cp = cp << 6 | (byte(i + k) & 0x3Fu);
  }
  constexpr std::uint32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

}  // namespace

void JsonText::before_value() {
  if (after_key_) {
    after_key_ = false;
  } else if (!first_) {
    out_.push_back(',');
  }
  first_ = false;
}

JsonText& JsonText::begin_object() {
  before_value();
  out_.push_back('{');
  first_ = true;
  return *this;
}

JsonText& JsonText::end_object() {
  out_.push_back('}');
  first_ = false;
  return *this;
}

JsonText& JsonText::begin_array() {
  before_value();
  out_.push_back('[');
  first_ = true;
  return *this;
}

JsonText& JsonText::end_array() {
  out_.push_back(']');
  first_ = false;
  return *this;
}

JsonText& JsonText::key(std::string_view name) {
  before_value();
  out_.push_back('"');
  out_.append(name);
  out_.append("\":");
  after_key_ = true;
  return *this;
}

template <typename T>
JsonText& JsonText::write_chars(T v) {
  before_value();
  char text[32];
  const auto r = std::to_chars(text, text + sizeof text, v);
  out_.append(text, r.ptr);
  return *this;
}

JsonText& JsonText::number(double v) {
  return std::isfinite(v) ? write_chars(v) : null();
}

JsonText& JsonText::integer(std::int64_t v) {
  return write_chars(v);
}

JsonText& JsonText::unsigned_integer(std::uint64_t v) {
  return write_chars(v);
}

JsonText& JsonText::string(std::string_view s) {
  before_value();
  out_.push_back('"');
  static constexpr char kHex[] = "0123456789abcdef";
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '"' || c == '\\') {
      out_.push_back('\\');
      out_.push_back(static_cast<char>(c));
      ++i;
    } else if (c < 0x20) {
      switch (c) {
        case '\n':
          out_.append("\\n");
          break;
        case '\t':
          out_.append("\\t");
          break;
        case '\r':
          out_.append("\\r");
          break;
        default:
          out_.append("\\u00");
          out_.push_back(kHex[c >> 4]);
          out_.push_back(kHex[c & 0xF]);
      }
      ++i;
    } else if (const std::size_t n = utf8_length(s, i); n == 0) {
      out_.append("\\ufffd");
      ++i;
    } else {
      out_.append(s.substr(i, n));
      i += n;
    }
  }
  out_.push_back('"');
  return *this;
}

JsonText& JsonText::boolean(bool v) {
  before_value();
  out_.append(v ? "true" : "false");
  return *this;
}

JsonText& JsonText::null() {
  before_value();
  out_.append("null");
  return *this;
}

}  // namespace krhr::exporting
