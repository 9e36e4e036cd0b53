#include "pcd_header.hpp"

#include <array>
#include <cstdio>
#include <limits>
#include <optional>

#include "eodmc/input_error.hpp"
#include "input_checks.hpp"
#include "reader_messages.hpp"

namespace eodmc {

namespace {

// A header line longer than this is not a PCD header (a FIELDS line of 10,000 names fits).
constexpr size_t kMaxHeaderLine = 1 << 16;
// Counts as PCL keeps them (uint32): WIDTH, HEIGHT and a field's COUNT.
constexpr uint64_t kMaxCount = std::numeric_limits<uint32_t>::max();

// The entries of a v0.7 header, in their order; the optional ones may be left out.
enum Entry { Version, Fields, Size, Type, Count, Width, Height, Viewpoint, Points, Data, kEntries };
struct EntrySpec {
  const char* keyword;
  bool optional;
};
constexpr std::array<EntrySpec, kEntries> kEntrySpecs = {{{"VERSION", false},
                                                          {"FIELDS", false},
                                                          {"SIZE", false},
                                                          {"TYPE", false},
                                                          {"COUNT", true},
                                                          {"WIDTH", false},
                                                          {"HEIGHT", false},
                                                          {"VIEWPOINT", true},
                                                          {"POINTS", false},
                                                          {"DATA", false}}};
constexpr const char* kOrder = "VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA";

class HeaderParser {
 public:
  HeaderParser(std::istream& in, const std::string& name) : in_(in), name_(name) {}

  PcdHeader parse() {
    int next = Version;  // the first entry that may still come
    while (next <= Data) {
      if (!readLine()) {
        if (line_ == 1) fail("empty file: not a PCD point cloud");
        failAt(line_ - 1, std::string("the file ends after this line, in the header: no ") +
                              kEntrySpecs[next].keyword + (next == Data ? "" : ", ..., DATA") + " line");
      }
      splitWords();
      if (words_.empty() || words_[0][0] == '#') continue;
      const int entry = entryOf(words_[0]);
      if (entry < 0)
        fail("'" + shortened(words_[0]) + "' is not a PCD v0.7 header entry (" + kOrder + ")");
      if (entry < next) {
        if (lines_[entry]) fail(std::string(kEntrySpecs[entry].keyword) + " appears twice (first on line " +
                                std::to_string(lines_[entry]) + ")");
        fail(std::string(kEntrySpecs[entry].keyword) + " comes too late: a PCD v0.7 header is, in this order, " + kOrder);
      }
      for (int e = next; e < entry; ++e)
        if (!kEntrySpecs[e].optional)
          fail(std::string(kEntrySpecs[entry].keyword) + " where " + kEntrySpecs[e].keyword +
               " should come: a PCD v0.7 header is, in this order, " + kOrder);
      lines_[entry] = line_;
      read(static_cast<Entry>(entry));
      next = entry + 1;
    }
    finish();
    return h_;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const { failAt(line_, why); }
  [[noreturn]] void failAt(uint64_t line, const std::string& why) const {
    throw InputError(name_ + ":" + std::to_string(line) + ": " + why);
  }

  // The next line into text_ (without its '\n' and a '\r' before it); false at the end of the
  // file before any byte of a line. A line that the file ends in is incomplete: the data must
  // follow the DATA line's newline.
  bool readLine() {
    text_.clear();
    ++line_;
    std::streambuf* buf = in_.rdbuf();
    for (;;) {
      const int c = buf->sbumpc();
      if (c == std::char_traits<char>::eof()) {
        if (text_.empty()) return false;
        fail("the file ends in the header, inside this line");
      }
      ++offset_;
      if (c == '\n') break;
      const unsigned char b = static_cast<unsigned char>(c);
      if ((b < 0x20 && b != '\t' && b != '\r') || b == 0x7f) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", b);
        fail(std::string("binary data (byte ") + hex + ") in the header");
      }
      if (text_.size() == kMaxHeaderLine) fail("a header line longer than 64 KiB: not a PCD header");
      text_.push_back(static_cast<char>(c));
    }
    if (!text_.empty() && text_.back() == '\r') text_.pop_back();
    return true;
  }

