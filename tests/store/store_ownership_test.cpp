// A single-owner store (issue 13): one StoreLock per database file, the refusal naming the
// owner's process; a damaged file refused before anything is written to it.
#include "server/store/store_lock.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <string>

#include "server/store/session_store.hpp"
#include "server/store/store_error.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

std::string bytes_of(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(StoreOwnership, ASecondLockIsRefusedNamingTheOwnerUntilTheFirstIsGone) {
  test::TempFolder folder;
  const auto db = folder.file("owned.db");
  {
    const StoreLock first(db);
    try {
      const StoreLock second(db);
      FAIL() << "two owners of one store";
    } catch (const StoreInUseError& e) {
      const std::string message = e.what();
      // flock locks belong to open files, so even this process is refused a second one.
      EXPECT_NE(message.find("is in use by process " + std::to_string(::getpid())),
                std::string::npos)
          << message;
      EXPECT_NE(message.find("one station per database"), std::string::npos) << message;
    }
    const auto owner = StoreLock::owner_of(db);
    ASSERT_TRUE(owner);
    EXPECT_NE(owner->find(std::to_string(::getpid())), std::string::npos) << *owner;
  }
  EXPECT_NO_THROW(StoreLock again(db));
  EXPECT_FALSE(StoreLock::owner_of(db).has_value());
}

TEST(StoreOwnership, ADamagedFileIsRefusedAndLeftUntouched) {
  test::TempFolder folder;
  const auto db = folder.file("damaged.db");
  {
    SessionStore store(db);
    const std::int64_t id = store.begin_session("v", "{}", 1000);
    test::write_session_data(db, id, test::synthetic_samples(5000, 1000));
    store.end_session(id, EndReason::kStopped);
    store.database().exec("PRAGMA wal_checkpoint(TRUNCATE)");
  }
  // Garbage over a page in the middle of the samples' b-tree.
  {
    std::fstream f(db, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(db) / 2));
    const std::string garbage(16384, '\x5a');
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  const std::string before = bytes_of(db);
  try {
    SessionStore store(db, SessionStore::Open::kQuickCheck);
    FAIL() << "a damaged store was opened";
  } catch (const StoreError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("is damaged (quick_check:"), std::string::npos) << message;
    EXPECT_NE(message.find("left untouched"), std::string::npos) << message;
  }
  EXPECT_EQ(bytes_of(db), before) << "the damaged file was written";
  EXPECT_FALSE(std::filesystem::exists(db.string() + "-wal") &&
               std::filesystem::file_size(db.string() + "-wal") > 0);

  // Not a database at all: refused too.
  const auto text = folder.file("notes.txt");
  std::ofstream(text) << std::string(100000, 'x');
  const std::string text_before = bytes_of(text);
  EXPECT_THROW(SessionStore(text, SessionStore::Open::kQuickCheck), StoreError);
  EXPECT_EQ(bytes_of(text), text_before);
}

}  // namespace
}  // namespace krhr::store
