#include "ground_station/session_pipeline.hpp"

namespace alight::ground_station {

SessionPipeline::SessionPipeline(std::unique_ptr<FrameHandler> handler, const common::Clock& clock, AnswerHandler on_answer,
                                 FrameObserver observer)
    : handler_(std::move(handler)),
      clock_(clock),
      on_answer_(std::move(on_answer)),
      observer_(std::move(observer)),
      worker_([this] { run(); }) {}

SessionPipeline::~SessionPipeline() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void SessionPipeline::submit(protocol::ImageFrame&& frame) {
  {
    std::lock_guard lock(mu_);
    if (waiting_) ++dropped_;
    waiting_ = std::move(frame);
    waiting_since_ns_ = clock_.now().count();
  }
  cv_.notify_one();
}

void SessionPipeline::run() {
  while (true) {
    protocol::ImageFrame frame;
    int64_t received_ns = 0;
    {
      std::unique_lock lock(mu_);
      cv_.wait(lock, [this] { return stop_ || waiting_; });
      if (stop_) return;
      frame = std::move(*waiting_);
      waiting_.reset();
      received_ns = waiting_since_ns_;
    }
    protocol::TargetState answer;
    {
      std::lock_guard lock(handler_mu_);
      answer = handler_->handle(frame);
    }
    // Frame received -> answer ready, queueing included.
    answer.total_ns = clock_.now().count() - received_ns;
    ++handled_;
    if (!observer_) {
      on_answer_(std::move(answer), frame);
      continue;
    }
    const protocol::TargetState copy = answer;
    on_answer_(std::move(answer), frame);
    std::lock_guard lock(handler_mu_);
    observer_(frame, *handler_, copy);
  }
}

FrameHandlerStats SessionPipeline::stats() const {
  std::lock_guard lock(handler_mu_);
  return handler_->stats();
}

}  // namespace alight::ground_station
