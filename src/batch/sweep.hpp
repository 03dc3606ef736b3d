// Sweep files: a base scenario plus the overrides of every run (scenarios/sweeps/README.md).
//
//   base: ../thesis/nmpc.yaml          # scenario file, relative to the sweep file (required)
//   set: {duration_s: 2, camera.width: 240}   # fixed overrides of every run (nested maps allowed)
//   grid:                              # Cartesian product; key -> list of YAML values
//     controller.type: [nmpc, empc]
//   random:                            # key -> {uniform: [lo, hi]} | {choice: [v, ...]},
//     initial.position_ned:            #   or a list of those (and plain values) per element
//       - {uniform: [-1.2, 1.2]}
//       - {uniform: [-0.8, 0.8]}
//       - -3
//   count: 4                           # random samples (required with random:)
//   seed: 7                            # sampler seed (not the scenario's `seed` key)
//   digits: 6                          # significant digits of sampled numbers (default 6)
//   require:                           # optional acceptance constraints on each random sample
//     target_in_image: {margin_px: 10} #   the board's 4 corners inside the image at the start
//     max_norm: {initial.velocity_ned: 1.0}   # Euclidean norm of a random key's value <= max
//
// Runs: index = g * count + k, with g the grid combination (nested loops over the grid keys in
// file order, the first key slowest) and k the random sample; sample k's values depend only on
// (seed, k), so every grid combination sees the same random samples (paired comparisons).
// With require:, sample k is drawn by rejection: attempt a = 0, 1, ... draws from a splitmix64
// state seeded from (seed, k, a) — attempt 0 is the draw of the same sweep without require: —
// until every requirement holds (SweepError after 10000 attempts, naming the requirement).
// The requirements are evaluated on the scenario base + set + the sample, never the grid, so
// every grid combination still gets the same samples.
// Ids are "r" + the index zero-padded to max(4, digits of the last index): r0000, r0001, ...
// Each run's overrides are `key=value` strings in the order set, grid, random, applied to the
// base scenario exactly like `ibvs run BASE --set ...`.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sim/scenario.hpp"

namespace ibvs::batch {

struct SweepError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct SweepRun {
  int index = 0;
  std::string id;  ///< r0000, ...
  /// The swept (grid, random) keys and this run's YAML value text, in Sweep::varying_keys order.
  std::vector<std::pair<std::string, std::string>> varying;
  /// Every override ("key=value", value in YAML flow form): set, then grid, then random.
  std::vector<std::string> overrides;
};

/// Where a key of the sweep was declared (for messages).
struct SweepKey {
  std::string section;  ///< set | grid | random
  std::string key;      ///< dotted scenario key
  int line = 0;         ///< 1-based line in the sweep file (0: unknown)
};

struct Sweep {
  std::string file;                       ///< the sweep file as given
  std::string base_scenario;              ///< absolute path of the base scenario
  std::vector<std::string> varying_keys;  ///< grid keys then random keys, in file order
  std::vector<SweepKey> keys;             ///< every key of set, grid and random
  std::vector<SweepRun> runs;
  /// Per random sample: the draws it took (1 = accepted at attempt 0; all 1 without require:).
  std::vector<int> sample_attempts;
};

/// Smallest distance, px, of the four board corners (±board_length_m/2, ±board_width_m/2, 0)
/// in N from the image border (min(col, W−1−col, row, H−1−row), as min_fov_margin_px) at the
/// scenario's initial pose: camera origin COG + R_NB · camera_offset_body_m, C with B's axes,
/// ProjectToPixel with the scenario's intrinsics. −inf when a corner is not in front of the
/// camera. The `require: target_in_image` test is TargetImageMarginPx >= margin_px.
double TargetImageMarginPx(const Scenario& scenario);

/// Parses a sweep. `source` names it in messages; `base_dir` resolves a relative `base:`.
/// Checks the sweep's own structure only (SweepError naming source:line and the key); with
/// `require: target_in_image` it also loads the base scenario with set + each attempted sample.
Sweep ParseSweep(const std::string& yaml_text, const std::string& source,
                 const std::string& base_dir);

/// Reads and parses a sweep file, then validates every run with the scenario loader
/// (LoadScenarioFile(base, overrides)); an invalid key or value is reported as a SweepError
/// naming the sweep file, its line, the section and the key, with the loader's message.
Sweep LoadSweepFile(const std::string& path);

/// Runs every run of `sweep` through the scenario loader (see LoadSweepFile).
void ValidateSweep(const Sweep& sweep);

/// "r" + index zero-padded to max(4, digits of total - 1).
std::string RunId(int index, int total);

}  // namespace ibvs::batch
