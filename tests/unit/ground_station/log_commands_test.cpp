// `ground_station log export`: what a lab's log turns into, read back as a CSV reader would.
#include "ground_station/log_commands.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "../python_reads.hpp"
#include "protocol/log/flight_log.hpp"

namespace alight::ground_station {
namespace {

namespace lg = protocol::log;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream s(line);
  for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
  return cells;
}

// A mocap server stamps in Unix seconds (1.8e9 in 2026): the export keeps every microsecond of
// it, where 9 significant digits would have left 10-second steps.
TEST(LogExport, MocapServerTimesAreWrittenExactly) {
  const auto dir = std::filesystem::path(ALIGHT_TEST_OUTPUT_DIR) / "log_export_times";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "flight.alog").string();
  const double server_s[] = {1797182180.123456, 1797182180.131789, 1797182189.999999};
  {
    lg::Writer w;
    lg::Header header;
    header.program = "log_commands_test";
    ASSERT_EQ(w.open(file, header), "");
    for (size_t i = 0; i < std::size(server_s); ++i) {
      lg::MocapRecord m;
      m.time_ns = 1797182180123456789 + static_cast<int64_t>(i);
      m.body = "target";
      m.server_time_s = server_s[i];
      w.append(m);
    }
    w.close();
  }
  ASSERT_EQ(run_log_export({file, (dir / "csv").string()}), 0);
  std::ifstream csv(dir / "csv" / "mocap.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  const auto header = split(line);
  ASSERT_EQ(header.back(), "server_time_s");
  ASSERT_EQ(header.front(), "time_ns");
  for (size_t i = 0; i < std::size(server_s); ++i) {
    ASSERT_TRUE(std::getline(csv, line)) << i;
    const auto cells = split(line);
    ASSERT_EQ(cells.size(), header.size()) << line;
    EXPECT_EQ(cells.front(), std::to_string(1797182180123456789 + static_cast<int64_t>(i)));
    EXPECT_NEAR(std::stod(cells.back()), server_s[i], 1e-6) << cells.back();
  }
}

// A log's text (mocap body names, event texts) with commas, quotes, backslashes, line breaks
// and control characters in it, exported and read back by Python's csv module: byte for byte.
TEST(LogExport, HostileTextReadsBackInPythonsCsvModule) {
  const auto dir = std::filesystem::path(ALIGHT_TEST_OUTPUT_DIR) / "log_export_text";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "flight.alog").string();
  const std::vector<std::string> texts = {"plain",       "tar,get",      "say \"hi\"",
                                          "back\\slash", "two\r\nlines", "bell\x07 escape\x1b[2J",
                                          "\""};
  {
    lg::Writer w;
    lg::Header header;
    header.program = "log_commands_test";
    ASSERT_EQ(w.open(file, header), "");
    for (size_t i = 0; i < texts.size(); ++i) {
      lg::MocapRecord m;
      m.time_ns = static_cast<int64_t>(i);
      m.body = texts[i];
      w.append(m);
      lg::EventRecord e;
      e.time_ns = static_cast<int64_t>(i);
      e.text = texts[i];
      w.append(e);
    }
    w.close();
  }
  ASSERT_EQ(run_log_export({file, (dir / "csv").string()}), 0);
  std::string want;
  for (const auto& t : texts) want += testing::hex(t) + "\n";
  const auto column = [&](const std::string& csv, const std::string& name) {
    return testing::python_reads(
        "import csv, sys\n"
        "for row in csv.DictReader(open(sys.argv[1], newline='')):\n"
        "  print(row['" +
            name + "'].encode().hex())\n",
        (dir / "csv" / csv).string());
  };
  EXPECT_EQ(column("mocap.csv", "body"), want);
  EXPECT_EQ(column("events.csv", "text"), want);
}

}  // namespace
}  // namespace alight::ground_station
