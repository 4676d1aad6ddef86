#pragma once

#include <cstdint>

namespace krhr::server {

// Bytes the process holds in live heap allocations: glibc's arenas in use plus its mmapped
// blocks (mallinfo2), or, in a sanitizer build, the sanitizer allocator's own count (which
// leaves out its quarantine of freed blocks and its shadow memory, both of which the resident
// size includes). For /api/metrics and the memory-bound tests.
[[nodiscard]] std::uint64_t process_heap_bytes();

}  // namespace krhr::server
