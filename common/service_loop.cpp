#include "common/service_loop.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>

namespace alight::common {

void run_until_signal(boost::asio::io_context& io, std::chrono::milliseconds status_period,
                      const std::function<void()>& status, const std::function<void()>& on_stop) {
  boost::asio::steady_timer timer(io);
  std::function<void()> tick = [&] {
    timer.expires_after(status_period);
    timer.async_wait([&](const boost::system::error_code& ec) {
      if (ec) return;
      status();
      tick();
    });
  };
  if (status) tick();
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code& ec, int sig) {
    if (ec) return;
    spdlog::info("signal {}: stopping", sig);
    timer.cancel();
    if (on_stop) on_stop();
    io.stop();
  });
  io.run();
}

}  // namespace alight::common
