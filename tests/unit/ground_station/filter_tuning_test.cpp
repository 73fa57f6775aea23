#include "ground_station/filter_tuning.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "../python_reads.hpp"
#include "common/config.hpp"

namespace alight::ground_station::tuning {
namespace {

TEST(Tuning, SpaceSpecParsesAndNamesWhatIsWrong) {
  const auto d = parse_space(kDefaultSpace);
  ASSERT_EQ(d.size(), 6u);
  EXPECT_EQ(d[0].name, "Q_p");
  EXPECT_DOUBLE_EQ(d[0].lo, 1e-12);
  EXPECT_EQ(d[4].name, "N");
  EXPECT_EQ(d[5].choices, (std::vector<std::string>{"hold_last", "predict_only"}));
  for (const char* bad : {"Q_x=1:2", "Q_p=0:1", "Q_p=1e-3", "N=0:4", "N=1.5:3", "missed=sometimes", "R_p=a:b", ""}) {
    EXPECT_THROW(parse_space(bad), std::invalid_argument) << bad;
  }
  try {
    parse_space("Q_p=1e-6:1e-2,Q_x=1:2");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Q_x"), std::string::npos) << e.what();
  }
}

TEST(Tuning, TruthInterpolatesAndRefusesGaps) {
  MocapTruth t;
  t.add(1'050'000'000, Eigen::Vector3d(2, 0, 0));
  t.add(1'000'000'000, Eigen::Vector3d(1, 0, 0));
  t.add(1'100'000'000, Eigen::Vector3d(5, 0, 0));
  t.sort();
  ASSERT_TRUE(t.at(1'025'000'000));
  EXPECT_NEAR(t.at(1'025'000'000)->x(), 1.5, 1e-12);
  EXPECT_NEAR(t.at(1'000'000'000)->x(), 1.0, 1e-12);
  EXPECT_NEAR(t.at(1'075'000'000)->x(), 3.5, 1e-12);
  EXPECT_FALSE(t.at(500'000'000));    // before the first sample
  EXPECT_FALSE(t.at(3'000'000'000));  // after the last
  MocapTruth dense;
  for (int i = 0; i <= 10; ++i) dense.add(i * 10'000'000, Eigen::Vector3d(i, 0, 0));
  dense.add(300'000'000, Eigen::Vector3d(0, 0, 0));  // 0.2 s after the last: a gap
  dense.sort();
  EXPECT_TRUE(dense.at(55'000'000));
  EXPECT_FALSE(dense.at(200'000'000));
}

// A platform at 0.2 m/s in x seen at 60 Hz with 1 cm of noise: the search must find a filter
// that predicts it far better than one that cannot estimate velocity.
TEST(Tuning, TheSearchBeatsABadStartOnHeldOutFrames) {
  MocapTruth truth;
  for (int i = 0; i < 1500; ++i) {
    const int64_t t = int64_t{i} * 5'000'000;  // 200 Hz mocap
    truth.add(t, Eigen::Vector3d(0.2 * t * 1e-9, 0.1, -0.2));
  }
  truth.sort();
  Sequence seq;
  seq.name = "synthetic";
  seq.truth = &truth;
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0, 0.01);
  for (int i = 0; i < 420; ++i) {
    FrameSample s;
    s.capture_time_ns = 100'000'000 + int64_t{i} * 16'666'667;
    s.truth_time_ns = s.capture_time_ns;
    s.judged = true;
    const double x = 0.2 * s.capture_time_ns * 1e-9;
    if (i % 7 != 3) s.measurement = estimation::Vector4d(x + noise(rng), 0.1 + noise(rng), -0.2, 0);
    seq.frames.push_back(s);
  }
  estimation::FilterParams bad;
  bad.P0 << 4, 4, 1e-27, 2.25, 1e-27, 1e-27, 1e-27, 0.04;
  bad.Q << 1e-14, 1e-14, 1e-14, 1e-8, 1e-27, 1e-27, 1e-27, 1e-5;
  bad.R = estimation::Vector4d(4, 4, 4, 2e-4);
  bad.N = 1;
  bad.init = estimation::FilterInit::kFirstMeasurement;
  TuningOptions o;
  o.space = parse_space("Q_p=1e-12:1e-2,Q_v=1e-10:1e-1,R_p=1e-5:1,N=1:3,missed=hold_last|predict_only");
  o.max_evals = 150;
  o.jobs = 2;
  const auto r = tune(bad, {seq}, o);
  EXPECT_GT(r.evaluations, 100u);
  EXPECT_GT(r.held_before.n, 100u);
  EXPECT_EQ(r.held_before.n, r.held_after.n);
  EXPECT_GT(r.held_before.rms_horizontal, 0.1);
  EXPECT_LT(r.held_after.rms_horizontal, r.held_before.rms_horizontal / 10);
  EXPECT_LT(r.held_after.rms_horizontal, 0.015);  // near the 1 cm noise
  EXPECT_GT(r.best.Q[4], 1e-10);  // it learned that the velocity must move
  const auto yaml = preset_yaml(r.best, "a test");
  EXPECT_NE(yaml.find("# a test\nkf:\n"), std::string::npos);
  EXPECT_NE(yaml.find("missed_detection:"), std::string::npos);
}

// A written preset reads back as the filter it was made from, the turn model included; a
// comment naming a file whose name holds a carriage return (a line break to YAML, and to
// Python's reader, though not to ours) and a newline stays a comment instead of adding keys.
TEST(Tuning, AWrittenPresetReadsBackAsItsFilterWhateverItsCommentHolds) {
  auto p = common::Config::from_file(std::string(ALIGHT_CONFIG_DIR) + "/kf_turning.yaml")
               .get(estimation::filter_param_table());
  p.N = 7;
  const std::string path = std::string(ALIGHT_TEST_OUTPUT_DIR) + "/tuned_preset.yaml";
  {
    std::ofstream f(path);
    f << preset_yaml(p, "Tuned from log\rkf:\r  N: 600\nand a\x01second line");
  }
  const auto back = common::Config::from_file(path).get(estimation::filter_param_table());
  EXPECT_EQ(back.model, estimation::MotionModel::kCoordinatedTurn);
  EXPECT_EQ(back.N, 7);
  EXPECT_EQ(back.Q, p.Q);
  EXPECT_EQ(back.R, p.R);
  EXPECT_EQ(back.missed, p.missed);
  EXPECT_EQ(testing::python_reads("import sys, yaml\n"
                                  "d = yaml.safe_load(open(sys.argv[1]))\n"
                                  "print(sorted(d), d['kf']['N'], d['kf']['model'])\n",
                                  path),
            "['kf'] 7 coordinated_turn\n");
}

}  // namespace
}  // namespace alight::ground_station::tuning
