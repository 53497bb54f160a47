#include "pass1_hmcr/pass1_progress.h"

#include <algorithm>
#include <cstdio>
#include <ctime>

namespace twopass {
namespace {

double cpuSeconds(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

}  // namespace

PhaseClock::PhaseClock(Pass1Statistics& stats)
    : stats_(stats), process_(cpuSeconds(CLOCK_PROCESS_CPUTIME_ID)), caller_(cpuSeconds(CLOCK_THREAD_CPUTIME_ID)) {}

void PhaseClock::mark(double Pass1PhaseSeconds::*phase, double wallSeconds) {
  const double process = cpuSeconds(CLOCK_PROCESS_CPUTIME_ID), caller = cpuSeconds(CLOCK_THREAD_CPUTIME_ID);
  stats_.wallSeconds.*phase += wallSeconds - wall_;
  stats_.cpuSeconds.*phase += process - process_;
  stats_.callerCpuSeconds.*phase += caller - caller_;
  wall_ = wallSeconds, process_ = process, caller_ = caller;
}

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

ProgressUpdate pass1ProgressUpdate(const Pass1Solution& solution, bool incremental) {
  const Pass1Statistics& stats = solution.statistics;
  const Pass1Settings& used = solution.settings;
  ProgressUpdate update;
  update.stage = "pass1";
  double fraction = used.particles > 0 ? double(stats.particles) / double(used.particles) : 0;
  if (used.timeBudgetSeconds > 0) fraction = std::max(fraction, stats.seconds / used.timeBudgetSeconds);
  update.fraction = std::min(1.0, fraction);
  update.detail = pass1IterationDetail(stats, incremental, solution.hierarchy.elements().size(), solution.links.size(),
                                       solution.bytesUsed());
  return update;
}

}  // namespace twopass