  void splitWords() {
    words_.clear();
    size_t i = 0;
    while (i < text_.size()) {
      while (i < text_.size() && (text_[i] == ' ' || text_[i] == '\t' || text_[i] == '\r')) ++i;
      const size_t start = i;
      while (i < text_.size() && text_[i] != ' ' && text_[i] != '\t' && text_[i] != '\r') ++i;
      if (i > start) words_.push_back(text_.substr(start, i - start));
    }
  }

  static int entryOf(const std::string& word) {
    for (int e = 0; e < kEntries; ++e)
      if (word == kEntrySpecs[e].keyword) return e;
    return -1;
  }

  // The values after the keyword; exactly `n` of them unless n is 0 (then at least one).
  size_t values(const char* what, size_t n = 0) const {
    const size_t got = words_.size() - 1;
    if (n == 0 && got == 0) fail(std::string(what) + " has no values");
    if (n != 0 && got != n)
      fail(std::string(what) + " takes " + std::to_string(n) + (n == 1 ? " value" : " values") + ", not " +
           std::to_string(got));
    return got;
  }

  // One value per field.
  void perField(const char* what) const {
    const size_t got = words_.size() - 1;
    if (got != h_.fields.size())
      fail(std::string(what) + " has " + std::to_string(got) + (got == 1 ? " value" : " values") + " for the " +
           std::to_string(h_.fields.size()) + " FIELDS");
  }

  uint64_t count(const std::string& word, const char* what, uint64_t least) const {
    const std::optional<uint64_t> v = parseCount(word, kMaxCount);
    if (!v || *v < least)
      fail(std::string(what) + " '" + shortened(word) + "' is not a whole number from " + std::to_string(least) +
           " to " + std::to_string(kMaxCount));
    return *v;
  }

  std::string fieldName(size_t i) const { return "field '" + shortened(h_.fields[i].name) + "'"; }

