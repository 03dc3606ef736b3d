// ParamBlock (plugin/plugin.hpp): typed reads with defaults and ranges, errors that name the
// key, and the record of what was read (unread keys are the loop's typo check).
#include <gtest/gtest.h>

#include "plugin/plugin.hpp"

namespace ibvs::plugin {
namespace {

ParamValue Number(double x) {
  ParamValue v;
  v.number = x;
  return v;
}
ParamValue Numbers(std::vector<double> x) {
  ParamValue v;
  v.kind = ParamValue::Kind::kNumbers;
  v.numbers = std::move(x);
  return v;
}
ParamValue Text(std::string t) {
  ParamValue v;
  v.kind = ParamValue::Kind::kText;
  v.text = std::move(t);
  return v;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const PluginError& e) {
    return e.what();
  }
  return "";
}

TEST(ParamBlock, ReadsValuesAndDefaults) {
  const ParamBlock b("controller.params", {{"gain", Number(0.5)},
                                           {"ref", Numbers({0, 0, 1, 0})},
                                           {"on", Text("true")},
                                           {"mode", Text("fast")}});
  EXPECT_DOUBLE_EQ(b.Number("gain", 1.0, 0.0), 0.5);
  EXPECT_DOUBLE_EQ(b.Number("absent", 1.25), 1.25);
  EXPECT_EQ(b.Numbers("ref", {}, 4), (std::vector<double>{0, 0, 1, 0}));
  EXPECT_TRUE(b.Flag("on", false));
  EXPECT_EQ(b.Text("mode", ""), "fast");
  EXPECT_TRUE(b.Unread().empty());
  EXPECT_EQ(b.Requested(), (std::vector<std::string>{"absent", "gain", "mode", "on", "ref"}));
}

TEST(ParamBlock, BadValuesNameTheKeyAndTheExpectation) {
  const ParamBlock b("controller.params",
                     {{"gain", Number(-1)}, {"ref", Numbers({0, 1})}, {"on", Text("yes")}});
  EXPECT_EQ(ErrorOf([&] { b.Number("gain", 1.0, 0.0); }),
            "key 'controller.params.gain': expected a number >= 0.000000");
  EXPECT_EQ(ErrorOf([&] { b.Number("gain", 1.0, -2.0, -1.5); }),
            "key 'controller.params.gain': expected a number in [-2.000000, -1.500000]");
  EXPECT_EQ(ErrorOf([&] { b.Numbers("ref", {}, 4); }),
            "key 'controller.params.ref': expected a list of 4 numbers");
  EXPECT_EQ(ErrorOf([&] { b.Number("ref", 0.0); }),
            "key 'controller.params.ref': expected a number");
  EXPECT_EQ(ErrorOf([&] { b.Flag("on", false); }),
            "key 'controller.params.on': expected true or false");
  EXPECT_EQ(ErrorOf([&] { b.Text("gain", ""); }), "key 'controller.params.gain': expected a text");
}

TEST(ParamBlock, UnreadKeysAreReported) {
  const ParamBlock b("observer.params", {{"gian", Number(1)}, {"gain", Number(2)}});
  b.Number("gain", 0.0);
  EXPECT_EQ(b.Unread(), (std::vector<std::string>{"gian"}));
}

}  // namespace
}  // namespace ibvs::plugin
