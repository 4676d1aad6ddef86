#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "server/export/channels.hpp"
#include "server/export/mcap/writer.hpp"
#include "server/store/session_records.hpp"
#include "server/store/session_store.hpp"

namespace krhr::exporting {

// What to export: a session, a time range (seconds since its start, infinite bounds allowed)
// and field groups (as the CSV export; none = all).
struct McapExportRequest {
  std::int64_t session_id = 0;
  double from_t = -std::numeric_limits<double>::infinity();
  double to_t = std::numeric_limits<double>::infinity();
  std::vector<std::string> fields;
};

// Writer settings of the export: zstd level 1, 1 MiB chunks (about 2 s of samples at 250 Hz).
[[nodiscard]] mcap::WriterOptions default_mcap_options();

// A session as an MCAP file (https://mcap.dev/spec), produced in pieces so that it can be
// streamed while other requests use the same store connection.
//
// Contents: the channels of ChannelSet for the fields asked, each sample of the range on every
// sample channel (and /krhr/tf), every event of the range on /krhr/events and /krhr/log, every
// parameter change on /krhr/params, in time order; log and publish time of a message =
// session_time_ns(start of the session, t). Sequence numbers: a sample's control cycle number
// (modulo 2^32), an event's or a parameter change's row id. Metadata records `session` (id,
// times, end reason, software version, host, rates, the range and fields exported),
// `robot_configuration` (`json`: the configuration the session ran with) and `notes` (`text`).
//
// The samples are read in short queries from a cursor, the events and parameter changes once,
// at the start; a running session is exported up to its last sample at that moment.
class SessionMcapExport {
 public:
  // Checks the request (store::BadRequestError, store::NotFoundError: nothing written yet),
  // reads the session, its events and parameter changes, and writes the file's start.
  SessionMcapExport(store::SessionStore& store, McapExportRequest request,
                    const mcap::WriterOptions& options = default_mcap_options());
  ~SessionMcapExport();
  SessionMcapExport(const SessionMcapExport&) = delete;
  SessionMcapExport& operator=(const SessionMcapExport&) = delete;

  // Appends the next part of the file to `out`: at least `max_bytes` unless the file ends.
  // Returns whether more follows. The first call appends at least the file's start.
  bool next(store::SessionStore& store, std::string& out, std::size_t max_bytes);

  [[nodiscard]] std::uint64_t samples_written() const noexcept { return samples_; }
  [[nodiscard]] const mcap::Statistics& statistics() const noexcept;
  [[nodiscard]] const ChannelSet& channels() const noexcept { return channels_; }

 private:
  void write_start(const store::SessionDetails& session);
  void write_sample(const rt::Sample& s);
  // Events and parameter changes at or before t (all that are left: +infinity).
  void write_records_until(double t);

  McapExportRequest request_;
  ChannelSet channels_;
  mcap::Writer writer_;
  std::vector<std::uint16_t> channel_ids_;  // MCAP channel id of channels_.channels()[i]
  std::int64_t start_ns_ = 0;
  std::vector<store::EventRecord> events_;
  std::vector<store::ParamChangeRecord> params_;
  std::size_t next_event_ = 0;
  std::size_t next_param_ = 0;
  store::SampleCursor cursor_;
  std::vector<rt::Sample> page_;
  bool samples_done_ = false;
  std::uint64_t samples_ = 0;
};

// The whole export into `out` (the `krhr sessions export ID --mcap FILE` command).
void write_session_mcap(store::SessionStore& store, const McapExportRequest& request,
                        std::ostream& out);

}  // namespace krhr::exporting
