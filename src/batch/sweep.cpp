#include "batch/sweep.hpp"

#include <yaml-cpp/yaml.h>

#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "batch/summary.hpp"
#include "common/camera_model.hpp"
#include "common/frames.hpp"
#include "sim/scenario.hpp"

namespace ibvs::batch {
namespace {
namespace fs = std::filesystem;

const char* const kTopKeys[] = {"name",   "base",  "set",  "grid",   "cases",
                                "random", "count", "seed", "digits", "require"};
constexpr long kMaxRuns = 1000000;
constexpr long kMaxSampleAttempts = 10000;  ///< rejection-sampling attempts per random sample

/// "source:line" of a node (line 1-based), or "source" when the node has no mark.
std::string Where(const std::string& source, const YAML::Node& n) {
  const int line = n.Mark().line;
  return line >= 0 ? source + ":" + std::to_string(line + 1) : source;
}
int LineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

/// A YAML value as one line of flow-style YAML text (what `--set key=value` takes).
std::string FlowText(const YAML::Node& n) {
  YAML::Emitter e;
  e.SetSeqFormat(YAML::Flow);
  e.SetMapFormat(YAML::Flow);
  e << n;
  return e.c_str();
}

std::string NumberText(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

/// splitmix64 (Steele, Lea, Flood 2014): a tiny generator whose output is fixed by its
/// definition, independent of the standard library, the compiler and the platform.
std::uint64_t SplitMix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
/// Uniform in [0, 1) with 53 random bits.
double Unit(std::uint64_t& state) {
  return static_cast<double>(SplitMix64(state) >> 11) * 0x1.0p-53;
}

/// One random element: a {uniform: [lo, hi]} or {choice: [...]} spec, or a fixed value.
struct ElementSpec {
  enum Kind { kFixed, kUniform, kChoice } kind = kFixed;
  double lo = 0, hi = 0;
  std::vector<std::string> choices;  ///< flow texts
  std::string fixed;
};
struct RandomKey {
  std::string key;
  bool is_list = false;  ///< per-element list → "[a, b, ...]"
  std::vector<ElementSpec> elements;
};

bool IsSpecMap(const YAML::Node& n) {
  return n.IsMap() && n.size() == 1 && (n["uniform"].IsDefined() || n["choice"].IsDefined());
}

ElementSpec ParseElement(const YAML::Node& n, const std::string& source, const std::string& key) {
  const std::string what = Where(source, n) + ": random key '" + key + "': ";
  ElementSpec e;
  if (!n.IsMap()) {
    if (!n.IsScalar() && !n.IsSequence()) {
      throw SweepError(what + "expected {uniform: [lo, hi]}, {choice: [...]} or a value");
    }
    e.fixed = FlowText(n);
    return e;
  }
  if (!IsSpecMap(n)) {
    throw SweepError(what + "expected {uniform: [lo, hi]} or {choice: [v1, v2, ...]}, got " +
                     FlowText(n));
  }
  if (const YAML::Node u = n["uniform"]) {
    bool ok = u.IsSequence() && u.size() == 2;
    if (ok) {
      try {
        e.lo = u[0].as<double>();
        e.hi = u[1].as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok || !std::isfinite(e.lo) || !std::isfinite(e.hi) || e.lo > e.hi) {
      throw SweepError(what + "uniform: expected [lo, hi] with two numbers lo <= hi, got " +
                       FlowText(u));
    }
    e.kind = ElementSpec::kUniform;
    return e;
  }
  const YAML::Node c = n["choice"];
  if (!c.IsSequence() || c.size() == 0) {
    throw SweepError(what + "choice: expected a non-empty list of values, got " + FlowText(c));
  }
  for (const YAML::Node& v : c) e.choices.push_back(FlowText(v));
  e.kind = ElementSpec::kChoice;
  return e;
}

std::string Draw(const ElementSpec& e, std::uint64_t& state, int digits) {
  switch (e.kind) {
    case ElementSpec::kUniform:
      return NumberText(e.lo + (e.hi - e.lo) * Unit(state), digits);
    case ElementSpec::kChoice: {
      const size_t n = e.choices.size();
      const size_t i = std::min(n - 1, static_cast<size_t>(Unit(state) * static_cast<double>(n)));
      return e.choices[i];
    }
    case ElementSpec::kFixed:
      break;
  }
  return e.fixed;
}

/// Flattens nested mappings of `set:` (or of a case level's `set:`; `section` names it) into
/// dotted keys (leaves keep their YAML value).
void Flatten(const YAML::Node& n, const std::string& prefix, const std::string& source,
             std::vector<std::pair<SweepKey, std::string>>& out,
             const std::string& section = "set") {
  for (const auto& kv : n) {
    if (!kv.first.IsScalar()) {
      throw SweepError(Where(source, kv.first) + ": " + section + ": expected scalar keys");
    }
    const std::string key = prefix + kv.first.Scalar();
    if (kv.second.IsMap() && kv.second.size() > 0) {
      Flatten(kv.second, key + ".", source, out, section);
    } else {
      out.push_back({SweepKey{section, key, LineOf(kv.first), ""}, FlowText(kv.second)});
    }
  }
}

/// One factor of `cases:`: a name and its levels, each a name and a group of overrides.
struct CaseLevel {
  std::string name;
  std::vector<std::pair<SweepKey, std::string>> overrides;  ///< in the level's order
};
struct CaseFactor {
  std::string name;
  int line = 0;
  std::vector<CaseLevel> levels;
};

/// The `cases:` section: factor name -> list of {name: LEVEL, set: {key: value, ...}}.
std::vector<CaseFactor> ParseCases(const YAML::Node& c, const std::string& source) {
  const std::string form =
      "a mapping FACTOR -> list of {name: LEVEL, set: {key: value, ...}}, got ";
  if (!c.IsMap() || c.size() == 0) {
    throw SweepError(Where(source, c) + ": key 'cases': expected " + form + FlowText(c));
  }
  std::vector<CaseFactor> factors;
  for (const auto& kv : c) {
    CaseFactor f;
    f.name = kv.first.IsScalar() ? kv.first.Scalar() : FlowText(kv.first);
    f.line = LineOf(kv.first);
    const std::string at = Where(source, kv.first) + ": cases factor '" + f.name + "': ";
    if (!kv.first.IsScalar() || f.name.empty()) {
      throw SweepError(Where(source, kv.first) + ": key 'cases': a factor name must be a text");
    }
    if (!kv.second.IsSequence() || kv.second.size() == 0) {
      throw SweepError(at + "expected a non-empty list of levels {name: LEVEL, set: {...}}, got " +
                       FlowText(kv.second));
    }
    std::set<std::string> names;
    for (const YAML::Node& lv : kv.second) {
      const std::string where = Where(source, lv) + ": cases factor '" + f.name + "': ";
      if (!lv.IsMap()) {
        throw SweepError(where + "expected a level {name: LEVEL, set: {key: value, ...}}, got " +
                         FlowText(lv));
      }
      for (const auto& e : lv) {
        const std::string k = e.first.IsScalar() ? e.first.Scalar() : FlowText(e.first);
        if (k != "name" && k != "set") {
          throw SweepError(Where(source, e.first) + ": cases factor '" + f.name +
                           "': unknown level key '" + k + "' (expected name, set)");
        }
      }
      const YAML::Node name = lv["name"];
      if (!name || !name.IsScalar() || name.Scalar().empty()) {
        throw SweepError(where +
                         "a level lacks its name (expected {name: LEVEL, set: {...}}), got " +
                         FlowText(lv));
      }
      CaseLevel level;
      level.name = name.Scalar();
      if (!names.insert(level.name).second) {
        throw SweepError(Where(source, name) + ": cases factor '" + f.name + "': level name '" +
                         level.name + "' is given more than once");
      }
      const std::string section = "cases '" + f.name + "' level '" + level.name + "'";
      if (const YAML::Node set = lv["set"]) {
        if (!set.IsMap()) {
          throw SweepError(Where(source, set) + ": " + section +
                           ": key 'set': expected a mapping key -> value, got " + FlowText(set));
        }
        Flatten(set, "", source, level.overrides, section);
      }
      f.levels.push_back(level);
    }
    factors.push_back(f);
  }
  return factors;
}

/// The `require:` section: acceptance constraints on each random sample (rejection sampling).
struct Requirements {
  bool target_in_image = false;
  double margin = 0;  ///< normalised image units (pixels / fx)
  /// target_in_image in the start image AND in that of a level camera at the start position
  bool level = false;
  int target_line = 0;
  /// board_cut_by_border: a board corner outside the start image, every disc centre inside it
  /// by at least disc_margin (normalised image units, pixels / fx)
  bool board_cut = false;
  double disc_margin = 0;
  int board_cut_line = 0;
  struct Norm {
    std::string key;
    double max = 0;
    int line = 0;
    size_t random_index = 0;  ///< which random key
  };
  std::vector<Norm> max_norm;
  bool any() const { return target_in_image || board_cut || !max_norm.empty(); }
};

double NumberOf(const YAML::Node& n, bool& ok) {
  ok = n.IsScalar();
  if (!ok) return 0;
  try {
    const double v = n.as<double>();
    ok = std::isfinite(v);
    return v;
  } catch (const YAML::Exception&) {
    ok = false;
    return 0;
  }
}

const char* const kRequireKeys =
    "target_in_image: {margin: M[, level: true]}, board_cut_by_border: {disc_margin: M}, "
    "max_norm: {KEY: MAX, ...}";

Requirements ParseRequirements(const YAML::Node& r, const std::string& source,
                               const std::vector<std::string>& random_keys) {
  Requirements req;
  if (!r.IsMap() || r.size() == 0) {
    throw SweepError(Where(source, r) + ": key 'require': expected a mapping with " + kRequireKeys +
                     ", got " + FlowText(r));
  }
  if (random_keys.empty()) {
    throw SweepError(Where(source, r) +
                     ": key 'require': only meaningful with 'random:' (it constrains the "
                     "random samples)");
  }
  for (const auto& kv : r) {
    const std::string name = kv.first.IsScalar() ? kv.first.Scalar() : FlowText(kv.first);
    const std::string what = Where(source, kv.first) + ": require '" + name + "': ";
    if (name == "target_in_image") {
      const YAML::Node v = kv.second;
      if (v.IsMap() && v["margin_px"]) {
        throw SweepError(what +
                         "margin_px was replaced by margin, in normalised image units (pixels / "
                         "fx, fx = camera.focal_length_m / camera.pixel_size_m), so that it means "
                         "the same at any resolution; got " +
                         FlowText(v));
      }
      if (!v.IsMap() || !v["margin"] || v.size() != (v["level"] ? 2u : 1u)) {
        throw SweepError(what +
                         "expected {margin: M} or {margin: M, level: true|false} with a number "
                         "M >= 0 (normalised image units, pixels / fx), got " +
                         FlowText(v));
      }
      if (v["level"]) {
        const YAML::Node l = v["level"];
        const std::string t = l.IsScalar() ? l.Scalar() : "";
        if (t != "true" && t != "false") {
          throw SweepError(what + "level: expected true or false, got " + FlowText(l));
        }
        req.level = t == "true";
      }
      bool ok = false;
      req.margin = NumberOf(v["margin"], ok);
      if (!ok || req.margin < 0) {
        throw SweepError(what + "margin: expected a number >= 0, got " + FlowText(v["margin"]));
      }
      req.target_in_image = true;
      req.target_line = LineOf(kv.first);
    } else if (name == "board_cut_by_border") {
      const YAML::Node v = kv.second;
      if (!v.IsMap() || !v["disc_margin"] || v.size() != 1u) {
        throw SweepError(what +
                         "expected {disc_margin: M} with a number M >= 0 (normalised image "
                         "units, pixels / fx), got " +
                         FlowText(v));
      }
      bool ok = false;
      req.disc_margin = NumberOf(v["disc_margin"], ok);
      if (!ok || req.disc_margin < 0) {
        throw SweepError(what + "disc_margin: expected a number >= 0, got " +
                         FlowText(v["disc_margin"]));
      }
      req.board_cut = true;
      req.board_cut_line = LineOf(kv.first);
    } else if (name == "max_norm") {
      if (!kv.second.IsMap() || kv.second.size() == 0) {
        throw SweepError(what + "expected a mapping KEY: MAX (a random key and a number), got " +
                         FlowText(kv.second));
      }
      for (const auto& nk : kv.second) {
        Requirements::Norm n;
        n.key = nk.first.IsScalar() ? nk.first.Scalar() : FlowText(nk.first);
        n.line = LineOf(nk.first);
        const std::string at =
            Where(source, nk.first) + ": require 'max_norm' key '" + n.key + "': ";
        size_t i = 0;
        while (i < random_keys.size() && random_keys[i] != n.key) ++i;
        if (i == random_keys.size()) {
          throw SweepError(at +
                           "not a key of 'random:' (the constraint applies to sampled values)");
        }
        n.random_index = i;
        bool ok = false;
        n.max = NumberOf(nk.second, ok);
        if (!ok || n.max < 0) {
          throw SweepError(at + "expected a number >= 0, got " + FlowText(nk.second));
        }
        req.max_norm.push_back(n);
      }
    } else {
      throw SweepError(Where(source, kv.first) + ": unknown require key '" + name + "' (expected " +
                       kRequireKeys + ")");
    }
  }
  return req;
}

/// Euclidean norm of a sampled value (a number or a list of numbers); false if not numeric.
bool NormOf(const std::string& flow, double& norm) {
  YAML::Node n;
  try {
    n = YAML::Load(flow);
  } catch (const YAML::Exception&) {
    return false;
  }
  double sum = 0;
  bool ok = true;
  if (n.IsSequence()) {
    for (const YAML::Node& e : n) {
      const double v = NumberOf(e, ok);
      if (!ok) return false;
      sum += v * v;
    }
  } else {
    const double v = NumberOf(n, ok);
    if (!ok) return false;
    sum = v * v;
  }
  norm = std::sqrt(sum);
  return true;
}

long IntegerValue(const YAML::Node& n, const std::string& source, const std::string& key,
                  long min) {
  long v = 0;
  bool ok = n.IsScalar();
  if (ok) {
    try {
      v = n.as<long>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  if (!ok || v < min) {
    throw SweepError(Where(source, n) + ": key '" + key +
                     "': expected an integer >= " + std::to_string(min) + ", got " + FlowText(n));
  }
  return v;
}

}  // namespace

std::string RunId(int index, int total) {
  int width = 1;
  for (int v = std::max(total - 1, 0); v >= 10; v /= 10) ++width;
  width = std::max(width, 4);
  char buf[32];
  std::snprintf(buf, sizeof buf, "r%0*d", width, index);
  return buf;
}

namespace {
/// Smallest border margin, px, of ground points (n1, n2, 0) at the scenario's initial pose.
template <size_t N>
double GroundPointsMarginPx(const Scenario& s, bool level, const std::array<Vec3, N>& points_N) {
  EulerRPY euler = EulerRPY::from(s.initial_euler_rpy);
  if (level) euler.roll_rad = euler.pitch_rad = 0.0;
  const Mat3 R_NB = RotationFromEuler(euler);
  const Vec3 p_NC_N = s.initial_position_ned + R_NB * s.camera_offset_body_m;  // C has B's axes
  const CameraIntrinsics& K = s.camera;
  double margin = std::numeric_limits<double>::infinity();
  for (const Vec3& point_N : points_N) {
    const Vec3 p_C = R_NB.transpose() * (point_N - p_NC_N);
    if (!(p_C.z() > 0)) return -std::numeric_limits<double>::infinity();
    margin = std::min(margin, BorderMarginPx(ProjectToPixel(K, p_C), K.width_px, K.height_px));
  }
  return margin;
}
}  // namespace

double TargetImageMarginPx(const Scenario& s, bool level) {
  const double hl = 0.5 * s.target.board_length_m, hw = 0.5 * s.target.board_width_m;
  return GroundPointsMarginPx(
      s, level,
      std::array<Vec3, 4>{Vec3(hl, hw, 0), Vec3(-hl, hw, 0), Vec3(-hl, -hw, 0), Vec3(hl, -hw, 0)});
}

double DiscImageMarginPx(const Scenario& s) {
  return GroundPointsMarginPx(s, false, s.target.points_N());
}

namespace {
/// A scenario loader error of run/sample `what` as a SweepError naming the sweep key it is about.
SweepError LocatedScenarioError(const std::string& file, const std::vector<SweepKey>& keys,
                                const std::string& what, const std::string& msg) {
  // A key of a case level (which may also be a set: key, or a key of another level of the
  // factor) is located by its value too: the message starts with the override that failed.
  for (const SweepKey& k : keys) {
    if (!k.value.empty() && msg.rfind("--set " + k.key + "=" + k.value + ":", 0) == 0) {
      return SweepError(file + ":" + std::to_string(k.line) + ": " + k.section + " key '" + k.key +
                        "' (" + what + "): " + msg);
    }
  }
  for (const SweepKey& k : keys) {
    if (msg.rfind("--set " + k.key + "=", 0) == 0) {
      return SweepError(file + ":" + std::to_string(k.line) + ": " + k.section + " key '" + k.key +
                        "' (" + what + "): " + msg);
    }
  }
  return SweepError(file + ": " + what + ": " + msg);
}
}  // namespace

Sweep ParseSweep(const std::string& yaml_text, const std::string& source,
                 const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw SweepError(source + ": invalid YAML: " + e.what());
  }
  if (!root.IsMap()) throw SweepError(source + ": expected a mapping with base, set, grid, random");

  // ---- Top-level keys ----
  std::string expected;
  for (const char* k : kTopKeys) expected += std::string(expected.empty() ? "" : ", ") + k;
  for (const auto& kv : root) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : FlowText(kv.first);
    bool known = false;
    for (const char* t : kTopKeys) known = known || k == t;
    if (!known) {
      throw SweepError(Where(source, kv.first) + ": unknown sweep key '" + k + "' (expected " +
                       expected + ")");
    }
  }

  Sweep sweep;
  sweep.file = source;

  // ---- base ----
  const YAML::Node base = root["base"];
  if (!base || !base.IsScalar() || base.Scalar().empty()) {
    throw SweepError(source + ": key 'base': expected the path of the base scenario file");
  }
  fs::path bp = base.Scalar();
  if (bp.is_relative()) bp = fs::path(base_dir.empty() ? "." : base_dir) / bp;
  bp = fs::absolute(bp).lexically_normal();
  if (!fs::is_regular_file(bp)) {
    throw SweepError(Where(source, base) + ": key 'base': cannot read the scenario file '" +
                     bp.string() + "'");
  }
  sweep.base_scenario = bp.string();

  // ---- set ----
  std::vector<std::pair<SweepKey, std::string>> fixed;
  if (const YAML::Node set = root["set"]) {
    if (!set.IsMap()) {
      throw SweepError(Where(source, set) + ": key 'set': expected a mapping key -> value");
    }
    Flatten(set, "", source, fixed);
  }

  // ---- grid ----
  struct GridKey {
    std::string key;
    std::vector<std::string> values;
  };
  std::vector<GridKey> grid;
  if (const YAML::Node g = root["grid"]) {
    if (!g.IsMap()) {
      throw SweepError(Where(source, g) + ": key 'grid': expected a mapping key -> list of values");
    }
    for (const auto& kv : g) {
      const std::string key = kv.first.Scalar();
      if (!kv.second.IsSequence() || kv.second.size() == 0) {
        throw SweepError(Where(source, kv.first) + ": grid key '" + key +
                         "': expected a non-empty list of values, got " + FlowText(kv.second));
      }
      GridKey gk{key, {}};
      for (const YAML::Node& v : kv.second) gk.values.push_back(FlowText(v));
      grid.push_back(gk);
      sweep.keys.push_back({"grid", key, LineOf(kv.first), ""});
    }
  }

  // ---- cases: one more grid dimension per factor, after the grid keys ----
  std::vector<CaseFactor> cases;
  if (const YAML::Node c = root["cases"]) cases = ParseCases(c, source);

  // ---- random, count, seed, digits ----
  std::vector<RandomKey> random;
  if (const YAML::Node r = root["random"]) {
    if (!r.IsMap()) {
      throw SweepError(Where(source, r) +
                       ": key 'random': expected a mapping key -> {uniform: [lo, hi]} | "
                       "{choice: [...]} | list of those per element");
    }
    for (const auto& kv : r) {
      RandomKey rk;
      rk.key = kv.first.Scalar();
      if (kv.second.IsSequence()) {
        rk.is_list = true;
        if (kv.second.size() == 0) {
          throw SweepError(Where(source, kv.first) + ": random key '" + rk.key +
                           "': expected a non-empty list");
        }
        for (const YAML::Node& el : kv.second)
          rk.elements.push_back(ParseElement(el, source, rk.key));
      } else {
        if (!IsSpecMap(kv.second)) {
          throw SweepError(Where(source, kv.first) + ": random key '" + rk.key +
                           "': expected {uniform: [lo, hi]}, {choice: [...]} or a list of those "
                           "per element, got " +
                           FlowText(kv.second));
        }
        rk.elements.push_back(ParseElement(kv.second, source, rk.key));
      }
      random.push_back(rk);
      sweep.keys.push_back({"random", rk.key, LineOf(kv.first), ""});
    }
  }
  long count = 1;
  if (const YAML::Node c = root["count"]) {
    if (random.empty()) {
      throw SweepError(Where(source, c) +
                       ": key 'count': only meaningful with 'random:' "
                       "(runs are deterministic, so repeating one would give identical results)");
    }
    count = IntegerValue(c, source, "count", 1);
  } else if (!random.empty()) {
    throw SweepError(source + ": key 'count': required with 'random:' (number of samples)");
  }
  std::uint64_t seed = 1;
  if (const YAML::Node s = root["seed"])
    seed = static_cast<std::uint64_t>(IntegerValue(s, source, "seed", 0));
  int digits = 6;
  if (const YAML::Node d = root["digits"]) {
    digits = static_cast<int>(IntegerValue(d, source, "digits", 1));
    if (digits > 17) throw SweepError(Where(source, d) + ": key 'digits': expected 1..17");
  }

  // ---- Each key at most once over set, grid and random ----
  for (const auto& f : fixed) sweep.keys.push_back(f.first);
  std::set<std::string> seen;
  for (const SweepKey& k : sweep.keys) {
    if (!seen.insert(k.key).second) {
      throw SweepError(source + ":" + std::to_string(k.line) + ": " + k.section + " key '" + k.key +
                       "' is given more than once (in set, grid or random)");
    }
  }
  // ---- cases: factor names are summary columns; level keys may refine set: only ----
  std::set<std::string> grid_random;
  for (const GridKey& g : grid) grid_random.insert(g.key);
  for (const RandomKey& r : random) grid_random.insert(r.key);
  std::set<std::string> reserved{"id", "status"};
  for (const std::string& m : SummaryMetricKeys()) reserved.insert(m);
  std::map<std::string, std::string> key_factor;  // level key -> the factor that sets it
  std::set<std::string> factor_names;
  for (const CaseFactor& f : cases) {
    const std::string at =
        source + ":" + std::to_string(f.line) + ": cases factor '" + f.name + "': ";
    if (seen.count(f.name)) {
      throw SweepError(at +
                       "the name is also a set, grid or random key (the factor's column in "
                       "summary.csv would be ambiguous)");
    }
    if (reserved.count(f.name)) {
      throw SweepError(at + "the name is a column of summary.csv (id, status, the metrics)");
    }
    if (!factor_names.insert(f.name).second) {
      throw SweepError(at + "is given more than once");
    }
    for (const CaseLevel& level : f.levels) {
      for (const auto& o : level.overrides) {
        const SweepKey& k = o.first;
        const std::string kat =
            source + ":" + std::to_string(k.line) + ": " + k.section + " key '" + k.key + "': ";
        if (grid_random.count(k.key)) {
          throw SweepError(kat +
                           "is also a grid or random key (that value would replace the level's)");
        }
        const auto it = key_factor.emplace(k.key, f.name).first;
        if (it->second != f.name) {
          throw SweepError(kat + "is also set by cases factor '" + it->second +
                           "' (one key belongs to one factor)");
        }
      }
    }
  }
  for (const CaseFactor& f : cases) {
    for (const CaseLevel& level : f.levels) {
      for (const auto& o : level.overrides) {
        SweepKey k = o.first;
        k.value = o.second;
        sweep.keys.push_back(k);
      }
    }
  }
  for (const GridKey& g : grid) sweep.varying_keys.push_back(g.key);
  for (const CaseFactor& f : cases) sweep.varying_keys.push_back(f.name);
  for (const RandomKey& r : random) sweep.varying_keys.push_back(r.key);

  // ---- require ----
  Requirements req;
  if (const YAML::Node r = root["require"]) {
    std::vector<std::string> random_keys;
    for (const RandomKey& rk : random) random_keys.push_back(rk.key);
    req = ParseRequirements(r, source, random_keys);
  }

  // ---- Random samples: sample k depends on (seed, k) only ----
  std::vector<std::vector<std::string>> samples(static_cast<size_t>(count));
  long combos = 1;
  for (const GridKey& g : grid) {
    combos *= static_cast<long>(g.values.size());
    if (combos * count > kMaxRuns) throw SweepError(source + ": more than 1000000 runs");
  }
  for (const CaseFactor& f : cases) {
    combos *= static_cast<long>(f.levels.size());
    if (combos * count > kMaxRuns) throw SweepError(source + ": more than 1000000 runs");
  }
  if (combos * count > kMaxRuns) throw SweepError(source + ": more than 1000000 runs");
  // With require:, the base scenario text is read once; each attempt's scenario is base + set
  // + the sample (never the grid: every grid combination gets the same samples).
  std::string base_text;
  std::vector<std::string> set_overrides;
  if (req.target_in_image || req.board_cut) {
    std::ifstream in(sweep.base_scenario);
    std::stringstream t;
    t << in.rdbuf();
    if (!in) {
      throw SweepError(Where(source, base) + ": key 'base': cannot read the scenario file '" +
                       sweep.base_scenario + "'");
    }
    base_text = t.str();
    for (const auto& f : fixed) set_overrides.push_back(f.first.key + "=" + f.second);
  }
  const std::string base_dir_abs = fs::path(sweep.base_scenario).parent_path().string();
  sweep.sample_attempts.assign(static_cast<size_t>(count), 1);
  for (long k = 0; k < count; ++k) {
    // target_in_image, board_cut_by_border, then each norm
    std::vector<long> rejected(2 + req.max_norm.size(), 0);
    for (long a = 0;; ++a) {
      if (a == kMaxSampleAttempts) {
        size_t worst = 0;
        for (size_t i = 1; i < rejected.size(); ++i) {
          if (rejected[i] > rejected[worst]) worst = i;
        }
        const std::string name = worst == 0   ? std::string("target_in_image")
                                 : worst == 1 ? std::string("board_cut_by_border")
                                              : "max_norm' key '" + req.max_norm[worst - 2].key;
        const int line = worst == 0   ? req.target_line
                         : worst == 1 ? req.board_cut_line
                                      : req.max_norm[worst - 2].line;
        throw SweepError(source + ":" + std::to_string(line) + ": require '" + name +
                         "': random sample " + std::to_string(k) + " has no accepted draw in " +
                         std::to_string(kMaxSampleAttempts) + " attempts (rejected by it " +
                         std::to_string(rejected[worst]) +
                         " times): the random ranges hardly meet the requirement");
      }
      // Attempt 0 draws from the state of a sweep without require: (same samples); attempt
      // a > 0 mixes a into it.
      std::uint64_t state = seed;
      state = SplitMix64(state) ^ (static_cast<std::uint64_t>(k) * 0xD1B54A32D192ED03ULL);
      if (a > 0) {
        std::uint64_t t = static_cast<std::uint64_t>(a) * 0xA24BAED4963EE407ULL;
        state ^= SplitMix64(t);
      }
      std::vector<std::string> sample;
      for (const RandomKey& r : random) {
        std::string text;
        for (size_t i = 0; i < r.elements.size(); ++i) {
          text += (i ? ", " : "") + Draw(r.elements[i], state, digits);
        }
        sample.push_back(r.is_list ? "[" + text + "]" : text);
      }
      bool accepted = true;
      for (size_t i = 0; i < req.max_norm.size() && accepted; ++i) {
        const Requirements::Norm& n = req.max_norm[i];
        double norm = 0;
        if (!NormOf(sample[n.random_index], norm)) {
          throw SweepError(source + ":" + std::to_string(n.line) + ": require 'max_norm' key '" +
                           n.key + "': the sampled value " + sample[n.random_index] +
                           " is not a number or a list of numbers");
        }
        if (norm > n.max) {
          accepted = false;
          ++rejected[2 + i];
        }
      }
      if (accepted && (req.target_in_image || req.board_cut)) {
        std::vector<std::string> overrides = set_overrides;
        for (size_t i = 0; i < random.size(); ++i) {
          overrides.push_back(random[i].key + "=" + sample[i]);
        }
        Scenario sc;
        try {
          sc = ParseScenario(base_text, sweep.base_scenario, overrides, base_dir_abs);
        } catch (const ScenarioError& e) {
          throw LocatedScenarioError(source, sweep.keys,
                                     "random sample " + std::to_string(k) + ", require", e.what());
        }
        if (req.target_in_image) {
          double margin = TargetImageMarginPx(sc, false);
          if (req.level) margin = std::min(margin, TargetImageMarginPx(sc, true));
          if (!(margin >= NormalisedToPx(sc.camera, req.margin))) {
            accepted = false;
            ++rejected[0];
          }
        }
        if (accepted && req.board_cut &&
            !(TargetImageMarginPx(sc, false) < 0 &&
              DiscImageMarginPx(sc) >= NormalisedToPx(sc.camera, req.disc_margin))) {
          accepted = false;
          ++rejected[1];
        }
      }
      if (accepted) {
        samples[static_cast<size_t>(k)] = sample;
        sweep.sample_attempts[static_cast<size_t>(k)] = static_cast<int>(a + 1);
        break;
      }
    }
  }

  // ---- Runs: combination g (grid keys then cases factors, the first slowest) x sample k ----
  const int total = static_cast<int>(combos * count);
  for (int index = 0; index < total; ++index) {
    SweepRun run;
    run.index = index;
    run.id = RunId(index, total);
    for (const auto& f : fixed) run.overrides.push_back(f.first.key + "=" + f.second);
    long g = index / count;
    std::vector<size_t> level_of(cases.size());
    for (size_t i = cases.size(); i-- > 0;) {
      const long n = static_cast<long>(cases[i].levels.size());
      level_of[i] = static_cast<size_t>(g % n);
      g /= n;
    }
    std::vector<std::string> grid_values(grid.size());
    for (size_t i = grid.size(); i-- > 0;) {
      const long n = static_cast<long>(grid[i].values.size());
      grid_values[i] = grid[i].values[static_cast<size_t>(g % n)];
      g /= n;
    }
    for (size_t i = 0; i < cases.size(); ++i) {
      for (const auto& o : cases[i].levels[level_of[i]].overrides) {
        run.overrides.push_back(o.first.key + "=" + o.second);
      }
    }
    for (size_t i = 0; i < grid.size(); ++i) {
      run.varying.push_back({grid[i].key, grid_values[i]});
      run.overrides.push_back(grid[i].key + "=" + grid_values[i]);
    }
    for (size_t i = 0; i < cases.size(); ++i) {
      run.varying.push_back({cases[i].name, cases[i].levels[level_of[i]].name});
    }
    const auto& sample = samples[static_cast<size_t>(index % count)];
    for (size_t i = 0; i < random.size(); ++i) {
      run.varying.push_back({random[i].key, sample[i]});
      run.overrides.push_back(random[i].key + "=" + sample[i]);
    }
    sweep.runs.push_back(run);
  }
  return sweep;
}

void ValidateSweep(const Sweep& sweep) {
  for (const SweepRun& run : sweep.runs) {
    try {
      LoadScenarioFile(sweep.base_scenario, run.overrides);
    } catch (const ScenarioError& e) {
      throw LocatedScenarioError(sweep.file, sweep.keys, "run " + run.id, e.what());
    }
  }
}

Sweep LoadSweepFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SweepError(path + ": cannot read the sweep file");
  std::stringstream text;
  text << in.rdbuf();
  const std::string dir = fs::absolute(path).parent_path().string();
  Sweep sweep = ParseSweep(text.str(), path, dir);
  ValidateSweep(sweep);
  return sweep;
}

}  // namespace ibvs::batch
