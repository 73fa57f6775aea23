#include "ground_station/terminal.hpp"

#include <spdlog/spdlog.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <string_view>

namespace alight::ground_station {

std::unique_ptr<KeyTerminal> KeyTerminal::open(int fd) {
  termios before{};
  if (!::isatty(fd) || ::tcgetattr(fd, &before) != 0) return nullptr;
  // Started in the background (`ground_station &`): changing the terminal or reading it would
  // stop the whole server with SIGTTOU or SIGTTIN. No keys then.
  if (const pid_t foreground = ::tcgetpgrp(fd); foreground >= 0 && foreground != ::getpgrp()) return nullptr;
  termios raw = before;
  raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
  raw.c_cc[VMIN] = 1;
  raw.c_cc[VTIME] = 0;
  // A server suspended by a stray Ctrl-Z is a link lost for every drone in the air.
  raw.c_cc[VSUSP] = _POSIX_VDISABLE;
  if (::tcsetattr(fd, TCSANOW, &raw) != 0) return nullptr;
  return std::unique_ptr<KeyTerminal>(new KeyTerminal(fd, before));
}

KeyTerminal::~KeyTerminal() { ::tcsetattr(fd_, TCSANOW, &saved_); }

StatusArea::StatusArea(spdlog::sink_ptr inner, std::FILE* out, std::string shown_prefix)
    : inner_(std::move(inner)), out_(out), shown_prefix_(std::move(shown_prefix)) {}

void StatusArea::set_lines(std::vector<std::string> lines) {
  std::lock_guard lock(mutex_);
  if (lines == lines_) return;  // ten refreshes a second would otherwise repaint an unchanged block
  erase();
  lines_ = std::move(lines);
  draw();
}

void StatusArea::clear() {
  std::lock_guard lock(mutex_);
  erase();
  lines_.clear();
}

void StatusArea::sink_it_(const spdlog::details::log_msg& msg) {
  if (!shown_prefix_.empty() && std::string_view(msg.payload.data(), msg.payload.size()).starts_with(shown_prefix_)) return;
  erase();
  inner_->log(msg);
  draw();
}

void StatusArea::flush_() {
  inner_->flush();
  std::fflush(out_);
}

void StatusArea::set_pattern_(const std::string& pattern) { inner_->set_pattern(pattern); }

void StatusArea::set_formatter_(std::unique_ptr<spdlog::formatter> formatter) { inner_->set_formatter(std::move(formatter)); }

void StatusArea::erase() {
  if (drawn_ == 0) return;
  // Up to the block's first line, then clear to the end of the screen.
  std::fprintf(out_, "\033[%dA\r\033[J", drawn_);
  drawn_ = 0;
}

void StatusArea::draw() {
  winsize ws{};
  const size_t width = ::ioctl(::fileno(out_), TIOCGWINSZ, &ws) == 0 && ws.ws_col > 1 ? ws.ws_col - 1 : 119;
  for (size_t i = 0; i < lines_.size(); ++i) {
    const std::string text = lines_[i].substr(0, width);
    const bool legend = i + 1 == lines_.size();
    std::fprintf(out_, "%s%s%s\n", legend ? "\033[7m" : "", text.c_str(), legend ? "\033[0m" : "");
  }
  drawn_ = static_cast<int>(lines_.size());
  std::fflush(out_);
}

std::shared_ptr<StatusArea> install_status_area(std::FILE* out, const std::string& shown_prefix) {
  auto& sinks = spdlog::default_logger()->sinks();
  auto area = std::make_shared<StatusArea>(sinks.front(), out, shown_prefix);
  sinks.front() = area;
  return area;
}

}  // namespace alight::ground_station
