#pragma once

#include <string>
#include <string_view>

namespace alight::common {

// A peer's text (a drone id, a reason, a phase name) made safe to show in a terminal or a log:
// every byte outside printable ASCII becomes \xNN, so that no escape sequence a peer sends can
// move the cursor, rewrite the status area or forge a log line.
std::string printable(std::string_view text);

}  // namespace alight::common
