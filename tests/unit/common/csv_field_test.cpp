#include "common/csv_field.hpp"

#include <gtest/gtest.h>

namespace alight::common {
namespace {

// RFC 4180's rule, field by field (the round trip through Python's csv module is
// FlightReport.EventsCsvReadsBackInPythonsCsvModule's).
TEST(CsvField, QuotedOnlyWhenItMustBeWithQuotesDoubled) {
  EXPECT_EQ(csv_field("Hover"), "Hover");
  EXPECT_EQ(csv_field(""), "");
  EXPECT_EQ(csv_field("a\\b\tc"), "a\\b\tc");
  EXPECT_EQ(csv_field("lost, climbing"), "\"lost, climbing\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(csv_field("cr\r"), "\"cr\r\"");
  EXPECT_EQ(csv_field("\""), "\"\"\"\"");
}

}  // namespace
}  // namespace alight::common
