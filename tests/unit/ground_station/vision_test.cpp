#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/aruco.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgproc.hpp>

#include "common/config.hpp"
#include "common/params.hpp"
#include "common/quaternion.hpp"
#include "ground_station/vision/line_fit.hpp"
#include "ground_station/vision/marker_detector.hpp"
#include "ground_station/vision/marker_pose.hpp"
#include "ground_station/vision/marker_reader.hpp"
#include "ground_station/vision/target_measurement.hpp"
#include "vision_scenes.hpp"

namespace alight::ground_station::vision {
namespace {

using ::testing::HasSubstr;

// Heading error (rad) about the plate's normal: the marker's x axis, estimated and true, both
// projected into the true plate plane.
double heading_error(const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth) {
  const Eigen::Vector3d up = truth.linear().col(2);
  Eigen::Vector3d a = est.linear().col(0), b = truth.linear().col(0);
  a -= up * up.dot(a);
  b -= up * up.dot(b);
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? std::nan("") : v[v.size() / 2];
}

class Vision : public ::testing::Test {
 protected:
  common::CameraModel cam_;
  common::MarkerLayout layout_ = common::default_earuco_layout();
  sim::MarkerRenderer renderer_{cam_, layout_};
  MarkerDetector detector_{layout_};
  PoseEstimator poses_{cam_, layout_};

