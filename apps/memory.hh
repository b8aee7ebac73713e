// Memory figures of the running process, for the reports (peak resident set
// size, as the kernel counts it).
#pragma once

#include <cstddef>

namespace cmg::apps {

/// Peak resident set size of this process in bytes (VmHWM), 0 if unknown.
std::size_t peak_memory_bytes();
/// Current resident set size in bytes (VmRSS), 0 if unknown.
std::size_t current_memory_bytes();

/// Makes glibc serve large blocks from the heap and keep freed memory mapped.
/// A run allocates and frees matrices of 1e8 bytes level after level; by
/// default each comes from a fresh mmap whose pages the kernel zero-fills on
/// first touch, which was a third of a 2D run at 1.4e6 nodes. With this the
/// next level reuses pages that are already mapped. A process-wide policy,
/// so the program sets it (main), not the library. No effect under other
/// allocators (sanitizers).
void keep_freed_memory();

/// One BLAS/OpenMP thread unless the user set OPENBLAS_NUM_THREADS or
/// OMP_NUM_THREADS. The multigrid is single-threaded; BLAS only runs in
/// CHOLMOD's coarsest factorisation, and OpenBLAS's and OpenMP's idle
/// threads wait busily: with another job on this 2-core machine the 9,198-dof
/// neo-Hooke Hertz run took 3.5 s with two BLAS threads, 1.35 s with one
/// (the same 0.77 s of user time). Found at run time (dlsym), so that any
/// BLAS works. A process-wide policy, so the program sets it (main).
void single_threaded_blas();

}  // namespace cmg::apps
