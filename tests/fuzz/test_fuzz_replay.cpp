// Replays the fuzz seed corpora (tests/fuzz/corpus/<harness>/) and the inputs that once broke a
// contract (tests/fuzz/regressions/<harness>/, fixed since) through the harnesses' entry points,
// so the fixes stay fixed in the normal (g++) suite and under the sanitized build.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "control/empc/explicit_mpc.hpp"
#include "fuzz_entries.hpp"

namespace {

namespace fs = std::filesystem;
using Entry = std::string (*)(const std::uint8_t*, std::size_t);

const fs::path kFuzzDir = fs::path(IBVS_SOURCE_DIR) / "tests" / "fuzz";

/// Runs `entry` over every file of corpus/<harness> and regressions/<harness>; returns the count.
int Replay(const std::string& harness, Entry entry) {
  int n = 0;
  for (const char* kind : {"corpus", "regressions"}) {
    const fs::path dir = kFuzzDir / kind / harness;
    if (!fs::is_directory(dir)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.is_regular_file() && e.path().filename() != "README.md") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      std::ifstream in(f, std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
      EXPECT_EQ(entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), "") << f;
      ++n;
    }
  }
  return n;
}

TEST(FuzzReplay, ScenarioText) { EXPECT_GT(Replay("scenario", ibvs::fuzz::ScenarioText), 0); }
TEST(FuzzReplay, ScenarioOverrides) {
  EXPECT_GT(Replay("overrides", ibvs::fuzz::ScenarioOverrides), 0);
}
TEST(FuzzReplay, EmpcFile) { EXPECT_GT(Replay("empc", ibvs::fuzz::EmpcFile), 0); }
TEST(FuzzReplay, BlobImage) { EXPECT_GT(Replay("blob", ibvs::fuzz::BlobImage), 0); }

// The seed controller files load as they are (so the EMPC fuzzer starts from inputs that reach
// the whole parser, not from ones it rejects early).
TEST(FuzzReplay, EmpcSeedsLoad) {
  ibvs::empc::EmpcSettings settings;
  settings.N = 2;  // as in fuzz_empc.cpp
  // Per process: the same test of another build may run at the same time.
  const fs::path path = fs::temp_directory_path() /
                        ("ibvs_test_fuzz_replay_seed_" + std::to_string(::getpid()) + ".empc");
  int loaded = 0;
  for (const auto& e : fs::directory_iterator(kFuzzDir / "corpus" / "empc")) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.empty() || bytes[0] != 0) continue;  // raw-file seeds (first byte 0)
    std::ofstream(path, std::ios::binary) << bytes.substr(1);
    EXPECT_NO_THROW(ibvs::empc::LoadExplicitController(path.string(), settings)) << e.path();
    ++loaded;
  }
  fs::remove(path);
  EXPECT_GE(loaded, 1);
}

}  // namespace
