#pragma once

#include <string>
#include <string_view>

namespace alight::common {

// One field of a CSV file as RFC 4180 writes it and Python's csv module, spreadsheets and
// pandas read it back: as it is, or, when it holds a comma, a double quote or a line break,
// between double quotes with each double quote doubled. Any other byte is written as it is.
std::string csv_field(std::string_view text);

}  // namespace alight::common
