#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace krhr::test {

// A checker for the subset of JSON Schema (draft 2020-12) that schema/ws uses: type (one or a
// list), enum, required, properties, items, minItems, maxItems. Returns "" when `value`
// conforms, else where and why it does not.
inline std::string schema_violation(const nlohmann::json& schema, const nlohmann::json& value,
                                    const std::string& path = "$") {
  using nlohmann::json;
  auto has_type = [&](const std::string& t) {
    if (t == "object") return value.is_object();
    if (t == "array") return value.is_array();
    if (t == "string") return value.is_string();
    if (t == "boolean") return value.is_boolean();
    if (t == "null") return value.is_null();
    if (t == "integer") return value.is_number_integer();
    if (t == "number") return value.is_number();
    throw std::invalid_argument("schema uses unknown type " + t);
  };
  if (const auto t = schema.find("type"); t != schema.end()) {
    bool ok = false;
    if (t->is_string()) {
      ok = has_type(t->get<std::string>());
    } else {
      for (const auto& one : *t)
        ok = ok || has_type(one.get<std::string>());
    }
    if (!ok) return path + ": expected type " + t->dump() + ", got " + value.dump().substr(0, 80);
  }
  if (const auto e = schema.find("enum"); e != schema.end()) {
    bool ok = false;
    for (const auto& one : *e)
      ok = ok || one == value;
    if (!ok) return path + ": " + value.dump().substr(0, 80) + " not in " + e->dump();
  }
  if (value.is_object()) {
    if (const auto r = schema.find("required"); r != schema.end()) {
      for (const auto& key : *r) {
        if (!value.contains(key.get<std::string>())) return path + ": missing " + key.dump();
      }
    }
    if (const auto p = schema.find("properties"); p != schema.end()) {
      for (const auto& [key, sub] : p->items()) {
        if (value.contains(key)) {
          if (auto v = schema_violation(sub, value[key], path + "." + key); !v.empty()) return v;
        }
      }
    }
  }
  if (value.is_array()) {
    if (const auto m = schema.find("minItems");
        m != schema.end() && value.size() < m->get<std::size_t>()) {
      return path + ": fewer than " + m->dump() + " items";
    }
    if (const auto m = schema.find("maxItems");
        m != schema.end() && value.size() > m->get<std::size_t>()) {
      return path + ": more than " + m->dump() + " items";
    }
    if (const auto items = schema.find("items"); items != schema.end()) {
      for (std::size_t i = 0; i < value.size(); ++i) {
        if (auto v = schema_violation(*items, value[i], path + "[" + std::to_string(i) + "]");
            !v.empty()) {
          return v;
        }
      }
    }
  }
  return {};
}

// schema/ws/<name>.schema.json of the source tree.
inline nlohmann::json load_ws_schema(const std::string& name) {
  const std::string path = std::string(KRHR_SOURCE_DIR) + "/schema/ws/" + name + ".schema.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  return nlohmann::json::parse(in);
}

// The schema matching a server message's type (hello, state, ack, error, event).
inline std::string message_violation(const nlohmann::json& message) {
  static const nlohmann::json schemas = {
      {"hello", load_ws_schema("hello")},    {"state", load_ws_schema("state")},
      {"ack", load_ws_schema("ack")},        {"error", load_ws_schema("error")},
      {"event", load_ws_schema("event")},    {"command", load_ws_schema("command")},
      {"program", load_ws_schema("program")}};
  if (!message.is_object() || !message.contains("type") || !message["type"].is_string() ||
      !schemas.contains(message["type"].get<std::string>())) {
    return "not a known message: " + message.dump().substr(0, 80);
  }
  return schema_violation(schemas[message["type"].get<std::string>()], message);
}

}  // namespace krhr::test
