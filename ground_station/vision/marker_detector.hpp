#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "common/camera_model.hpp"
#include "common/marker_layout.hpp"
#include "ground_station/vision/marker_reader.hpp"

namespace alight::ground_station::vision {

enum class CornerRefinement {
  kNone,       // the contour's corners, about half a pixel inside the true edge
  kSubpix,     // cv::cornerSubPix, its half-window scaled to the marker's cell
  kEdgeLines,  // sub-pixel edge points along each side, a line fitted per side, intersected
};

struct DetectorParams {
  CornerRefinement refinement = CornerRefinement::kEdgeLines;
  // kSubpix: OpenCV's own SUBPIX refinement has a fixed 5 px window, poor on small markers.
  double subpix_window_cells = 0.6;
  int subpix_min_px = 1;
  int subpix_max_px = 5;
  double min_side_px = 10;  // smaller candidates are rejected: a tiny 979 can decode as 190
  // A marker with a corner closer to the image border than this, or whose black border runs
  // into the image border, is cut by it, and its corners are wrong: rejected.
  double border_margin_px = 2;
  // Search first in a region around where the target was (or is predicted), then the whole
  // frame if that fails.
  bool use_roi = true;
  // Adaptive-threshold windows (px) of a whole-frame search, one pass each, in this order:
  // OpenCV's default is 3, 13 and 23 in one call. Measured on the eArUco (1 px blur): 7 alone
  // finds the inner marker more often than all three (100% against 92% at 0.8 m) in half the
  // time; 3 keeps small sharp markers, and traces a large marker's outline closest to its edge
  // (10 traces it up to 5 px inside), 17 the outer when it fills the frame. With
  // stop_when_all_found, the passes stop once every layout marker that can be accepted has
  // been read: those not read are placed through the layout from the largest one read, and
  // one placed below min_side_px or past the image border cannot be; the passes after the
  // first look only around where the rest are placed.
  std::vector<int> threshold_windows = {3, 10, 17};
  bool stop_when_all_found = true;
  int roi_threshold_window = 7;  // one pass in a tracked region
  // Where the image's noise is at least search_blur_min_noise grey levels, the candidates are
  // searched for (threshold, contours) in the image smoothed by a 3x3 Gaussian of
  // search_blur_sigma_px; their bits are read and their corners refined in the image itself.
  // Such noise, near OpenCV's threshold constant (7), breaks the thresholded image into
  // thousands of specks, each traced as a contour: at noise 8 that is 5 ms a frame, nine tenths
  // of the detector's time. Below it the specks are few, and smoothing would only cost the
  // smallest markers their outline.
  double search_blur_min_noise = 5.0;
  double search_blur_sigma_px = 1.0;
  // The threshold windows of the search of the image itself where the smoothed image's found
  // nothing (OpenCV's default 13 and 23; 3 and 7 find only specks in such noise), and the
  // side under which the largest marker may need it. Smoothing cost markers of 22-31 px their
  // outline (outer marker 3-4 m away), none of 37 px or more (2.5 m and nearer); the search
  // costs some 3 ms a frame at noise 8, paid only where the marker may be that small.
  std::vector<int> unsmoothed_windows = {13, 23};
  double unsmoothed_below_side_px = 36;
  double roi_margin = 0.6;  // added on each side, as a fraction of the region's size
  int roi_min_px = 48;
  // Tracking: given the previous frame's detections, each of its markers is first looked for
  // where its corners' last motion takes them: its edges refined from there (from up to
  // track_reach_cells of a cell away, within which no other edge runs parallel to a side), its
  // id read again, the border rules applied. When every one is found so, nothing is searched;
  // one lost while another is found is searched for in its own neighbourhood (unless its
  // motion takes it past the image border: it is cut there, and rejected). When none is
  // found, and at every search_every-th frame in any case (for markers that came into view),
  // the region and then the whole frame are searched as without tracking; when every one was
  // leaving the view, not until the next frame, which has none to track.
  bool track = true;
  double track_reach_cells = 0.45;
  int search_every = 8;
};

struct DetectedMarker {
  int id = 0;
  size_t layout_index = 0;
  std::array<cv::Point2f, 4> corners;  // image pixels (distorted), OpenCV's corner order
  double side_px = 0;                  // mean edge length
  // The corners are where the sides' refined edges meet (kEdgeLines; cornerSubPix's for
  // kSubpix); false: the contour's, a pixel or more off.
  bool refined = false;
  // How far each corner moved since the frame before (px), where that frame had this id too:
  // tracking looks for the marker there again in the next frame.
  std::array<cv::Point2f, 4> motion{};
};

struct Detections {
  std::vector<DetectedMarker> markers;  // at most one per layout marker
  uint32_t ignored_ids = 0;             // ids that are not in the layout
  uint32_t rejected_small = 0;
  uint32_t rejected_at_border = 0;
  uint32_t rejected_inconsistent = 0;   // a second copy of an id, or a nested marker outside its parent
  bool used_roi = false;
  bool fell_back = false;               // the ROI search failed and the whole frame was searched
  int threshold_passes = 0;             // adaptive-threshold passes the search took
  bool tracked = false;                 // markers found where they were; no search but near a lost one
  int frames_since_search = 0;          // consecutive tracked frames before this one's
  // The region the target occupied (for the next frame's ROI), empty when nothing was found.
  cv::Rect region;
};

// Finds the layout's markers in a GRAY8 image: OpenCV's ArUco detector, then only the
// configured ids, geometric consistency, and scaled sub-pixel refinement. No I/O, no state
// but the ArUco objects (so detect() is not thread-safe; use one detector per thread).
// The least side (px) a marker of side_m can have in an image of `camera` taken from
// altitude_m above the floor: at most that far away straight below; toward the image's corner
// the distance grows and the square foreshortens, by up to some 0.7 within a 64 degree field.
double smallest_side_px(const common::CameraModel& camera, double side_m, double altitude_m);

class MarkerDetector {
 public:
  MarkerDetector(const common::MarkerLayout& layout, DetectorParams params = {});

