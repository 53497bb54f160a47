// The media a point of a path is in, innermost last: the rule for nested and touching media.
// A path crossing the boundary of a closed mesh whose material has an interior medium enters
// that medium (from the front, outward side) or leaves it (from the back); the medium of the
// path is the one entered last and not yet left, or the scene's filling medium when there is
// none. So a liquid inside a glass, or a glass object inside room fog, takes the innermost
// medium without the file having to say which volume contains which, and two volumes that
// touch hand over at their shared face whatever order the two boundaries are hit in.
#pragma once

#include <array>
#include <cstdint>

#include "media/medium.h"

namespace twopass {

class MediumStack {
 public:
  // Volumes nested deeper than this are treated as the deepest one kept (their boundaries
  // still balance: a leave without its enter is ignored).
  static constexpr int kCapacity = 8;

  explicit MediumStack(MediumIndex filling = kVacuum) : filling_(filling) {}

  MediumIndex current() const { return size_ > 0 ? entries_[size_ - 1] : filling_; }
  int depth() const { return size_; }
  MediumIndex filling() const { return filling_; }

  void enter(MediumIndex medium) {
    if (medium == kVacuum || size_ == kCapacity) return;
    entries_[size_++] = medium;
  }
  // Removes the innermost entry of `medium`; none (a path that leaked into a volume through a
  // crack, or a stack that overflowed) changes nothing.
  void leave(MediumIndex medium) {
    for (int i = size_ - 1; i >= 0; --i) {
      if (entries_[i] != medium) continue;
      for (int j = i; j + 1 < size_; ++j) entries_[j] = entries_[j + 1];
      --size_;
      return;
    }
  }
  void cross(MediumIndex medium, bool entering) {
    if (entering) {
      enter(medium);
    } else {
      leave(medium);
    }
  }

 private:
  std::array<MediumIndex, kCapacity> entries_{};
  int size_ = 0;
  MediumIndex filling_ = kVacuum;
};

}  // namespace twopass