  // The farthest of a detected marker's corners from where the renderer put it, px.
  double worst_corner_error(const DetectedMarker& m, const Eigen::Isometry3d& T_cam_target) const {
    const auto truth = renderer_.project_corners(T_cam_target, m.layout_index);
    double worst = 0;
    for (size_t c = 0; c < 4; ++c) worst = std::max(worst, std::hypot(m.corners[c].x - truth[c].x(), m.corners[c].y - truth[c].y()));
    return worst;
  }
};

TEST_F(Vision, PoseAccuracyOverTiltedViews) {
  // A grid of views: heights, offsets up to 20% of the height, tilts up to 20 degrees, every
  // heading; blur 1 px and noise 3.
  std::mt19937 rng(7);
  std::map<double, std::vector<double>> t_err[2], yaw_err[2];  // [marker][height]
  for (double h : {0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0, 4.0}) {
    for (int k = 0; k < 48; ++k) {
      std::uniform_real_distribution<double> u(-1, 1);
      const double tilt = 20 * M_PI / 180;
      const auto T = sim::camera_above_target(h, 0.2 * h * u(rng), 0.2 * h * u(rng), 2 * M_PI * k / 48, tilt * u(rng),
                                              tilt * u(rng));
      const auto found = detector_.detect(renderer_.render(T, testing::realistic(), rng));
      for (const auto& m : found.markers) {
        if (!renderer_.fully_in_view(T, m.layout_index, 2)) continue;
        PoseHints hints;
        hints.up_cam = testing::up_in_camera(T);
        const auto p = poses_.solve(m, hints);
        ASSERT_TRUE(p) << "no pose at " << h << " m";
        const double d = T.translation().norm();
        t_err[m.layout_index][h].push_back((p->T_cam_target.translation() - T.translation()).norm() / d);
        yaw_err[m.layout_index][h].push_back(heading_error(p->T_cam_target, T));
      }
    }
  }
  // Bounds hold where each marker is reliably detected (>= 95% of realistic frames, see the
  // range test): the outer from 0.8 m, the inner up to 0.7 m. Beyond, the figures are printed.
  for (int m = 0; m < 2; ++m) {
    for (const auto& [h, errs] : t_err[m]) {
      if (errs.size() < 10) continue;
      const double e = median(errs), y = median(yaw_err[m][h]) * 180 / M_PI;
      std::printf("%s h=%.1f m: median translation error %.2f%% of distance, heading %.2f deg (%zu views)\n",
                  m == 0 ? "outer" : "inner", h, 100 * e, y, errs.size());
      if (m == 0 ? h < 0.8 : h > 0.7) continue;
      EXPECT_LT(e, h <= 2.0 ? 0.01 : 0.02) << (m == 0 ? "outer" : "inner") << " at " << h << " m";
      EXPECT_LT(y, m == 0 ? 1.0 : 2.0) << (m == 0 ? "outer" : "inner") << " heading at " << h << " m";
    }
  }
  EXPECT_GE(t_err[1][0.5].size(), 30u);
  EXPECT_GE(t_err[0][4.0].size(), 25u);
}

TEST_F(Vision, NoFlipsInASlowSweepThroughNadir) {
  // Level camera at 1 m and at 0.5 m moving across the target's centre in 2 mm steps, with the
  // hints the pipeline has (the drone's attitude, the previous pose): the pose stays
  // continuous through the exactly centred view. Translation and heading are what the
  // estimator uses; the tilt only has to stay near level (single-marker PnP tilt is poor, 1 to
  // 20 degrees on small markers, and near nadir a flip is itself a small tilt change).
  std::mt19937 rng(3);
  for (double h : {1.0, 0.5}) {
    std::optional<Eigen::Isometry3d> prev;
    for (int i = -40; i <= 40; ++i) {
      const auto T = sim::camera_above_target(h, 0.002 * i, 0.001 * i, 0.4);
      const auto found = detector_.detect(renderer_.render(T, testing::realistic(), rng));
      ASSERT_FALSE(found.markers.empty()) << "step " << i << " at " << h;
      const auto& m = found.markers.front();  // the largest one in view
      ASSERT_TRUE(renderer_.fully_in_view(T, m.layout_index, 2))
          << "a cut marker was reported at step " << i << ": id " << m.id << ", corner 0 at " << m.corners[0]
          << " (true " << renderer_.project_corners(T, m.layout_index)[0].transpose() << ")";
      PoseHints hints;
      hints.previous = prev;
      hints.up_cam = testing::up_in_camera(T);
      const auto p = poses_.solve(m, hints);
      ASSERT_TRUE(p) << "step " << i;
      ASSERT_TRUE(p->T_cam_target.matrix().allFinite());
      const auto& est = p->T_cam_target;
      // Per frame (the 1% bound of the accuracy test is on the median): a flip would be far more.
      EXPECT_LT((est.translation() - T.translation()).norm(), 0.02 * h) << "step " << i << " at " << h << " m";
      // Heading bounds: 1 degree for the outer, 2 for the inner.
      EXPECT_LT(heading_error(est, T), (m.layout_index == 0 ? 1.0 : 2.0) * M_PI / 180) << "step " << i << " at " << h << " m";
      const double tilt = std::acos(std::clamp(est.linear().col(2).dot(T.linear().col(2)), -1.0, 1.0));
      EXPECT_LT(tilt, 15 * M_PI / 180) << "step " << i << " at " << h << " m, id " << m.id << ", reprojection "
                                      << p->reprojection_px << " px, ambiguous " << p->ambiguous << ", fallback "
                                      << p->fallback;
      if (prev) {
        EXPECT_LT((est.translation() - prev->translation()).norm(), 0.01) << "jump at step " << i;
      }
      prev = est;
    }
  }
}

TEST_F(Vision, CentredNadirTrapGivesAFiniteFacingPose) {
  // Exact corners of a centred, level, nadir view (no image at all): the case where OpenCV
  // 4.6's IPPE_SQUARE returns NaN or the flipped solution with zero error.
  for (double h : {0.5, 1.0, 2.0}) {
    const auto T = sim::camera_above_target(h);
    DetectedMarker m;
    m.id = 190;
    m.layout_index = 0;
    const auto px = renderer_.project_corners(T, 0);
    for (int k = 0; k < 4; ++k) m.corners[k] = cv::Point2f(static_cast<float>(px[k].x()), static_cast<float>(px[k].y()));
    m.side_px = cam_.fx * 0.285 / h;
    for (const bool with_hint : {false, true}) {
      PoseHints hints;
      if (with_hint) hints.up_cam = testing::up_in_camera(T);
      const auto p = poses_.solve(m, hints);
      ASSERT_TRUE(p) << h;
      EXPECT_TRUE(p->T_cam_target.matrix().allFinite());
      EXPECT_LT(p->T_cam_target.linear().col(2).z(), -0.99);  // facing, not flipped
      EXPECT_NEAR(p->T_cam_target.translation().z(), h, 1e-3 * h);
      EXPECT_LT(p->reprojection_px, 0.01);
    }
  }
}

TEST_F(Vision, TinyInnerMarkerIsNeverReportedAsAFarAway190) {
  // The inner marker alone at 8 to 12 px: id 979 is 3 bits from 190, so a small blurry one can
  // decode as 190. Whatever decodes below the minimum side is rejected, and no 190 is seen.
  common::MarkerLayout inner_only = layout_;
  inner_only.markers = {layout_.markers[1]};
  const sim::MarkerRenderer r(cam_, inner_only);
  std::mt19937 rng(5);
  int rejected = 0;
  for (double h = 1.3; h <= 2.0; h += 0.05) {
    for (int k = 0; k < 6; ++k) {
      const auto v = testing::random_view(rng, h, 0.05, 3 * M_PI / 180);
      const auto found = detector_.detect(r.render(v.T_cam_target, testing::realistic(), rng));
      for (const auto& m : found.markers) EXPECT_NE(m.id, 190) << "a " << m.side_px << " px 190 at " << h << " m";
      rejected += found.rejected_small;
    }
  }
  std::printf("candidates rejected as too small: %d\n", rejected);
}

TEST_F(Vision, NoFalseDetections) {
  std::mt19937 rng(11);
  int found = 0, ignored = 0;
  // The floor alone (the target far out of view), in many places.
  for (int k = 0; k < 100; ++k) {
    const auto T = sim::camera_above_target(0.5 + k * 0.03, 20 + k * 0.3, -15, k);
    found += static_cast<int>(detector_.detect(renderer_.render(T, testing::realistic(), rng)).markers.size());
  }
  // Pure noise, uniform and Gaussian.
  for (int k = 0; k < 100; ++k) {
    cv::Mat noise(cam_.height, cam_.width, CV_8UC1);
    if (k % 2) {
      cv::randu(noise, 0, 255);
    } else {
      cv::randn(noise, 128, 60);
    }
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), 0.5 + (k % 5) * 0.5);
    found += static_cast<int>(detector_.detect(noise).markers.size());
  }
  // Other ids of the same dictionary, and a marker of another dictionary.
  common::MarkerLayout others = layout_;
  others.markers = {{191, 0.285, {0, 0}, 0}, {500, 0.05, {0, 0}, 0}};
  common::MarkerLayout other_dict = layout_;
  other_dict.dictionary = "DICT_6X6_1000";
  other_dict.marker_bits = 6;
  other_dict.markers = {{190, 0.285, {0, 0}, 0}};
  for (const auto* l : {&others, &other_dict}) {
    const sim::MarkerRenderer r(cam_, *l);
    for (int k = 0; k < 50; ++k) {
      const auto v = testing::random_view(rng, 0.4 + 0.05 * k, 0.05, 0.05);
      const auto d = detector_.detect(r.render(v.T_cam_target, testing::realistic(), rng));
      found += static_cast<int>(d.markers.size());
      ignored += static_cast<int>(d.ignored_ids);
    }
  }
  EXPECT_EQ(found, 0);
  EXPECT_GT(ignored, 40);  // the other ids were seen, and ignored
}

