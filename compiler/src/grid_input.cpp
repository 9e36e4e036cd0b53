#include "grid_input.hpp"

#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "box_nodes.hpp"
#include "input_checks.hpp"
#include "memory_budget.hpp"
#include "reader_messages.hpp"

namespace eodmc {

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& why) { throw InputError(where + ": " + why); }

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// A .yaml line without its comment, as YAML reads one: a '#' starts the comment at the line's
// start or after whitespace, never inside a quoted value (one whose quote opens it, after ':').
std::string withoutComment(const std::string& line) {
  char quote = 0, previous = ':';  // the last character before this one that is not a blank
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quote) {
      if (c == quote) quote = 0;
    } else if ((c == '"' || c == '\'') && (previous == ':' || previous == '[' || previous == ',')) {
      quote = c;
    } else if (c == '#' && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t')) {
      return line.substr(0, i);
    }
    if (c != ' ' && c != '\t') previous = c;
  }
  return line;
}

// The image's name from its value: quoted whole, or plain without '#' (which a reader of the
// file could take either for part of the name or for a comment); never cut short.
std::string imageName(const std::string& value, const std::string& where) {
  if (!value.empty() && (value[0] == '"' || value[0] == '\'')) {
    if (value.size() < 2 || value.back() != value[0] || value.find(value[0], 1) != value.size() - 1)
      fail(where, "the image name " + shortened(value) + " has an unterminated quote (or text after it)");
    return value.substr(1, value.size() - 2);
  }
  if (value.find('#') != std::string::npos)
    fail(where, "the image name '" + shortened(value) + "' holds a '#': quote the name");
  return value;
}

// A grayscale image, row 0 at the top, values 0..255.
struct GrayImage {
  int width = 0, height = 0;
  std::vector<uint8_t> pixels;
};

// PGM, binary (P5) or text (P2), maxval up to 65535 (scaled to 0..255).
GrayImage readPgm(const std::string& path, uint64_t maxMemory) {
  RegularFileStream file(path);
  const uint64_t fileBytes = file.size();
  std::istream& in = file.stream();
  std::string magic;
  in >> magic;
  if (magic != "P5" && magic != "P2") fail(path, "not a PGM image (magic '" + shortened(magic) + "')");
  auto next = [&]() {  // the next header number, skipping comments
    for (;;) {
      in >> std::ws;
      if (in.peek() == '#') {
        std::string comment;
        std::getline(in, comment);
        continue;
      }
      std::string token;
      in >> token;
      const std::optional<uint64_t> v = parseCount(token, 1u << 20);
      if (!v) fail(path, "damaged PGM header: '" + shortened(token) + "' is not a whole number up to 2^20");
      return static_cast<long>(*v);
    }
  };
  GrayImage img;
  const long w = next(), h = next(), maxval = next();
  if (w <= 0 || h <= 0 || w > 65536 || h > 65536 || maxval <= 0 || maxval > 65535)
    fail(path, "PGM size or maxval out of range");
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  // Before allocating: the pixels must be there (a binary pixel is 1 or 2 bytes, a text one at
  // least 2 with its separator) and fit the memory budget.
  const uint64_t pixels = static_cast<uint64_t>(w) * static_cast<uint64_t>(h);
  const uint64_t present = fileBytes - std::min<uint64_t>(fileBytes, static_cast<uint64_t>(std::max<std::streamoff>(in.tellg(), 0)));
  const uint64_t needed = magic == "P5" ? pixels * (maxval > 255 ? 2 : 1) : 2 * pixels - 1;
  if (needed > present)
    fail(path, "PGM pixel data is truncated: the header declares " + std::to_string(w) + " x " + std::to_string(h) +
                   " pixels (" + std::to_string(needed) + " bytes or more), the file holds " + std::to_string(present) +
                   " bytes after it");
  checkMemoryBudget(path, pixels, "image pixels", maxMemory, 8);
  img.pixels.resize(pixels);
  // Pixel i scaled to 0..255, refused above maxval in either encoding alike: a P5 value above it
  // would otherwise scale past 255 and wrap into an obstacle.
  auto scaled = [&](long v, size_t i) {
    if (v < 0 || v > maxval)
      fail(path, "PGM pixel " + std::to_string(i) + " (row " + std::to_string(i / img.width) + ", column " +
                     std::to_string(i % img.width) + ") is " + std::to_string(v) + ", above maxval " +
                     std::to_string(maxval));
    return static_cast<uint8_t>(v * 255 / maxval);
  };
  if (magic == "P5") {
    in.get();  // the single whitespace after maxval
    const int bytes = maxval > 255 ? 2 : 1;
    std::vector<unsigned char> raw(img.pixels.size() * bytes);
    if (!in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size())))
      fail(path, "PGM pixel data is truncated");
    for (size_t i = 0; i < img.pixels.size(); ++i) {
      img.pixels[i] = scaled(bytes == 2 ? (raw[2 * i] << 8 | raw[2 * i + 1]) : raw[i], i);
    }
  } else {
    for (size_t i = 0; i < img.pixels.size(); ++i) {
      long v;
      if (!(in >> v)) fail(path, "PGM pixel data is truncated or not a number at pixel " + std::to_string(i));
      img.pixels[i] = scaled(v, i);
    }
  }
  return img;
}

