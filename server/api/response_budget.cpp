#include "server/api/response_budget.hpp"

#include <algorithm>

namespace krhr::server {

struct ResponseBudget::Share {
  ResponseBudget* budget;
  std::weak_ptr<int> alive;
  std::size_t bytes = 0;
  ~Share() {
    if (alive.lock()) budget->release(bytes);
  }
};

ResponseBudget::Ticket ResponseBudget::admit() {
  const std::lock_guard lock(mutex_);
  if (usage_.requests >= max_requests_) {
    ++usage_.refused;
    return nullptr;
  }
  ++usage_.requests;
  auto share = std::make_shared<Share>();
  share->budget = this;
  share->alive = alive_;
  return share;
}

bool ResponseBudget::reserve(const Ticket& ticket, std::size_t bytes) {
  auto* share = static_cast<Share*>(ticket.get());
  if (share == nullptr) return false;
  const std::lock_guard lock(mutex_);
  if (usage_.bytes + bytes > max_bytes_) {
    ++usage_.refused;
    return false;
  }
  usage_.bytes += bytes;
  share->bytes += bytes;
  return true;
}

void ResponseBudget::release(std::size_t bytes) {
  const std::lock_guard lock(mutex_);
  --usage_.requests;
  usage_.bytes -= std::min(usage_.bytes, bytes);
}

ResponseBudget::Usage ResponseBudget::usage() const {
  const std::lock_guard lock(mutex_);
  return usage_;
}

StreamedResponse streamed_json(const HttpRequest& head, http::status status, std::string body,
                               ResponseBudget::Ticket ticket, std::size_t piece_bytes,
                               std::size_t send_buffer_bytes) {
  StreamedResponse res;
  res.send_buffer_bytes = send_buffer_bytes;
  res.head = HttpResponse{status, head.version()};
  res.head.set(http::field::server, "krhr/" KRHR_VERSION);
  res.head.set(http::field::content_type, "application/json");
  res.head.set(http::field::cache_control, "no-store");
  res.head.keep_alive(head.keep_alive());
  struct Body {
    std::string text;
    std::size_t sent = 0;
    ResponseBudget::Ticket ticket;
  };
  auto state = std::make_shared<Body>(Body{std::move(body), 0, std::move(ticket)});
  piece_bytes = std::max<std::size_t>(piece_bytes, 1);
  res.next = [state, piece_bytes](const StreamedResponse::Piece& piece) {
    const std::size_t n = std::min(piece_bytes, state->text.size() - state->sent);
    std::string part = state->text.substr(state->sent, n);
    state->sent += n;
    const bool more = state->sent < state->text.size();
    if (!more) {
      std::string().swap(state->text);  // free the body (and the share) before the last write
      state->ticket.reset();
    }
    piece(std::move(part), more, true);
  };
  return res;
}

}  // namespace krhr::server