  // roi_hint: where to look first (image pixels), e.g. the last detection's region. previous:
  // the last frame's detections, to track (see DetectorParams::track). largest_side_px: the
  // least side the layout's largest marker can have in this image (smallest_side_px), 0 when
  // not known.
  Detections detect(const cv::Mat& gray, const std::optional<cv::Rect>& roi_hint = std::nullopt,
                    const Detections* previous = nullptr, double largest_side_px = 0) const;

  const DetectorParams& params() const { return params_; }

 private:
  // tracked: one pass of the tracked region's window, never the unsmoothed search.
  void detect_in(const cv::Mat& gray, const cv::Rect& area, bool tracked, Detections& out,
                 double largest_side_px = 0) const;
  // One threshold pass's outlines (in the searched region, whose corner is `offset`) read in
  // `gray`: the layout's markers refined and added to `found`, the rest counted in `out`;
  // outlines already `seen` (read and rejected, or refined) skipped.
  void read_outlines(const cv::Mat& gray, const std::vector<std::vector<cv::Point2f>>& outlines,
                     const cv::Point& offset, std::vector<std::array<cv::Point2f, 4>>& seen,
                     std::vector<DetectedMarker>& found, Detections& out) const;
  // Where another pass may still find a layout marker missing from `found` (or found but not
  // refined): around its outline, placed through the layout from the largest one found, if
  // that is large enough and inside the image. The whole image when nothing was found; empty
  // when nothing more can be.
  cv::Rect still_to_find(const std::vector<DetectedMarker>& found, const cv::Size& size) const;
  // Whether a corner lies within margin_px of the image border.
  bool near_border(const DetectedMarker& m, const cv::Size& size, double margin_px) const;
  bool cut_by_border(const cv::Mat& gray, const DetectedMarker& m) const;
  // Whether m's corners are as good as they will get: refined, or no refinement configured.
  bool settled(const DetectedMarker& m) const;
  // The configured corner refinement; sets m.refined.
  void refine(const cv::Mat& gray, DetectedMarker& m) const;
  void refine_subpix(const cv::Mat& gray, DetectedMarker& m) const;
  // True when the refined corners were taken. reach_px: how far either side of each side to
  // look for its edge; 0 for the default, half a cell within [1.5, 4] px.
  bool refine_edges(const cv::Mat& gray, DetectedMarker& m, float reach_px = 0) const;
  Detections search_or_track(const cv::Mat& gray, const std::optional<cv::Rect>& roi_hint,
                             const Detections* previous, double largest_side_px) const;
  // Each marker's motion since `previous`, where that had its id.
  static void note_motion(const Detections* previous, Detections& out);
  // Tracking: one marker found again from where it was (true), or not.
  bool follow(const cv::Mat& gray, DetectedMarker& m) const;
  std::optional<Detections> track(const cv::Mat& gray, const Detections& previous) const;
  // A searched region around `r`: grown by roi_margin, at least roi_min_px, inside the image.
  cv::Rect around(const cv::Rect& r, const cv::Size& size) const;
  // Whether a marker found in `roi` runs into its edge (and may be cut by it).
  static bool touches_edge(const DetectedMarker& m, const cv::Rect& roi);
  // A search's markers that the border cuts rejected, and the region the rest take.
  void finish(const cv::Mat& gray, Detections& out) const;

  common::MarkerLayout layout_;
  DetectorParams params_;
  cv::Ptr<cv::aruco::Dictionary> dictionary_;
  cv::Ptr<cv::aruco::DetectorParameters> aruco_;
  std::shared_ptr<const MarkerCodes> codes_;  // shared by copies: built once, never changed
  // Kept to reuse their memory: the searched region smoothed, a candidate warped to cells.
  mutable cv::Mat smoothed_, cell_scratch_;
};

}  // namespace alight::ground_station::vision