// The detector reads each outline's bits itself (in the image, where OpenCV's search saw a
// smoothed copy): held to OpenCV's own reading of the same outlines, on the same image, sharp
// and noisy, near and far: the same id and corner order for every marker OpenCV reads, and no
// id for any outline it could not read.
TEST_F(Vision, ReaderReadsWhatOpenCvReads) {
  const auto dict = cv::aruco::getPredefinedDictionary(layout_.dictionary_id());
  auto params = cv::aruco::DetectorParameters::create();
  params->perspectiveRemovePixelPerCell = 8;
  const MarkerCodes codes(dict, params->errorCorrectionRate);
  std::mt19937 rng(31);
  cv::Mat scratch;
  int read = 0, unread = 0;
  for (const double noise : {0.0, 3.0, 8.0}) {
    for (const double h : {0.3, 0.6, 1.0, 1.4, 2.5, 4.0}) {
      for (int k = 0; k < 6; ++k) {
        sim::RenderOptions o;
        o.blur_sigma_px = 1;
        o.noise_sigma = noise;
        const cv::Mat img = renderer_.render(testing::random_view(rng, h, 0.05, 0.08).T_cam_target, o, rng);
        std::vector<int> ids;
        std::vector<std::vector<cv::Point2f>> corners, rejected;
        cv::aruco::detectMarkers(img, dict, corners, ids, params, rejected);
        for (size_t i = 0; i < ids.size(); ++i) {
          // Handed over in another rotation: the reader must turn it back.
          const int turn = static_cast<int>(i + k) % 4;
          std::array<cv::Point2f, 4> quad;
          for (int c = 0; c < 4; ++c) quad[static_cast<size_t>(c)] = corners[i][static_cast<size_t>((c + turn) % 4)];
          const auto r = read_marker(img, quad, codes, *params, scratch);
          ASSERT_TRUE(r) << "id " << ids[i] << " at " << h << " m, noise " << noise;
          EXPECT_EQ(r->id, ids[i]);
          for (size_t c = 0; c < 4; ++c) EXPECT_EQ(r->corners[c], corners[i][c]);
          ++read;
        }
        for (const auto& q : rejected) {
          EXPECT_FALSE(read_marker(img, {q[0], q[1], q[2], q[3]}, codes, *params, scratch))
              << h << " m, noise " << noise;
          ++unread;
        }
      }
    }
  }
  EXPECT_GT(read, 100);
  EXPECT_GT(unread, 20);
}

// A marker side's line, fitted as the detector does (Huber's loss, 0.5 px): as near the true
// line as cv::fitLine's DIST_HUBER (the same kind of loss, 1.345 px, from random starts) or
// nearer, with and without a share of strays on one side (a neighbouring edge, a smear), which
// pull least squares off; and as near as least squares without them.
TEST(LineFit, AsNearTheTrueLineAsOpenCvsHuberWithOrWithoutStrays) {
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0, 0.3f);
  std::uniform_real_distribution<float> u(0, 1);
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  for (const float strays : {0.0f, 0.15f, 0.3f}) {
    std::vector<double> ours_off, theirs_off, l2_off;
    for (int trial = 0; trial < 400; ++trial) {
      const float angle = 6.2832f * u(rng);
      const cv::Point2f dir(std::cos(angle), std::sin(angle)), normal(-dir.y, dir.x);
      const cv::Point2f a(100 * u(rng), 100 * u(rng));
      const float len = 20 + 60 * u(rng);
      std::vector<cv::Point2f> pts;
      for (int i = 0; i < 30; ++i) {
        const float across = u(rng) < strays ? 2.0f + 3.0f * u(rng) : noise(rng);
        pts.push_back(a + dir * (len * (0.15f + 0.7f * (static_cast<float>(i) + 0.5f) / 30)) +
                      normal * across);
      }
      // Looked for from a side a little off the true one, as a contour's is.
      const cv::Point2f side_dir(std::cos(angle + 0.02f), std::sin(angle + 0.02f));
      const cv::Vec4f ours = fit_line_huber(pts, median_line(pts, side_dir), 0.5);
      cv::Vec4f theirs, l2;
      cv::fitLine(pts, theirs, cv::DIST_HUBER, 0, 0.01, 0.01);
      cv::fitLine(pts, l2, cv::DIST_L2, 0, 0.01, 0.01);
      EXPECT_NEAR(std::hypot(ours[0], ours[1]), 1.0, 1e-5);
      // The distance from the true line at the side's ends, where the corners are.
      const auto off = [&](const cv::Vec4f& l) {
        const auto d = [&](const cv::Point2f& p) {
          return std::abs((p.x - l[2]) * l[1] - (p.y - l[3]) * l[0]);
        };
        return static_cast<double>(std::max(d(a), d(a + dir * len)));
      };
      ours_off.push_back(off(ours));
      theirs_off.push_back(off(theirs));
      l2_off.push_back(off(l2));
    }
    const double ours = median(ours_off), theirs = median(theirs_off), l2 = median(l2_off);
    std::printf(
        "strays %.0f%%: median distance from the true line at the ends: ours %.3f px, "
        "cv::fitLine's Huber "
        "%.3f px, least squares %.3f px\n",
        100 * strays, ours, theirs, l2);
    EXPECT_LE(ours, theirs) << "strays " << strays;
    EXPECT_LE(ours, strays > 0 ? 0.8 * l2 : 1.05 * l2) << "strays " << strays;
  }
}

