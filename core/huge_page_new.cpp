// Replaces the global operator new and delete of the executables that link this file (the
// `twopass` command and the benchmarks): allocations of 2 MB and more are aligned to 2 MB and
// marked MADV_HUGEPAGE, so the kernel backs them with transparent huge pages.
//
// Why: Debian's default transparent_hugepage setting is "madvise", and the large scenes'
// vectors faulted 4 KB at a time on first touch. Only the allocation functions change; every
// result is the same. Measured: bench/SPEED_ACCURACY.md, "operator new (core/huge_page_new.cpp)".
#include <sys/mman.h>

#include <cstdlib>
#include <new>

namespace {

constexpr std::size_t kHugePageBytes = std::size_t(2) << 20;
// From one huge page up. Country kitchen, `render --pass1 FILE --spp 1`: with 8 MB as the
// threshold 78k page faults, with 2 MB 54k, and the peak RSS 3 MB higher (1.037 GB).
constexpr std::size_t kHugeAllocationBytes = kHugePageBytes;

// `alignment` 0: malloc's own (enough for every type without an extended alignment).
void* tryAllocate(std::size_t bytes, std::size_t alignment = 0) noexcept {
  if (bytes == 0) bytes = 1;
  if (bytes >= kHugeAllocationBytes) alignment = alignment > kHugePageBytes ? alignment : kHugePageBytes;
  if (alignment == 0) return std::malloc(bytes);
  void* block = nullptr;
  if (posix_memalign(&block, alignment < sizeof(void*) ? sizeof(void*) : alignment, bytes) != 0) return nullptr;
  if (bytes >= kHugeAllocationBytes) madvise(block, bytes, MADV_HUGEPAGE);  // advice: the block works without it
  return block;
}

// As the standard's operator new: the new-handler is called until memory comes or it gives up.
void* allocate(std::size_t bytes, std::size_t alignment = 0) {
  for (;;) {
    if (void* block = tryAllocate(bytes, alignment)) return block;
    std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

}  // namespace

void* operator new(std::size_t bytes) { return allocate(bytes); }
void* operator new[](std::size_t bytes) { return allocate(bytes); }
void* operator new(std::size_t bytes, const std::nothrow_t&) noexcept {
  try {
    return allocate(bytes);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t bytes, const std::nothrow_t& tag) noexcept { return operator new(bytes, tag); }
void operator delete(void* block) noexcept { std::free(block); }
void operator delete[](void* block) noexcept { std::free(block); }
void operator delete(void* block, std::size_t) noexcept { std::free(block); }
void operator delete[](void* block, std::size_t) noexcept { std::free(block); }
void operator delete(void* block, const std::nothrow_t&) noexcept { std::free(block); }
void operator delete[](void* block, const std::nothrow_t&) noexcept { std::free(block); }

// Types with an extended alignment (alignas(64) records): the same, at their alignment.
void* operator new(std::size_t bytes, std::align_val_t alignment) { return allocate(bytes, std::size_t(alignment)); }
void* operator new[](std::size_t bytes, std::align_val_t alignment) { return allocate(bytes, std::size_t(alignment)); }
void* operator new(std::size_t bytes, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  try {
    return allocate(bytes, std::size_t(alignment));
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t bytes, std::align_val_t alignment, const std::nothrow_t& tag) noexcept {
  return operator new(bytes, alignment, tag);
}
void operator delete(void* block, std::align_val_t) noexcept { std::free(block); }
void operator delete[](void* block, std::align_val_t) noexcept { std::free(block); }
void operator delete(void* block, std::size_t, std::align_val_t) noexcept { std::free(block); }
void operator delete[](void* block, std::size_t, std::align_val_t) noexcept { std::free(block); }
void operator delete(void* block, std::align_val_t, const std::nothrow_t&) noexcept { std::free(block); }
void operator delete[](void* block, std::align_val_t, const std::nothrow_t&) noexcept { std::free(block); }
