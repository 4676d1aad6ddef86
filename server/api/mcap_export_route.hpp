#pragma once

#include <cstddef>
#include <functional>
#include <memory>

#include "server/api/router.hpp"
#include "server/export/session_mcap.hpp"
#include "server/store/session_store.hpp"

namespace krhr::server {

// Work for the session API's worker thread, on its store connection; `post` queues it and says
// whether it was queued (false: the queue is full or the API stopped).
using StoreJob = std::function<void(store::SessionStore&)>;
using PostStoreJob = std::function<bool(StoreJob)>;

// GET /api/sessions/{id}/export.mcap?from=&to=&fields= (registered by SessionApi, which parses
// the request line as for export.csv): on the worker, checks the request and writes the file's
// start (store errors propagate: the caller answers them as JSON errors, before any byte is
// sent), then answers with a streamed response (`application/octet-stream`, attachment
// `session-{id}.mcap`) whose every further piece of about `piece_bytes` is a job of its own, so
// other requests are served between pieces.
[[nodiscard]] AnyResponse begin_mcap_export(store::SessionStore& store, const HttpRequest& head,
                                            exporting::McapExportRequest request, PostStoreJob post,
                                            std::size_t piece_bytes);

}  // namespace krhr::server
