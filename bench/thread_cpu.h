// The calling thread's CPU time for the throwaway probes (structured_probe.cpp, update_probe.cpp):
// on this shared machine a thread's own CPU time is steadier than the wall clock.
#pragma once

#include <time.h>

inline double thread_cpu_ms() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}