// PNG through libpng, converted to 8-bit gray (colour averaged as map_server does; alpha dropped).
GrayImage readPng(const std::string& path, uint64_t maxMemory) {
  RegularFileStream file(path);
  const uint64_t fileBytes = file.size();
  const int fd = ::dup(file.fd());  // libpng reads a FILE; it gets its own descriptor of the checked file
  std::unique_ptr<FILE, int (*)(FILE*)> f(fd >= 0 ? ::fdopen(fd, "rb") : nullptr, &std::fclose);
  if (!f && fd >= 0) ::close(fd);
  if (!f) fail(path, "cannot open the map image");
  unsigned char sig[8];
  if (std::fread(sig, 1, 8, f.get()) != 8 || png_sig_cmp(sig, 0, 8) != 0) fail(path, "not a PNG image");
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) fail(path, "libpng: out of memory");
  GrayImage img;
  std::vector<png_bytep> rows;
  std::vector<uint8_t> rgb;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    fail(path, "damaged PNG image");
  }
  png_init_io(png, f.get());
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  png_set_strip_16(png);
  png_set_strip_alpha(png);
  png_set_palette_to_rgb(png);
  png_set_expand_gray_1_2_4_to_8(png);
  png_set_gray_to_rgb(png);  // one layout for every input; averaged below
  png_read_update_info(png, info);
  const uint64_t w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  if (w == 0 || h == 0 || w > 65536 || h > 65536) {
    png_destroy_read_struct(&png, &info, nullptr);
    fail(path, "PNG size " + std::to_string(w) + " x " + std::to_string(h) +
                   " is outside 1..65536 per side (the largest map the format holds)");
  }
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  if (png_get_rowbytes(png, info) != static_cast<size_t>(img.width) * 3) {
    png_destroy_read_struct(&png, &info, nullptr);
    fail(path, "unsupported PNG pixel format");
  }
  // Deflate expands at most 1032:1: an image that declares more pixels than its compressed data
  // can hold is damaged, and is refused before its pixels are allocated; so is one beyond the
  // memory budget (rgb and gray: 4 bytes a pixel).
  const uint64_t raw = w * h;
  if (raw > 1032 * fileBytes + 1024) {
    png_destroy_read_struct(&png, &info, nullptr);
    fail(path, "damaged PNG image: it declares " + std::to_string(w) + " x " + std::to_string(h) +
                   " pixels, more than its " + std::to_string(fileBytes) + " bytes can hold");
  }
  try {
    checkMemoryBudget(path, raw, "image pixels", maxMemory, 8);
  } catch (...) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw;
  }
  rgb.resize(static_cast<size_t>(img.width) * img.height * 3);
  rows.resize(img.height);
  for (int y = 0; y < img.height; ++y) rows[y] = rgb.data() + static_cast<size_t>(y) * img.width * 3;
  png_read_image(png, rows.data());
  png_destroy_read_struct(&png, &info, nullptr);
  img.pixels.resize(static_cast<size_t>(img.width) * img.height);
  for (size_t i = 0; i < img.pixels.size(); ++i)
    img.pixels[i] = static_cast<uint8_t>((rgb[3 * i] + rgb[3 * i + 1] + rgb[3 * i + 2]) / 3);
  return img;
}

}  // namespace

NodeList gridToNodeList(const OccupancyGrid& g) {
  NodeList list;
  list.dimension = 2;
  list.levels = 1;
  while ((1 << list.levels) < std::max(g.width, g.height)) ++list.levels;
  list.origin[0] = g.origin[0];
  list.origin[1] = g.origin[1];
  list.voxelSize = g.resolution;
  Extent image;
  image.hi[0] = static_cast<uint32_t>(g.width);
  image.hi[1] = static_cast<uint32_t>(g.height);
  list.extent = image;
  for (int y = 0; y < g.height; ++y) {
    const uint8_t* row = g.blocked.data() + static_cast<size_t>(y) * g.width;
    for (int x = 0; x < g.width;) {
      if (!row[x]) {
        ++x;
        continue;
      }
      int end = x;
      while (end < g.width && row[end]) ++end;
      const uint32_t lo[2] = {uint32_t(x), uint32_t(y)}, hi[2] = {uint32_t(end), uint32_t(y + 1)};
      appendBoxNodes(list, lo, hi);
      x = end;
    }
  }
  return list;
}

