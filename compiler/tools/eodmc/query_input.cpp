// The files of spheres and segments that eodmc query reads (docs/cli.md): one record a line,
// numbers separated by blanks and/or single commas, '#' starting a comment.
#include "query_input.hpp"

#include <fstream>
#include <iostream>

#include "eodmc/node_list.hpp"
#include "number_text.hpp"
#include "reader_messages.hpp"

namespace eodmc::cli {

namespace {

[[noreturn]] void failAt(const std::string& name, long line, const std::string& why) {
  throw InputError(name + ":" + std::to_string(line) + ": " + why);
}

// Splits a line into fields separated by blanks and/or single commas ("1 2 3", "1,2,3",
// "1, 2, 3"). Two commas in a row, or a comma at either end, would silently hide a missing
// value, so they are errors.
std::vector<std::string> splitFields(const std::string& text, const std::string& name, long line) {
  std::vector<std::string> fields;
  std::string current;
  bool comma = false;  // a comma since the last field
  bool first = true;
  auto endField = [&] {
    if (current.empty()) return;
    fields.push_back(current);
    current.clear();
    comma = false;
    first = false;
  };
  for (char c : text) {
    if (c == ' ' || c == '\t' || c == '\r') {
      endField();
    } else if (c == ',') {
      endField();
      if (comma || first) failAt(name, line, "empty field (misplaced comma)");
      comma = true;
    } else {
      current.push_back(c);
    }
  }
  endField();
  if (comma) failAt(name, line, "empty field (trailing comma)");
  return fields;
}

double parseNumber(const std::string& s, const std::string& name, long line, const char* what) {
  double v = 0;
  if (const char* why = numberError(s, v)) failAt(name, line, std::string(what) + " '" + s + "' " + why);
  return v;
}

Sphere parseSphere(const std::vector<std::string>& f, int d, const std::string& name, long line) {
  static const char* const kAxis[] = {"x", "y", "z"};
  if (static_cast<int>(f.size()) != d + 1)
    failAt(name, line, std::string("expected ") + (d == 2 ? "'x y r'" : "'x y z r'") + " (" +
                           std::to_string(d + 1) + " numbers), got " + std::to_string(f.size()) + " fields");
  Sphere s;
  s.line = line;
  for (int a = 0; a < d; ++a) s.p[a] = parseNumber(f[a], name, line, kAxis[a]);
  s.r = parseNumber(f[d], name, line, "radius");
  if (s.r < 0) failAt(name, line, "radius " + f[d] + " is negative");
  return s;
}

Segment parseSegment(const std::vector<std::string>& f, int d, const std::string& name, long line) {
  static const char* const kEnds[] = {"x0", "y0", "z0", "x1", "y1", "z1"};
  if (static_cast<int>(f.size()) != 2 * d + 1)
    failAt(name, line, std::string("expected ") + (d == 2 ? "'x0 y0 x1 y1 r'" : "'x0 y0 z0 x1 y1 z1 r'") + " (" +
                           std::to_string(2 * d + 1) + " numbers), got " + std::to_string(f.size()) + " fields");
  Segment s;
  s.line = line;
  for (int a = 0; a < d; ++a) {
    s.from[a] = parseNumber(f[a], name, line, kEnds[a]);
    s.to[a] = parseNumber(f[d + a], name, line, kEnds[3 + a]);
  }
  s.r = parseNumber(f[2 * d], name, line, "radius");
  if (s.r < 0) failAt(name, line, "radius " + f[2 * d] + " is negative");
  return s;
}

// The longest line read: a sphere or a segment takes under 200 bytes, so an endless line (a
// character device such as /dev/zero, a stream without newlines) is refused at this length
// instead of growing the memory without bound.
constexpr std::streamsize kMaxLineBytes = 4096;

// Every non-blank line of a file (or stdin for "-"), '#' comments removed, parsed by `parse`.
// The whole input is read and validated before any query runs, so that a malformed line
// produces an error and no output at all.
template <class Record, class Parse>
std::vector<Record> readRecords(const std::string& path, int d, Parse parse) {
  std::ifstream file;
  if (path != "-") {
    file.open(path, std::ios::binary);
    if (!file) throw cannotOpenForReading(path);
  }
  std::istream& in = path == "-" ? std::cin : file;
  const std::string name = path == "-" ? "<stdin>" : path;
  std::vector<Record> records;
  std::vector<char> buffer(static_cast<size_t>(kMaxLineBytes) + 1);  // the line and getline's NUL (the newline is not stored)
  long line = 0;
  while (true) {
    in.getline(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const std::streamsize got = in.gcount();  // with the newline when one was read
    if (in.bad()) throw InputError(name + ": read error");
    if (in.fail() && !in.eof()) failAt(name, line + 1, "longer than " + std::to_string(kMaxLineBytes) + " bytes");
    if (got == 0 && in.eof()) break;
    ++line;
    const std::string raw(buffer.data(), static_cast<size_t>(in.eof() ? got : got - 1));
    const size_t hash = raw.find('#');
    const std::vector<std::string> f = splitFields(hash == std::string::npos ? raw : raw.substr(0, hash), name, line);
    if (!f.empty()) records.push_back(parse(f, d, name, line));
    if (in.eof()) break;
  }
  return records;
}

}  // namespace

std::vector<Sphere> readSphereFile(const std::string& path, int d) {
  return readRecords<Sphere>(path, d, parseSphere);
}

std::vector<Segment> readSegmentFile(const std::string& path, int d) {
  return readRecords<Segment>(path, d, parseSegment);
}

}  // namespace eodmc::cli
