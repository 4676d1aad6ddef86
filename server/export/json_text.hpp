#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace krhr::exporting {

// Appends compact JSON to a string, fast enough to encode every sample of a session (the
// messages of the MCAP export and the Foxglove stream): no intermediate tree, numbers in the
// shortest form that reads back as the same double (std::to_chars), a non-finite number as null,
// strings escaped with invalid UTF-8 replaced by U+FFFD. Commas are placed by the writer; the
// caller only pairs begin/end and puts a key before every value inside an object.
class JsonText {
 public:
  explicit JsonText(std::string& out) : out_(out) {}

  JsonText& begin_object();
  JsonText& end_object();
  JsonText& begin_array();
  JsonText& end_array();
  JsonText& key(std::string_view name);  // a name made of plain ASCII, not escaped
  JsonText& number(double v);
  JsonText& integer(std::int64_t v);
  JsonText& unsigned_integer(std::uint64_t v);
  JsonText& string(std::string_view s);
  JsonText& boolean(bool v);
  JsonText& null();

 private:
  void before_value();
  // The shortest text of a number that reads back as the same value (std::to_chars).
  template <typename T>
  JsonText& write_chars(T v);

  std::string& out_;
  bool first_ = true;       // nothing written yet at this level
  bool after_key_ = false;  // a key was just written: its value follows without a comma
};

}  // namespace krhr::exporting