OccupancyGrid readMovingAiMap(const std::string& path) {
  RegularFileStream file(path);
  std::istream& in = file.stream();
  OccupancyGrid g;
  std::string line;
  long lineNo = 0;
  auto where = [&] { return path + ":" + std::to_string(lineNo); };
  bool sawMap = false;
  while (!sawMap && std::getline(in, line)) {
    ++lineNo;
    const std::string t = trim(line);
    if (t.empty()) continue;
    std::istringstream f(t);
    std::string key;
    f >> key;
    if (key == "type") continue;
    if (key == "height" || key == "width") {
      std::string value, extra;
      f >> value >> extra;
      const std::optional<uint64_t> v = parseCount(value, 65536);
      if (!v || *v == 0 || !extra.empty())
        fail(where(), key + " must be a whole number from 1 to 65536, got '" + shortened(value + (extra.empty() ? "" : " " + extra)) + "'");
      int& field = key == "height" ? g.height : g.width;
      if (field != 0) fail(where(), key + " appears twice");
      field = static_cast<int>(*v);
    } else if (key == "map") {
      sawMap = true;
    } else {
      fail(where(), "unexpected header line '" + shortened(t) + "' (expected type, height, width, map)");
    }
  }
  if (!sawMap) fail(path + ":" + std::to_string(std::max(lineNo, 1L)), "no 'map' line: not a MovingAI map");
  if (g.width == 0 || g.height == 0) fail(where(), "the header gives no width or height");
  // Row by row as they are read: memory follows the rows present, not the header's claim.
  for (int y = 0; y < g.height; ++y) {
    if (!std::getline(in, line)) fail(path + ":" + std::to_string(lineNo), "the map has " + std::to_string(y) +
                                                                           " rows, the header says " +
                                                                           std::to_string(g.height));
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (static_cast<int>(line.size()) != g.width)
      fail(where(), "row has " + std::to_string(line.size()) + " cells, the header says " + std::to_string(g.width));
    for (int x = 0; x < g.width; ++x) {
      const char c = line[x];
      const bool blocked = c == '@' || c == 'O' || c == 'T' || c == 'W';
      if (!blocked && c != '.' && c != 'G' && c != 'S')
        fail(where(), "unknown terrain '" + shortened(std::string(1, c)) + "' in column " + std::to_string(x + 1));
      g.blocked.push_back(blocked);
    }
  }
  while (std::getline(in, line)) {
    ++lineNo;
    if (!trim(line).empty())
      fail(where(), "more rows than the header's height " + std::to_string(g.height));
  }
  return g;
}

namespace {

// What a map_server .yaml says, with map_server's defaults for the keys it leaves out.
struct RosMapYaml {
  std::string image;
  double resolution = 0, occupied = 0.65, free = 0.196, origin[3] = {0, 0, 0};
  int negate = 0;
};

// Origin "[x, y, yaw]": three decimal numbers.
void parseRosOrigin(const std::string& where, const std::string& value, double origin[3]) {
  if (value.size() < 2 || value.front() != '[' || value.back() != ']') fail(where, "origin must be [x, y, yaw]");
  std::string inner = value.substr(1, value.size() - 2);
  for (char& c : inner)
    if (c == ',') c = ' ';
  std::istringstream f(inner);
  std::string part[4];
  f >> part[0] >> part[1] >> part[2] >> part[3];
  for (int a = 0; a < 3; ++a) {
    const std::optional<double> v = parseDecimal(part[a]);
    if (!v || !part[3].empty()) fail(where, "origin must be [x, y, yaw], three decimal numbers");
    origin[a] = *v;
  }
}

// The .yaml's keys, each once, and the checks of what they say.
RosMapYaml parseRosYaml(const std::string& yamlPath) {
  RegularFileStream file(yamlPath);
  if (file.size() > (1u << 20)) fail(yamlPath, "larger than 1 MiB: not a map_server .yaml");
  std::istream& in = file.stream();
  RosMapYaml y;
  std::string line;
  std::set<std::string> seen;
  long lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    const std::string where = yamlPath + ":" + std::to_string(lineNo);
    const std::string t = trim(withoutComment(line));
    if (t.empty()) continue;
    const size_t colon = t.find(':');
    if (colon == std::string::npos) fail(where, "expected 'key: value'");
    const std::string key = trim(t.substr(0, colon));
    std::string value = trim(t.substr(colon + 1));
    // Each key once: map_server's YAML reader would take one of them, a person reading the
    // file may well assume the other.
    if (!seen.insert(key).second) fail(where, "'" + shortened(key) + "' appears twice");
    auto number = [&](double& out) {
      const std::optional<double> v = parseDecimal(value);
      if (!v) fail(where, key + " '" + shortened(value) + "' is not a decimal number");
      out = *v;
    };
    if (key == "image") {
      y.image = imageName(value, where);
    } else if (key == "resolution") {
      number(y.resolution);
    } else if (key == "origin") {
      parseRosOrigin(where, value, y.origin);
    } else if (key == "negate") {
      double v;
      number(v);
      y.negate = v != 0;
    } else if (key == "occupied_thresh") {
      number(y.occupied);
    } else if (key == "free_thresh") {
      number(y.free);
    } else if (key == "mode") {
      // trinary (the default) and scale classify occupied pixels alike (p > occupied_thresh);
      // raw reads pixel values as occupancy percentages, which this reader does not do.
      if (value != "trinary" && value != "scale")
        fail(where, "mode '" + shortened(value) + "' is not supported (trinary or scale)");
    }  // other keys (image size hints, comments) do not change the obstacles
  }
  if (!(y.occupied >= 0 && y.occupied <= 1) || !(y.free >= 0 && y.free <= 1) || !(y.free < y.occupied))
    fail(yamlPath, "thresholds must lie in [0, 1] with free_thresh < occupied_thresh (got free_thresh " +
                       shortened(std::to_string(y.free)) + ", occupied_thresh " + shortened(std::to_string(y.occupied)) + ")");
  if (y.image.empty()) fail(yamlPath, "no 'image:' key");
  if (!seen.count("resolution")) fail(yamlPath, "no 'resolution:'");
  if (!seen.count("origin")) fail(yamlPath, "no 'origin:'");
  checkWorldUnits(yamlPath, y.resolution, y.origin, 2);
  if (y.origin[2] != 0) fail(yamlPath, "a rotated origin (yaw != 0) is not supported");
  return y;
}