// The codes' lookup is held to OpenCV's Dictionary::identify: for every code of 4x4
// dictionaries (correction 0, the lookup) and of 5x5 and 6x6 ones (identify itself), in each
// rotation, the code with a bit or two flipped, and random bit patterns.
TEST(MarkerCodes, IdentifyAsOpenCvDoes) {
  std::mt19937 rng(5);
  for (const auto name : {cv::aruco::DICT_4X4_50, cv::aruco::DICT_4X4_1000, cv::aruco::DICT_5X5_250,
                          cv::aruco::DICT_6X6_100}) {
    const auto dict = cv::aruco::getPredefinedDictionary(name);
    const double rate = cv::aruco::DetectorParameters::create()->errorCorrectionRate;
    const MarkerCodes codes(dict, rate);
    const int n = dict->markerSize;
    int agreed = 0, identified = 0;
    const auto check = [&](const cv::Mat& bits) {
      int id = -1, rotation = -1, want_id = -1, want_rotation = -1;
      const bool want = dict->identify(bits, want_id, want_rotation, rate);
      ASSERT_EQ(codes.identify(bits, id, rotation), want) << "dictionary " << name;
      if (want) {
        EXPECT_EQ(id, want_id) << "dictionary " << name;
        EXPECT_EQ(rotation, want_rotation) << "dictionary " << name;
        ++identified;
      }
      ++agreed;
    };
    for (int m = 0; m < dict->bytesList.rows; ++m) {
      cv::Mat bits = cv::aruco::Dictionary::getBitsFromByteList(dict->bytesList.row(m), n);
      for (int r = 0; r < 4; ++r) {
        check(bits);
        cv::Mat flipped = bits.clone();
        for (int f = 0; f < 2; ++f) {
          const int at = static_cast<int>(rng() % static_cast<unsigned>(n * n));
          flipped.at<uint8_t>(at / n, at % n) ^= 1;
          check(flipped);
        }
        cv::rotate(bits, bits, cv::ROTATE_90_CLOCKWISE);
      }
    }
    for (int k = 0; k < 2000; ++k) {
      cv::Mat bits(n, n, CV_8UC1);
      for (int i = 0; i < n * n; ++i) bits.at<uint8_t>(i / n, i % n) = rng() & 1;
      check(bits);
    }
    EXPECT_EQ(agreed, dict->bytesList.rows * 12 + 2000);
    EXPECT_GE(identified, dict->bytesList.rows * 4) << "dictionary " << name;
  }
}

// A whole-frame search stops its threshold passes once every marker that can be accepted has
// been read. Against a search through all the passes, over views from 0.3 to 4 m tilted up to
// 20 degrees: every marker that search finds is found, its corners as close to the truth. In
// the range test's views (tilts up to 5 degrees), one pass is enough in most frames where the
// inner marker is alone in view (0.3 m) or too small to be accepted (2.5 m and above). (Where
// the outer may be just inside the frame, as at 0.6 m, or the inner is at the edge of its
// range, as at 1.4 m, the passes go on.)
TEST_F(Vision, SearchStopsOnceEveryMarkerThatCanBeFoundIs) {
  DetectorParams every_pass;
  every_pass.stop_when_all_found = false;
  const MarkerDetector all(layout_, every_pass);
  std::mt19937 rng(47);
  std::map<double, int> single_pass;
  std::vector<double> error_stopped, error_all;
  constexpr int kViews = 24;
  for (const double tilt_deg : {5.0, 20.0}) {
    for (const double h : {0.3, 0.6, 1.0, 1.4, 2.5, 4.0}) {
      for (int k = 0; k < kViews; ++k) {
        const double offset = tilt_deg > 5 ? 0.2 * h : 0.05;
        const auto T = testing::random_view(rng, h, offset, tilt_deg * M_PI / 180).T_cam_target;
        const cv::Mat img = renderer_.render(T, testing::realistic(), rng);
        const auto stopped = detector_.detect(img);
        const auto full = all.detect(img);
        EXPECT_EQ(full.threshold_passes, 3);
        if (tilt_deg == 5.0) single_pass[h] += stopped.threshold_passes == 1;
        for (const auto& f : full.markers) {
          const auto same = std::find_if(stopped.markers.begin(), stopped.markers.end(),
                                         [&](const DetectedMarker& m) { return m.id == f.id; });
          ASSERT_NE(same, stopped.markers.end())
              << h << " m, tilt " << tilt_deg << ", view " << k << ": " << f.id << " not found";
          error_stopped.push_back(worst_corner_error(*same, T));
          error_all.push_back(worst_corner_error(f, T));
        }
      }
    }
  }
  for (const auto& [h, n] : single_pass)
    std::printf("%.1f m: %d of %d searches in one pass\n", h, n, kViews);
  std::printf("median worst-corner error %.3f px (every pass %.3f px)\n", median(error_stopped),
              median(error_all));
  EXPECT_GE(single_pass[0.3], kViews * 3 / 4);
  EXPECT_GE(single_pass[2.5], kViews * 3 / 4);
  EXPECT_GE(single_pass[4.0], kViews * 3 / 4);
  EXPECT_LE(median(error_stopped), median(error_all) + 0.02);
}

// Under the noise gate the search sees the image itself, as before the smoothing existed: the
// same markers, the same corners. Above it (noise 8), at least as many markers are found as
// by the unsmoothed search, their corners (refined in the image itself) as close to the truth
// (compared marker by marker: the medians of 150 markers move by 0.03 px with the seed).
TEST_F(Vision, SmoothedSearchOnlyWhereTheNoiseCallsForIt) {
  DetectorParams unsmoothed;
  unsmoothed.search_blur_sigma_px = 0;
  const MarkerDetector plain(layout_, unsmoothed);
  std::mt19937 rng(37);
  int noisy_ours = 0, noisy_plain = 0;
  std::vector<double> error_ours, error_plain, difference;
  for (const double noise : {0.0, 3.0, 8.0}) {
    for (const double h : {0.4, 0.8, 1.2, 2.0, 3.5}) {
      for (int k = 0; k < (noise > 5 ? 24 : 8); ++k) {
        sim::RenderOptions o;
        o.blur_sigma_px = 1;
        o.noise_sigma = noise;
        const auto T = testing::random_view(rng, h, 0.05, 0.08).T_cam_target;
        const cv::Mat img = renderer_.render(T, o, rng);
        const auto a = detector_.detect(img);
        const auto b = plain.detect(img);
        if (noise < detector_.params().search_blur_min_noise) {
          ASSERT_EQ(a.markers.size(), b.markers.size()) << h << " m, noise " << noise;
          for (size_t i = 0; i < a.markers.size(); ++i) {
            for (size_t c = 0; c < 4; ++c) EXPECT_EQ(a.markers[i].corners[c], b.markers[i].corners[c]);
          }
          continue;
        }
        noisy_ours += static_cast<int>(a.markers.size());
        noisy_plain += static_cast<int>(b.markers.size());
        for (const auto& m : a.markers) {
          for (const auto& p : b.markers) {
            if (p.id != m.id) continue;
            error_ours.push_back(worst_corner_error(m, T));
            error_plain.push_back(worst_corner_error(p, T));
            difference.push_back(error_ours.back() - error_plain.back());
          }
        }
      }
    }
  }
  EXPECT_GE(noisy_ours, noisy_plain);
  EXPECT_GT(noisy_plain, 30);
  std::printf(
      "noise 8: %d markers found (unsmoothed %d); on the %zu found by both, median worst-corner "
      "error %.3f px "
      "(unsmoothed %.3f), median difference %.3f px\n",
      noisy_ours, noisy_plain, difference.size(), median(error_ours), median(error_plain),
      median(difference));
  EXPECT_LE(median(difference), 0.02);
}

