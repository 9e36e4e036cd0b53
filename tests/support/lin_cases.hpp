// Malformed .lin files, one per way a file can be wrong, with the line the error must name and
// a phrase its reason must contain. Shared by the reader's unit test and the eodmc CLI test, so
// the command line is held to exactly the reader's diagnostics.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace eodm::test {

struct BadLin {
  const char* name;  // also the file name the CLI test writes
  std::string text;
  int line;          // the line the message must name
  const char* reason;
};

// GoogleTest prints parameters with this (found by ADL) instead of dumping their bytes.
inline void PrintTo(const BadLin& c, std::ostream* os) { *os << c.name; }

inline const std::vector<BadLin>& badLinCases() {
  using namespace std::string_literals;
  static const std::vector<BadLin> cases = {
      {"digit_4_in_2d", "4\n16 16 0\n2341 4\n", 3, "out of range for a 2D tree"},
      {"digit_9_in_2d", "4\n16 16 0\n9 1\n", 3, "out of range for a 2D tree"},
      {"digit_8_in_3d", "3\n8 8 8\n18 2\n", 3, "out of range for a 3D tree"},
      {"more_digits_than_depth", "4\n16 16 0\n123 2\n", 3, "more than depth 2"},
      {"depth_above_levels", "4\n16 16 0\n1 5\n", 3, "outside 0..4"},
      {"depth_negative", "4\n16 16 0\n0 -1\n", 3, "outside 0..4"},
      {"size_zero", "4\n0 15 0\n", 2, "size 0 is outside 1..2^levels = 16"},
      {"size_past_the_world", "4\n32 32 0\n", 2, "size 32 is outside 1..2^levels = 16"},
      {"size_negative", "4\n16 -8 0\n", 2, "size -8 is outside"},
      {"sz_past_the_world", "4\n16 16 17\n", 2, "sz must be"},
      {"levels_not_a_number", "four\n16 16 0\n", 1, "not a number"},
      {"size_not_a_number", "4\n16 x 0\n", 2, "not a number"},
      {"lc_not_a_number", "4\n16 16 0\n12a 3\n", 3, "not a number"},
      {"lc_negative", "4\n16 16 0\n-12 3\n", 3, "not a number"},
      {"depth_not_a_number", "4\n16 16 0\n12 3.0\n", 3, "not a number"},
      {"depth_missing", "4\n16 16 0\n2301\n", 3, "got one field"},
      {"size_field_missing", "4\n16 16\n", 2, "world size"},
      {"node_extra_field", "4\n16 16 0\n2301 4 1\n", 3, "got 3 fields"},
      {"levels_extra_field", "4 4\n16 16 0\n", 1, "alone on the first line"},
      {"size_extra_field", "4\n16 16 0 0\n", 2, "world size"},
      {"empty_file", "", 1, "empty file"},
      {"only_comments", "# nothing here\n\n", 2, "empty file"},
      {"only_levels_line", "4\n", 1, "missing the world size"},
      {"only_levels_and_comment", "levels 4\n# no size line\n", 2, "missing the world size"},
      {"binary_nul", "4\n16 16 0\n23\0"s "01 4\n"s, 3, "binary data (byte 0x00)"},
      {"binary_ff", "4\n16 16 0\n\xff\xfe 4\n", 3, "binary data (byte 0xff)"},
      {"levels_0", "0\n1 1 0\n", 1, "between 1 and 16"},
      {"levels_17", "17\n131072 131072 0\n", 1, "between 1 and 16"},
      {"levels_overflow", "99999999999\n", 1, "out of range"},
      {"levels_plus_sign", "+4\n16 16 0\n", 1, "not a number"},
      // Line numbers count comments and blank lines too.
      {"error_after_comments", "# header\n\nlevels 4 # four\n16 16 0\n\n2301 4\n# c\n5 4\n", 8,
       "out of range for a 2D tree"},
  };
  return cases;
}

}  // namespace eodm::test
