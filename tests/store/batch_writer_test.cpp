#include "server/store/batch_writer.hpp"

#include <gtest/gtest.h>

#include "server/store/session_store.hpp"
#include "server/store/store_error.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

class BatchWriterTest : public ::testing::Test {
 protected:
  BatchWriterTest()
      : store_(folder_.file("batch.db")), id_(store_.begin_session("v", "{}", 1000)) {}
  std::int64_t count(const char* table) {
    return store_.database().query_int(std::string("SELECT COUNT(*) FROM ") + table);
  }
  test::TempFolder folder_;
  SessionStore store_;
  std::int64_t id_;
};

TEST_F(BatchWriterTest, ABatchIsWrittenWhollyOrNotAtAll) {
  store_.database().exec(
      "CREATE TRIGGER refuse BEFORE INSERT ON param_changes"
      " BEGIN SELECT RAISE(ABORT, 'refused by test'); END");
  BatchWriter out(store_.path(), id_);
  Batch batch;
  batch.samples = test::synthetic_samples(100, 1000);
  batch.param_changes.push_back({0.05, "k", 1, 2, "N/m", Role::kOperator});
  try {
    out.write(batch);
    FAIL() << "the trigger did not fire";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("refused by test"), std::string::npos) << e.what();
  }
  EXPECT_EQ(count("samples"), 0) << "samples of a failed batch were committed";
  EXPECT_EQ(store_.session(id_).sample_count, 0);

  store_.database().exec("DROP TRIGGER refuse");
  out.write(batch);
  EXPECT_EQ(count("samples"), 100);
  EXPECT_EQ(count("param_changes"), 1);
  EXPECT_EQ(store_.session(id_).sample_count, 100);
}

TEST_F(BatchWriterTest, TheWalGrowsWithCommitsAndATruncatingCheckpointEmptiesIt) {
  BatchWriter out(store_.path(), id_);
  Batch batch;
  batch.samples = test::synthetic_samples(1000, 1000);
  out.write(batch);
  const std::uint64_t wal = out.wal_bytes();
  EXPECT_GT(wal, 1000u * 500u);  // ~550 bytes a sample, plus index pages
  EXPECT_LE(wal, std::filesystem::file_size(store_.path().string() + "-wal"));
  EXPECT_TRUE(out.checkpoint(BatchWriter::Checkpoint::kTruncate));
  EXPECT_EQ(std::filesystem::file_size(store_.path().string() + "-wal"), 0u);
}

}  // namespace
}  // namespace krhr::store
