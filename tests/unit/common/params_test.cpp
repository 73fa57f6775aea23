#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "common/config.hpp"
#include "common/params.hpp"

namespace alight::common {
namespace {

using ::testing::HasSubstr;

enum class Policy { kHoldLast, kPredictOnly };

struct Example {
  double rate_hz = 0;
  int retries = 0;
  uint16_t port = 0;
  bool enabled = false;
  std::string name;
  std::vector<double> diag;
  Policy policy = Policy::kHoldLast;
};

const ParamTable<Example>& table() {
  static const auto t = [] {
    ParamTable<Example> t("example");
    t.add("rate_hz", &Example::rate_hz, 200.0, "Hz", "loop rate", {1.0, 2000.0})
        .add("retries", &Example::retries, 3, "", "tries", {0, 10})
        .add("port", &Example::port, uint16_t{5760}, "", "port", {uint16_t{1}, uint16_t{65535}})
        .add("enabled", &Example::enabled, true, "", "on or off")
        .add("name", &Example::name, std::string("x"), "", "a name")
        .add("diag", &Example::diag, std::vector<double>{1, 2}, "m^2", "variances", {0.0, {}})
        .add_choice("policy", &Example::policy, Policy::kHoldLast,
                    {{"hold_last", Policy::kHoldLast}, {"predict_only", Policy::kPredictOnly}},
                    "missed-detection policy");
    t.require("diag", [](const Example& e) { return e.diag.size() == 2; }, "a list of 2 numbers");
    return t;
  }();
  return t;
}

std::string error_of(const std::string& yaml, const std::vector<std::string>& overrides = {}) {
  try {
    auto cfg = Config::from_string(yaml, "test.yaml");
    cfg.add_overrides(overrides);
    cfg.get(table());
    cfg.check_all_used();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Params, DefaultsWhenSectionMissing) {
  auto cfg = Config::from_string("", "empty.yaml");
  const Example e = cfg.get(table());
  EXPECT_EQ(e.rate_hz, 200.0);
  EXPECT_EQ(e.retries, 3);
  EXPECT_EQ(e.port, 5760);
  EXPECT_TRUE(e.enabled);
  EXPECT_EQ(e.name, "x");
  EXPECT_EQ(e.diag, (std::vector<double>{1, 2}));
  EXPECT_EQ(e.policy, Policy::kHoldLast);
}

TEST(Params, LoadsEveryType) {
  auto cfg = Config::from_string(
      "example:\n  rate_hz: 1000\n  retries: 0\n  port: 6000\n  enabled: false\n  name: drone a\n"
      "  diag: [2.25, 1e-27]\n  policy: predict_only\n",
      "t.yaml");
  const Example e = cfg.get(table());
  cfg.check_all_used();
  EXPECT_EQ(e.rate_hz, 1000.0);
  EXPECT_EQ(e.retries, 0);
  EXPECT_EQ(e.port, 6000);
  EXPECT_FALSE(e.enabled);
  EXPECT_EQ(e.name, "drone a");
  EXPECT_EQ(e.diag, (std::vector<double>{2.25, 1e-27}));
  EXPECT_EQ(e.policy, Policy::kPredictOnly);
}

TEST(Params, ErrorsNameFileKeyAndExpectation) {
  EXPECT_THAT(error_of("example:\n  rate_hz: 5000\n"),
              AllOf(HasSubstr("test.yaml"), HasSubstr("'example.rate_hz'"), HasSubstr("[1, 2000]"),
                    HasSubstr("'5000'")));
  EXPECT_THAT(error_of("example:\n  rate_hz: fast\n"), HasSubstr("expected a number"));
  EXPECT_THAT(error_of("example:\n  rate_hz: nan\n"), HasSubstr("finite"));
  EXPECT_THAT(error_of("example:\n  retries: 2.5\n"), HasSubstr("expected an integer"));
  EXPECT_THAT(error_of("example:\n  port: 70000\n"), HasSubstr("'example.port'"));
  EXPECT_THAT(error_of("example:\n  port: -1\n"), HasSubstr("'example.port'"));
  EXPECT_THAT(error_of("example:\n  enabled: maybe\n"), HasSubstr("true or false"));
  EXPECT_THAT(error_of("example:\n  diag: 3\n"), HasSubstr("a list of"));
  EXPECT_THAT(error_of("example:\n  diag: [1, -1]\n"), HasSubstr("'-1'"));
  EXPECT_THAT(error_of("example:\n  diag: [1, 2, 3]\n"), HasSubstr("a list of 2 numbers"));
  EXPECT_THAT(error_of("example:\n  policy: guess\n"), HasSubstr("one of: hold_last, predict_only"));
  EXPECT_THAT(error_of("example:\n  rate: 3\n"), AllOf(HasSubstr("unknown key"), HasSubstr("rate_hz")));
  EXPECT_THAT(error_of("example: 3\n"), HasSubstr("expected a mapping"));
  EXPECT_THAT(error_of("exmple:\n  rate_hz: 3\n"), AllOf(HasSubstr("'exmple'"), HasSubstr("unknown section")));
  EXPECT_THAT(error_of("example: [\n"), HasSubstr("not valid YAML"));
  EXPECT_THAT(error_of("- 1\n- 2\n"), HasSubstr("mapping of sections"));
}

TEST(Params, CommandLineOverridesWinAndAreChecked) {
  auto cfg = Config::from_string("example:\n  rate_hz: 100\n", "t.yaml");
  cfg.add_overrides({"example.rate_hz=500", "example.diag=[3, 4]", "example.policy=predict_only"});
  const Example e = cfg.get(table());
  cfg.check_all_used();
  EXPECT_EQ(e.rate_hz, 500.0);
  EXPECT_EQ(e.diag, (std::vector<double>{3, 4}));
  EXPECT_EQ(e.policy, Policy::kPredictOnly);

  EXPECT_THAT(error_of("", {"example.rate_hz=0"}), AllOf(HasSubstr("--set example.rate_hz=0"), HasSubstr("[1, 2000]")));
  EXPECT_THAT(error_of("", {"example.nope=1"}), HasSubstr("unknown key"));
  EXPECT_THAT(error_of("", {"other.key=1"}), HasSubstr("no such section or key"));
  EXPECT_THAT(error_of("", {"rate_hz=1"}), HasSubstr("expected section.key=value"));
  EXPECT_THAT(error_of("", {"example.rate_hz"}), HasSubstr("expected section.key=value"));
  // A cross-key condition broken by an override names the command line.
  EXPECT_THAT(error_of("", {"example.diag=1"}), HasSubstr("command line"));
}

TEST(Params, OverrideCanRepairABadFileValueOfAConditionOnly) {
  // Range errors in the file fail at once; conditions are checked after overrides.
  EXPECT_EQ(error_of("example:\n  diag: [1]\n", {"example.diag=1,2"}), "");
}

TEST(Params, MissingFileNamesIt) {
  try {
    Config::from_file("/nonexistent/alight.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/alight.yaml"));
  }
}

TEST(Params, ShippedConfigFilesLoad) {
  // Every file in config/ must parse as YAML mappings (their sections are checked by the
  // binaries' own tests).
  for (const char* f : {"ground_station.yaml", "drone_app.yaml"}) {
    EXPECT_NO_THROW(Config::from_file(std::string(ALIGHT_CONFIG_DIR) + "/" + f)) << f;
  }
}

TEST(Params, DescribeListsEveryKey) {
  const std::string d = table().describe();
  for (const char* k : {"example.rate_hz = 200 Hz", "example.port", "example.policy = hold_last", "[1, 2]"}) {
    EXPECT_THAT(d, HasSubstr(k));
  }
}

}  // namespace
}  // namespace alight::common
