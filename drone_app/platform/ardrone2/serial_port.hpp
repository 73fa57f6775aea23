#pragma once

#include <cstdint>
#include <span>
#include <string>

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
  bool write_all(std::span<const uint8_t> bytes);
  void drain_input();
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

}  // namespace alight::drone_app::ardrone2