  void read(Entry entry) {
    switch (entry) {
      case Version:
        values("VERSION", 1);
        if (words_[1] != "0.7" && words_[1] != ".7")
          fail("VERSION '" + shortened(words_[1]) + "': eodmc reads PCD v0.7 (VERSION 0.7)");
        return;
      case Fields:
        values("FIELDS");
        for (size_t i = 1; i < words_.size(); ++i) {
          h_.fields.push_back(PcdField{words_[i]});
          for (int a = 0; a < 3; ++a)
            if (words_[i] == std::string(1, "xyz"[a])) {
              if (h_.xyz[a] >= 0) fail("FIELDS names '" + words_[i] + "' twice");
              h_.xyz[a] = static_cast<int>(i - 1);
            }
        }
        for (int a = 0; a < 3; ++a)
          if (h_.xyz[a] < 0)
            fail(std::string("FIELDS has no '") + "xyz"[a] + "': a point cloud needs x, y and z");
        return;
      case Size:
        perField("SIZE");
        for (size_t i = 0; i < h_.fields.size(); ++i) {
          const std::string& w = words_[i + 1];
          if (w != "1" && w != "2" && w != "4" && w != "8")
            fail("SIZE '" + shortened(w) + "' of " + fieldName(i) + " is not 1, 2, 4 or 8 bytes");
          h_.fields[i].size = static_cast<uint32_t>(w[0] - '0');
        }
        return;
      case Type:
        perField("TYPE");
        for (size_t i = 0; i < h_.fields.size(); ++i) {
          const std::string& w = words_[i + 1];
          if (w != "I" && w != "U" && w != "F") fail("TYPE '" + shortened(w) + "' of " + fieldName(i) + " is not I, U or F");
          h_.fields[i].type = w[0];
          if (w[0] == 'F' && h_.fields[i].size < 4)
            fail(fieldName(i) + " is TYPE F of SIZE " + std::to_string(h_.fields[i].size) + ": floats are 4 or 8 bytes");
        }
        return;
      case Count:
        perField("COUNT");
        for (size_t i = 0; i < h_.fields.size(); ++i) h_.fields[i].count = count(words_[i + 1], "COUNT", 1);
        return;
      case Width:
        values("WIDTH", 1);
        h_.width = count(words_[1], "WIDTH", 1);
        return;
      case Height:
        values("HEIGHT", 1);
        h_.height = count(words_[1], "HEIGHT", 1);
        return;
      case Viewpoint:
        values("VIEWPOINT (tx ty tz qw qx qy qz)", 7);
        for (int k = 0; k < 7; ++k) {
          const std::optional<double> v = parseDecimal(words_[k + 1]);
          if (!v) fail("VIEWPOINT value '" + shortened(words_[k + 1]) + "' is not a decimal number");
          h_.viewpoint[k] = *v;
        }
        return;
      case Points: {
        values("POINTS", 1);
        const std::optional<uint64_t> v = parseCount(words_[1], std::numeric_limits<uint64_t>::max());
        if (!v) fail("POINTS '" + shortened(words_[1]) + "' is not a whole number");
        h_.points = *v;
        if (h_.points != h_.width * h_.height)  // each below 2^32: no overflow
          fail("POINTS " + std::to_string(h_.points) + " is not WIDTH x HEIGHT = " + std::to_string(h_.width) + " x " +
               std::to_string(h_.height) + " = " + std::to_string(h_.width * h_.height));
        h_.pointsLine = line_;
        return;
      }
      case Data:
        values("DATA", 1);
        if (words_[1] == "ascii") h_.data = PcdData::Ascii;
        else if (words_[1] == "binary") h_.data = PcdData::Binary;
        else if (words_[1] == "binary_compressed") h_.data = PcdData::BinaryCompressed;
        else fail("DATA '" + shortened(words_[1]) + "' is not ascii, binary or binary_compressed");
        h_.dataLine = line_;
        h_.dataOffset = offset_;
        return;
      case kEntries: return;
    }
  }

  // x, y and z as the point's coordinates: one float each; and the sizes of a point.
  void finish() {
    for (int a = 0; a < 3; ++a) {
      const size_t i = static_cast<size_t>(h_.xyz[a]);
      const PcdField& f = h_.fields[i];
      if (f.type != 'F') failAt(lines_[Type], fieldName(i) + " is TYPE " + f.type + ": x, y and z must be TYPE F");
      if (f.size != 4 && f.size != 8) failAt(lines_[Size], fieldName(i) + " is SIZE " + std::to_string(f.size) + ": x, y and z must be SIZE 4 or 8");
      if (f.count != 1) failAt(lines_[Count], fieldName(i) + " has COUNT " + std::to_string(f.count) + ": x, y and z must have COUNT 1");
    }
    // At most 32,768 fields (the line's length) of at most 2^32 elements of 8 bytes: below 2^50.
    for (const PcdField& f : h_.fields) {
      h_.recordBytes += f.bytes();
      if (!f.padding()) h_.packedBytes += f.bytes();
      h_.tokens += f.count;
    }
  }

  std::istream& in_;
  const std::string& name_;
  PcdHeader h_;
  std::string text_;
  std::vector<std::string> words_;
  uint64_t line_ = 0, offset_ = 0;
  std::array<uint64_t, kEntries> lines_{};
};

}  // namespace

const char* pcdDataName(PcdData data) {
  switch (data) {
    case PcdData::Ascii: return "ascii";
    case PcdData::Binary: return "binary";
    case PcdData::BinaryCompressed: return "binary_compressed";
  }
  return "?";
}

PcdHeader readPcdHeader(std::istream& in, const std::string& name) { return HeaderParser(in, name).parse(); }

}  // namespace eodmc
