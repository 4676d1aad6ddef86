#pragma once

#include <stdexcept>
#include <string>

namespace krhr::store {

// Errors of the session store. The server maps them to HTTP status codes:
// BadRequestError -> 400, NotFoundError -> 404, ConflictError -> 409, anything else -> 500.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A request that can never succeed as asked: an unknown field, a bad time range, an empty name.
class BadRequestError : public StoreError {
 public:
  using StoreError::StoreError;
};

// The session, program or black box asked for does not exist.
class NotFoundError : public StoreError {
 public:
  using StoreError::StoreError;
};

// The request clashes with the current state: deleting the running session, renaming a program
// onto an existing name, ending a session twice.
class ConflictError : public StoreError {
 public:
  using StoreError::StoreError;
};

// The database or the disk under it is full (SQLITE_FULL: no space left, or the file reached
// its configured size limit). The failed transaction was rolled back.
class StoreFullError : public StoreError {
 public:
  using StoreError::StoreError;
};

// The database file was written by a newer krhr (its schema version is higher than this binary's).
class SchemaVersionError : public StoreError {
 public:
  using StoreError::StoreError;
};

}  // namespace krhr::store
