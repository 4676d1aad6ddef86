#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/store/database.hpp"

namespace krhr::store {

// Parameter values by name. The store does not know the parameters: the server checks names
// and ranges (controller::param_table()) before anything is saved or applied.
using ParamValues = std::map<std::string, double, std::less<>>;

// The value in force of a live parameter, as the session writer last recorded it.
struct LiveParam {
  std::string name;
  double value = 0;
  std::optional<std::int64_t> session_id;  // where it was changed (null: that session deleted)
  std::optional<double> t_s;
  std::string role;
  std::string updated_at;  // ISO-8601 UTC
};

struct ParamSetRecord {
  std::int64_t id = 0;
  std::string name;
  std::string notes;
  std::string created_at;
  std::string updated_at;
  ParamValues values;
};

// A change of a parameter in any session, newest first (the history of its value).
struct ParamHistoryEntry {
  std::int64_t session_id = 0;
  double t_s = 0;
  std::string at;  // wall-clock time: the session's start + t, ISO-8601 UTC
  std::optional<double> old_value;
  std::optional<double> new_value;
  std::string role;
};

// The live parameters that survive restarts and the named parameter sets (tables of
// schema/migrations/0006), on a connection it does not own. Not thread-safe, like the connection.
class ParamStore {
 public:
  explicit ParamStore(Database& db) : db_(db) {}

  [[nodiscard]] std::vector<LiveParam> live_values();

  [[nodiscard]] std::vector<ParamSetRecord> list_sets();
  [[nodiscard]] std::optional<ParamSetRecord> find_set(std::string_view name);
  // Creates the set or replaces its notes and values (all of them), atomically. Returns the
  // stored set and whether it is new.
  std::pair<ParamSetRecord, bool> save_set(std::string_view name, std::string_view notes,
                                           const ParamValues& values);
  // False if there was no such set.
  bool delete_set(std::string_view name);

  // The last `limit` changes of parameter `name` over every session, newest first.
  [[nodiscard]] std::vector<ParamHistoryEntry> history(std::string_view name, int limit);

 private:
  Database& db_;
};

}  // namespace krhr::store
