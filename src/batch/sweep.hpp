// Sweep files: a base scenario plus the overrides of every run (scenarios/sweeps/README.md).
//
//   base: ../thesis/nmpc.yaml          # scenario file, relative to the sweep file (required)
//   set: {duration_s: 2, camera.width: 240}   # fixed overrides of every run (nested maps allowed)
//   grid:                              # Cartesian product; key -> list of YAML values
//     controller.type: [nmpc, empc]
//   cases:                             # factor -> levels, each a named group of overrides
//     estimator:
//       - {name: high_gain, set: {observer.type: high_gain}}
//       - {name: true_velocity, set: {observer.type: high_gain, observer.velocity_source: "true"}}
//   random:                            # key -> {uniform: [lo, hi]} | {choice: [v, ...]},
//     initial.position_ned:            #   or a list of those (and plain values) per element
//       - {uniform: [-1.2, 1.2]}
//       - {uniform: [-0.8, 0.8]}
//       - -3
//   count: 4                           # random samples (required with random:)
//   seed: 7                            # sampler seed (not the scenario's `seed` key)
//   digits: 6                          # significant digits of sampled numbers (default 6)
//   require:                           # optional acceptance constraints on each random sample
//     target_in_image: {margin: 0.02}  #   the board's 4 corners inside the image at the start
//                                      #   (`level: true`: and in a level camera's image)
//     board_cut_by_border: {disc_margin: 0.04}   # a board corner outside the start image, every
//                                      #   disc centre at least that far inside it
//     max_norm: {initial.velocity_ned: 1.0}   # Euclidean norm of a random key's value <= max
//
// Runs: index = g * count + k, with g the grid combination (nested loops over the grid keys in
// file order, then the cases factors in file order, the first slowest) and k the random sample;
// sample k's values depend only on (seed, k), so every grid combination sees the same random
// samples (paired comparisons). A sweep without cases: expands exactly as before.
// cases: each factor is one more grid dimension whose values are its levels (in list order); a
// level's `set:` (nested maps = dotted keys, like set:; optional: a level without it keeps the
// sweep's set-up) is applied after the sweep's set: — a level may refine a set: key — and
// before grid and random, which may not touch a level's keys (their value would silently
// replace the level's: SweepError); a key belongs to at most one factor. The run's varying value
// of the factor (its summary.csv column, named after the factor) is the level's name. Errors
// (SweepError naming the file, the line and the factor): an empty cases: or level list, a level
// that is not a mapping, without a name, with another key than name/set, a duplicate level name,
// a non-mapping set:, a factor name that is a set/grid/random key or a summary.csv column.
// With require:, sample k is drawn by rejection: attempt a = 0, 1, ... draws from a splitmix64
// state seeded from (seed, k, a) — attempt 0 is the draw of the same sweep without require: —
// until every requirement holds (SweepError after 10000 attempts, naming the requirement).
// The requirements are evaluated on the scenario base + set + the sample, never the grid or the
// cases, so every grid combination and case level still gets the same samples.
// Ids are "r" + the index zero-padded to max(4, digits of the last index): r0000, r0001, ...
// Each run's overrides are `key=value` strings in the order set, cases (factors in file order),
// grid, random, applied to the base scenario exactly like `ibvs run BASE --set ...` (the last
// value of a key wins).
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
  /// The swept (grid, cases, random) keys and this run's YAML value text (a cases factor: the
  /// level's name), in Sweep::varying_keys order.
  std::vector<std::pair<std::string, std::string>> varying;
  /// Every override ("key=value", value in YAML flow form): set, cases, grid, then random.
  std::vector<std::string> overrides;
};

/// Where a key of the sweep was declared (for messages).
struct SweepKey {
  std::string section;  ///< set | grid | random | cases 'FACTOR' level 'LEVEL'
  std::string key;      ///< dotted scenario key
  int line = 0;         ///< 1-based line in the sweep file (0: unknown)
  std::string value;    ///< a case level's value text (which level a loader error is about)
};

struct Sweep {
  std::string file;           ///< the sweep file as given
  std::string base_scenario;  ///< absolute path of the base scenario
  /// Grid keys, cases factor names, then random keys, each in file order.
  std::vector<std::string> varying_keys;
  std::vector<SweepKey> keys;  ///< every key of grid, random, set and the case levels
  std::vector<SweepRun> runs;
  /// Per random sample: the draws it took (1 = accepted at attempt 0; all 1 without require:).
  std::vector<int> sample_attempts;
};

/// Smallest distance, px, of the four board corners (±board_length_m/2, ±board_width_m/2, 0)
/// in N from the image border (min(col, W−1−col, row, H−1−row), as min_fov_margin_px) at the
/// scenario's initial pose: camera origin COG + R_NB · camera_offset_body_m, C with B's axes,
/// ProjectToPixel with the scenario's intrinsics. −inf when a corner is not in front of the
/// camera. level: with the initial roll and pitch set to 0 (the yaw kept): the view of a level
/// camera at the start position. The `require: target_in_image` test is TargetImageMarginPx
/// >= margin × fx (margin in normalised image units); with `level: true`, for the start image
/// and the level one.
double TargetImageMarginPx(const Scenario& scenario, bool level = false);

/// The same for the four disc centres (TargetGeometry::disc_centres_N) in the start image. The
/// `require: board_cut_by_border` test is TargetImageMarginPx < 0 and DiscImageMarginPx >=
/// disc_margin × fx: the board's outline is cut by the image border, its discs are in view.
double DiscImageMarginPx(const Scenario& scenario);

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
