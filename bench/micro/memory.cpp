// The host's price of fresh memory: bytes per second at which a process
// first touches anonymous pages it has just mapped, against the rate at which
// it writes pages it already has. On the virtual machines immerse is
// measured on, the first touch is paid to the host (it backs a guest page
// only when the guest first writes it), and its rate moves by two orders of
// magnitude from minute to minute; most of the "slow spells" in the suite's
// history are this. The suite prints the 2 MiB rate before and after its
// runs, so that a figure can be read against the state of the host.
//
// page: 0 small pages (4 KiB, no advice), 1 transparent huge pages advised
// (MADV_HUGEPAGE, as core/big_blocks does for every large array).
//
// Each first touch is one iteration on a mapping that stays until the
// process ends: pages this process freed would come back from the guest's
// free lists already backed, and say nothing of what a fresh command meets.
#include <benchmark/benchmark.h>
#include <sys/mman.h>

#include <cstdint>
#include <cstring>

namespace {

constexpr std::size_t kBytes = std::size_t(128) << 20;  // per thread and iteration
constexpr std::size_t kHuge = std::size_t(2) << 20;

// A fresh mapping of kBytes, 2 MiB aligned (so that every huge page is whole).
char* map_fresh(bool huge, void*& base) {
  base = mmap(nullptr, kBytes + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (base == MAP_FAILED) return nullptr;
  char* p = reinterpret_cast<char*>((reinterpret_cast<std::uintptr_t>(base) + kHuge - 1) & ~(kHuge - 1));
  if (huge) madvise(p, kBytes, MADV_HUGEPAGE);
  return p;
}

void touch(char* p) {
  for (std::size_t i = 0; i < kBytes; i += 4096) p[i] = 1;
  benchmark::ClobberMemory();
}

void BM_first_touch(benchmark::State& state) {
  const bool huge = state.range(0) != 0;
  for (auto _ : state) {
    state.PauseTiming();
    void* base = nullptr;
    char* p = map_fresh(huge, base);  // kept: see above
    state.ResumeTiming();
    if (!p) {
      state.SkipWithError("mmap failed");
      break;
    }
    touch(p);
  }
  state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(kBytes));
}

// The same pages written again: what the touch costs once the host has
// backed them (memset, the stores a real pass makes).
void BM_rewrite(benchmark::State& state) {
  const bool huge = state.range(0) != 0;
  void* base = nullptr;
  char* p = map_fresh(huge, base);
  if (!p) {
    state.SkipWithError("mmap failed");
    return;
  }
  touch(p);
  for (auto _ : state) {
    std::memset(p, 2, kBytes);
    benchmark::ClobberMemory();
  }
  munmap(base, kBytes + kHuge);
  state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(kBytes));
}

}  // namespace

BENCHMARK(BM_first_touch)->ArgName("huge")->Arg(0)->Arg(1)->Threads(1)->Threads(2)->Iterations(1)->UseRealTime();
BENCHMARK(BM_rewrite)->ArgName("huge")->Arg(1)->Threads(1)->UseRealTime();
