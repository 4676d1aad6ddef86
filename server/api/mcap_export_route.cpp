#include "server/api/mcap_export_route.hpp"

#include <exception>
#include <string>
#include <utility>

namespace krhr::server {

namespace {

struct McapStream {
  std::unique_ptr<exporting::SessionMcapExport> exporter;
  std::string first;  // the file's start, until sent
};

}  // namespace

AnyResponse begin_mcap_export(store::SessionStore& store, const HttpRequest& head,
                              exporting::McapExportRequest request, PostStoreJob post,
                              std::size_t piece_bytes) {
  const std::int64_t id = request.session_id;
  auto state = std::make_shared<McapStream>();
  state->exporter = std::make_unique<exporting::SessionMcapExport>(store, std::move(request));
  (void)state->exporter->next(store, state->first, 0);  // the header, schemas and channels

  StreamedResponse res;
  res.head = HttpResponse{http::status::ok, head.version()};
  res.head.set(http::field::server, "krhr/" KRHR_VERSION);
  res.head.set(http::field::content_type, "application/octet-stream");
  res.head.set(http::field::content_disposition,
               "attachment; filename=\"session-" + std::to_string(id) + ".mcap\"");
  res.head.set(http::field::cache_control, "no-store");
  res.head.keep_alive(head.keep_alive());
  res.next = [state, post = std::move(post), piece_bytes](StreamedResponse::Piece piece) {
    if (!state->first.empty()) {
      std::string first = std::move(state->first);
      state->first.clear();
      return piece(std::move(first), true, true);
    }
    const bool queued = post([state, piece, piece_bytes](store::SessionStore& s) {
      std::string out;
      bool more = false;
      try {
        more = state->exporter->next(s, out, piece_bytes);
      } catch (const std::exception&) {
        return piece({}, false, false);  // the client sees a truncated file
      }
      piece(std::move(out), more, true);
    });
    if (!queued) piece({}, false, false);
  };
  return res;
}

}  // namespace krhr::server
