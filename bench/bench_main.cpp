// The main() of the benchmark programs that register their cases at run time (they depend on
// which hands GEOMATCH_DATA provides): each defines geomatch::RegisterBenchmarks().
#include <benchmark/benchmark.h>

namespace geomatch {
void RegisterBenchmarks();
}

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  geomatch::RegisterBenchmarks();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
