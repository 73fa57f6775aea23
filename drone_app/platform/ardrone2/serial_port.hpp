#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

// A raw 8N1 serial port (termios), the navboard's and the motors' link. Errors come back as
// text naming the device, for the start-up checks to print.
namespace alight::drone_app::ardrone2 {

class SerialPort {
 public:
  SerialPort() = default;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  ~SerialPort();

  // Empty on success, else why not (no such device, unsupported baud rate, not a tty).
  std::string open(const std::string& path, int baud);
  void close();
  bool is_open() const { return fd_ >= 0; }

  // Whatever arrives within timeout_ms: the byte count, 0 on a timeout, -1 on an error.
  long read_some(std::span<uint8_t> buf, int timeout_ms);
  // Exactly n bytes within timeout_ms in all, or false.
  bool read_exact(std::span<uint8_t> buf, int timeout_ms);
  // The bytes, each write of them given 20 ms for the port to take more. True when all went.
  // Bytes are messages on these lines (a 5-byte speed frame): one that went out in part has
  // its tail kept, and written first, before the next bytes are, so that the line never
  // carries a message cut short with the next one's bytes after it. False then, and false
  // while that tail cannot go (the next bytes are not started).
  bool write_all(std::span<const uint8_t> bytes);
  // Bytes of a message written in part, still to go.
  size_t unsent() const { return unsent_.size(); }
  void drain_input();
  const std::string& path() const { return path_; }

 private:
  // How many of the bytes the port took, within 20 ms of the last it took.
  size_t write_some(std::span<const uint8_t> bytes);

  int fd_ = -1;
  std::string path_;
  std::vector<uint8_t> unsent_;
};

}  // namespace alight::drone_app::ardrone2
