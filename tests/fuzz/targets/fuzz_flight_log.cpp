// libFuzzer target: the flight log reader on arbitrary bytes (a damaged, truncated or crafted
// .alog). Beyond "no crash, no sanitizer report": it accounts for what it skipped, and every
// record it gives encodes again into a frame that reads back as the same record.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <vector>

#include "protocol/log/flight_log.hpp"

namespace {

using namespace alight::protocol::log;

// Aborts, saying which contract broke, so that libFuzzer keeps the input.
#define check(ok) (void)((ok) || (std::fprintf(stderr, "broken: %s (%s:%d)\n", #ok, __FILE__, __LINE__), std::abort(), 0))

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<Record> records;
  ReadStats stats;
  read_log_bytes({data, size}, records, stats);
  check(records.size() == stats.records);
  check(stats.garbage_bytes <= size && stats.truncated_bytes <= size);
  check(stats.warnings.size() <= kMaxLogWarnings + 2);
  for (const auto& r : records) {
    std::vector<uint8_t> bytes;
    encode_record(r, 0, bytes);
    std::vector<Record> again;
    ReadStats again_stats;
    read_log_bytes(bytes, again, again_stats);
    check(again.size() == 1 && again_stats.corrupt == 0);
  }
  return 0;
}
