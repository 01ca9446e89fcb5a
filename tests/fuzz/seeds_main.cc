// iom-fuzz-seeds OUT_DIR SOURCE_DIR: writes the generated seeds of every
// harness to OUT_DIR/<harness>/ (scripts/fuzz passes that folder to the
// fuzzer next to the committed corpus).
#include <filesystem>
#include <fstream>
#include <iostream>

#include "tests/fuzz/fuzz_targets.h"
#include "tests/fuzz/seeds.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: iom-fuzz-seeds OUT_DIR SOURCE_DIR\n";
    return 2;
  }
  for (const iom::fuzz::HarnessInfo& h : iom::fuzz::kHarnesses) {
    const std::filesystem::path dir = std::filesystem::path(argv[1]) / h.name;
    std::filesystem::create_directories(dir);
    for (const iom::fuzz::Seed& s :
         iom::fuzz::GeneratedSeeds(h.name, argv[2])) {
      std::ofstream(dir / s.name, std::ios::binary) << s.bytes;
    }
  }
  return 0;
}
