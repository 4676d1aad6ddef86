#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "control/rt/sample.hpp"
#include "server/store/database.hpp"
#include "server/store/end_reason.hpp"
#include "server/store/program.hpp"
#include "server/store/retention_policy.hpp"
#include "server/store/sample_series.hpp"
#include "server/store/session_records.hpp"

namespace krhr::store {

// Where a chunked CSV export stands (SessionStore::export_csv_chunk()). Starts empty.
struct CsvExportCursor {
  bool header_written = false;
  bool finished = false;
  bool has_position = false;  // a row was written: the next one comes after (last_t, last_rowid)
  double last_t = 0;
  std::int64_t last_rowid = 0;
};

// Where a paged read of samples stands (SessionStore::read_samples()). Starts before the first.
struct SampleCursor {
  bool has_position = false;  // a row was read: the next one comes after (last_t, last_rowid)
  double last_t = 0;
  std::int64_t last_rowid = 0;
};

// The session store: sessions and their recorded data, programs, retention, the review
// queries and the CSV export, over one SQLite connection (the samples themselves are written by
// a SessionWriter on its own connection). Opening migrates the schema (see migrate()).
//
// Not thread-safe, like the connection under it: use one SessionStore per thread. Several may
// open the same file at once; WAL lets them read while the writer writes.
//
// Errors: BadRequestError (400), NotFoundError (404), ConflictError (409), SchemaVersionError,
// StoreError for everything else (store_error.hpp).
class SessionStore {
 public:
  // kQuickCheck: PRAGMA quick_check before anything else; a damaged file is refused
  // (StoreError) and never written. Takes a moment on a large file: the station does it once.
  enum class Open : std::uint8_t { kPlain, kQuickCheck };
  explicit SessionStore(const std::filesystem::path& file, Open open = Open::kPlain);

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return db_.path(); }
  // The connection, for plain SQL (tools, tests).
  [[nodiscard]] Database& database() noexcept { return db_; }

  // --- sessions (session_store.cpp) ---
  // Closes sessions left open by a crash (see close_crashed_sessions()), then starts a new one.
  // Only the store's owner (the process holding its StoreLock) may do this: another process's
  // session that is still open is running, not crashed.
  std::int64_t begin_session(std::string_view software_version, std::string_view config_json,
                             double sample_rate_hz);
  // `detail`: anything a reader of the session must know about its end (why logging stopped
  // early); `samples_lost`: samples the writer never stored.
  void end_session(std::int64_t id, EndReason reason, std::string_view detail = {},
                   std::uint64_t samples_lost = 0);
  void set_notes(std::int64_t id, std::string_view notes);
  // Deletes a session with all its data. Refused (ConflictError) for a running session.
  void delete_session(std::int64_t id);
  // Marks every session still open as `crashed`, ended at the time of its last sample (or its
  // start). Returns how many. begin_session() does this first.
  int close_crashed_sessions();

  // --- retention (session_retention.cpp) ---
  RetentionResult apply_retention(
      const RetentionPolicy& policy,
      std::chrono::system_clock::time_point now = std::chrono::system_clock::now());
  // Bytes of the database's pages in use (free pages, kept for reuse, not counted).
  [[nodiscard]] std::uint64_t used_bytes();

  // --- review (session_queries.cpp) ---
  // page >= 1, 1 <= per_page <= 1000.
  [[nodiscard]] SessionPage list_sessions(int page, int per_page);
  [[nodiscard]] SessionDetails session(std::int64_t id);
  [[nodiscard]] std::vector<EventRecord> events(std::int64_t id);
  // At most `limit` (>= 1) events after the event `after` (none: from the start).
  [[nodiscard]] EventPage events_page(std::int64_t id, std::optional<std::int64_t> after,
                                      std::size_t limit);
  [[nodiscard]] std::vector<ParamChangeRecord> param_changes(std::int64_t id);
  [[nodiscard]] std::vector<BlackBoxRecord> black_boxes(std::int64_t id);
  [[nodiscard]] std::vector<rt::Sample> black_box_samples(std::int64_t black_box_id);

