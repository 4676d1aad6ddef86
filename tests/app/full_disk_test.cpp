// A full disk for real (issue 13). The station runs on a 6 MiB tmpfs when this test may mount
// one (root with mount permission), else with its database capped by --db-max-mb 4 (SQLite's
// own max_page_count); the output says which. Every cycle is logged (--log-hz 0) with no
// watermark, so the disk really fills within seconds. Then: the loop keeps running and holding
// the robot, logging stops with the reason in /api/status and /metrics, SIGTERM closes the
// session saying what happened, and the exit code is 0.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/mount.h>
#include <unistd.h>

#include "server/store/session_store.hpp"
#include "tests/app/app_test_station.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::app {
namespace {

using namespace std::chrono_literals;

// A tmpfs of `size` (e.g. "6m") at `dir`, in a mount namespace of this test process's own (the
// station child inherits it; nothing shows outside); mounted() false when that is not allowed.
class SmallDisk {
 public:
  SmallDisk(std::filesystem::path dir, const char* size) : dir_(std::move(dir)) {
    std::filesystem::create_directories(dir_);
    const std::string options = std::string("size=") + size + ",mode=0700";
    mounted_ = ::geteuid() == 0 && ::unshare(CLONE_NEWNS) == 0 &&
               ::mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr) == 0 &&
               ::mount("tmpfs", dir_.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, options.c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted_) (void)::umount2(dir_.c_str(), MNT_DETACH);
  }
  SmallDisk(const SmallDisk&) = delete;
  SmallDisk& operator=(const SmallDisk&) = delete;
  [[nodiscard]] bool mounted() const noexcept { return mounted_; }
  [[nodiscard]] const std::filesystem::path& dir() const noexcept { return dir_; }

 private:
  std::filesystem::path dir_;
  bool mounted_ = false;
};

double metric(const std::string& text, const std::string& name) {
  const auto at = text.find("\n" + name + " ");
  return at == std::string::npos ? -1 : std::stod(text.substr(at + name.size() + 2));
}

TEST(FullDisk, TheLoopHoldsTheRobotLoggingStopsVisiblyAndSigtermClosesTheSession) {
  store::test::TempFolder folder;
  SmallDisk disk(folder.path() / "disk", "6m");
  const auto db = disk.dir() / "krhr.db";
  std::vector<std::string> more = {"--log-hz", "0", "--store-min-free-mb", "0"};
  if (!disk.mounted()) more.insert(more.end(), {"--db-max-mb", "4"});
  std::printf("[ figures  ] full disk: %s\n",
              disk.mounted() ? "a 6 MiB tmpfs mounted by the test"
                             : "no mount allowed: the database capped at 4 MiB (--db-max-mb)");
  test::KrhrChild station(test::sim_args(db, more), folder.path(), "full");
  const auto port = station.port(60s);
  ASSERT_TRUE(port) << station.out() << station.err();
  const auto t0 = std::chrono::steady_clock::now();

  nlohmann::json status;
  ASSERT_TRUE(test::eventually(
      [&] {
        status = test::api_get(*port, "/api/status").json();
        return status["store"]["logging"] == false;
      },
      180s))
      << "logging never stopped: " << status.dump();
  const double fill_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::json store = status["store"];
  std::printf("[ figures  ] logging stopped after %.1f s, %llu rows written: %s\n", fill_s,
              store["rows_written"].get<unsigned long long>(),
              store["stop_reason"].get<std::string>().c_str());
  EXPECT_NE(store["stop_reason"].get<std::string>().find("full"), std::string::npos)
      << store.dump();
  EXPECT_GE(store["failed_batches"].get<int>(), 1);
  EXPECT_TRUE(store["last_error"].is_string());

  // The robot is held, the loop runs on, and the losses are counted.
  const double t0_s = status["t"].get<double>();
  const auto lost0 = store["rows_lost"].get<std::uint64_t>();
  ASSERT_TRUE(test::eventually(
      [&] {
        status = test::api_get(*port, "/api/status").json();
        return status["t"].get<double>() > t0_s + 1.0 &&
               status["store"]["rows_lost"].get<std::uint64_t>() > lost0;
      },
      60s))
      << status.dump();
  EXPECT_EQ(status["mode"], "hold");
  EXPECT_NEAR(status["pose"]["p"][2].get<double>(), 0.25, 0.002);
  const std::string metrics = test::api_get(*port, "/metrics").body;
  EXPECT_EQ(metric(metrics, "krhr_store_logging"), 0.0) << metrics;
  EXPECT_GT(metric(metrics, "krhr_store_rows_lost_total"), 0.0);

  station.signal(SIGTERM);
  const auto code = station.wait(60s);
  ASSERT_TRUE(code) << "still running 60 s after SIGTERM";
  EXPECT_EQ(*code, 0) << station.err();
  EXPECT_EQ(station.err().find("could not be closed"), std::string::npos) << station.err();
  EXPECT_NE(station.err().find(": logging stopped: the store is full"), std::string::npos)
      << "the log says so: " << station.err();

  store::SessionStore sessions(db);
  const auto page = sessions.list_sessions(1, 10);
  ASSERT_EQ(page.total, 1);
  const store::SessionDetails d = sessions.session(page.sessions[0].id);
  std::printf("[ figures  ] the session: %lld samples stored, %lld lost; end: %s (%s)\n",
              static_cast<long long>(d.sample_count), static_cast<long long>(d.samples_lost),
              d.end_reason ? std::string(store::to_string(*d.end_reason)).c_str() : "open",
              d.end_detail.c_str());
  EXPECT_EQ(d.end_reason, store::EndReason::kStopped);
  EXPECT_NE(d.end_detail.find("logging stopped"), std::string::npos) << d.end_detail;
  EXPECT_NE(d.end_detail.find("full"), std::string::npos) << d.end_detail;
  EXPECT_GT(d.samples_lost, 0);
  EXPECT_GT(d.sample_count, 1000);
  EXPECT_EQ(sessions.database().query_text("PRAGMA quick_check"), "ok");
}

}  // namespace
}  // namespace krhr::app