// Where the smoothed copy of a noisy frame has no marker, the frame itself is searched too (its
// own threshold passes), unless the altitude says the largest marker is too large for the
// smoothing to have lost it; a quiet frame is never smoothed, so never searched twice.
TEST_F(Vision, TheNoisyFrameItselfIsSearchedWhereTheSmoothedOneHasNoMarkerThatMayBeSmall) {
  std::mt19937 rng(43);
  const auto& p = detector_.params();
  const int smoothed = static_cast<int>(p.threshold_windows.size());
  const int both = smoothed + static_cast<int>(p.unsmoothed_windows.size());
  double outer_m = 0;
  for (const auto& m : layout_.markers) outer_m = std::max(outer_m, m.side_m);
  for (const double noise : {3.0, 8.0}) {
    sim::RenderOptions o;
    o.noise_sigma = noise;
    // The bare floor, 3 m beside the plate.
    const cv::Mat img = renderer_.render(sim::camera_above_target(1.2, 3.0, 0.5), o, rng);
    const auto unknown = detector_.detect(img);
    const auto low =
        detector_.detect(img, std::nullopt, nullptr, smallest_side_px(cam_, outer_m, 1.2));
    const auto high =
        detector_.detect(img, std::nullopt, nullptr, smallest_side_px(cam_, outer_m, 4.0));
    EXPECT_TRUE(unknown.markers.empty() && low.markers.empty() && high.markers.empty());
    EXPECT_EQ(unknown.threshold_passes, noise > 5 ? both : smoothed) << "noise " << noise;
    EXPECT_EQ(low.threshold_passes, smoothed) << "noise " << noise;
    EXPECT_EQ(high.threshold_passes, noise > 5 ? both : smoothed) << "noise " << noise;
  }
  // From 1.2 m the outer marker is over 36 px wherever it is in view; from 4 m it may be 20.
  EXPECT_GT(smallest_side_px(cam_, outer_m, 1.2), p.unsmoothed_below_side_px);
  EXPECT_LT(smallest_side_px(cam_, outer_m, 4.0), p.unsmoothed_below_side_px);
}

// Tracking: over a slow pass (a few pixels a frame, turning), every marker is found where the
// last frame had it, its corners as close to the truth as a search's, and a search runs every
// search_every-th frame all the same.
TEST_F(Vision, TrackingFindsWhatTheSearchFindsAndStillSearches) {
  std::mt19937 rng(41);
  Detections last;
  int tracked = 0, searched = 0;
  std::vector<double> error_tracked, error_searched;
  for (int i = 0; i < 48; ++i) {
    const auto T = sim::camera_above_target(0.8 - 0.004 * i, 0.002 * i, -0.001 * i, 0.4 + 0.004 * i, 0.02, -0.01);
    const cv::Mat img = renderer_.render(T, testing::realistic(), rng);
    const auto d = detector_.detect(img, last.region, &last);
    const auto fresh = detector_.detect(img);
    // Every marker the search finds (tracking may keep one that the search misses).
    for (const auto& f : fresh.markers) {
      const auto same = std::find_if(d.markers.begin(), d.markers.end(), [&](const DetectedMarker& m) { return m.id == f.id; });
      ASSERT_NE(same, d.markers.end()) << "frame " << i << ": " << f.id << " lost";
      if (!d.tracked) continue;
      error_tracked.push_back(worst_corner_error(*same, T));
      error_searched.push_back(worst_corner_error(f, T));
    }
    if (d.tracked) {
      ++tracked;
      EXPECT_EQ(d.frames_since_search, last.frames_since_search + 1);
      EXPECT_LT(d.frames_since_search, detector_.params().search_every);
    } else {
      ++searched;
      EXPECT_EQ(d.frames_since_search, 0);
    }
    last = d;
  }
  EXPECT_GE(tracked, 38);
  EXPECT_GE(searched, 48 / detector_.params().search_every);
  std::printf("tracking: %d of 48 frames tracked; median worst-corner error %.3f px tracked, %.3f px searched\n", tracked,
              median(error_tracked), median(error_searched));
  EXPECT_LE(median(error_tracked), median(error_searched) + 0.03);
}

