#include "server/api/process_heap.hpp"

#include <malloc.h>

#include <cstddef>

#ifdef KRHR_SANITIZER
extern "C" std::size_t __sanitizer_get_current_allocated_bytes();
#endif

namespace krhr::server {

std::uint64_t process_heap_bytes() {
#ifdef KRHR_SANITIZER
  return __sanitizer_get_current_allocated_bytes();
#else
  const struct mallinfo2 info = mallinfo2();
  return info.uordblks + info.hblkhd;
#endif
}

}  // namespace krhr::server
