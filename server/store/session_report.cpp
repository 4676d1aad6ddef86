#include "server/store/session_report.hpp"

#include <cmath>
#include <cstdio>
#include <ostream>

namespace krhr::store {

namespace {
std::string end_text(const SessionSummary& s) {
  return s.end_reason ? std::string(to_string(*s.end_reason)) : "running";
}

std::string printf_text(const char* format, auto... values) {
  const int size = std::snprintf(nullptr, 0, format, values...);
  if (size <= 0) return {};
  std::string text(static_cast<std::size_t>(size) + 1, '\0');
  std::snprintf(text.data(), text.size(), format, values...);
  text.pop_back();
  return text;
}
}  // namespace

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "-";
  if (seconds < 60) return printf_text("%.1f s", seconds);
  const auto total = static_cast<long long>(std::llround(seconds));
  const long long h = total / 3600, m = total / 60 % 60, s = total % 60;
  if (h == 0) return printf_text("%lld:%02lld", m, s);
  return printf_text("%lld:%02lld:%02lld", h, m, s);
}

void write_session_table(std::ostream& out, const SessionPage& page) {
  out << printf_text("%6s  %-24s  %10s  %10s  %6s  %s\n", "id", "started (UTC)", "duration",
                     "samples", "faults", "end");
  for (const SessionSummary& s : page.sessions) {
    out << printf_text("%6lld  %-24s  %10s  %10lld  %6lld  %s\n", static_cast<long long>(s.id),
                       s.started_at.c_str(), format_duration(s.duration_s).c_str(),
                       static_cast<long long>(s.sample_count),
                       static_cast<long long>(s.fault_count), end_text(s).c_str());
  }
  const long long shown_from = static_cast<long long>(page.page - 1) * page.per_page + 1;
  const long long shown_to = shown_from + static_cast<long long>(page.sessions.size()) - 1;
  if (page.sessions.empty()) {
    out << "(no sessions on page " << page.page << "; " << page.total << " in all)\n";
  } else {
    out << "(" << shown_from << "-" << shown_to << " of " << page.total << ", newest first)\n";
  }
}

void write_session_details(std::ostream& out, const SessionDetails& s,
                           const std::vector<EventRecord>& events) {
  const auto field = [&](const char* name, const std::string& value) {
    out << printf_text("  %-13s", name) << value << "\n";
  };
  out << "session " << s.id << "\n";
  field("started", s.started_at);
  field("ended", s.ended_at ? *s.ended_at + " (" + end_text(s) + ")" : "running");
  field("duration", format_duration(s.duration_s));
  field("software", s.software_version);
  field("host", s.host);
  std::string rate = printf_text("%g Hz", s.sample_rate_hz);
  if (s.log_hz)
    rate += *s.log_hz > 0 ? printf_text(", logged at %g Hz", *s.log_hz) : ", all logged";
  field("sample rate", rate);
  field("samples",
        std::to_string(s.sample_count) +
            (s.samples_lost > 0 ? " (" + std::to_string(s.samples_lost) + " lost)" : ""));
  if (!s.end_detail.empty()) field("end detail", s.end_detail);
  field("events", std::to_string(s.event_count) + " (" + std::to_string(s.fault_count) +
                      (s.fault_count == 1 ? " fault)" : " faults)"));
  field("black boxes", std::to_string(s.black_box_count));
  field("notes", s.notes.empty() ? "-" : s.notes);
  field("config", s.config_json);
  if (events.empty()) return;
  out << "\nevents:\n"
      << printf_text("%12s  %-15s  %-8s  %8s  %6s  %-20s  %s\n", "t [s]", "kind", "role", "code",
                     "detail", "name", "text");
  for (const EventRecord& e : events) {
    out << printf_text("%12.3f  %-15s  %-8s  %8lld  %6lld  %-20s  %s\n", e.t_s, e.kind.c_str(),
                       e.role.c_str(), static_cast<long long>(e.code),
                       static_cast<long long>(e.detail), e.name.c_str(), e.text.c_str());
  }
}

}  // namespace krhr::store
