// Our rejection rules (border run, nesting, perimeter, fallback) against OpenCV's default
// detector on hard frames: 8 px of motion blur, half exposure, noise 5 (and 8), at 0.5 m and 4 m.
// A frame where OpenCV finds the outer marker (190) with its corners where they are and we do
// not is a marker our rules threw away; only markers under our 10 px rule may be. And on the
// same frames, none that the image border cuts may get through.
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/aruco.hpp>

#include "ground_station/vision/marker_detector.hpp"
#include "vision_scenes.hpp"

namespace alight::ground_station::vision {
namespace {

struct Counts {
  int frames = 0, opencv = 0, ours = 0, opencv_only = 0, opencv_only_small = 0;
};

// One exposure: the camera slides `blur_px` pixels' worth across the plate while the shutter
// is open, at half exposure, then noise. Drawn as the reference path draws it, one render()
// per instant.
struct Smear {
  double h, yaw, dir, ox, oy, tilt_x, tilt_y, travel_m;
  Eigen::Isometry3d at(double s) const {
    return sim::camera_above_target(h, ox + s * travel_m * std::cos(dir), oy + s * travel_m * std::sin(dir), yaw, tilt_x,
                                    tilt_y);
  }
};

Smear random_smear(double h, double blur_px, double fx, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  return {h, M_PI * u(rng), M_PI * u(rng), 0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng), blur_px * h / fx};
}

cv::Mat expose(const sim::MarkerRenderer& r, const Smear& m, double noise, std::mt19937& rng) {
  sim::RenderOptions o;
  o.exposure = 0.5;
  constexpr int kInstants = 11;
  cv::Mat acc = cv::Mat::zeros(240, 320, CV_32FC1);
  for (int k = 0; k < kInstants; ++k) {
    cv::Mat f;
    r.render(m.at(static_cast<double>(k) / (kInstants - 1) - 0.5), o, rng).convertTo(f, CV_32FC1);
    acc += f / kInstants;
  }
  sim::add_gaussian_noise(acc, noise, rng);
  cv::Mat out;
  acc.convertTo(out, CV_8UC1);
  return out;
}

Counts count(double h, double noise) {
  common::CameraModel cam;
  const auto layout = common::default_earuco_layout();
  const sim::MarkerRenderer renderer(cam, layout);
  const MarkerDetector ours(layout);
  const auto dict = cv::aruco::getPredefinedDictionary(layout.dictionary_id());
  const auto defaults = cv::aruco::DetectorParameters::create();
  size_t outer = 0;
  for (size_t i = 0; i < layout.markers.size(); ++i) {
    if (layout.markers[i].side_m > layout.markers[outer].side_m) outer = i;
  }
  const int id = layout.markers[outer].id;
  std::mt19937 rng(static_cast<uint32_t>(h * 1000));
  Counts c;
  // 60 views with the whole smear of the outer marker in the image (at 0.5 m it spans 180 px
  // of the 240, so most headings and offsets put a corner out).
  for (int tries = 0; c.frames < 60 && tries < 4000; ++tries) {
    const Smear m = random_smear(h, 8.0, cam.fx, rng);
    if (!renderer.fully_in_view(m.at(-0.5), outer, 2.0) || !renderer.fully_in_view(m.at(0.5), outer, 2.0)) continue;
    const Eigen::Isometry3d T = m.at(0);
    const cv::Mat img = expose(renderer, m, noise, rng);
    ++c.frames;
    const auto truth = renderer.project_corners(T, outer);
    std::vector<int> ids;
    std::vector<std::vector<cv::Point2f>> corners;
    cv::aruco::detectMarkers(img, dict, corners, ids, defaults);
    bool theirs = false;
    double side = 0;
    for (size_t m = 0; m < ids.size(); ++m) {
      if (ids[m] != id) continue;
      // Its corners where the marker is (within 3 px: the smear moves a contour's corner), in
      // OpenCV's order, so not a misread.
      double worst = 0;
      for (int j = 0; j < 4; ++j) {
        worst = std::max(worst, std::hypot(corners[m][j].x - truth[j].x(), corners[m][j].y - truth[j].y()));
        side += cv::norm(corners[m][j] - corners[m][(j + 1) % 4]) / 4;
      }
      theirs = worst <= 3.0;
    }
    // Found with no altitude known (the detect command), and with the one the station has
    // (the drone's height above the floor, here the camera's above the plate).
    bool found = false, found_at_altitude = false;
    for (const auto& m : ours.detect(img).markers) found = found || m.id == id;
    const double least_side = smallest_side_px(cam, layout.markers[outer].side_m, h);
    for (const auto& m : ours.detect(img, std::nullopt, nullptr, least_side).markers) {
      found_at_altitude = found_at_altitude || m.id == id;
    }
    found = found && found_at_altitude;
    c.opencv += theirs;
    c.ours += found;
    if (theirs && !found) {
      ++c.opencv_only;
      if (side < ours.params().min_side_px) ++c.opencv_only_small;
    }
  }
  std::printf(
      "%.1f m, noise %.0f: %d frames with the outer marker in view; OpenCV %d, ours %d; OpenCV's "
      "alone %d (%d under %.0f px)\n",
      h, noise, c.frames, c.opencv, c.ours, c.opencv_only, c.opencv_only_small,
      ours.params().min_side_px);
  return c;
}

TEST(DetectorVsOpenCv, NoMarkerThatOpenCvFindsIsThrownAwayOnSmearedDimNoisyFrames) {
  // Noise 8 as well as 5: there the search's smoothing is on in every frame.
  for (const double noise : {5.0, 8.0}) {
    for (const double h : {0.5, 4.0}) {
      const auto c = count(h, noise);
      ASSERT_EQ(c.frames, 60) << h;
      // At 4 m OpenCV finds the smeared 23 px marker in about one frame in ten: enough to count.
      ASSERT_GE(c.opencv, 3) << "frames too hard for the comparison to mean anything, at " << h
                             << " m";
      // Before the search looked at the noisy image itself where the smoothed one had nothing,
      // there were 2 such frames of 60 at 4 m and noise 5, and 5 at noise 8.
      EXPECT_EQ(c.opencv_only - c.opencv_only_small, 0) << h << " m, noise " << noise;
    }
  }
}

// The other side of that rule: on the same smeared frames, with the plate sliding out of view
// in every direction, no marker is reported whose corners are not all in the image.
TEST(DetectorVsOpenCv, NoMarkerCutByTheBorderIsReportedOnSmearedDimNoisyFrames) {
  common::CameraModel cam;
  const auto layout = common::default_earuco_layout();
  const sim::MarkerRenderer renderer(cam, layout);
  const MarkerDetector ours(layout);
  std::mt19937 rng(29);
  int cut = 0, reported_cut = 0;
  for (const double h : {0.5, 0.8, 1.2}) {
    for (int k = 0; k < 40; ++k) {
      Smear m = random_smear(h, 8.0, cam.fx, rng);
      // Far enough off centre that the outer marker crosses the border in most views.
      std::uniform_real_distribution<double> off(0.35 * h, 0.6 * h);
      const double a = std::uniform_real_distribution<double>(-M_PI, M_PI)(rng);
      m.ox = off(rng) * std::cos(a);
      m.oy = off(rng) * std::sin(a);
      const Eigen::Isometry3d T = m.at(0);
      const cv::Mat img = expose(renderer, m, 5.0, rng);
      for (size_t i = 0; i < layout.markers.size(); ++i) cut += !renderer.fully_in_view(T, i, 0.0);
      for (const auto& d : ours.detect(img).markers) {
        const bool in_view = renderer.fully_in_view(T, d.layout_index, 0.0);
        reported_cut += !in_view;
        EXPECT_TRUE(in_view) << "marker " << d.id << " at " << h << " m, view " << k;
      }
    }
  }
  std::printf("%d markers cut by the border in 120 views, %d of them reported\n", cut, reported_cut);
  EXPECT_GT(cut, 60);
}

}  // namespace
}  // namespace alight::ground_station::vision
