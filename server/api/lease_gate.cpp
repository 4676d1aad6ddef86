#include "server/api/lease_gate.hpp"

#include <nlohmann/json.hpp>

#include "server/api/rest_api.hpp"
#include "server/api/token.hpp"

namespace krhr::server {

std::optional<HttpResponse> refuse_without_lease(const HttpRequest& req,
                                                 const LeaseAuthority& authority,
                                                 std::string_view action) {
  const auto token = bearer_token(req);
  const BearerCheck check = !token                                ? BearerCheck::kMissing
                            : authority.is_operator_token(*token) ? BearerCheck::kOk
                                                                  : BearerCheck::kWrong;
  if (auto refusal = bearer_refusal(check, action)) return bearer_refusal_response(req, *refusal);
  const auto lease = req.find(boost::beast::string_view(kLeaseHeader.data(), kLeaseHeader.size()));
  const std::string_view key = lease == req.end()
                                   ? std::string_view()
                                   : std::string_view(lease->value().data(), lease->value().size());
  std::optional<LeaseHolder> holder;
  if (authority.lease_key_valid(key, holder)) return std::nullopt;
  std::string message = std::string(action) + " needs the operator lease: ";
  nlohmann::json who = nullptr;
  if (holder) {
    message += "client " + std::to_string(holder->client) + " (" + holder->remote +
               ") holds it; only its lease key (" + std::string(kLeaseHeader) +
               " header, from its hello or take_control ack on /ws) may write, or take control "
               "over /ws first";
    who = {{"client", holder->client}, {"remote", holder->remote}};
  } else {
    message +=
        "nobody holds it; connect to /ws with the operator token and send the lease key "
        "of its hello in the " +
        std::string(kLeaseHeader) + " header";
  }
  HttpResponse res = json_response(req, http::status::conflict,
                                   {{"error", "not_operator"},
                                    {"field", std::string(kLeaseHeader)},
                                    {"message", message},
                                    {"holder", who}});
  return res;
}

}  // namespace krhr::server
