// Fuzz entry points: one function per harness, shared by the libFuzzer drivers
// (fuzz_main.cpp, built with clang -fsanitize=fuzzer,address,undefined when IBVS_FUZZ=ON) and by
// the GoogleTest replay of the seed corpora and the kept crash inputs (test_fuzz_replay.cpp,
// built with the normal suite).
//
// Each function feeds the bytes to one input parser of the project and checks its contract. It
// returns "" when the contract held and a description of the violation otherwise (the drivers
// abort on it, the replay test fails). Crashes, sanitizer reports, hangs and out-of-memory are
// caught by the tools around it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace ibvs::fuzz {

/// (a) bytes = scenario YAML → ParseScenario(text, "fuzz.yaml", {}, ""): returns a scenario or
/// throws ScenarioError; a returned scenario's resolved YAML (ScenarioToYaml) loads again.
std::string ScenarioText(const std::uint8_t* data, std::size_t size);

/// (b) bytes split at '\n' into up to 4 `key=value` strings → ParseScenario("", "fuzz", those):
/// same contract as (a).
std::string ScenarioOverrides(const std::uint8_t* data, std::size_t size);

/// (c) EMPC controller file → LoadExplicitController(temp file, settings): loads, or throws
/// std::runtime_error whose message names the file. First byte even: the rest is the file as
/// is; odd: the rest is a payload, wrapped in a valid header (magic, version, size, checksum) so
/// that mutations reach the payload parser. Expected settings: EmpcSettings{} with N = 2 (the
/// seed files are `ibvs empc build scenarios/thesis/empc.yaml --set
/// controller.empc.horizon_steps=2`). A loaded controller is evaluated at a few states.
std::string EmpcFile(const std::uint8_t* data, std::size_t size);

/// (d) bytes → image → ExtractTargetPoints and two BlobTracker updates (the second one searches
/// the window around the first detection). Byte 0: width − 1, byte 1: height − 1 (1..256 px),
/// byte 2 % 3: 1, 3 or 4 channels (CV_8UC1 / BGR / BGRA); the rest: pixels row by row (missing
/// ones are 0). Found/completed results must have every point finite and inside the image
/// ([0, W−1] × [0, H−1]).
std::string BlobImage(const std::uint8_t* data, std::size_t size);

}  // namespace ibvs::fuzz
