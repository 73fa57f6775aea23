// Detection range of the eArUco at 320x240 (f = 320 px), camera 0.1 to 4.0 m above the plate,
// near-nadir views (random heading, tilt up to 5 degrees, offset up to 5 cm), clean and
// realistic (1 px blur, noise 3). Rates count the frames where the marker is fully in view.
// Prints the table docs/accuracy.md shows.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "ground_station/vision/marker_detector.hpp"
#include "vision_scenes.hpp"

namespace alight::ground_station::vision {
namespace {

struct Rate {
  int seen = 0, in_view = 0;
  double value() const { return in_view ? static_cast<double>(seen) / in_view : -1; }
};

TEST(VisionRange, DetectionRatesOverAltitude) {
  const common::CameraModel cam;
  const auto layout = common::default_earuco_layout();
  const sim::MarkerRenderer renderer(cam, layout);
  const MarkerDetector detector(layout);
  constexpr int kFrames = 40;
  std::mt19937 rng(2024);
  std::string table = "| h (m) | outer clean | inner clean | outer realistic | inner realistic |\n|---|---|---|---|---|\n";
  auto cell = [](const Rate& r) {
    char b[32];
    if (r.in_view == 0) return std::string("out of view");
    std::snprintf(b, sizeof b, "%.0f%%", 100 * r.value());
    return std::string(b);
  };
  for (int hi = 1; hi <= 40; ++hi) {
    const double h = hi / 10.0;
    Rate rates[2][2];  // [condition][marker]
    for (int cond = 0; cond < 2; ++cond) {
      const sim::RenderOptions opt = cond == 0 ? sim::RenderOptions{} : testing::realistic();
      for (int k = 0; k < kFrames; ++k) {
        const auto v = testing::random_view(rng, h, 0.05, 5 * M_PI / 180);
        const auto found = detector.detect(renderer.render(v.T_cam_target, opt, rng));
        for (size_t m = 0; m < 2; ++m) {
          // In view: all four corners at least 3 px inside (the detector refuses markers that
          // touch the border, whose corners cannot be trusted).
          if (!renderer.fully_in_view(v.T_cam_target, m, 3)) continue;
          ++rates[cond][m].in_view;
          for (const auto& d : found.markers) rates[cond][m].seen += d.layout_index == m;
        }
      }
    }
    table += "| " + std::to_string(h).substr(0, 3) + " | " + cell(rates[0][0]) + " | " + cell(rates[0][1]) + " | " +
             cell(rates[1][0]) + " | " + cell(rates[1][1]) + " |\n";
    // The detection range the project holds itself to, on realistic images:
    auto expect_at_least = [&](const Rate& r, double min, const char* what) {
      if (r.in_view > 0) {
        EXPECT_GE(r.value(), min) << what << " at " << h << " m";
      }
    };
    if (h >= 0.8 - 1e-9) expect_at_least(rates[1][0], 0.95, "outer, realistic");
    if (h >= 0.3 - 1e-9 && h <= 0.7 + 1e-9) expect_at_least(rates[1][1], 0.95, "inner, realistic");
    // Clean images: the inner down to the lowest altitude where it is fully in view.
    if (h <= 1.0 + 1e-9) expect_at_least(rates[0][1], 0.95, "inner, clean");
    if (h >= 0.7 - 1e-9) expect_at_least(rates[0][0], 0.95, "outer, clean");
  }
  std::printf("%s", table.c_str());
  std::ofstream(std::string(ALIGHT_TEST_OUTPUT_DIR) + "/vision_ranges.md") << table;
}

}  // namespace
}  // namespace alight::ground_station::vision
