// Runs a fuzz target's LLVMFuzzerTestOneInput on every file of the directories given (the committed
// corpus and the inputs that once failed), so that CTest replays them with the normal compiler and
// without libFuzzer. A violated property aborts; an empty or missing directory is an error.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  long files = 0;
  for (int a = 1; a < argc; ++a) {
    if (!fs::is_directory(argv[a])) {
      std::fprintf(stderr, "%s: not a directory\n", argv[a]);
      return 2;
    }
    for (const auto& entry : fs::directory_iterator(argv[a])) {
      if (!entry.is_regular_file() || entry.path().filename().string()[0] == '.') continue;  // .gitkeep
      std::ifstream in(entry.path(), std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      std::printf("%s\n", entry.path().c_str());
      std::fflush(stdout);
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      ++files;
    }
  }
  std::printf("%ld inputs replayed\n", files);
  return files > 0 ? 0 : 2;
}
