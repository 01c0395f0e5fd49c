#include "qr_results.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "tb_options.hpp"

namespace fga::tb {

void writeQrVerify(const QrVerifyFragment& f) {
  std::ostringstream s;
  s << "{\"test\":\"" << f.test << "\",\"blocks\":" << f.blocks << ",\"words_compared\":" << f.words_compared
    << ",\"mismatches\":" << f.mismatches << ",\"mutants\":" << f.mutants
    << ",\"mutants_caught\":" << f.mutants_caught << "}\n";
  writeResult("qr_verify/" + f.test + ".json", s.str());
  // Totals over every fragment (fixed key order, so a scan is enough).
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(tbOptions().results_dir) / "qr_verify";
  QrVerifyFragment total;
  std::vector<std::string> tests;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    std::ifstream in(e.path());
    std::string line;
    std::getline(in, line);
    char name[256] = {0};
    QrVerifyFragment g;
    if (std::sscanf(line.c_str(),
                    "{\"test\":\"%255[^\"]\",\"blocks\":%lld,\"words_compared\":%lld,\"mismatches\":%lld,"
                    "\"mutants\":%lld,\"mutants_caught\":%lld}",
                    name, &g.blocks, &g.words_compared, &g.mismatches, &g.mutants, &g.mutants_caught) != 6)
      continue;
    tests.push_back(line.substr(0, line.find_last_not_of("\n") + 1));
    total.blocks += g.blocks;
    total.words_compared += g.words_compared;
    total.mismatches += g.mismatches;
    total.mutants += g.mutants;
    total.mutants_caught += g.mutants_caught;
  }
  std::sort(tests.begin(), tests.end());
  std::ostringstream t;
  t << "{\"module\":\"fga_qr_engine\",\"blocks\":" << total.blocks << ",\"words_compared\":" << total.words_compared
    << ",\"mismatches\":" << total.mismatches << ",\"mutants\":" << total.mutants
    << ",\"mutants_caught\":" << total.mutants_caught << ",\"tests\":[";
  for (std::size_t i = 0; i < tests.size(); ++i) t << (i ? "," : "") << tests[i];
  t << "]}\n";
  writeResult("qr_verify.json", t.str());
}

}  // namespace fga::tb
