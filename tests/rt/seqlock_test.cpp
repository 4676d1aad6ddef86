#include "control/rt/seqlock.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <thread>

namespace {

struct Payload {
  std::uint64_t n = 0;
  std::array<double, 37> copies{};  // every entry equals n: a torn read would show
};

TEST(SeqLock, ReturnsWhatWasStoredLast) {
  krhr::rt::SeqLock<Payload> lock;
  Payload p;
  p.n = 7;
  p.copies.fill(7.0);
  lock.store(p);
  EXPECT_EQ(lock.load().n, 7u);
  EXPECT_EQ(lock.version(), 2u);  // the constructor stores once too
}

TEST(SeqLock, ReaderNeverSeesATornValueWhileTheWriterRuns) {
  krhr::rt::SeqLock<Payload> lock;
  std::atomic<bool> done{false};
  std::atomic<bool> reading{false};
  std::thread writer([&] {
    // The reader must be reading before the writer starts (on a loaded machine the writer could
    // otherwise finish before the reader is ever scheduled).
    while (!reading.load())
      std::this_thread::yield();
    Payload p;
    for (std::uint64_t i = 1; i <= 200000; ++i) {
      p.n = i;
      p.copies.fill(static_cast<double>(i));
      lock.store(p);
    }
    done = true;
  });
  std::uint64_t torn = 0, last = 0, reads = 0;
  bool monotonic = true;
  while (!done) {
    const Payload p = lock.load();
    reading = true;
    for (double c : p.copies)
      torn += c != static_cast<double>(p.n);
    monotonic = monotonic && p.n >= last;
    last = p.n;
    ++reads;
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_TRUE(monotonic);
  EXPECT_GT(reads, 0u);
  EXPECT_EQ(lock.load().n, 200000u);
}

}  // namespace
