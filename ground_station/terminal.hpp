#pragma once

#include <spdlog/sinks/base_sink.h>
#include <termios.h>

#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace alight::ground_station {

// The terminal serve reads the operator's keys from: each key as it is pressed, not echoed.
// Ctrl-C still raises SIGINT; Ctrl-Z does nothing. The terminal's settings come back when this
// goes.
class KeyTerminal {
 public:
  // Null when fd is not a terminal, or is one whose foreground is another process group.
  static std::unique_ptr<KeyTerminal> open(int fd);
  ~KeyTerminal();
  KeyTerminal(const KeyTerminal&) = delete;
  KeyTerminal& operator=(const KeyTerminal&) = delete;
  int fd() const { return fd_; }

 private:
  KeyTerminal(int fd, const termios& saved) : fd_(fd), saved_(saved) {}
  int fd_;
  termios saved_;  // the settings before
};

// A spdlog sink that keeps a block of status lines at the bottom of a terminal, below the
// scrolling log: each log line erases the block, is written above it by the wrapped sink, and
// the block is drawn again. Lines are cut to the terminal's width so that none wraps (the
// erase counts lines). The last line is shown in reverse video (the legend). Log lines that
// begin with `shown_prefix` are what the block already shows: they are left to the logger's
// other sinks (the log file) and not written above it.
class StatusArea final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  StatusArea(spdlog::sink_ptr inner, std::FILE* out, std::string shown_prefix = "");
  void set_lines(std::vector<std::string> lines);
  // Erases the block for good (at exit, so the shell's prompt follows the log).
  void clear();

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override;
  void flush_() override;
  void set_pattern_(const std::string& pattern) override;
  void set_formatter_(std::unique_ptr<spdlog::formatter> formatter) override;

 private:
  void erase();
  void draw();

  spdlog::sink_ptr inner_;
  std::FILE* out_;
  std::string shown_prefix_;
  std::vector<std::string> lines_;
  int drawn_ = 0;
};

// Puts a StatusArea in front of the default logger's terminal sink (the first; setup_logging's)
// and returns it.
std::shared_ptr<StatusArea> install_status_area(std::FILE* out, const std::string& shown_prefix);

}  // namespace alight::ground_station
