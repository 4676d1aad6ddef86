#pragma once

#include <cstddef>
#include <memory>
#include <mutex>
#include <string>

#include "server/api/router.hpp"

namespace krhr::server {

// Bounds the memory the heavy reads (samples, events, CSV exports) can hold, whatever the
// clients do: at most `max_requests` of them are queued, being built or waiting for their
// client to read them, and their bodies together hold at most `max_bytes`. A client that does
// not read keeps its share until the write times out (HttpSession::kRequestTimeout), so
// memory stays below max_bytes plus the one response being built. Beyond: 503 busy. Thread-safe.
class ResponseBudget {
 public:
  ResponseBudget(std::size_t max_requests, std::size_t max_bytes)
      : max_requests_(max_requests), max_bytes_(max_bytes) {}

  // A share of the budget; released when the last copy goes.
  using Ticket = std::shared_ptr<void>;
  // A slot for one heavy request (no bytes yet); null when the budget is exhausted.
  [[nodiscard]] Ticket admit();
  // Adds `bytes` to a ticket's share; false (nothing added) when they do not fit.
  [[nodiscard]] bool reserve(const Ticket& ticket, std::size_t bytes);

  struct Usage {
    std::size_t requests = 0;
    std::size_t bytes = 0;
    std::size_t refused = 0;  // admits and reserves refused so far
  };
  [[nodiscard]] Usage usage() const;
  [[nodiscard]] std::size_t max_bytes() const noexcept { return max_bytes_; }
  [[nodiscard]] std::size_t max_requests() const noexcept { return max_requests_; }

 private:
  struct Share;
  void release(std::size_t bytes);

  const std::size_t max_requests_;
  const std::size_t max_bytes_;
  mutable std::mutex mutex_;
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);  // shares outliving the budget
  Usage usage_;
};

// `body` (JSON) sent in pieces of `piece_bytes` (chunked), holding `ticket` until it is sent
// or the connection ends; the headers as json_response() sets them. `send_buffer_bytes`: see
// StreamedResponse (the caller counts twice as much in the ticket).
[[nodiscard]] StreamedResponse streamed_json(const HttpRequest& head, http::status status,
                                             std::string body, ResponseBudget::Ticket ticket,
                                             std::size_t piece_bytes = 64 * 1024,
                                             std::size_t send_buffer_bytes = 0);

}  // namespace krhr::server
