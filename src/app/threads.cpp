#include "threads.hpp"

#include <omp.h>
#include <unistd.h>

#include <cstdlib>

#include "force_evaluation.hpp"

namespace dem2d {

void prefer_bounded_omp_wait(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  setenv("OMP_WAIT_POLICY", "passive", 1);
  setenv("GOMP_SPINCOUNT", "300", 1);
  execv("/proc/self/exe", argv);
}

int apply_thread_count(int requested) {
  const int threads = requested > 0 ? requested : omp_get_num_procs();
  omp_set_num_threads(threads);
  ForcePassOptions options = force_pass_options();
  options.threaded = threads > 1;
  set_force_pass_options(options);
  return threads;
}

}  // namespace dem2d
