// `krhr sessions list|show ID|export ID`: the recorded sessions of the store (DESIGN section 7).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "server/app/commands.hpp"
#include "server/export/session_mcap.hpp"
#include "server/store/database_path.hpp"
#include "server/store/session_report.hpp"
#include "server/store/session_store.hpp"

namespace krhr::app {
namespace {

constexpr const char* kSessionsUsage =
    "usage: krhr sessions list [--page N] [--per-page N] [--db FILE]\n"
    "       krhr sessions show ID [--db FILE]\n"
    "       krhr sessions export ID [--csv FILE | --mcap FILE] [--from S] [--to S] [--fields "
    "LIST]\n"
    "                               [--db FILE]\n"
    "\n"
    "list     the sessions, newest first, 20 to a page\n"
    "show     one session: what ran, how it ended, its events\n"
    "export   its samples as CSV (header with units, full precision) to stdout or --csv FILE,\n"
    "         or the session as MCAP (samples, events, parameter changes; for Foxglove,\n"
    "         PlotJuggler, the mcap CLI) to --mcap FILE\n"
    "\n"
    "options:\n"
    "  --db FILE       the store (default: $XDG_DATA_HOME/krhr/krhr.db or\n"
    "                  ~/.local/share/krhr/krhr.db)\n"
    "  --page N        page of the list, from 1\n"
    "  --per-page N    sessions per page, 1..1000\n"
    "  --csv FILE      write the CSV to FILE instead of stdout\n"
    "  --mcap FILE     write an MCAP file (zstd chunks, indexed) to FILE\n"
    "  --from S, --to S  time range in seconds since the session started (default: all)\n"
    "  --fields LIST   comma-separated groups: p, q, theta, theta_dot, torque, gripper, beta,\n"
    "                  margins, timing, mode (default: all)\n"
    "  --help          this text\n";

struct Options {
  std::string action;
  std::optional<std::int64_t> id;
  std::optional<std::filesystem::path> db;
  std::optional<std::filesystem::path> csv;
  std::optional<std::filesystem::path> mcap;
  int page = 1;
  int per_page = 20;
  double from_t = -std::numeric_limits<double>::infinity();
  double to_t = std::numeric_limits<double>::infinity();
  std::vector<std::string> fields;
};

struct UsageError {
  std::string message;
};

double parse_number(std::string_view option, std::string_view text) {
  const std::string v(text);
  char* end = nullptr;
  const double value = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size()) {
    throw UsageError{std::string(option) + " " + v + " is not a number"};
  }
  return value;
}

std::int64_t parse_integer(std::string_view what, std::string_view text, std::int64_t min,
                           std::int64_t max) {
  const std::string v(text);
  char* end = nullptr;
  const long long value = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || end != v.c_str() + v.size() || value < min || value > max) {
    throw UsageError{std::string(what) + " must be a whole number " + std::to_string(min) + ".." +
                     std::to_string(max) + ", not '" + v + "'"};
  }
  return value;
}

std::vector<std::string> split_fields(std::string_view list) {
  std::vector<std::string> fields;
  while (!list.empty()) {
    const auto comma = list.find(',');
    if (std::string_view f = list.substr(0, comma); !f.empty()) fields.emplace_back(f);
    if (comma == std::string_view::npos) break;
    list.remove_prefix(comma + 1);
  }
  return fields;
}

Options parse(std::span<const std::string_view> args) {
  Options o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view a = args[i];
    const auto value = [&]() {
      if (i + 1 >= args.size()) throw UsageError{std::string(a) + " needs a value"};
      return args[++i];
    };
    if (a == "--db") {
      o.db = std::filesystem::path(std::string(value()));
    } else if (a == "--csv") {
      o.csv = std::filesystem::path(std::string(value()));
    } else if (a == "--mcap") {
      o.mcap = std::filesystem::path(std::string(value()));
    } else if (a == "--page") {
      o.page = static_cast<int>(parse_integer("--page", value(), 1, 1'000'000));
    } else if (a == "--per-page") {
      o.per_page = static_cast<int>(parse_integer("--per-page", value(), 1, 1000));
    } else if (a == "--from") {
      o.from_t = parse_number(a, value());
    } else if (a == "--to") {
      o.to_t = parse_number(a, value());
    } else if (a == "--fields") {
      o.fields = split_fields(value());
    } else if (a.starts_with("-")) {
      throw UsageError{"unknown option '" + std::string(a) + "'"};
    } else if (o.action.empty()) {
      o.action = a;
    } else if (!o.id) {
      o.id = parse_integer("the session ID", a, 1, std::numeric_limits<std::int64_t>::max());
    } else {
      throw UsageError{"unexpected argument '" + std::string(a) + "'"};
    }
  }
  if (o.action != "list" && o.action != "show" && o.action != "export") {
    throw UsageError{o.action.empty() ? "list, show or export?"
                                      : "unknown action '" + o.action + "'"};
  }
  if (o.action != "list" && !o.id) throw UsageError{o.action + " needs a session ID"};
  if (o.action == "list" && o.id) throw UsageError{"list takes no session ID"};
  if (o.csv && o.mcap) throw UsageError{"--csv and --mcap: one export at a time"};
  if ((o.csv || o.mcap) && o.action != "export") {
    throw UsageError{std::string(o.csv ? "--csv" : "--mcap") + " belongs to export"};
  }
  return o;
}

store::SessionStore open_existing(const std::optional<std::filesystem::path>& db) {
  const std::filesystem::path file = db ? *db : store::default_database_path();
  if (!std::filesystem::exists(file)) {
    throw std::runtime_error("no session store at " + file.string() +
                             " (the station creates it on its first run; --db FILE for another)");
  }
  return store::SessionStore(file);
}

}  // namespace

int run_sessions(std::span<const std::string_view> args) {
  for (std::string_view a : args) {
    if (a == "--help" || a == "-h") {
      std::cout << kSessionsUsage;
      return 0;
    }
  }
  Options o;
  try {
    o = parse(args);
  } catch (const UsageError& e) {
    std::cerr << "krhr sessions: " << e.message << "\n\n" << kSessionsUsage;
    return 2;
  }
  store::SessionStore sessions = open_existing(o.db);
  if (o.action == "list") {
    store::write_session_table(std::cout, sessions.list_sessions(o.page, o.per_page));
  } else if (o.action == "show") {
    const auto details = sessions.session(*o.id);
    store::write_session_details(std::cout, details, sessions.events(*o.id));
  } else if (o.mcap) {
    std::ofstream out(*o.mcap, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + o.mcap->string());
    try {
      exporting::write_session_mcap(sessions, {*o.id, o.from_t, o.to_t, o.fields}, out);
      out.close();
      if (!out) throw std::runtime_error("writing " + o.mcap->string() + " failed");
    } catch (...) {
      out.close();
      std::filesystem::remove(*o.mcap);  // no half-written file left behind
      throw;
    }
  } else if (o.csv) {
    std::ofstream out(*o.csv, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + o.csv->string());
    sessions.export_csv(*o.id, o.from_t, o.to_t, o.fields, out);
    out.close();
    if (!out) throw std::runtime_error("writing " + o.csv->string() + " failed");
  } else {
    sessions.export_csv(*o.id, o.from_t, o.to_t, o.fields, std::cout);
  }
  return 0;
}

}  // namespace krhr::app
