// A main() for the fuzz targets when the compiler has no libFuzzer (gcc): runs
// LLVMFuzzerTestOneInput on every file named on the command line or found in a named directory
// (a corpus), so that the committed corpora replay as a regression test under gcc's sanitizers
// and a finding can be reproduced in a debugger. Arguments starting with '-' (libFuzzer flags)
// are ignored.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {
void run_file(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}
}  // namespace

int main(int argc, char** argv) {
  long runs = 0;
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] == '-') continue;
    const std::filesystem::path p(argv[i]);
    if (std::filesystem::is_directory(p)) {
      for (const auto& entry : std::filesystem::directory_iterator(p))
        if (entry.is_regular_file()) {
          run_file(entry.path());
          ++runs;
        }
    } else {
      run_file(p);
      ++runs;
    }
  }
  std::printf("replayed %ld inputs\n", runs);
  return runs > 0 ? 0 : 1;
}
