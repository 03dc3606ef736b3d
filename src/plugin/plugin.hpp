// Plug-in interface, version 1 (issue 18): bring your own outer-loop controller or velocity
// estimator into the rendered closed loop, its scenarios, its batch runs and its regression gate.
//
// What a plug-in implements (the stable interfaces, unchanged for the built-in laws):
//   - an outer-loop controller: ibvs::OuterLoopController (control/outer_loop.hpp). Each
//     controller instant it gets OuterLoopInput — the features s = (s1..s4) of (2.27) with
//     their measurement time and validity, the velocity estimate v̂ in V (m/s), the IMU reading
//     (η, η̇, gyro, specific force), the real-image points (px), the height above the surface
//     (m) and the velocity sensor — and returns u = (ψ̇_d rad/s, f_V m/s²) of (3.3), which the
//     loop turns into thrust and attitude through (3.23)–(3.24). The Supervisor above it runs the
//     §4.4.1 termination, the landing and (policy recover) the lost-target law, as for NMPC/EMPC.
//   - a velocity estimator: ibvs::VelocityEstimator (estimation/velocity_estimator.hpp), with
//     the timing contract stated there.
// What the loop guarantees: Compute is called at every controller instant in time order;
// in.features.valid == false means no measurement (then s is NaN); every other input is finite.
// What it expects: Compute never throws and returns finite values (a non-finite command stops
// the run with status numerical_error, naming the signal and the time).
//
// Registration: a plug-in registers factories by name in a Registrar; `controller.type: NAME`
// (or `observer.type: NAME`) selects one, and `controller.params` (or `observer.params`) is
// its block of parameters, read through ParamBlock. A key of the block the factory did not
// read is an error naming it, so a typo never passes silently.
//   - in-tree: a folder src/plugins/NAME/ with a plugin.cpp that defines
//     IBVS_PLUGIN_REGISTER(registrar) { ... } is built into `ibvs` and also as
//     build/plugins/libNAME.so (src/plugins/README.md);
//   - out-of-tree: a shared library built against these headers with the same compiler,
//     named in the scenario by `controller.plugin: path/to/libNAME.so` (relative to the
//     scenario file). It exports ibvs_plugin_abi_version() and ibvs_plugin_register(), which
//     IBVS_PLUGIN_REGISTER defines; a missing file, a missing symbol or another ABI version is
//     an error naming the file.
// The header is self-contained (inline): a plug-in library links nothing of the testbed.
#pragma once

#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/camera_model.hpp"
#include "common/signals.hpp"
#include "control/outer_loop.hpp"
#include "estimation/velocity_estimator.hpp"

namespace ibvs::plugin {

/// Bumped whenever a type a plug-in sees (the interfaces above, the contexts, ParamBlock)
/// changes its layout or meaning.
constexpr int kAbiVersion = 1;

/// A bad parameter, library or name; the message names the key or the file.
struct PluginError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// One value of a params block: a number, a list of numbers, or a text (true/false included).
struct ParamValue {
  enum class Kind { kNumber, kNumbers, kText };
  Kind kind = Kind::kNumber;
  double number = 0.0;
  std::vector<double> numbers;
  std::string text;
};

/// The plug-in's own scenario block (`controller.params` / `observer.params`): typed reads
/// with defaults and ranges; every read is recorded so that unread keys can be reported.
class ParamBlock {
 public:
  ParamBlock() = default;
  ParamBlock(std::string prefix, std::map<std::string, ParamValue> values)
      : prefix_(std::move(prefix)), values_(std::move(values)) {}

  /// A number in [lo, hi]; `fallback` when absent.
  double Number(const std::string& key, double fallback, double lo = -HUGE_VAL,
                double hi = HUGE_VAL) const {
    const ParamValue* v = Find(key);
    if (!v) return fallback;
    if (v->kind != ParamValue::Kind::kNumber) Fail(key, "a number");
    if (!(v->number >= lo && v->number <= hi)) Fail(key, Range(lo, hi));
    return v->number;
  }
  /// A list of n numbers (n = 0: any length), each in [lo, hi]; `fallback` when absent.
  std::vector<double> Numbers(const std::string& key, const std::vector<double>& fallback,
                              size_t n = 0, double lo = -HUGE_VAL, double hi = HUGE_VAL) const {
    const ParamValue* v = Find(key);
    if (!v) return fallback;
    const std::string what =
        (n ? "a list of " + std::to_string(n) + " numbers" : std::string("a list of numbers"));
    if (v->kind != ParamValue::Kind::kNumbers || (n && v->numbers.size() != n)) Fail(key, what);
    for (double x : v->numbers) {
      if (!(x >= lo && x <= hi)) Fail(key, what + ", each " + Range(lo, hi));
    }
    return v->numbers;
  }
  bool Flag(const std::string& key, bool fallback) const {
    const ParamValue* v = Find(key);
    if (!v) return fallback;
    if (v->kind == ParamValue::Kind::kText && (v->text == "true" || v->text == "false")) {
      return v->text == "true";
    }
    Fail(key, "true or false");
  }
  std::string Text(const std::string& key, const std::string& fallback) const {
    const ParamValue* v = Find(key);
    if (!v) return fallback;
    if (v->kind != ParamValue::Kind::kText) Fail(key, "a text");
    return v->text;
  }