// What tracking must not do: report a marker where it was when it has gone (a jump, the floor
// alone, another id in its place, the image border cutting it). Each is left to the search.
TEST_F(Vision, TrackingLetsGoOfWhatIsNotThere) {
  std::mt19937 rng(43);
  const auto T = sim::camera_above_target(0.9, 0.01, 0.0, 0.3, 0.02, 0.0);
  const auto before = detector_.detect(renderer_.render(T, testing::realistic(), rng));
  ASSERT_FALSE(before.markers.empty());
  // Moved by a third of the plate: the search finds it at its new place.
  const auto T_jump = sim::camera_above_target(0.9, 0.09, 0.0, 0.3, 0.02, 0.0);
  const auto jumped = detector_.detect(renderer_.render(T_jump, testing::realistic(), rng), before.region, &before);
  EXPECT_FALSE(jumped.tracked);
  ASSERT_FALSE(jumped.markers.empty());
  const auto truth = renderer_.project_corners(T_jump, jumped.markers.front().layout_index);
  EXPECT_LT(std::hypot(jumped.markers.front().corners[0].x - truth[0].x(), jumped.markers.front().corners[0].y - truth[0].y()), 1.0);
  // The floor alone.
  const auto gone = detector_.detect(renderer_.render(sim::camera_above_target(0.9, 20, -15, 0.3), testing::realistic(), rng),
                                     before.region, &before);
  EXPECT_FALSE(gone.tracked);
  EXPECT_TRUE(gone.markers.empty());
  // Another id of the same dictionary, the same size, at the same pose: the outer marker
  // alone, whose sides look the same whatever its bits.
  common::MarkerLayout outer = layout_, other = layout_;
  outer.markers = {layout_.markers.front()};
  other.markers = {layout_.markers.front()};
  other.markers.front().id += 1;
  const auto alone = detector_.detect(sim::MarkerRenderer(cam_, outer).render(T, testing::realistic(), rng));
  ASSERT_EQ(alone.markers.size(), 1u);
  const auto swapped = detector_.detect(sim::MarkerRenderer(cam_, other).render(T, testing::realistic(), rng), alone.region, &alone);
  EXPECT_FALSE(swapped.tracked);
  EXPECT_TRUE(swapped.markers.empty());
  // Sliding out of the frame, tracked from frame to frame: never reported cut.
  Detections last;
  int rejected = 0;
  for (int i = 0; i < 60; ++i) {
    const auto Ts = sim::camera_above_target(0.7, 0.004 * i, 0.0, 0.3);
    const auto d = detector_.detect(renderer_.render(Ts, testing::realistic(), rng), last.region, &last);
    for (const auto& m : d.markers) EXPECT_TRUE(renderer_.fully_in_view(Ts, m.layout_index, 1)) << i;
    rejected += static_cast<int>(d.rejected_at_border);
    last = d;
  }
  EXPECT_GT(rejected, 0);
}

// The inner marker alone (0.3 m up) sliding out of the frame, tracked from frame to frame: in
// the frame where its motion takes it past the border nothing is searched (it is cut there, and
// a search would reject it too), and the next frame, with nothing to track, searches the whole
// frame; without that, the leaving frame took a region search and a whole-frame one, the
// slowest frame of a tracked flight.
TEST_F(Vision, AMarkerLeavingTheViewIsNotSearchedForUntilTheNextFrame) {
  std::mt19937 rng(47);
  Detections last;
  int left_at = -1;
  std::vector<Detections> seen;
  for (int i = 0; i < 60 && left_at < 0; ++i) {
    const auto T = sim::camera_above_target(0.3, 0.004 * i, 0.0, 0.3);
    seen.push_back(
        detector_.detect(renderer_.render(T, testing::realistic(), rng), last.region, &last));
    if (!last.markers.empty() && seen.back().markers.empty()) left_at = i;
    last = seen.back();
  }
  ASSERT_GT(left_at, 5) << "the marker never left the view";
  const Detections& leaving = seen[static_cast<size_t>(left_at)];
  EXPECT_TRUE(leaving.tracked);
  EXPECT_EQ(leaving.threshold_passes, 0);
  EXPECT_GE(leaving.rejected_at_border, 1u);
  const auto T_next = sim::camera_above_target(0.3, 0.004 * (left_at + 1), 0.0, 0.3);
  const auto next = detector_.detect(renderer_.render(T_next, testing::realistic(), rng),
                                     leaving.region, &leaving);
  EXPECT_FALSE(next.tracked);
  EXPECT_FALSE(next.used_roi);
  EXPECT_GE(next.threshold_passes, 1);
  // Back over the marker, that search finds it.
  const auto back = detector_.detect(
      renderer_.render(sim::camera_above_target(0.3, 0.0, 0.0, 0.3), testing::realistic(), rng),
      next.region, &next);
  EXPECT_FALSE(back.markers.empty());
}

TEST_F(Vision, MarkersCutByTheImageBorderAreRejected) {
  // The outer marker sliding out of the frame: never reported with clipped corners.
  std::mt19937 rng(23);
  int rejected = 0;
  for (int i = 0; i < 60; ++i) {
    const auto T = sim::camera_above_target(0.7, 0.004 * i, 0.0, 0.3);
    const auto found = detector_.detect(renderer_.render(T, testing::realistic(), rng));
    for (const auto& m : found.markers) EXPECT_TRUE(renderer_.fully_in_view(T, m.layout_index, 1)) << i;
    rejected += static_cast<int>(found.rejected_at_border);
  }
  EXPECT_GT(rejected, 0);
}

TEST_F(Vision, RegionOfInterestFindsTheSameCornersAndFallsBack) {
  std::mt19937 rng(13);
  const auto T = sim::camera_above_target(1.2, 0.1, -0.05, 0.7);
  const cv::Mat img = renderer_.render(T, testing::realistic(), rng);
  const auto full = detector_.detect(img);
  ASSERT_EQ(full.markers.size(), 1u);
  EXPECT_FALSE(full.used_roi);
  const auto roi = detector_.detect(img, full.region);
  EXPECT_TRUE(roi.used_roi);
  EXPECT_FALSE(roi.fell_back);
  ASSERT_EQ(roi.markers.size(), 1u);
  // The same marker to within the refinement's noise (the two searches threshold differently).
  for (int k = 0; k < 4; ++k) EXPECT_LT(cv::norm(roi.markers[0].corners[k] - full.markers[0].corners[k]), 0.2);
  // A stale hint on the wrong side of the image: the whole frame is searched.
  const auto stale = detector_.detect(img, cv::Rect(5, 5, 30, 30));
  EXPECT_TRUE(stale.fell_back);
  EXPECT_EQ(stale.markers.size(), 1u);
}

