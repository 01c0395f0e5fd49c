// Prints the FP32 solver's output hash on the fixed problem; built at -O0 and at -O2
// (model/fp32_hash.cmake) and the two outputs compared by CTest.

#include <cinttypes>
#include <cstdio>

#include "fga/fp32_solver.hpp"
#include "hash_problem.hpp"

int main() {
  const fga::LinearWindow w = fga::makeHashProblem();
  for (int k : {1, 4, 8}) {
    fga::Fp32Order order;
    order.reduction_width = k;
    const fga::Fp32Solution s = fga::solveChainFp32(w, order);
    const fga::Fp32Solution p = fga::solveChainParallelFp32(w, order);
    std::printf("K=%d hash=%016" PRIx64 " status=%u parallel=%016" PRIx64 " status=%u\n", k,
                fga::hashFp32Solution(s), unsigned(s.status), fga::hashFp32Solution(p), unsigned(p.status));
  }
  fga::Fp32Order skip;
  skip.skip_structural_zeros = true;
  const fga::Fp32Solution z = fga::solveChainFp32(w, skip);
  const fga::Fp32Solution zp = fga::solveChainParallelFp32(w, skip);
  std::printf("K=8 skip-zeros hash=%016" PRIx64 " status=%u parallel=%016" PRIx64 " status=%u\n",
              fga::hashFp32Solution(z), unsigned(z.status), fga::hashFp32Solution(zp), unsigned(zp.status));
  return 0;
}
