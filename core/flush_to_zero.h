// Flush-to-zero and denormals-are-zero for every render thread: denormals are ~100x slower,
// and the same floating-point mode everywhere keeps results independent of which thread
// ran a tile. Shared by every method that renders tiles with TBB.
#pragma once

#include <pmmintrin.h>
#include <tbb/task_scheduler_observer.h>
#include <xmmintrin.h>

namespace twopass {

inline void enableFlushToZero() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

// Sets the mode in every TBB worker that joins while it is alive.
class FlushToZeroObserver : public tbb::task_scheduler_observer {
 public:
  FlushToZeroObserver() { observe(true); }
  ~FlushToZeroObserver() override { observe(false); }
  void on_scheduler_entry(bool) override { enableFlushToZero(); }
};

// Sets the mode in the calling thread and restores the previous one on exit.
class ScopedFlushToZero {
 public:
  ScopedFlushToZero() : saved_(_mm_getcsr()) { enableFlushToZero(); }
  ~ScopedFlushToZero() { _mm_setcsr(saved_); }
  ScopedFlushToZero(const ScopedFlushToZero&) = delete;
  ScopedFlushToZero& operator=(const ScopedFlushToZero&) = delete;

 private:
  unsigned saved_;
};

}  // namespace twopass