  /// Keys present but never read (the loop rejects them after the factory ran).
  std::vector<std::string> Unread() const {
    std::vector<std::string> out;
    for (const auto& kv : values_) {
      if (!read_.count(kv.first)) out.push_back(kv.first);
    }
    return out;
  }
  /// Keys the plug-in asked for, present or not (what it accepts).
  std::vector<std::string> Requested() const { return {read_.begin(), read_.end()}; }
  const std::string& prefix() const { return prefix_; }
  const std::map<std::string, ParamValue>& values() const { return values_; }

 private:
  const ParamValue* Find(const std::string& key) const {
    read_.insert(key);
    auto it = values_.find(key);
    return it == values_.end() ? nullptr : &it->second;
  }
  static std::string Range(double lo, double hi) {
    if (std::isinf(lo) && std::isinf(hi)) return "a finite number";
    if (std::isinf(hi)) return "a number >= " + std::to_string(lo);
    if (std::isinf(lo)) return "a number <= " + std::to_string(hi);
    return "a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }
  [[noreturn]] void Fail(const std::string& key, const std::string& expected) const {
    throw PluginError("key '" + prefix_ + "." + key + "': expected " + expected);
  }

  std::string prefix_ = "params";
  std::map<std::string, ParamValue> values_;
  mutable std::set<std::string> read_;
};

/// What a controller factory gets: the scenario's facts a servoing law needs (units in the
/// names; N = the NED world frame of §2.1) and its params block.
struct ControllerContext {
  double mass_kg = 1.2;          ///< m of (3.23)
  double gravity_mps2 = 9.8;     ///< g
  double z_star_m = 1.0;         ///< Z*, the desired height above the target (2.30)
  double outer_period_s = 0.03;  ///< Ts: the camera / controller period
  double thrust_min_N = 0.0;     ///< collective thrust range the vehicle can produce
  double thrust_max_N = 0.0;
  CameraIntrinsics camera;                ///< the rendered camera
  std::array<Vec3, 4> target_points_N{};  ///< disc centres of the board at rest, m
  double lost_hold_s = 0.5;               ///< controller.lost_hold_s: hold before hover
  ParamBlock params;                      ///< controller.params
};

/// What an estimator factory gets.
struct EstimatorContext {
  double z_star_m = 1.0;          ///< Z* of (2.28)
  double gravity_mps2 = 9.8;      ///< g
  double outer_period_s = 0.03;   ///< camera period
  double inner_period_s = 0.003;  ///< inner-loop (IMU) period
  ParamBlock params;              ///< observer.params
};

using ControllerFactory =
    std::function<std::unique_ptr<OuterLoopController>(const ControllerContext&)>;
using EstimatorFactory = std::function<std::unique_ptr<VelocityEstimator>(const EstimatorContext&)>;

/// Where a plug-in registers its factories (the testbed's Registry implements it; virtual so a
/// plug-in library calls it without linking the testbed).
class Registrar {
 public:
  virtual ~Registrar() = default;
  virtual void AddController(const std::string& name, ControllerFactory factory) = 0;
  virtual void AddEstimator(const std::string& name, EstimatorFactory factory) = 0;
};

}  // namespace ibvs::plugin

// IBVS_PLUGIN_REGISTER(r) { r.AddController("my_law", ...); } — the one entry point of a
// plug-in. Built as a shared library it defines the exported C symbols the loader looks for;
// built in-tree (IBVS_PLUGIN_IN_TREE_NAME defined by CMake) a function the testbed calls.
#define IBVS_PLUGIN_CAT2(a, b) a##b
#define IBVS_PLUGIN_CAT(a, b) IBVS_PLUGIN_CAT2(a, b)
#ifdef IBVS_PLUGIN_IN_TREE_NAME
#define IBVS_PLUGIN_REGISTER(registrar)       \
  void IBVS_PLUGIN_CAT(ibvs_plugin_register_, \
                       IBVS_PLUGIN_IN_TREE_NAME)(::ibvs::plugin::Registrar & registrar)
#else
#define IBVS_PLUGIN_REGISTER(registrar)                                                  \
  extern "C" __attribute__((visibility("default"))) int ibvs_plugin_abi_version() {      \
    return ::ibvs::plugin::kAbiVersion;                                                  \
  }                                                                                      \
  static void ibvs_plugin_register_impl(::ibvs::plugin::Registrar& registrar);           \
  extern "C" __attribute__((visibility("default"))) void ibvs_plugin_register(void* r) { \
    ibvs_plugin_register_impl(*static_cast<::ibvs::plugin::Registrar*>(r));              \
  }                                                                                      \
  static void ibvs_plugin_register_impl(::ibvs::plugin::Registrar& registrar)
#endif
