#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <string_view>

#include "control/rt/sample.hpp"
#include "server/export/json_text.hpp"

namespace krhr::exporting {

// A field group of a sample (the names of store/field_groups.hpp: `p`, `theta`, `margins`, ...)
// as channel messages carry it: the JSON Schema of its properties and the code that writes them,
// side by side, so that the schema and the messages cannot disagree.
struct SampleGroupCodec {
  std::string_view name;
  // Adds the group's properties to a JSON Schema "properties" object.
  void (*schema)(nlohmann::ordered_json& properties);
  // Writes the group's "key": value pairs into the open message object.
  void (*write)(JsonText& json, const rt::Sample& s);
};

// Every group, in the order of store::field_groups().
[[nodiscard]] std::span<const SampleGroupCodec> sample_group_codecs() noexcept;
// The codec of a group; std::out_of_range for a name that is not a group.
[[nodiscard]] const SampleGroupCodec& sample_group_codec(std::string_view name);

}  // namespace krhr::exporting
