#include "pass1_hmcr/pass1_progress.h"

#include <cstdio>

namespace twopass {

std::string humanCount(double value) {
  char buffer[32];
  if (value >= 1e6) std::snprintf(buffer, sizeof buffer, "%.2fM", value / 1e6);
  else if (value >= 1e3) std::snprintf(buffer, sizeof buffer, "%.1fk", value / 1e3);
  else std::snprintf(buffer, sizeof buffer, "%.0f", value);
  return buffer;
}

std::string pass1IterationDetail(const Pass1Statistics& stats, bool incremental, size_t elements, size_t links,
                                 size_t bytes) {
  char detail[256];
  std::snprintf(detail, sizeof detail, "iter %u (%s), particles %s, unshot %.2f%%, elements %s, links %s, %.1f MB",
                stats.iterations, incremental ? "incremental" : "regular", humanCount(double(stats.particles)).c_str(),
                100.0 * stats.unshotFraction, humanCount(double(elements)).c_str(), humanCount(double(links)).c_str(),
                double(bytes) / 1e6);
  return detail;
}

}  // namespace twopass
