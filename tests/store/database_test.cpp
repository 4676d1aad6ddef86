#include "server/store/database.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "server/store/statement.hpp"
#include "server/store/store_error.hpp"
#include "server/store/transaction.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

class DatabaseTest : public ::testing::Test {
 protected:
  DatabaseTest() : db_(folder_.file("raii.db")) {
    db_.exec("CREATE TABLE t (i INTEGER, r REAL, s TEXT)");
  }
  test::TempFolder folder_;
  Database db_;
};

TEST_F(DatabaseTest, StatementBindsAndReadsBackEveryType) {
  Statement insert(db_, "INSERT INTO t (i, r, s) VALUES (?, ?, ?)");
  insert.bind(1, std::int64_t{-9007199254740993}).bind(2, 0.1).bind(3, "text").run();
  insert.bind(1, std::nullopt).bind(2, std::optional<double>{}).bind(3, std::string("x")).run();
  Statement select(db_, "SELECT i, r, s FROM t ORDER BY rowid");
  ASSERT_TRUE(select.step());
  EXPECT_EQ(select.column_int64(0), -9007199254740993);
  EXPECT_EQ(select.column_double(1), 0.1);
  EXPECT_EQ(select.column_text(2), "text");
  EXPECT_EQ(select.column_name(2), "s");
  ASSERT_TRUE(select.step());
  EXPECT_TRUE(select.column_is_null(0));
  EXPECT_FALSE(select.column_optional_double(1).has_value());
  EXPECT_FALSE(select.step());
}

TEST_F(DatabaseTest, ANaNIsStoredAsNullAndReadBackAsNaN) {
  Statement insert(db_, "INSERT INTO t (r) VALUES (?)");
  insert.bind(1, std::numeric_limits<double>::quiet_NaN()).run();
  EXPECT_EQ(db_.query_int("SELECT COUNT(*) FROM t WHERE r IS NULL"), 1);
  Statement select(db_, "SELECT r FROM t");
  ASSERT_TRUE(select.step());
  EXPECT_TRUE(std::isnan(select.column_double(0)));
}

TEST_F(DatabaseTest, ATransactionLeftByAnExceptionIsRolledBack) {
  try {
    Transaction transaction(db_);
    db_.exec("INSERT INTO t (i) VALUES (1)");
    throw std::runtime_error("interrupted");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(db_.query_int("SELECT COUNT(*) FROM t"), 0);
  {
    Transaction transaction(db_);
    db_.exec("INSERT INTO t (i) VALUES (2)");
    transaction.commit();
  }
  EXPECT_EQ(db_.query_int("SELECT COUNT(*) FROM t"), 1);
}

TEST_F(DatabaseTest, ErrorsNameTheFileAndTheStatement) {
  try {
    Statement bad(db_, "SELECT nope FROM t");
    FAIL() << "prepared a statement naming a missing column";
  } catch (const StoreError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("raii.db"), std::string::npos) << message;
    EXPECT_NE(message.find("SELECT nope FROM t"), std::string::npos) << message;
    EXPECT_NE(message.find("no such column"), std::string::npos) << message;
  }
}

TEST(Database, AFileThatCannotBeCreatedIsReportedByName) {
  test::TempFolder folder;
  const auto file = folder.file("missing-folder") / "x.db";
  try {
    Database db(file);
    FAIL() << "opened " << file;
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace krhr::store
