#pragma once

#include <functional>
#include <string_view>

#include "server/api/api_backend.hpp"
#include "server/api/router.hpp"
#include "server/api/session_routes.hpp"

namespace krhr::server {

struct ParamSetApiOptions {
  ApiBackend* backend = nullptr;  // live values, defaults, the control thread, the token
  // Runs a job on the session store's worker (SessionApi::store_runner()).
  std::function<bool(SessionApi::StoreJob)> run_on_store;
  // A change made through these routes, for the session log (called on the store worker).
  std::function<void(std::string_view name, std::string_view text)> on_operator_action;
};

// Named parameter sets and the reset of live parameters (issue 14):
//
//   GET    /api/param-sets                   {"sets": [...], "live": {...}, "defaults": {...}}
//   PUT    /api/param-sets                   operator: {"name", "values"?, "notes"?}
//   GET    /api/param-sets/{name}
//   PUT    /api/param-sets/{name}            operator: {"values"?, "notes"?}; no values: the
//                                            live values of every parameter
//   DELETE /api/param-sets/{name}            operator
//   POST   /api/param-sets/{name}/load       operator: applies the set, every value or none
//   POST   /api/params/reset                 operator: {"names"?: [...]}: back to the defaults
//   GET    /api/params/{name}/history?limit= the parameter's changes over every session
//
// A set is {"name", "notes", "created_at", "updated_at", "values": {parameter: value}}. Saving
// checks every value as a single change would be checked (name, range, partner rules) against
// the live values with the set applied. Loading (and reset) checks them again and sends one
// command: the control thread checks the whole resulting set and applies every value or none
// (one param_change event per value that changes).
void add_param_set_routes(Router& router, ParamSetApiOptions options);

}  // namespace krhr::server
