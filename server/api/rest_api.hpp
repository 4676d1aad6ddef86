#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

#include "server/api/api_backend.hpp"
#include "server/api/router.hpp"
#include "server/api/token.hpp"

namespace krhr::server {

// Adds the REST routes: GET /api/status, GET /api/params, PUT /api/params/{name}, GET /metrics.
// Session and program routes are added to the same router by their own modules.
void add_rest_routes(Router& router, ApiBackend& backend);

// Helpers for handlers.
[[nodiscard]] HttpResponse json_response(const HttpRequest& req, http::status status,
                                         const nlohmann::json& body);
// {"error": code, "field": field, "message": message}
[[nodiscard]] HttpResponse json_error(const HttpRequest& req, http::status status,
                                      std::string_view code, std::string_view field,
                                      std::string_view message);
[[nodiscard]] HttpResponse text_response(const HttpRequest& req, http::status status,
                                         std::string_view content_type, std::string body);

}  // namespace krhr::server
