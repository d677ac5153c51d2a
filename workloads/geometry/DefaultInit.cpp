#include "geometry/DefaultInit.h"

#include <sys/mman.h>

namespace grug {

void adviseHuge(void* p, size_t bytes)
{
#ifdef MADV_HUGEPAGE
    (void)::madvise(p, bytes, MADV_HUGEPAGE);
#else
    (void)p;
    (void)bytes;
#endif
}

} // namespace grug
