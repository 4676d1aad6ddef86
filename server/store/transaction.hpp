#pragma once

namespace krhr::store {

class Database;

// A transaction (RAII): BEGIN IMMEDIATE in the constructor (takes the write lock at once, so
// two writers never deadlock upgrading a read lock), ROLLBACK in the destructor unless commit()
// was called. An exception between the two leaves the database as it was.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  void commit();

 private:
  Database& db_;
  bool open_ = true;
};

}  // namespace krhr::store
