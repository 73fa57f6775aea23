#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/pose_track.hpp"
#include "ground_station/estimation/target_filter.hpp"
#include "protocol/log/flight_log.hpp"

// Offline filter work on recorded flights (the paper tuned its filter by replaying recordings
// "by trial and error"; this does it by search): the target's mocap truth on the mocap server's
// timeline, the per-frame sequence the filter sees, its prediction error, and the search.
namespace alight::ground_station::tuning {

// The target's truth, linear between samples; nullopt outside the samples or across a gap of
// more than 0.1 s.
class MocapTruth {
 public:
  void add(int64_t t_ns, const Eigen::Vector3d& p) { track_.add(t_ns, p); }
  void sort() { track_.sort(); }
  std::optional<Eigen::Vector3d> at(int64_t t_ns) const { return track_.position_at(t_ns); }
  bool empty() const { return track_.empty(); }

 private:
  common::PoseTrack track_;
};

// One frame as the filter sees it, with where it sits on the truth's timeline.
struct FrameSample {
  int64_t capture_time_ns = 0;
  std::optional<estimation::Vector4d> measurement;  // the live answer's, when it detected
  std::optional<int64_t> truth_time_ns;             // the mocap server time the frame shows
  bool judged = false;  // the drone flew on the prediction then (its telemetry), after a detection
};

// One drone session of one log.
struct Sequence {
  uint32_t session = 0;
  std::string name;  // "FILE session N"
  std::vector<FrameSample> frames;
  const MocapTruth* truth = nullptr;
};

// The sequences of a ground-station log, built from its records one at a time as a
// protocol::log::Reader gives them: each session's camera frames in arrival order (the k-th
// frame received from a session is its sequence's frames[k]) with the measurements of the
// live answers. No pixels are kept. `truth` must outlive the sequences.
class SequenceBuilder {
 public:
  explicit SequenceBuilder(MocapTruth& truth) : truth_(truth) {}
  void add(const protocol::log::Record& r);
  std::vector<Sequence> finish(const std::string& name);

 private:
  MocapTruth& truth_;
  std::map<uint32_t, Sequence> by_session_;
  std::map<uint32_t, std::string> phase_;
  std::map<std::pair<uint32_t, std::pair<int64_t, uint32_t>>, size_t> index_;  // (session, frame) -> sample
  std::optional<int64_t> last_target_ns_;
};

struct ErrorStats {
  size_t n = 0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Vector2d rms = Eigen::Vector2d::Zero();
  double rms_horizontal = 0;  // sqrt(mean(ex^2 + ey^2))
};

// Runs a fresh filter over each sequence and scores its N-step prediction against the truth at
// the judged frames; `select(seq_index, frame_time)` picks which of them count (training or
// held out).
using FrameFilter = std::function<bool(size_t sequence, int64_t capture_time_ns)>;
ErrorStats prediction_error(const estimation::FilterParams& p, const std::vector<Sequence>& seqs,
                            const FrameFilter& select);

struct Dimension {
  std::string name;  // Q_p, Q_v, Q_psi, Q_omega, R_p, R_psi, P0 (log-uniform), N (integer), missed
  double lo = 0, hi = 0;
  std::vector<std::string> choices;  // for missed
};

// "Q_p=1e-12:1e-2,Q_v=1e-10:1e-1,R_p=1e-5:1,P0=1e-3:1e3,N=1:10,missed=hold_last|predict_only".
// Throws std::invalid_argument naming the bad part.
std::vector<Dimension> parse_space(const std::string& spec);
inline constexpr const char* kDefaultSpace =
    "Q_p=1e-12:1e-2,Q_v=1e-10:1e-1,R_p=1e-5:1,P0=1e-3:1e3,N=1:10,missed=hold_last|predict_only";

struct TuningResult {
  estimation::FilterParams best;
  ErrorStats train_before, train_after, held_before, held_after;
  size_t evaluations = 0;
  std::string held_out;  // what was held out, in words
};

struct TuningOptions {
  std::vector<Dimension> space;
  double holdout = 0.3;  // fraction held out: whole sequences when there are several, else the end of the one
  int max_evals = 400;   // per discrete combination
  int jobs = 0;          // 0: every core
};

// Derivative-free search (NLopt's Subplex, bounded, in log space) of the continuous dimensions
// from `start`, once per combination of the discrete ones, the combinations spread over `jobs`
// threads; the best on the training part wins.
TuningResult tune(const estimation::FilterParams& start, const std::vector<Sequence>& seqs, const TuningOptions& o);

// A filter preset file, every key of section `kf`, with a comment line on top.
std::string preset_yaml(const estimation::FilterParams& p, const std::string& comment);

}  // namespace alight::ground_station::tuning
