#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

// The AR.Drone 2 navigation board's serial protocol (/dev/ttyO1, 460800 8N1): one-byte
// commands in, a 60-byte little-endian frame out at 200 Hz. Layout from the public
// reverse-engineering of the board (Perquin; Paparazzi's navdata driver), checked on hardware
// only by those sources: see docs/lab-guide.md, The AR.Drone 2.
namespace alight::drone_app::ardrone2 {

inline constexpr uint8_t kNavCmdStart = 0x01;
inline constexpr uint8_t kNavCmdStop = 0x02;
inline constexpr uint8_t kNavCmdReadCalibration = 0x17;

inline constexpr size_t kNavFrameSize = 60;
inline constexpr uint16_t kNavSizeWord = 0x3a;  // the first word: the frame's size minus 2, the sync

struct NavFrame {
  uint16_t seq = 0;
  std::array<uint16_t, 3> acc{};   // raw, 12-bit around 2048
  std::array<int16_t, 3> gyro{};   // raw, 16.4 LSB per deg/s
  uint16_t acc_temp = 0, gyro_temp = 0;
  uint16_t us_echo = 0;            // bit 15: a new echo; bits 0-14: its time
  uint16_t us_echo_start = 0, us_echo_end = 0, us_association_echo = 0, us_distance_echo = 0;
  uint16_t us_curve_time = 0, us_curve_value = 0, us_curve_ref = 0;
  uint16_t nb_echo = 0;
  uint32_t sum_echo = 0;
  int16_t gradient = 0;
  uint16_t flag_echo_ini = 0;
  int32_t pressure = 0;
  uint16_t pressure_temp = 0;
  std::array<int16_t, 3> mag{};
  uint16_t checksum = 0;
};

// The sum of the 16-bit words at offsets 2..56, truncated: what offset 58 must hold.
uint16_t nav_checksum(std::span<const uint8_t, kNavFrameSize> bytes);

// A whole frame, if its size word and checksum are right.
std::optional<NavFrame> decode_nav_frame(std::span<const uint8_t, kNavFrameSize> bytes);
// The frame's bytes with its checksum computed (the checksum field is ignored): for tests and
// for a bench replay of recorded navdata.
std::array<uint8_t, kNavFrameSize> encode_nav_frame(const NavFrame& f);

// Sonar height of a frame with a new echo: (us_echo & 0x7fff) * 0.034 / 100 m (the echo's
// time in the board's units, at the speed of sound); nullopt when no new echo came.
std::optional<double> sonar_height_m(uint16_t us_echo);

struct NavStreamStats {
  uint64_t frames = 0;
  uint64_t checksum_errors = 0;  // a frame-sized window with the sync word but a bad sum
  uint64_t bytes_skipped = 0;    // bytes dropped to find the next sync
};

// Frames out of the serial byte stream, whatever the reads' sizes: reads split a frame, or
// bring several. After a bad checksum it resynchronises one byte on, so a lost byte costs one
// frame, not all the ones after it.
class NavStream {
 public:
  // Appends bytes; returns the frames they completed, oldest first.
  void feed(std::span<const uint8_t> bytes, std::vector<NavFrame>& out);
  const NavStreamStats& stats() const { return stats_; }

 private:
  std::vector<uint8_t> buf_;
  NavStreamStats stats_;
};

}  // namespace alight::drone_app::ardrone2
