#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

// The real binaries as child processes, for the tests that drive them over loopback.
namespace alight::testing {

// Starts args[0] with its output (both streams) in the file log.
inline pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

inline std::string read_file(const std::string& path) {
  std::ifstream f(path);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// A number from /proc/PID/status (VmRSS in kB, Threads, ...); -1 when it cannot be read.
inline long proc_status(pid_t pid, const std::string& field) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stol(line.substr(field.size() + 1));
  }
  return -1;
}

// A ground_station serving on a port of the system's choosing, read back from its log.
struct Station {
  pid_t pid = 0;
  int port = 0;
  std::string log;

  Station(const std::string& bin, std::string log_file, std::vector<std::string> extra) : log(std::move(log_file)) {
    std::vector<std::string> args{bin + "/ground_station", "--set", "link.bind_address=127.0.0.1", "--set", "link.port=0",
                                  "--set", "mocap.enabled=false", "--no-console"};
    args.insert(args.end(), extra.begin(), extra.end());
    pid = spawn(args, log);
    const std::regex listening(R"(listening on 127\.0\.0\.1:(\d+))");
    std::smatch m;
    for (int i = 0; i < 500; ++i) {
      const std::string text = read_file(log);
      if (std::regex_search(text, m, listening)) {
        port = std::stoi(m[1]);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_NE(port, 0) << read_file(log);
  }
  // SIGINT, then its exit status.
  int stop() {
    if (pid == 0) return -1;
    kill(pid, SIGINT);
    int status = 0;
    waitpid(pid, &status, 0);
    pid = 0;
    return status;
  }
  ~Station() { stop(); }
  Station(const Station&) = delete;
  Station& operator=(const Station&) = delete;
};

}  // namespace alight::testing