// Where the image the .yaml names lies: relative to the .yaml unless absolute.
std::string rosImagePath(const std::string& yamlPath, const std::string& image) {
  const std::string dir = yamlPath.find('/') == std::string::npos ? "" : yamlPath.substr(0, yamlPath.rfind('/') + 1);
  return image[0] == '/' ? image : dir + image;
}

// The map's image, PGM or PNG by its first bytes.
GrayImage readRosImage(const std::string& yamlPath, const std::string& imagePath, uint64_t maxMemory) {
  if (::access(imagePath.c_str(), R_OK) != 0) fail(yamlPath, "the image '" + imagePath + "' does not exist or cannot be read");
  unsigned char head[8] = {};
  RegularFileStream(imagePath).stream().read(reinterpret_cast<char*>(head), 8);
  const bool png = head[0] == 0x89 && head[1] == 'P' && head[2] == 'N' && head[3] == 'G';
  const bool pgm = head[0] == 'P' && (head[1] == '5' || head[1] == '2');
  if (!png && !pgm) fail(imagePath, "the map image is neither PGM nor PNG");
  return png ? readPng(imagePath, maxMemory) : readPgm(imagePath, maxMemory);
}

// map_server's trinary rule, pixel by pixel; the image's top row is the world's highest y.
OccupancyGrid classifyRosPixels(const RosMapYaml& y, const GrayImage& img, bool unknownIsOccupied) {
  OccupancyGrid g;
  g.width = img.width;
  g.height = img.height;
  g.origin[0] = y.origin[0];
  g.origin[1] = y.origin[1];
  g.resolution = y.resolution;
  g.occupiedThreshold = y.occupied;
  g.blocked.assign(img.pixels.size(), 0);
  for (int row = 0; row < img.height; ++row)
    for (int x = 0; x < img.width; ++x) {
      const double v = img.pixels[static_cast<size_t>(row) * img.width + x];
      const double p = y.negate ? v / 255.0 : (255.0 - v) / 255.0;
      const bool unknown = !(p > y.occupied) && !(p < y.free);
      if (unknown) ++g.unknownCells;
      const int gy = img.height - 1 - row;
      g.blocked[static_cast<size_t>(gy) * img.width + x] = p > y.occupied || (unknown && unknownIsOccupied);
    }
  return g;
}

}  // namespace

OccupancyGrid readRosMap(const std::string& yamlPath, bool unknownIsOccupied, uint64_t maxMemory) {
  const RosMapYaml yaml = parseRosYaml(yamlPath);
  const std::string imagePath = rosImagePath(yamlPath, yaml.image);
  OccupancyGrid grid = classifyRosPixels(yaml, readRosImage(yamlPath, imagePath, maxMemory), unknownIsOccupied);
  grid.imagePath = imagePath;
  return grid;
}

}  // namespace eodmc