  // --- samples (sample_queries.cpp) ---
  // How many samples have from_t <= t <= to_t, counting no further than `limit`: the smaller
  // of the two. Cheap on any range (a count of a whole hour on the index takes a while).
  [[nodiscard]] std::size_t sample_rows(std::int64_t id, double from_t, double to_t,
                                        std::size_t limit);
  // Samples with from_t <= t <= to_t (infinite bounds allowed) of the field groups named
  // (field_groups.hpp; none = all), min/max-decimated to at most max_points rows when there
  // are more (0 = no limit; otherwise >= 2). See MinMaxDecimator.
  [[nodiscard]] SampleSeries samples(std::int64_t id, double from_t, double to_t,
                                     std::span<const std::string> fields, std::size_t max_points);
  // How many samples the session has with from_t <= t <= to_t.
  [[nodiscard]] std::size_t count_samples(std::int64_t id, double from_t, double to_t);
  // The same selection at full stored rate as CSV, one line (with '\n') per call of `line`:
  // a header with units ("t [s]", "p_x [m]", ...), then rows with numbers as the shortest text
  // that reads back as the same double.
  void export_csv(std::int64_t id, double from_t, double to_t, std::span<const std::string> fields,
                  const std::function<void(std::string_view line)>& line);
  void export_csv(std::int64_t id, double from_t, double to_t, std::span<const std::string> fields,
                  std::ostream& out);
  // The same export in pieces, for streaming it while others use the connection: appends the
  // next part to `out` and returns whether more follows. The first call checks the request
  // (BadRequestError, NotFoundError) and appends only the header; every later call appends
  // whole rows until it appended at least max_bytes or the rows end, in short queries of its
  // own, so no read transaction stays open between calls. Rows committed meanwhile after the
  // cursor are included.
  bool export_csv_chunk(std::int64_t id, double from_t, double to_t,
                        std::span<const std::string> fields, CsvExportCursor& cursor,
                        std::string& out, std::size_t max_bytes);

  // Whole samples of session `id` with from_t <= t <= to_t after `cursor`, in time order (ties
  // in insertion order), at most `limit` of them appended to `out`, in one short query (no read
  // transaction stays open between calls); advances the cursor. Returns how many were read.
  std::size_t read_samples(std::int64_t id, double from_t, double to_t, SampleCursor& cursor,
                           std::size_t limit, std::vector<rt::Sample>& out);

  // The sample of session `id` nearest before an instant: the last with t <= t_s, or the first
  // when all are later; none when the session has no samples. One indexed query each way.
  [[nodiscard]] std::optional<rt::Sample> sample_at(std::int64_t id, double t_s);

  // --- programs (program_store.cpp) ---
  // Creates the program or replaces its waypoints, atomically. Returns its id.
  std::int64_t save_program(std::string_view name, std::span<const Waypoint> waypoints);
  // A new program; ConflictError if the name is taken. Returns its id.
  std::int64_t create_program(std::string_view name, std::span<const Waypoint> waypoints);
  // Replaces the name and the waypoints of program `id`, atomically (NotFoundError;
  // ConflictError if another program has that name).
  void update_program(std::int64_t id, std::string_view name, std::span<const Waypoint> waypoints);
  [[nodiscard]] Program load_program(std::string_view name);
  [[nodiscard]] Program load_program_by_id(std::int64_t id);
  [[nodiscard]] std::vector<ProgramSummary> list_programs();
  void delete_program(std::string_view name);
  void delete_program_by_id(std::int64_t id);
  void rename_program(std::string_view from, std::string_view to);

 private:
  void require_session(std::int64_t id);
  [[nodiscard]] std::string now_text() const;

  Database db_;
  std::optional<std::int64_t> running_;  // begun here and not yet ended
};

}  // namespace krhr::store
