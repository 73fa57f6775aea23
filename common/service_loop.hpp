#pragma once

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <functional>

namespace alight::common {

// The tail of every alight program's main: runs io until SIGINT or SIGTERM, calling `status`
// every `status_period` (none when it is empty) and `on_stop` when the signal comes, before io
// is stopped.
void run_until_signal(boost::asio::io_context& io, std::chrono::milliseconds status_period,
                      const std::function<void()>& status, const std::function<void()>& on_stop);

}  // namespace alight::common
