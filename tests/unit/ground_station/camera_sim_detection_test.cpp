// What the detector sees from the simulator's camera: frames drawn by CameraSim's fast path
// (MarkerRenderer::expose) against the same frames drawn the way the simulator drew them
// before (MarkerRenderer::render at 2x for each subframe, averaged), with the camera settings
// of the paper scenario and of the heavy-blur one, moving over the exposure. The detection
// rate and the corner error must stay what they were: speed must not buy a different image.
// Prints the table of both.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "common/camera_config.hpp"
#include "ground_station/vision/marker_detector.hpp"
#include "sim/scenario.hpp"
#include "vision_scenes.hpp"

namespace alight::ground_station::vision {
namespace {

struct Score {
  int in_view = 0, found = 0;
  std::vector<double> error_px;  // the worst corner of each marker found
  double rate() const { return in_view ? static_cast<double>(found) / in_view : 1; }
  double median_error() const {
    if (error_px.empty()) return 0;
    auto e = error_px;
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    return e[e.size() / 2];
  }
};

sim::CameraSimParams scenario_camera(const char* name) {
  auto cfg = common::Config::from_file(common::config_path(std::string("scenarios/") + name + ".yaml"));
  return sim::load_scenario(cfg).camera;
}

class CameraSimDetection : public ::testing::TestWithParam<const char*> {};

TEST_P(CameraSimDetection, TheFastPathDrawsWhatTheDetectorSawBefore) {
  const common::CameraModel cam;
  const auto layout = common::default_earuco_layout();
  const MarkerDetector detector(layout);
  sim::CameraSimParams fast_params = scenario_camera(GetParam()), reference_params = fast_params;
  reference_params.reference_render = true;
  sim::CameraSim fast(cam, layout, fast_params, 7), reference(cam, layout, reference_params, 7);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::printf("%s: h (m) | found fast / reference | median corner error fast / reference (px)\n", GetParam());
  for (double h : {0.4, 0.7, 1.0, 1.5, 2.5}) {
    Score score[2];  // fast, reference
    for (int k = 0; k < 30; ++k) {
      // A camera sliding up to 0.6 m/s and turning up to 1 rad/s over the exposure, as the
      // drone does while it follows the platform.
      const auto start = testing::random_view(rng, h, 0.05, 5 * M_PI / 180);
      const double vx = 0.6 * u(rng), vy = 0.6 * u(rng), wz = u(rng), t = fast_params.exposure_s;
      std::vector<Eigen::Isometry3d> poses;
      for (int i = 0; i <= 8; ++i) {
        const double s = t * i / 8;
        Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
        step.linear() = Eigen::AngleAxisd(wz * s, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        step.translation() = Eigen::Vector3d(-vx * s, -vy * s, 0);
        poses.push_back(step * start.T_cam_target);
      }
      const auto& mid = poses[4];
      const cv::Mat images[2] = {fast.capture(poses, 0), reference.capture(poses, 0)};
      for (int p = 0; p < 2; ++p) {
        const auto found = detector.detect(images[p]);
        for (size_t m = 0; m < layout.markers.size(); ++m) {
          if (!fast.renderer().fully_in_view(mid, m, 3)) continue;
          ++score[p].in_view;
          for (const auto& d : found.markers) {
            if (d.layout_index != m) continue;
            ++score[p].found;
            const auto truth = fast.renderer().project_corners(mid, m);
            double worst = 0;
            for (int c = 0; c < 4; ++c) {
              worst = std::max(worst, std::hypot(d.corners[c].x - truth[c].x(), d.corners[c].y - truth[c].y()));
            }
            score[p].error_px.push_back(worst);
          }
        }
      }
    }
    std::printf("  %.1f | %d / %d of %d | %.2f / %.2f\n", h, score[0].found, score[1].found, score[0].in_view,
                score[0].median_error(), score[1].median_error());
    EXPECT_GE(score[0].rate(), score[1].rate() - 0.05) << "at " << h << " m";
    EXPECT_LE(score[0].median_error(), score[1].median_error() + 0.1) << "at " << h << " m";
  }
}

INSTANTIATE_TEST_SUITE_P(Scenarios, CameraSimDetection, ::testing::Values("paper_moving", "blur_dropouts"));

}  // namespace
}  // namespace alight::ground_station::vision
