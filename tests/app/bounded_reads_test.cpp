// Clients that ask for large reads and never read the answers cost bounded memory (issue 13).
// Twenty-four connections ask for the largest samples response allowed and for event pages, with
// a 4 KiB receive buffer, and read nothing. The heavy reads share a budget (32 MiB of bodies
// waiting for clients, 8 requests: ResponseBudget), so the station's resident memory grows by
// less than that plus the one response being built, whatever the clients do; the rest get 503.
#include <gtest/gtest.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <fstream>
#include <memory>

#include "server/store/session_store.hpp"
#include "tests/app/app_test_station.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::app {
namespace {

#ifdef KRHR_SANITIZER
constexpr bool kSanitizer = true;
#else
constexpr bool kSanitizer = false;
#endif

using namespace std::chrono_literals;
namespace net = boost::asio;

// VmRSS of process `pid` in bytes.
std::uint64_t resident_bytes(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
  }
  return 0;
}

// The station's krhr_process_heap_bytes (live heap allocations, /metrics); 0 if unread.
std::uint64_t heap_bytes(unsigned short port) {
  const krhr::test::HttpResult r = test::api_get(port, "/metrics");
  const std::string key = "\nkrhr_process_heap_bytes ";
  const auto at = r.body.find(key);
  if (r.status != 200 || at == std::string::npos) return 0;
  return static_cast<std::uint64_t>(std::stod(r.body.substr(at + key.size())));
}

// A connection that sends one request and never reads.
struct Silent {
  Silent(net::io_context& ioc, unsigned short port, const std::string& target) : socket(ioc) {
    socket.open(net::ip::tcp::v4());
    socket.set_option(net::socket_base::receive_buffer_size(4096));
    socket.connect({net::ip::make_address("127.0.0.1"), port});
    const std::string request =
        "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n\r\n";
    net::write(socket, net::buffer(request));
  }
  net::ip::tcp::socket socket;
};

TEST(BoundedReads, ClientsThatNeverReadCostBoundedMemory) {
  store::test::TempFolder folder;
  const auto db = folder.file("big.db");
  {
    // A long session: 60 000 samples (60 s at 1 kHz) and 20 000 events.
    store::SessionStore store(db);
    const std::int64_t id = store.begin_session("old", "{}", 1000);
    std::vector<rt::Event> events;
    for (int i = 0; i < 20000; ++i) {
      rt::Event e;
      e.t_s = 0.003 * i;
      e.kind = rt::EventKind::kContact;
      e.set_name("contact");
      e.set_text("estimated external torque above contact_torque, for a long text in every row");
      events.push_back(e);
    }
    store::test::write_session_data(db, id, store::test::synthetic_samples(60000, 1000), events);
    store.end_session(id, store::EndReason::kStopped);
  }
  test::KrhrChild station(test::sim_args(db), folder.path(), "station");
  const auto port = station.port(60s);
  ASSERT_TRUE(port) << station.out() << station.err();
  std::this_thread::sleep_for(2s);  // past start-up
  const std::uint64_t rss0 = resident_bytes(station.pid());
  ASSERT_GT(rss0, 0u);
  const std::uint64_t heap0 = heap_bytes(*port);
  ASSERT_GT(heap0, 0u);

  // p, q, theta, theta_dot: 25 columns and t; 15000 points = 390 000 numbers, about 7 MB.
  const std::string samples = "/api/sessions/1/samples?fields=p,q,theta,theta_dot&max_points=15000";
  net::io_context ioc;
  std::vector<std::unique_ptr<Silent>> silent;
  // Without the budget the 20 samples answers alone would hold 20 x 7 MB = 140 MB; with it 32 MiB.
  constexpr int kSilent = 24;
  for (int i = 0; i < kSilent; ++i) {
    silent.push_back(std::make_unique<Silent>(
        ioc, *port, i % 6 == 5 ? "/api/sessions/1/events?limit=5000" : samples));
  }
  // The budget is exhausted once the silent ones hold their answers: a further heavy read is
  // refused at once (503), while a light one is served.
  krhr::test::HttpResult busy;
  std::uint64_t rss_max = 0;
  std::uint64_t heap_max = 0;
  ASSERT_TRUE(test::eventually(
      [&] {
        rss_max = std::max(rss_max, resident_bytes(station.pid()));
        heap_max = std::max(heap_max, heap_bytes(*port));
        busy = test::api_get(*port, samples);
        return busy.status == 503;
      },
      120s))
      << "never refused: " << busy.status;
  EXPECT_NE(busy.body.find("too many large responses"), std::string::npos) << busy.body;
  EXPECT_EQ(test::api_get(*port, "/api/sessions/1").status, 200);
  for (int i = 0; i < 20; ++i) {
    rss_max = std::max(rss_max, resident_bytes(station.pid()));
    heap_max = std::max(heap_max, heap_bytes(*port));
    std::this_thread::sleep_for(100ms);
  }
  const auto mib = [](std::uint64_t bytes) { return static_cast<double>(bytes) / 1048576.0; };
  const double growth_mib = mib(rss_max) - mib(rss0);
  const double heap_growth_mib = mib(heap_max) - mib(heap0);
  std::printf(
      "[ figures  ] %d clients that never read: resident memory %.1f -> %.1f MiB (+%.1f MiB), "
      "live heap %.1f -> %.1f MiB (+%.1f MiB); bound: 32 MiB of waiting bodies + the one being "
      "built\n",
      kSilent, mib(rss0), mib(rss_max), growth_mib, mib(heap0), mib(heap_max), heap_growth_mib);
  // The live heap holds the budget's 32 MiB and the answer being built (+33-34 MiB measured
  // under ASan and TSan), checked in every build. The resident memory adds what the allocator
  // and SQLite's cache keep (61.5 MiB measured with 12 clients), well below what the answers
  // would hold unbounded; it is checked in a plain build only, as a sanitizer's runtime adds its
  // own (AddressSanitizer's quarantine of freed blocks, 256 MiB by default, and redzones: +288
  // MiB measured; ThreadSanitizer's shadow: +141 MiB).
  EXPECT_LT(heap_growth_mib, 64.0);
  if (!kSanitizer) {
    EXPECT_LT(growth_mib, 100.0);
  }

  // They go away: the budget is free again.
  silent.clear();
  krhr::test::HttpResult ok;
  ASSERT_TRUE(test::eventually(
      [&] {
        ok = test::api_get(*port, samples);
        return ok.status == 200;
      },
      120s))
      << ok.status;
  EXPECT_EQ(ok.json()["t"].size(), 15000u);
  station.signal(SIGTERM);
  const auto code = station.wait(60s);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 0) << station.err();
}

}  // namespace
}  // namespace krhr::app
