#include "protocol/log/flight_log.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "protocol/crc32c.hpp"
#include "protocol/frame.hpp"
#include "protocol/wire.hpp"

namespace alight::protocol::log {
namespace {

std::vector<Record> sample_records() {
  std::vector<Record> r;
  Header h;
  h.program = "ground_station 0.1.0";
  h.clock = "steady";
  h.clock_at_start_ns = 123;
  h.unix_at_start_ns = 1'700'000'000'000'000'000;
  h.config = std::string(3000, 'k') + "\nlink:\n  port: 5760\n";  // longer than a u8 string
  r.push_back(h);
  ImageFrame f;
  f.capture_time_ns = 1000;
  f.frame_seq = 7;
  f.width = 4;
  f.height = 2;
  f.format = PixelFormat::kGray8;
  f.pixels = {1, 2, 3, 4, 5, 6, 7, 8};
  r.push_back(MessageRecord{2000, Direction::kReceived, 3, f});
  TargetState t;
  t.capture_time_ns = 1000;
  t.frame_seq = 7;
  t.detected = true;
  r.push_back(MessageRecord{2500, Direction::kSent, 3, t});
  MocapRecord m;
  m.time_ns = 2600;
  m.body = "ugv";
  m.p_world = {0.5, -0.25, -0.2};
  m.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  m.v_world = {0.15, 0, 0};
  m.velocity_valid = true;
  m.server_time_s = 12.5;
  r.push_back(m);
  r.push_back(EventRecord{2700, "session 3 connected: drone 'ardrone2-01'"});
  for (int i = 0; i < 5; ++i) r.push_back(EventRecord{3000 + i, "event " + std::to_string(i)});
  return r;
}

std::vector<uint8_t> encode_all(const std::vector<Record>& rs, std::vector<size_t>& ends) {
  std::vector<uint8_t> out;
  uint32_t seq = 0;
  for (const auto& r : rs) {
    encode_record(r, seq++, out);
    ends.push_back(out.size());
  }
  return out;
}

TEST(FlightLog, EveryRecordKindRoundTrips) {
  const auto rs = sample_records();
  std::vector<size_t> ends;
  const auto bytes = encode_all(rs, ends);
  std::vector<Record> back;
  ReadStats st;
  read_log_bytes(bytes, back, st);
  ASSERT_EQ(back.size(), rs.size());
  EXPECT_TRUE(st.warnings.empty());
  EXPECT_EQ(std::get<Header>(back[0]), std::get<Header>(rs[0]));
  const auto& img = std::get<MessageRecord>(back[1]);
  EXPECT_EQ(img.time_ns, 2000);
  EXPECT_EQ(img.session, 3u);
  EXPECT_EQ(img.direction, Direction::kReceived);
  EXPECT_EQ(std::get<ImageFrame>(img.message), std::get<ImageFrame>(std::get<MessageRecord>(rs[1]).message));
  EXPECT_EQ(std::get<MessageRecord>(back[2]).direction, Direction::kSent);
  const auto& m = std::get<MocapRecord>(back[3]);
  EXPECT_EQ(m.body, "ugv");
  EXPECT_EQ(m.p_world, std::get<MocapRecord>(rs[3]).p_world);
  EXPECT_TRUE(m.q_world_body.isApprox(std::get<MocapRecord>(rs[3]).q_world_body, 0));
  EXPECT_TRUE(m.velocity_valid);
  EXPECT_EQ(std::get<EventRecord>(back[4]).text, "session 3 connected: drone 'ardrone2-01'");
}

TEST(FlightLog, ALogCutAtAnyByteReadsItsWholeRecords) {
  const auto rs = sample_records();
  std::vector<size_t> ends;
  const auto bytes = encode_all(rs, ends);
  for (size_t cut = 0; cut <= bytes.size(); ++cut) {
    size_t whole = 0;
    while (whole < ends.size() && ends[whole] <= cut) ++whole;
    std::vector<Record> back;
    ReadStats st;
    read_log_bytes(std::span(bytes).first(cut), back, st);
    ASSERT_EQ(back.size(), whole) << "cut at byte " << cut;
    EXPECT_EQ(st.corrupt, 0u) << "cut at byte " << cut;
    const bool mid_record = whole < ends.size() && cut > (whole == 0 ? 0 : ends[whole - 1]);
    EXPECT_EQ(st.truncated_bytes > 0 || st.garbage_bytes > 0, mid_record) << "cut at byte " << cut;
  }
}

TEST(FlightLog, ACorruptRecordIsSkippedAndTheRestRead) {
  const auto rs = sample_records();
  std::vector<size_t> ends;
  auto bytes = encode_all(rs, ends);
  // One flipped bit inside each record in turn: that record alone is lost.
  for (size_t k = 0; k < rs.size(); ++k) {
    auto damaged = bytes;
    const size_t start = k == 0 ? 0 : ends[k - 1];
    damaged[start + (ends[k] - start) / 2] ^= 0x10;
    std::vector<Record> back;
    ReadStats st;
    read_log_bytes(damaged, back, st);
    EXPECT_EQ(back.size(), rs.size() - 1) << "record " << k;
    EXPECT_EQ(st.corrupt, 1u) << "record " << k;
    EXPECT_FALSE(st.warnings.empty());
  }
  // A crash mid-record, then the process appended again: the cut record is lost, not the rest.
  std::vector<uint8_t> spliced(bytes.begin(), bytes.begin() + static_cast<long>(ends[2] - 7));
  spliced.insert(spliced.end(), bytes.begin() + static_cast<long>(ends[2]), bytes.end());
  std::vector<Record> back;
  ReadStats st;
  read_log_bytes(spliced, back, st);
  EXPECT_EQ(back.size(), rs.size() - 1);
}

// A log recorded in protocol version 1: its records' frames say version 1, and its images end
// at their pixels (no platform pose). It reads whole, each image without the platform's pose.
TEST(FlightLog, ALogOfProtocolVersion1ReadsItsImagesWithoutThePlatformsPose) {
  const auto rs = sample_records();
  std::vector<uint8_t> bytes;
  uint32_t seq = 0;
  for (const auto& r : rs) {
    std::vector<uint8_t> f;
    encode_record(r, seq++, f);
    // As version 1 wrote it: the platform's pose (flag, position, quaternion) cut from an
    // image's end, then the header's version, length and checks made again.
    std::vector<uint8_t> payload(f.begin() + kHeaderSize, f.end() - kCrcSize);
    const auto* m = std::get_if<MessageRecord>(&r);
    if (m && std::holds_alternative<ImageFrame>(m->message))
      payload.resize(payload.size() - (1 + 7 * 8));
    const size_t start = bytes.size();
    append_frame(f[3], load_u32(f.data() + 10), payload, bytes);
    bytes[start + 2] = 1;
    store_u16(bytes.data() + start + 14, header_check({bytes.data() + start, 14}));
    store_u32(bytes.data() + bytes.size() - kCrcSize,
              crc32c({bytes.data() + start, bytes.size() - start - kCrcSize}));
  }
  std::vector<Record> back;
  ReadStats st;
  read_log_bytes(bytes, back, st);
  EXPECT_EQ(st.corrupt, 0u);
  ASSERT_EQ(back.size(), rs.size());
  const auto& image = std::get<ImageFrame>(std::get<MessageRecord>(back[1]).message);
  EXPECT_EQ(image, std::get<ImageFrame>(std::get<MessageRecord>(rs[1]).message));
  EXPECT_FALSE(image.target_pose_valid);
  // The link's decoder refuses such frames: no peer of version 1 is spoken to.
  FrameDecoder link;
  EXPECT_EQ(link.feed(bytes).status, DecodeStatus::kInvalid);
}

TEST(FlightLog, UnknownRecordTypesAreCountedNotFatal) {
  std::vector<uint8_t> bytes;
  encode_record(sample_records()[0], 0, bytes);
  const std::vector<uint8_t> payload = {1, 2, 3};
  append_frame(0x55, 1, payload, bytes);
  encode_record(EventRecord{5, "after"}, 2, bytes);
  std::vector<Record> back;
  ReadStats st;
  read_log_bytes(bytes, back, st);
  EXPECT_EQ(back.size(), 2u);
  EXPECT_EQ(st.unknown, 1u);
}

TEST(FlightLog, WriterCreatesNeverOverwritesAndReadsBack) {
  const auto dir = std::filesystem::temp_directory_path() / ("alight_log_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "a.alog").string();
  std::filesystem::remove(path);
  const auto rs = sample_records();
  {
    Writer w;
    ASSERT_EQ(w.open(path, std::get<Header>(rs[0])), "");
    for (size_t i = 1; i < rs.size(); ++i) w.append(rs[i]);
    w.flush();
    EXPECT_EQ(w.records(), rs.size());
    Writer again;
    EXPECT_NE(again.open(path, Header{}).find("File exists"), std::string::npos);
  }
  std::string error;
  Reader reader;
  ASSERT_TRUE(reader.open(path, error)) << error;
  Record r;
  size_t n = 0;
  while (reader.next(r)) ++n;
  EXPECT_EQ(n, rs.size());
  EXPECT_EQ(reader.stats().records, rs.size());
  Reader nothing;
  EXPECT_FALSE(nothing.open((dir / "missing.alog").string(), error));
  EXPECT_NE(error.find("missing.alog"), std::string::npos);
  Writer nowhere;
  EXPECT_NE(nowhere.open((dir / "no/such/dir/x.alog").string(), Header{}), "");
  std::filesystem::remove_all(dir);
}

// A file read in chunks, its records crossing the chunks' edges, damage and all, reads as the
// same bytes in memory do.
TEST(FlightLog, AFileReadAsAStreamGivesWhatItsBytesGiveInMemory) {
  const auto dir = std::filesystem::temp_directory_path() / ("alight_log_stream_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "big.alog").string();
  std::vector<uint8_t> bytes;
  const auto rs = sample_records();
  uint32_t seq = 0;
  for (int i = 0; i < 3000; ++i) {
    for (const auto& r : rs) encode_record(r, seq++, bytes);
    if (i % 500 == 7) bytes[bytes.size() - 9] ^= 0x40;  // a damaged record now and then
  }
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(std::fwrite(bytes.data(), 1, bytes.size(), f), bytes.size());
  std::fclose(f);
  ASSERT_GT(bytes.size(), 2u * 256 * 1024);

  std::vector<Record> in_memory;
  ReadStats memory_stats;
  read_log_bytes(bytes, in_memory, memory_stats);
  Reader reader;
  std::string error;
  ASSERT_TRUE(reader.open(path, error)) << error;
  std::vector<uint8_t> a, b;
  size_t i = 0;
  Record r;
  while (reader.next(r)) {
    ASSERT_LT(i, in_memory.size());
    a.clear();
    b.clear();
    encode_record(r, 0, a);
    encode_record(in_memory[i++], 0, b);
    ASSERT_EQ(a, b) << "record " << i - 1;
  }
  EXPECT_EQ(i, in_memory.size());
  EXPECT_EQ(reader.stats().corrupt, memory_stats.corrupt);
  EXPECT_EQ(reader.stats().corrupt, 6u);
  EXPECT_EQ(reader.stats().warnings, memory_stats.warnings);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace alight::protocol::log
