#include "hm/core/allocator.h"

#include <cstdlib> // defines __GLIBC__ where it applies

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace hm {

void keepFreedMemoryForReuse()
{
#if defined(__GLIBC__)
    // Blocks up to 32 MiB (a few full-resolution frames) from the heap; trim only beyond 256 MiB
    // of free memory at the top. Both fixed values also switch off glibc's dynamic threshold,
    // which threads working on their own arenas keep resetting.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

} // namespace hm
