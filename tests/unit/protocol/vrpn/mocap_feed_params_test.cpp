#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "common/config.hpp"
#include "protocol/vrpn/mocap_feed.hpp"
#include "protocol/vrpn/mocap_params.hpp"

namespace alight::protocol::vrpn {
namespace {

using ::testing::HasSubstr;

TEST(MocapFeed, SamplesAtItsRateOnAFixedGrid) {
  FeedParams p;
  p.rate_hz = 100;
  MocapFeed feed(p);
  int n = 0;
  for (int k = 0; k < 10000; ++k) n += feed.step(k * 1e-3, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()).has_value();
  EXPECT_NEAR(n, 1000, 1);
  // Uneven calls do not drift the grid.
  MocapFeed uneven(p);
  int m = 0;
  double t = 0;
  for (int k = 0; k < 20000; ++k) {
    t += (k % 3 == 0) ? 0.0009 : 0.0003;
    m += uneven.step(t, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()).has_value();
  }
  EXPECT_NEAR(m, static_cast<int>(t * 100), 2);
}

TEST(MocapFeed, NoiseHasTheConfiguredSpread) {
  FeedParams p;
  p.rate_hz = 1000;
  p.position_noise_m = 0.002;
  p.angle_noise_rad = 0.01;
  MocapFeed feed(p);
  double sum2 = 0, ang2 = 0;
  int n = 0;
  for (int k = 0; k < 20000; ++k) {
    const auto s = feed.step(k * 1e-3, Eigen::Vector3d(1, 2, 3), Eigen::Quaterniond::Identity());
    ASSERT_TRUE(s);
    sum2 += (s->p - Eigen::Vector3d(1, 2, 3)).squaredNorm();
    ang2 += std::pow(2 * std::acos(std::min(1.0, std::abs(s->q.w()))), 2);
    ++n;
  }
  EXPECT_NEAR(std::sqrt(sum2 / (3 * n)), 0.002, 0.0001);
  EXPECT_NEAR(std::sqrt(ang2 / (3 * n)), 0.01, 0.0005);
}

TEST(MocapFeed, DropoutsAndDeterminism) {
  FeedParams p;
  p.rate_hz = 100;
  p.dropout_probability = 0.02;
  p.dropout_mean_s = 0.1;
  p.seed = 9;
  MocapFeed a(p), b(p);
  std::vector<bool> got_a, got_b;
  for (int k = 0; k < 100000; ++k) {
    got_a.push_back(a.step(k * 1e-3, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()).has_value());
    got_b.push_back(b.step(k * 1e-3, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()).has_value());
  }
  EXPECT_EQ(got_a, got_b);
  // Each dropout starts with p = 0.02 per sample and lasts 0.1 s (10 samples) on average:
  // about 2% x 11 of the samples are lost.
  const double lost = static_cast<double>(a.dropped()) / static_cast<double>(a.dropped() + a.samples());
  EXPECT_GT(lost, 0.10);
  EXPECT_LT(lost, 0.30);
  EXPECT_THROW(MocapFeed(FeedParams{0}), std::invalid_argument);
}

std::string error_of(const std::vector<std::string>& overrides) {
  try {
    auto cfg = common::Config::from_string("", "t.yaml");
    cfg.add_overrides(overrides);
    cfg.get(mocap_param_table());
  } catch (const common::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(MocapParams, ServerAddressForms) {
  std::string h;
  uint16_t p;
  ASSERT_TRUE(parse_server("192.168.1.5", h, p));
  EXPECT_EQ(h, "192.168.1.5");
  EXPECT_EQ(p, 3883);
  ASSERT_TRUE(parse_server("10.0.0.2:4000", h, p));
  EXPECT_EQ(p, 4000);
  ASSERT_TRUE(parse_server("[::1]:3884", h, p));
  EXPECT_EQ(h, "::1");
  ASSERT_TRUE(parse_server("::1", h, p));
  EXPECT_FALSE(parse_server("mocap.lab", h, p));
  EXPECT_FALSE(parse_server("10.0.0.2:0", h, p));
  EXPECT_FALSE(parse_server("10.0.0.2:70000", h, p));
  EXPECT_FALSE(parse_server("10.0.0.2:", h, p));
  EXPECT_FALSE(parse_server("10.0.0.2:x", h, p));
}

TEST(MocapParams, BadValuesAreNamed) {
  EXPECT_EQ(error_of({}), "");
  EXPECT_THAT(error_of({"mocap.server=motive.local"}), HasSubstr("'mocap.server'"));
  EXPECT_THAT(error_of({"mocap.frame=x_up"}), HasSubstr("one of: ned, z_up, y_up"));
  EXPECT_THAT(error_of({"mocap.mode=serial"}), HasSubstr("one of: udp, tcp"));
  EXPECT_THAT(error_of({"mocap.drone_body=drone@-1"}), HasSubstr("'mocap.drone_body'"));
  EXPECT_THAT(error_of({"mocap.scale=0"}), HasSubstr("'mocap.scale'"));
  auto cfg = common::Config::from_string("mocap:\n  server: 10.1.1.1:3884\n  frame: z_up\n  scale: 0.001\n"
                                         "  drone_body: Rigid Body 1@2\n  mode: tcp\n", "t.yaml");
  const auto c = cfg.get(mocap_param_table());
  const auto params = client_params(c, {*parse_body_spec(c.drone_body)});
  EXPECT_EQ(params.server_address, "10.1.1.1");
  EXPECT_EQ(params.server_port, 3884);
  EXPECT_EQ(params.mode, TransportMode::kTcp);
  EXPECT_EQ(params.bodies[0], (BodySpec{"Rigid Body 1", 2}));
  EXPECT_LT((params.axes.position({1000, 0, 0}) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
}

}  // namespace
}  // namespace alight::protocol::vrpn
