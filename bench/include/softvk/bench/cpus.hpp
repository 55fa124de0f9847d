// The CPUs a cache-line round trip is timed between (softvk bench's machine
// line and softvk_microbench's BM_CoreRoundTrip): the first two the process
// may run on, and a thread pinned to one of them.
#pragma once

#include <pthread.h>
#include <sched.h>

namespace softvk::bench {

// The first two CPUs of the process's affinity mask; false with fewer.
inline bool firstTwoCpus(int (&cpus)[2]) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) return false;
  cpus[0] = cpus[1] = -1;
  for (int c = 0, found = 0; c < CPU_SETSIZE && found < 2; ++c) {
    if (CPU_ISSET(c, &allowed)) cpus[found++] = c;
  }
  return cpus[1] >= 0;
}

// Pins the calling thread to `cpu`; whether it could.
inline bool pinThisThread(int cpu) {
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpu, &one);
  return pthread_setaffinity_np(pthread_self(), sizeof one, &one) == 0;
}

}  // namespace softvk::bench
