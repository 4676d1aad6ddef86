// krhr_make_session: writes a made-up recorded session into a session database, for measuring
// the review and the export on sessions of real length (bench/review_bench.mjs).
//   build/release/bench/krhr_make_session --db FILE [--minutes 60] [--rate 250]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "bench/synthetic_session.hpp"

int main(int argc, char** argv) {
  std::string db;
  double minutes = 60, rate = 250;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--db") == 0)
      db = argv[i + 1];
    else if (std::strcmp(argv[i], "--minutes") == 0)
      minutes = std::atof(argv[i + 1]);
    else if (std::strcmp(argv[i], "--rate") == 0)
      rate = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    }
  }
  if (db.empty() || !(minutes > 0) || !(rate > 0)) {
    std::fprintf(stderr, "usage: krhr_make_session --db FILE [--minutes 60] [--rate 250]\n");
    return 2;
  }
  try {
    const auto s = krhr::bench::write_synthetic_session(db, minutes * 60, rate);
    std::printf("session %lld: %zu samples, %.0f s at %.0f Hz in %s\n",
                static_cast<long long>(s.id), s.rows, s.duration_s, rate, db.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "krhr_make_session: %s\n", e.what());
    return 1;
  }
  return 0;
}