TEST_F(Vision, DistortedCameraStillGivesAccuratePoses) {
  common::CameraModel wide = cam_;
  wide.dist = {-0.25, 0.08, 0.001, -0.0005, 0};
  const sim::MarkerRenderer r(wide, layout_);
  const PoseEstimator p(wide, layout_);
  std::mt19937 rng(17);
  std::vector<double> errs;
  for (int k = 0; k < 30; ++k) {
    const auto T = sim::camera_above_target(1.5, 0.3 * std::sin(k), 0.2 * std::cos(k), k);
    const auto found = detector_.detect(r.render(T, testing::realistic(), rng));
    ASSERT_EQ(found.markers.size(), 1u) << k;
    PoseHints hints;
    hints.up_cam = testing::up_in_camera(T);
    const auto pose = p.solve(found.markers[0], hints);
    ASSERT_TRUE(pose);
    errs.push_back((pose->T_cam_target.translation() - T.translation()).norm() / T.translation().norm());
  }
  EXPECT_LT(median(errs), 0.01);
}

TEST(MarkerSelection, PaperRuleAndHysteresis) {
  const auto layout = common::default_earuco_layout();
  MarkerPose outer, inner;
  outer.layout_indices = {0};
  inner.layout_indices = {1};
  const std::vector<MarkerPose> both = {outer, inner};
  MarkerSelector paper(layout, {SelectionPolicy::kPaper, 1.15, 0.1});
  EXPECT_EQ(paper.select(both, 1.2), 0u);
  EXPECT_EQ(paper.select(both, 1.1), 1u);
  EXPECT_EQ(paper.select({inner}, 3.0), 0u);  // one seen: that one
  EXPECT_FALSE(paper.select({}, 1.0));
  MarkerSelector hyst(layout, {SelectionPolicy::kHysteresis, 1.15, 0.1});
  EXPECT_EQ(hyst.select(both, 1.5), 0u);
  EXPECT_EQ(hyst.select(both, 1.1), 0u);   // inside the band: keeps the outer
  EXPECT_EQ(hyst.select(both, 1.04), 1u);  // below it: the inner
  EXPECT_EQ(hyst.select(both, 1.2), 1u);   // back inside: keeps the inner
  EXPECT_EQ(hyst.select(both, 1.26), 0u);
}

TEST_F(Vision, JointPoseUsesBothMarkers) {
  std::mt19937 rng(19);
  std::vector<double> joint, single;
  for (int k = 0; k < 30; ++k) {
    const auto T = sim::camera_above_target(0.6, 0.02 * std::sin(k), 0.02 * std::cos(k), k, 0.05, -0.03);
    const auto found = detector_.detect(renderer_.render(T, testing::realistic(), rng));
    if (found.markers.size() != 2) continue;
    PoseHints hints;
    hints.up_cam = testing::up_in_camera(T);
    const auto j = poses_.solve_joint(found.markers, hints);
    ASSERT_TRUE(j);
    EXPECT_EQ(j->layout_indices.size(), 2u);
    joint.push_back((j->T_cam_target.translation() - T.translation()).norm());
    for (const auto& m : found.markers) {
      if (m.layout_index == 1) single.push_back((poses_.solve(m, hints)->T_cam_target.translation() - T.translation()).norm());
    }
  }
  ASSERT_GE(joint.size(), 20u);
  std::printf("at 0.6 m, median error: joint %.2f mm, inner alone %.2f mm\n", 1000 * median(joint), 1000 * median(single));
  EXPECT_LT(median(joint), 0.006);
}

TEST(CameraModel, ReadsWhatOpenCvWritesAndRoundTripsPoints) {
  const std::string path = std::string(ALIGHT_TEST_OUTPUT_DIR) + "/cam_written_by_opencv.yaml";
  {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "image_width" << 640 << "image_height" << 480;
    fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 505, 240, 0, 0, 1);
    fs << "distortion_coefficients" << (cv::Mat_<double>(1, 5) << -0.2, 0.05, 0.001, 0.002, -0.01);
  }
  const auto c = common::load_camera_model(path);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.fy, 505);
  EXPECT_EQ(c.dist[4], -0.01);
  for (double x = -0.5; x <= 0.5; x += 0.25) {
    for (double y = -0.4; y <= 0.4; y += 0.2) {
      const Eigen::Vector2d px = c.project({x, y, 1});
      EXPECT_LT((c.undistort(px) - Eigen::Vector2d(x, y)).norm(), 1e-6);
    }
  }
  const auto shipped = common::load_camera_model(std::string(ALIGHT_CONFIG_DIR) + "/camera_ardrone2_bottom.yaml");
  EXPECT_EQ(shipped.width, 320);
  EXPECT_EQ(shipped.fx, 320);
}

