#include "apps/memory.hh"

#include <dlfcn.h>
#include <malloc.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>

namespace cmg::apps {

static std::size_t read_status_kb(const char* key) {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return 0;
  char line[256];
  std::size_t kb = 0;
  const std::size_t n = std::strlen(key);
  while (std::fgets(line, sizeof line, f)) {
    if (std::strncmp(line, key, n) == 0) {
      std::sscanf(line + n, " %zu", &kb);
      break;
    }
  }
  std::fclose(f);
  return kb * 1024;
}

std::size_t peak_memory_bytes() { return read_status_kb("VmHWM:"); }
std::size_t current_memory_bytes() { return read_status_kb("VmRSS:"); }

void single_threaded_blas() {
  if (std::getenv("OPENBLAS_NUM_THREADS") || std::getenv("OMP_NUM_THREADS")) return;
  using SetThreads = void (*)(int);
  for (const char* name : {"openblas_set_num_threads", "omp_set_num_threads"})
    if (void* f = ::dlsym(RTLD_DEFAULT, name)) reinterpret_cast<SetThreads>(f)(1);
}

void keep_freed_memory() {
  mallopt(M_MMAP_MAX, 0);                 // no mmap per large block: the heap serves them
  mallopt(M_TRIM_THRESHOLD, 0x7fffffff);  // and freed memory stays mapped for reuse (about 2 GB)
}

}  // namespace cmg::apps
