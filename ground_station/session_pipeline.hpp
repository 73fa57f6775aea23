#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "common/clock.hpp"
#include "ground_station/frame_handler.hpp"

namespace alight::ground_station {

// One drone's frames, handled on a worker thread of their own so that OpenCV and the filter
// never block the network thread. Newest frame wins: a frame that arrives while
// another waits replaces it, and each replaced frame is counted. The answer callback runs on
// the worker thread, with the frame it answers (its pose at capture); it is expected to post
// the answer to the network thread.
class SessionPipeline {
 public:
  using AnswerHandler = std::function<void(protocol::TargetState&&, const protocol::ImageFrame&)>;
  // Sees each frame after its answer has gone, with the handler that made it (for the video).
  using FrameObserver =
      std::function<void(const protocol::ImageFrame&, const FrameHandler&, const protocol::TargetState&)>;

  SessionPipeline(std::unique_ptr<FrameHandler> handler, const common::Clock& clock, AnswerHandler on_answer,
                  FrameObserver observer = {});
  ~SessionPipeline();
  SessionPipeline(const SessionPipeline&) = delete;
  SessionPipeline& operator=(const SessionPipeline&) = delete;

  // From the network thread: the frame as received.
  void submit(protocol::ImageFrame&& frame);

  uint64_t dropped() const { return dropped_; }
  uint64_t handled() const { return handled_; }
  // A copy of the handler's counters, taken under the handler's lock.
  FrameHandlerStats stats() const;

 private:
  void run();

  std::unique_ptr<FrameHandler> handler_;
  const common::Clock& clock_;
  AnswerHandler on_answer_;
  FrameObserver observer_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::optional<protocol::ImageFrame> waiting_;
  int64_t waiting_since_ns_ = 0;
  bool stop_ = false;
  std::atomic<uint64_t> dropped_{0};
  std::atomic<uint64_t> handled_{0};
  mutable std::mutex handler_mu_;
  std::thread worker_;
};

}  // namespace alight::ground_station
