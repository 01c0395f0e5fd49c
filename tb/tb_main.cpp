// main() of every GoogleTest bench: our options first, then GoogleTest's.
#include <gtest/gtest.h>

#include "tb_options.hpp"

int main(int argc, char** argv) {
  fga::tb::parseTbOptions(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
