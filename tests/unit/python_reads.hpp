#pragma once

#include <cstdio>
#include <fstream>
#include <string>

// What Python's standard library makes of a file we wrote: its csv and json modules are
// readers independent of ours, and the ones the repository's tools and a lab's scripts use.
namespace alight::testing {

// Runs `script` under /usr/bin/python3 with `file` as its argument; its standard output, or
// "exit N: " and its output when it fails.
inline std::string python_reads(const std::string& script, const std::string& file) {
  const std::string py = file + ".py";
  std::ofstream(py) << script;
  FILE* p = ::popen(("/usr/bin/python3 '" + py + "' '" + file + "' 2>&1").c_str(), "r");
  if (!p) return "cannot start /usr/bin/python3";
  std::string out;
  char buf[4096];
  while (const size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int rc = ::pclose(p);
  return rc == 0 ? out : "exit " + std::to_string(rc) + ": " + out;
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