std::string camera_error(const std::string& text) {
  const std::string path = std::string(ALIGHT_TEST_OUTPUT_DIR) + "/bad_cam.yaml";
  std::ofstream(path) << "%YAML:1.0\n---\n" << text;
  try {
    common::load_camera_model(path);
  } catch (const common::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(CameraModel, BadCalibrationFilesAreNamed) {
  const std::string k = "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 300., 0., 160., 0., 300., 120., 0., 0., 1. ]\n";
  const std::string d = "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n";
  EXPECT_EQ(camera_error("image_width: 320\nimage_height: 240\n" + k + d), "");
  EXPECT_THAT(camera_error("image_height: 240\n" + k + d), HasSubstr("'image_width': missing"));
  EXPECT_THAT(camera_error("image_width: wide\nimage_height: 240\n" + k + d), HasSubstr("expected an integer"));
  EXPECT_THAT(camera_error("image_width: 320\nimage_height: 240\n" + d), HasSubstr("'camera_matrix': missing"));
  EXPECT_THAT(camera_error("image_width: 320\nimage_height: 240\ncamera_matrix: !!opencv-matrix\n   data: [1, 2]\n" + d),
              HasSubstr("expected 9 to 9 numbers"));
  EXPECT_THAT(camera_error("image_width: 320\nimage_height: 240\n" + k), HasSubstr("'distortion_coefficients'"));
  EXPECT_THROW(common::load_camera_model("/no/cam.yaml"), common::ConfigError);
}

std::string layout_error(const std::string& text) {
  const std::string path = std::string(ALIGHT_TEST_OUTPUT_DIR) + "/bad_layout.yaml";
  std::ofstream(path) << text;
  try {
    common::load_marker_layout(path);
  } catch (const common::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(MarkerLayoutFile, ShippedLayoutIsThePapersAndErrorsAreNamed) {
  const auto l = common::load_marker_layout(std::string(ALIGHT_CONFIG_DIR) + "/marker_earuco.yaml");
  ASSERT_EQ(l.markers.size(), 2u);
  EXPECT_EQ(l.markers[0].id, 190);
  EXPECT_EQ(l.markers[1].side_m, 0.05);
  EXPECT_EQ(l.dictionary_id(), 3);  // cv::aruco::DICT_4X4_1000
  EXPECT_NEAR(l.plate_half_width_m(), 0.285 / 2 + 0.285 / 6, 1e-12);
  EXPECT_THAT(layout_error("markers: []\n"), HasSubstr("'markers'"));
  EXPECT_THAT(layout_error("dictionary: DICT_9X9_1\nmarkers:\n  - {id: 1, side_m: 0.1}\n"), HasSubstr("'dictionary'"));
  EXPECT_THAT(layout_error("markers:\n  - {id: 1, side_m: 0.1}\n  - {id: 1, side_m: 0.2}\n"), HasSubstr("appears twice"));
  EXPECT_THAT(layout_error("markers:\n  - {id: 1000, side_m: 0.1}\n"), HasSubstr("'markers[0].id'"));
  EXPECT_THAT(layout_error("markers:\n  - {id: 1, side_m: -1}\n"), HasSubstr("'markers[0].side_m'"));
  EXPECT_THAT(layout_error("markers:\n  - {id: 1, side_m: 0.1, centre: [0, 0]}\n"), HasSubstr("unknown key"));
  EXPECT_THAT(layout_error("quiet_zone_cells: 0.5\nmarkers:\n  - {id: 1, side_m: 0.1}\n"), HasSubstr("white margin"));
  EXPECT_THAT(layout_error("markers:\n  - {id: 1, side_m: 0.1, center_m: [0]}\n"), HasSubstr("'markers[0].center_m'"));
}

}  // namespace
}  // namespace alight::ground_station::vision

namespace alight::ground_station::vision {
namespace {

TEST(TargetInWorld, ChainsDronePoseCameraMountAndPnP) {
  // Drone at (1, 2, -1.5) (1.5 m up), yawed 30 degrees, camera looking down with the image top
  // towards the nose; the target 0.3 m ahead of the drone on the floor plate, turned 50 degrees.
  common::CameraExtrinsics cam;
  cam.q_body_cam = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  cam.t_body_cam = Eigen::Vector3d(0.05, 0, 0.02);
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  T_world_body.linear() = common::from_yaw(M_PI / 6).toRotationMatrix();
  T_world_body.translation() = Eigen::Vector3d(1, 2, -1.5);
  Eigen::Isometry3d T_world_target = Eigen::Isometry3d::Identity();
  // A level target faces up (its z is world -z): x along heading 50 degrees, y to its left.
  const double psi = 50 * M_PI / 180;
  T_world_target.linear().col(0) = Eigen::Vector3d(std::cos(psi), std::sin(psi), 0);
  T_world_target.linear().col(2) = Eigen::Vector3d(0, 0, -1);
  T_world_target.linear().col(1) = T_world_target.linear().col(2).cross(T_world_target.linear().col(0));
  T_world_target.translation() = Eigen::Vector3d(1.3, 2.1, -0.2);
  Eigen::Isometry3d T_body_cam = Eigen::Isometry3d::Identity();
  T_body_cam.linear() = cam.q_body_cam.toRotationMatrix();
  T_body_cam.translation() = cam.t_body_cam;
  const Eigen::Isometry3d T_cam_target = (T_world_body * T_body_cam).inverse() * T_world_target;
  const auto m = target_in_world(T_world_body, cam, T_cam_target);
  EXPECT_LT((m.p_world - T_world_target.translation()).norm(), 1e-12);
  EXPECT_NEAR(m.heading_rad, psi, 1e-12);
  // The level prior: the plate's up in the camera frame is its z there.
  EXPECT_LT((level_up_in_camera(Eigen::Quaterniond(T_world_body.linear()), cam) - T_cam_target.linear().col(2)).norm(), 1e-12);
}

TEST(CameraConfigSection, DefaultsAndBadValues) {
  auto ok = common::Config::from_string("", "t.yaml");
  const auto c = ok.get(common::camera_param_table());
  const auto e = common::extrinsics(c);
  // Default mounting: image x (right) is the body's right, image y (down) the body's back.
  EXPECT_LT((e.q_body_cam * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_LT((e.q_body_cam * Eigen::Vector3d::UnitY() + Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_EQ(common::config_path("x.yaml"), std::string(ALIGHT_CONFIG_DIR) + "/x.yaml");
  EXPECT_EQ(common::config_path("/abs/x.yaml"), "/abs/x.yaml");
  auto bad = common::Config::from_string("camera:\n  q_body_cam: [1, 0, 0, 0.5]\n", "t.yaml");
  EXPECT_THROW(bad.get(common::camera_param_table()), common::ConfigError);
  auto bad2 = common::Config::from_string("camera:\n  t_body_cam: [0, 0]\n", "t.yaml");
  EXPECT_THROW(bad2.get(common::camera_param_table()), common::ConfigError);
}

}  // namespace
}  // namespace alight::ground_station::vision
