// Cooperative cancellation: renders poll a token; the CLI's SIGINT handler trips it.
#pragma once

#include <atomic>

namespace twopass {

class CancelToken {
 public:
  void cancel() noexcept { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancelled() const noexcept { return cancelled_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> cancelled_{false};
};

}  // namespace twopass
