// The regression gate's check kinds (equals, near, max/min, abs_max) on hand-made values, the
// tolerance form max(abs, rel·|golden|), and the errors for malformed rules and tolerance
// tables (each names the file, the key and the expected form).
#include <gtest/gtest.h>

#include "regress/check.hpp"

namespace ibvs::regress {
namespace {

const ToleranceTable kTable = ParseTolerances(Json::parse(R"({
  "time_s": {"abs": 0.5},
  "mixed":  {"abs": 0.5, "rel": 0.3},
  "rel":    {"rel": 0.25}
})"),
                                              "t.json");

Rule Parse(const char* rule) { return ParseRule("metric", Json::parse(rule), kTable, "g.json"); }

std::string Check(const char* rule, const Json& actual, const Json& golden = Json()) {
  return CheckMetric(Parse(rule), actual, golden);
}

/// The GoldenError message of parsing `rule` ("" when it parses).
std::string ParseError(const char* rule) {
  try {
    Parse(rule);
  } catch (const GoldenError& e) {
    return e.what();
  }
  return "";
}

TEST(Tolerance, BoundIsTheLargerOfAbsoluteAndRelative) {
  const Tolerance& t = kTable.at("mixed");
  EXPECT_EQ(t.name, "mixed");
  EXPECT_DOUBLE_EQ(t.Bound(10.0), 3.0);   // 0.3 · 10
  EXPECT_DOUBLE_EQ(t.Bound(-10.0), 3.0);  // |golden|
  EXPECT_DOUBLE_EQ(t.Bound(1.0), 0.5);    // the absolute floor
  EXPECT_DOUBLE_EQ(t.Bound(0.0), 0.5);
  EXPECT_DOUBLE_EQ(kTable.at("time_s").Bound(100.0), 0.5);  // rel left out = 0
  EXPECT_DOUBLE_EQ(kTable.at("rel").Bound(0.0), 0.0);       // abs left out = 0
}

TEST(Check, EqualsLiteral) {
  EXPECT_EQ(Check(R"({"equals": true})", true), "");
  EXPECT_EQ(Check(R"({"equals": true})", false), "expected true");
  EXPECT_EQ(Check(R"({"equals": 0})", 0), "");
  EXPECT_EQ(Check(R"({"equals": 0})", 0.0), "");  // summary.csv cells parse as doubles
  EXPECT_NE(Check(R"({"equals": 0})", 1), "");
  EXPECT_NE(Check(R"({"equals": 0})", nullptr), "");
  EXPECT_EQ(Check(R"({"equals": ["empc", "yaw"]})", Json::parse(R"(["empc", "yaw"])")), "");
  EXPECT_NE(Check(R"({"equals": ["empc", "yaw"]})", Json::parse(R"(["empc"])")), "");
}

TEST(Check, EqualsGolden) {
  const Rule r = Parse(R"({"equals": "golden"})");
  EXPECT_TRUE(r.UsesGolden());
  EXPECT_EQ(CheckMetric(r, 4913, 4913), "");
  EXPECT_EQ(CheckMetric(r, 4913, 3825), "expected 3825");
  EXPECT_EQ(CheckMetric(r, "completed", "completed"), "");
  EXPECT_EQ(CheckMetric(r, Json::parse("[0.0, 3.3]"), Json::parse("[0.0, 3.3]")), "");
  EXPECT_NE(CheckMetric(r, Json::parse("[0.0, 3.3]"), Json::parse("[0.0, 3.30001]")), "");
  EXPECT_FALSE(Parse(R"({"equals": 1})").UsesGolden());
}

TEST(Check, NearAbsolute) {
  const char* rule = R"({"near": "golden", "tol": "time_s"})";  // ± 0.5
  EXPECT_EQ(Check(rule, 4.1, 4.1), "");
  EXPECT_EQ(Check(rule, 4.55, 4.1), "");
  EXPECT_EQ(Check(rule, 3.65, 4.1), "");
  EXPECT_NE(Check(rule, 4.65, 4.1), "");
  EXPECT_NE(Check(rule, 3.55, 4.1), "");
  EXPECT_EQ(Check(rule, 4.7, 4.1), "|4.7 - golden 4.1| = 0.6 > time_s = 0.5");
}

TEST(Check, NearRelativeWithAbsoluteFloor) {
  const char* rule = R"({"near": "golden", "tol": "mixed"})";  // max(0.5, 0.3·|g|)
  EXPECT_EQ(Check(rule, 12.9, 10.0), "");
  EXPECT_EQ(Check(rule, 7.1, 10.0), "");
  EXPECT_NE(Check(rule, 13.1, 10.0), "");
  EXPECT_NE(Check(rule, 6.9, 10.0), "");
  EXPECT_EQ(Check(rule, -70.5, -100.0), "");  // relative to |golden|
  EXPECT_NE(Check(rule, -69.5, -100.0), "");
  EXPECT_EQ(Check(rule, 1.45, 1.0), "");  // the floor: 0.5 > 0.3
  EXPECT_NE(Check(rule, 1.55, 1.0), "");
  EXPECT_EQ(Check(rule, 0.4, 0), "");  // a golden of 0: only the floor
  EXPECT_NE(Check(rule, 1, 0), "");
  // Purely relative: a golden of 0 must be met exactly.
  EXPECT_EQ(Check(R"({"near": "golden", "tol": "rel"})", 0.0, 0), "");
  EXPECT_NE(Check(R"({"near": "golden", "tol": "rel"})", 1e-12, 0), "");
}

TEST(Check, NearListsNullsAndTypes) {
  const char* rule = R"({"near": "golden", "tol": "time_s"})";
  const Json g = Json::parse("[0.42, 0.42]");
  EXPECT_EQ(Check(rule, Json::parse("[0.5, 0.0]"), g), "");
  EXPECT_EQ(Check(rule, Json::parse("[0.42, 1.0]"), g),
            "element 1: |1.0 - golden 0.42| = 0.58 > time_s = 0.5");
  EXPECT_NE(Check(rule, Json::parse("[0.42]"), g), "");  // another length
  EXPECT_NE(Check(rule, 0.42, g), "");                   // not a list
  EXPECT_NE(Check(rule, g, 0.42), "");
  EXPECT_EQ(Check(rule, nullptr, nullptr), "");  // e.g. convergence_time_s of a run that did not
  EXPECT_EQ(Check(rule, nullptr, 4.1), "expected 4.1");
  EXPECT_EQ(Check(rule, 4.1, nullptr), "expected null");
  EXPECT_NE(Check(rule, "4.1", 4.1), "");
}

TEST(Check, MaxMinBounds) {
  EXPECT_EQ(Check(R"({"max": 0.100001})", 0.1), "");
  EXPECT_EQ(Check(R"({"max": 0.100001})", 0.100001), "");
  EXPECT_EQ(Check(R"({"max": 0.100001})", 0.1000011), "exceeds 0.100001");
  EXPECT_EQ(Check(R"({"min": 0})", 0), "");
  EXPECT_EQ(Check(R"({"min": 0})", -1e-9), "below 0.0");
  EXPECT_EQ(Check(R"({"min": 50, "max": 60})", 55), "");
  EXPECT_NE(Check(R"({"min": 50, "max": 60})", 49), "");
  EXPECT_NE(Check(R"({"min": 50, "max": 60})", 61), "");
  EXPECT_EQ(Check(R"({"min": 0})", nullptr), "is null");  // a lost target has no margin
  EXPECT_NE(Check(R"({"max": 1})", "0"), "");
}

TEST(Check, AbsMaxOnScalarsAndLists) {
  const char* rule = R"({"abs_max": 0.015})";
  EXPECT_EQ(Check(rule, -0.015), "");
  EXPECT_EQ(Check(rule, 0.0151), "element 0 exceeds 0.015");
  EXPECT_EQ(Check(rule, Json::parse("[0.001, -0.01, 0.0]")), "");
  EXPECT_EQ(Check(rule, Json::parse("[0.001, 0.0, -0.021]")), "element 2 exceeds 0.015");
  EXPECT_EQ(Check(rule, Json::parse("[0.001, null]")), "element 1 is not a number");
  EXPECT_NE(Check(rule, nullptr), "");
}

TEST(ParseRule, ErrorsNameTheFileTheKeyAndTheForm) {
  EXPECT_EQ(ParseError(R"({"near": "golden", "tol": "mixed"})"), "");
  for (const char* bad : {R"(5)", R"({})", R"({"between": [1, 2]})"}) {
    SCOPED_TRACE(bad);
    const std::string e = ParseError(bad);
    EXPECT_NE(e.find("g.json: check 'metric': expected {\"equals\": V}"), std::string::npos) << e;
  }
  EXPECT_NE(ParseError(R"({"near": "golden"})").find("needs \"tol\""), std::string::npos);
  EXPECT_NE(ParseError(R"({"near": "golden", "tol": 0.5})").find("needs \"tol\""),
            std::string::npos);
  EXPECT_EQ(ParseError(R"({"near": "golden", "tol": "frames"})"),
            "g.json: check 'metric': unknown tolerance 'frames' (known: mixed, rel, time_s)");
  EXPECT_NE(ParseError(R"({"near": 4.1, "tol": "time_s"})").find("'near' must be \"golden\""),
            std::string::npos);
  EXPECT_NE(ParseError(R"({"max": "0.1"})").find("'max' must be a number"), std::string::npos);
  EXPECT_NE(ParseError(R"({"abs_max": null})").find("'abs_max' must be a number"),
            std::string::npos);
  // A stray key (e.g. a tolerance on a bound) is an error, not silently ignored.
  EXPECT_NE(ParseError(R"({"max": 0.1, "tol": "time_s"})").find("unexpected key 'tol'"),
            std::string::npos);
  EXPECT_NE(ParseError(R"({"equals": 0, "near": "golden"})").find("unexpected key 'near'"),
            std::string::npos);
}

TEST(ParseTolerances, ErrorsNameTheFileAndTheTolerance) {
  auto error = [](const char* table) {
    try {
      ParseTolerances(Json::parse(table), "tol.json");
    } catch (const GoldenError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error(R"({"a": {"abs": 1, "rel": 0.3, "what": "x"}})"), "");
  EXPECT_NE(error(R"([1, 2])").find("tol.json: expected an object"), std::string::npos);
  EXPECT_NE(error(R"({"a": 0.5})").find("tol.json: tolerance 'a': expected {"), std::string::npos);
  EXPECT_NE(error(R"({"a": {}})").find("tolerance 'a': expected 'abs' and/or 'rel'"),
            std::string::npos);
  EXPECT_NE(error(R"({"a": {"abs": -1}})").find("'abs' must be a finite number >= 0"),
            std::string::npos);
  EXPECT_NE(error(R"({"a": {"rel": "0.3"}})").find("'rel' must be a finite number >= 0"),
            std::string::npos);
  EXPECT_NE(error(R"({"a": {"abs": 1, "relative": 0.3}})").find("unknown key 'relative'"),
            std::string::npos);
  EXPECT_THROW(LoadTolerances("/nonexistent/tolerances.json"), GoldenError);
}

}  // namespace
}  // namespace ibvs::regress
