// JsonText against nlohmann::json's parser: valid JSON, numbers that read back bit for bit,
// escapes, invalid UTF-8 replaced.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "server/export/json_text.hpp"

namespace krhr::exporting {
namespace {

using nlohmann::json;

TEST(JsonText, PlacesCommasInNestedObjectsAndArrays) {
  std::string out;
  JsonText j(out);
  j.begin_object();
  j.key("a").begin_array().number(1).number(2).begin_object().key("x").null().end_object();
  j.end_array();
  j.key("b").begin_object().end_object();
  j.key("c").begin_array().end_array();
  j.key("d").boolean(true).key("e").integer(-3).key("f").unsigned_integer(18446744073709551615u);
  j.end_object();
  EXPECT_EQ(out,
            R"({"a":[1,2,{"x":null}],"b":{},"c":[],"d":true,"e":-3,"f":18446744073709551615})");
  EXPECT_TRUE(json::parse(out).is_object());
}

TEST(JsonText, NumbersReadBackAsTheSameDouble) {
  std::mt19937_64 rng(11);
  std::string out;
  JsonText j(out);
  // (-0.0 is written "-0", which nlohmann reads as the integer 0: see the next test.)
  std::vector<double> values = {
      0.0, 1.0, 0.1, 1e-300, 5e-324, 1.7976931348623157e308, -123456.789, 3.141592653589793};
  for (int i = 0; i < 2000; ++i) {
    double v = 0;
    const std::uint64_t bits = rng();
    std::memcpy(&v, &bits, sizeof v);
    if (std::isfinite(v) && v != 0) values.push_back(v);
  }
  j.begin_array();
  for (const double v : values)
    j.number(v);
  j.end_array();
  const json parsed = json::parse(out);
  ASSERT_EQ(parsed.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double back = parsed[i].get<double>();
    EXPECT_EQ(std::memcmp(&back, &values[i], sizeof back), 0) << out.substr(0, 200);
  }
}

TEST(JsonText, NonFiniteNumbersAreNullAndNegativeZeroKeepsItsSign) {
  std::string out;
  JsonText j(out);
  j.begin_array().number(-0.0).end_array();
  EXPECT_EQ(out, "[-0]");  // JavaScript's JSON.parse reads it as -0
  out.clear();
  JsonText k(out);
  k.begin_array().number(std::nan("")).number(std::numeric_limits<double>::infinity());
  k.number(-std::numeric_limits<double>::infinity()).end_array();
  EXPECT_EQ(out, "[null,null,null]");
}

TEST(JsonText, StringsAreEscapedAndInvalidUtf8Replaced) {
  std::string out;
  JsonText j(out);
  const std::string text = std::string("quote\" back\\ nl\n tab\t bell\x07 ") + "\xC3\xA9 " +
                           "\xE2\x82\xAC " + "\xF0\x9F\x99\x82 " + "bad\xFF" + " cut\xE2\x82" +
                           " overlong\xC0\xAF" + " surrogate\xED\xA0\x80";
  j.string(text);
  const json parsed = json::parse(out);
  EXPECT_EQ(parsed.get<std::string>(),
            "quote\" back\\ nl\n tab\t bell\x07 \xC3\xA9 \xE2\x82\xAC \xF0\x9F\x99\x82 "
            "bad\xEF\xBF\xBD cut\xEF\xBF\xBD\xEF\xBF\xBD overlong\xEF\xBF\xBD\xEF\xBF\xBD "
            "surrogate\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD");
}

}  // namespace
}  // namespace krhr::exporting
