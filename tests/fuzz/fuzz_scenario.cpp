// Harnesses (a) and (b): the scenario loader and the --set parser; see fuzz_entries.hpp.
#include <exception>
#include <typeinfo>
#include <vector>

#include "fuzz_entries.hpp"
#include "sim/scenario.hpp"

namespace ibvs::fuzz {
namespace {

std::string Describe(const std::exception& e) {
  return std::string("unexpected exception ") + typeid(e).name() + ": " + e.what();
}

/// ParseScenario's contract: a scenario, or ScenarioError; the resolved YAML re-loads.
std::string CheckScenario(const std::string& text, const std::string& source,
                          const std::vector<std::string>& overrides) {
  Scenario s;
  try {
    s = ParseScenario(text, source, overrides, "");
  } catch (const ScenarioError& e) {
    if (std::string(e.what()).empty()) return "ScenarioError without a message";
    return "";
  } catch (const std::exception& e) {
    return Describe(e);
  } catch (...) {
    return "unexpected exception of a non-std type";
  }
  // The resolved scenario (what `ibvs run` writes as scenario.yaml) must be re-runnable.
  try {
    (void)ParseScenario(ScenarioToYaml(s), "resolved.yaml", {}, "");
  } catch (const std::exception& e) {
    return std::string("the resolved scenario does not re-load: ") + e.what();
  }
  return "";
}

}  // namespace

std::string ScenarioText(const std::uint8_t* data, std::size_t size) {
  return CheckScenario(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml", {});
}

std::string ScenarioOverrides(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> overrides(1);
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == '\n' && overrides.size() < 4) {
      overrides.emplace_back();
    } else {
      overrides.back() += static_cast<char>(data[i]);
    }
  }
  return CheckScenario("", "fuzz", overrides);
}

}  // namespace ibvs::fuzz
