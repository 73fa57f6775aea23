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
// it, where 9 significant digits would have left 10-second steps. Each row's own time is
// written three ways, each exact: from the log's start, in Unix time, on the process's clock.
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
    header.clock_at_start_ns = 1797182180123456789 - 2'500'000'000;
    header.unix_at_start_ns = 1'800'000'000'000'000'000;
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
  std::ifstream csv(dir / "csv" / "mocap_target.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  const auto header = split(line);
  ASSERT_EQ(header.back(), "server_time_s");
  ASSERT_EQ(std::vector<std::string>(header.begin(), header.begin() + 5),
            (std::vector<std::string>{"t_s", "unix_time_ns", "time_ns", "body", "x_m"}));
  for (size_t i = 0; i < std::size(server_s); ++i) {
    ASSERT_TRUE(std::getline(csv, line)) << i;
    const auto cells = split(line);
    ASSERT_EQ(cells.size(), header.size()) << line;
    EXPECT_EQ(cells[0], "2.50000000" + std::to_string(i));
    EXPECT_EQ(cells[1], std::to_string(1'800'000'002'500'000'000 + static_cast<int64_t>(i)));
    EXPECT_EQ(cells[2], std::to_string(1797182180123456789 + static_cast<int64_t>(i)));
    EXPECT_NEAR(std::stod(cells.back()), server_s[i], 1e-6) << cells.back();
  }
}

// A log's text (mocap body names, event texts) with commas, quotes, backslashes, line breaks
// and control characters in it, exported and read back by Python's csv module: byte for byte.
// Each body has its own file, named by what is left of its name, each name kept apart.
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
  EXPECT_EQ(column("events.csv", "text"), want);
  const std::vector<std::string> files = {"mocap_plain.csv",      "mocap_tar_get.csv",
                                          "mocap_say__hi_.csv",   "mocap_back_slash.csv",
                                          "mocap_two__lines.csv", "mocap_bell__escape__2J.csv",
                                          "mocap__.csv"};
  for (size_t i = 0; i < texts.size(); ++i)
    EXPECT_EQ(column(files[i], "body"), testing::hex(texts[i]) + "\n") << files[i];
}

}  // namespace
}  // namespace alight::ground_station
