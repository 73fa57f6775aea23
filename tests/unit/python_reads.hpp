#pragma once

#include <cstdio>
#include <fstream>
#include <string>

// What a reader independent of ours makes of a file we wrote: Python's standard library (its
// csv and json modules, the ones the repository's tools and a lab's scripts use), or the
// official readers of a format.
namespace alight::testing {

// Runs `program` with `file` as its last argument; its output, or "exit N: " and its output
// when it fails.
inline std::string output_of(const std::string& program, const std::string& file) {
  FILE* p = ::popen((program + " '" + file + "' 2>&1").c_str(), "r");
  if (!p) return "cannot start " + program;
  std::string out;
  char buf[4096];
  while (const size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int rc = ::pclose(p);
  return rc == 0 ? out : "exit " + std::to_string(rc) + ": " + out;
}

// Runs `script` under /usr/bin/python3 with `file` as its argument.
inline std::string python_reads(const std::string& script, const std::string& file) {
  const std::string py = file + ".py";
  std::ofstream(py) << script;
  return output_of("/usr/bin/python3 '" + py + "'", file);
}

// Bytes as lower-case hex, as Python's bytes.hex() prints them.
inline std::string hex(const std::string& bytes) {
  std::string h;
  char b[3];
  for (const unsigned char c : bytes) {
    std::snprintf(b, sizeof b, "%02x", c);
    h += b;
  }
  return h;
}

}  // namespace alight::testing
