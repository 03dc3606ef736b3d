// Harness (c): the EMPC controller-file loader; see fuzz_entries.hpp.
#include <unistd.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <typeinfo>

#include "control/empc/explicit_mpc.hpp"
#include "fuzz_entries.hpp"

namespace ibvs::fuzz {
namespace {

std::string Describe(const std::exception& e) {
  return std::string("unexpected exception ") + typeid(e).name() + ": " + e.what();
}

// FNV-1a 64 over the payload (the controller file's checksum).
std::uint64_t Fnv1a64(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string TempPath() {
  static const std::string path =
      (std::filesystem::temp_directory_path() /
       ("ibvs_fuzz_empc_" + std::to_string(static_cast<long>(::getpid())) + ".empc"))
          .string();
  return path;
}

}  // namespace

std::string EmpcFile(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return "";
  std::string body(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] & 1) {
    char sum[32];
    std::snprintf(sum, sizeof(sum), "%016llx", static_cast<unsigned long long>(Fnv1a64(body)));
    body = "IBVS-EXPLICIT-MPC\nversion 1\npayload_bytes " + std::to_string(body.size()) +
           "\nchecksum_fnv1a64 " + sum + "\n" + body;
  }
  const std::string path = TempPath();
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(body.data(), static_cast<std::streamsize>(body.size()));
    if (!f) return "cannot write " + path;
  }
  empc::EmpcSettings settings;
  settings.N = 2;
  std::string result;
  try {
    const empc::ExplicitController c = empc::LoadExplicitController(path, settings);
    // A loaded controller must be usable: evaluate it inside, on and outside its box.
    const empc::Vector6d lo = settings.x_min, hi = settings.x_max;
    for (const empc::Vector6d& x : {settings.x_ref, lo, hi, empc::Vector6d(2.0 * hi),
                                    empc::Vector6d(0.5 * (lo + 0.3 * hi))}) {
      const empc::EmpcEval e = c.Evaluate(x);
      if (e.status != empc::EmpcEval::kInvalidInput && !e.u0.allFinite()) {
        result = "non-finite control from a loaded controller";
      }
    }
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    if (what.find(path) == std::string::npos) result = "error message without the file: " + what;
  } catch (const std::exception& e) {
    result = Describe(e);
  } catch (...) {
    result = "unexpected exception of a non-std type";
  }
  std::remove(path.c_str());
  return result;
}

}  // namespace ibvs::fuzz
