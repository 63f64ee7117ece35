// Thread count of the force pass (run.threads) and the OpenMP wait policy of the programs.
//
// OpenMP threads that spin at barriers without bound (libgomp's default, OMP_WAIT_POLICY=active) lose
// their time slices to each other when the cores are shared: the threaded pass measured 20-50x slower
// than the serial one on a loaded 2-core machine, and about as fast as serial or faster with passive
// waiting (studies/bench/RESULTS.md). Purely passive waiting has its own cost: on this machine a thread
// that sleeps at once takes about 26 us to start a parallel region and 12 us to leave a barrier, against
// 3 us when it spins first, and a central-difference step has two regions and a barrier. A short spin
// (GOMP_SPINCOUNT=300 pause instructions, about 15 us) before sleeping keeps most of the gain and little
// of the risk: with two threads at N = 1e4 it measured +9% on an idle machine, and within the noise
// (-12% and +13%) with another process spinning on one of the two cores (round 6 of RESULTS.md).
// libgomp reads the policy once, when it starts, so a program that wants it must re-execute itself.
#pragma once

namespace dem2d {

// Unless the caller chose a policy or a spin count: sets OMP_WAIT_POLICY=passive and GOMP_SPINCOUNT=300
// and re-executes the program (returns only if that fails, and then the run carries on with libgomp's
// defaults).
void prefer_bounded_omp_wait(char** argv);

// run.threads: 0 means every core. Sets the OpenMP thread count and turns the threaded force pass on
// when more than one thread is used (the pass stays serial below ForcePassOptions::min_parallel_slots
// slots). Returns the thread count used.
int apply_thread_count(int requested);

}  // namespace dem2d
