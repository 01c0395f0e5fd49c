#pragma once
// qr_verify.json: one fragment per test in results/qr_verify/, and the totals over
// every fragment present rewritten after each test (ctest runs tests one per process).

#include <string>

namespace fga::tb {

struct QrVerifyFragment {
  std::string test;
  long long blocks = 0;
  long long words_compared = 0;
  long long mismatches = 0;
  long long mutants = 0;
  long long mutants_caught = 0;
};

void writeQrVerify(const QrVerifyFragment& fragment);

}  // namespace fga::tb
