#include "regress/check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace ibvs::regress {
namespace {

std::string Fmt(const Json& v) { return v.dump(); }

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

/// Near on one scalar (or null) pair.
std::string NearScalar(const Tolerance& tol, const Json& actual, const Json& golden) {
  if (actual.is_null() || golden.is_null()) {
    return actual.is_null() && golden.is_null() ? "" : "expected " + Fmt(golden);
  }
  if (!actual.is_number()) return "is not a number, expected near " + Fmt(golden);
  if (!golden.is_number()) return "golden " + Fmt(golden) + " is not a number";
  const double g = golden.get<double>();
  const double d = std::fabs(actual.get<double>() - g);
  const double bound = tol.Bound(g);
  if (d <= bound) return "";
  return "|" + Fmt(actual) + " - golden " + Fmt(golden) + "| = " + Num(d) + " > " + tol.name +
         " = " + Num(bound);
}

}  // namespace

double Tolerance::Bound(double golden) const { return std::max(abs, rel * std::fabs(golden)); }

ToleranceTable ParseTolerances(const Json& table, const std::string& file) {
  if (!table.is_object()) {
    throw GoldenError(file +
                      ": expected an object {name: {\"abs\": a, \"rel\": r, \"what\": ...}}");
  }
  ToleranceTable out;
  for (const auto& [name, entry] : table.items()) {
    const std::string where = file + ": tolerance '" + name + "'";
    if (!entry.is_object()) throw GoldenError(where + ": expected {\"abs\": a, \"rel\": r}");
    Tolerance t;
    t.name = name;
    for (const auto& [k, v] : entry.items()) {
      if (k == "abs" || k == "rel") {
        if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0) {
          throw GoldenError(where + ": '" + k + "' must be a finite number >= 0, got " + Fmt(v));
        }
        (k == "abs" ? t.abs : t.rel) = v.get<double>();
      } else if (k == "what") {
        if (!v.is_string()) throw GoldenError(where + ": 'what' must be a string");
        t.what = v.get<std::string>();
      } else {
        throw GoldenError(where + ": unknown key '" + k + "' (expected abs, rel, what)");
      }
    }
    if (!entry.contains("abs") && !entry.contains("rel")) {
      throw GoldenError(where + ": expected 'abs' and/or 'rel'");
    }
    out[name] = t;
  }
  return out;
}

ToleranceTable LoadTolerances(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw GoldenError(path + ": cannot read the tolerance file");
  Json j;
  try {
    j = Json::parse(in);
  } catch (const Json::exception& e) {
    throw GoldenError(path + ": invalid JSON: " + e.what());
  }
  return ParseTolerances(j, path);
}

Rule ParseRule(const std::string& key, const Json& rule, const ToleranceTable& tolerances,
               const std::string& file) {
  const std::string where = file + ": check '" + key + "'";
  const char* const forms =
      "expected {\"equals\": V}, {\"near\": \"golden\", \"tol\": NAME}, {\"max\": B}, "
      "{\"min\": B} or {\"abs_max\": B}";
  if (!rule.is_object()) throw GoldenError(where + ": " + forms);
  auto allow_only = [&](std::initializer_list<const char*> keys) {
    for (const auto& [k, v] : rule.items()) {
      (void)v;
      if (std::none_of(keys.begin(), keys.end(), [&](const char* a) { return k == a; })) {
        throw GoldenError(where + ": unexpected key '" + k + "'; " + forms);
      }
    }
  };
  auto number = [&](const char* k) {
    const Json& v = rule[k];
    if (!v.is_number()) throw GoldenError(where + ": '" + k + "' must be a number, got " + Fmt(v));
    return v.get<double>();
  };
  Rule r;
  if (rule.contains("equals")) {
    allow_only({"equals"});
    r.kind = Rule::Kind::kEquals;
    r.equals_golden = rule["equals"] == "golden";
    r.equals = rule["equals"];
  } else if (rule.contains("near")) {
    allow_only({"near", "tol"});
    r.kind = Rule::Kind::kNear;
    if (rule["near"] != "golden") {
      throw GoldenError(where + ": 'near' must be \"golden\", got " + Fmt(rule["near"]));
    }
    if (!rule.contains("tol") || !rule["tol"].is_string()) {
      throw GoldenError(where + ": 'near' needs \"tol\": the name of a tolerance");
    }
    const std::string name = rule["tol"].get<std::string>();
    const auto it = tolerances.find(name);
    if (it == tolerances.end()) {
      std::string known;
      for (const auto& [n, t] : tolerances) known += (known.empty() ? "" : ", ") + n;
      throw GoldenError(where + ": unknown tolerance '" + name + "' (known: " + known + ")");
    }
    r.tol = it->second;
  } else if (rule.contains("max") || rule.contains("min")) {
    allow_only({"max", "min"});
    r.kind = Rule::Kind::kBounds;
    if (rule.contains("max")) r.max = number("max");
    if (rule.contains("min")) r.min = number("min");
  } else if (rule.contains("abs_max")) {
    allow_only({"abs_max"});
    r.kind = Rule::Kind::kAbsMax;
    r.abs_max = number("abs_max");
  } else {
    throw GoldenError(where + ": " + forms);
  }
  return r;
}

std::string CheckMetric(const Rule& rule, const Json& actual, const Json& golden) {
  switch (rule.kind) {
    case Rule::Kind::kEquals: {
      const Json& want = rule.equals_golden ? golden : rule.equals;
      return actual == want ? "" : "expected " + Fmt(want);
    }
    case Rule::Kind::kNear: {
      if (!actual.is_array() && !golden.is_array()) return NearScalar(rule.tol, actual, golden);
      if (!actual.is_array() || !golden.is_array() || actual.size() != golden.size()) {
        return "expected " + std::to_string(golden.is_array() ? golden.size() : 1) +
               " elements like " + Fmt(golden);
      }
      for (size_t i = 0; i < actual.size(); ++i) {
        const std::string why = NearScalar(rule.tol, actual[i], golden[i]);
        if (!why.empty()) return "element " + std::to_string(i) + ": " + why;
      }
      return "";
    }
    case Rule::Kind::kBounds: {
      if (actual.is_null()) return "is null";
      if (!actual.is_number()) return "is not a number";
      const double a = actual.get<double>();
      if (rule.max && a > *rule.max) return "exceeds " + Fmt(Json(*rule.max));
      if (rule.min && a < *rule.min) return "below " + Fmt(Json(*rule.min));
      return "";
    }
    case Rule::Kind::kAbsMax: {
      const Json list = actual.is_array() ? actual : Json::array({actual});
      for (size_t i = 0; i < list.size(); ++i) {
        const Json& v = list[i];
        if (!v.is_number()) return "element " + std::to_string(i) + " is not a number";
        if (std::fabs(v.get<double>()) > rule.abs_max) {
          return "element " + std::to_string(i) + " exceeds " + Fmt(Json(rule.abs_max));
        }
      }
      return "";
    }
  }
  return "unknown rule";
}

}  // namespace ibvs::regress
