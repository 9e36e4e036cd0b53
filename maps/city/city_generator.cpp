// eodm_city: a synthetic city as a PCD point cloud of its surfaces, from a seed (maps/README.md,
// "A synthetic city"), and for small cities as an OctoMap tree of the same points. The same
// options give the same bytes. Points are streamed block by block: to the PCD through a 768 KiB
// buffer, so that without --octomap memory is one block's plan and the buffer, whatever the
// city's size; into the tree as they are made, whose memory follows the city and is capped.
// The layout (--layout) is written beside it as text, for tests and benchmarks that need to know
// where the streets and buildings are. Every file is a temporary until all are complete.
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "city_layout.hpp"
#include "octomap_sink.hpp"
#include "pcd_stream.hpp"
#include "point_sink.hpp"
#include "surface_sampler.hpp"
#include "temporary_file.hpp"

namespace {

constexpr const char* kUsage =
    "usage: eodm_city [-o CITY.pcd] [--octomap CITY.bt --resolution R [--max-memory SIZE]]\n"
    "                 [--size X Y] [--seed S] [--spacing M] [--layout FILE] [-q]\n"
    "  -o FILE        the PCD v0.7 cloud to write (binary, float x y z), replaced only when complete\n"
    "  --octomap FILE also (or instead) an OctoMap tree of the same points (.bt, pruned): each\n"
    "                 point's voxel occupied, free space unknown (nothing is ray cast)\n"
    "  --resolution R the tree's voxel in metres, required with --octomap (a multiple of --spacing\n"
    "                 puts a point in every voxel a flat face crosses)\n"
    "  --max-memory SIZE  a cap on the tree: bytes, or K, M, G, T (powers of 1024); 0 for none\n"
    "                 (default: half the physical memory); a city whose tree passes it stops\n"
    "  --size X Y     the city's extent in metres (default 100 100; each from 50 to 100000)\n"
    "  --seed S       the seed, a whole number (default 1): the same seed gives the same bytes\n"
    "  --spacing M    metres between surface points (default 0.1; a build at a resolution that is\n"
    "                 a multiple of it has a point in every voxel a flat surface crosses)\n"
    "  --layout FILE  also write the plan as text: roads, buildings, cars, trees, poles\n"
    "  -q             no progress line and no summary\n";

[[noreturn]] void usageError(const std::string& why) {
  std::fprintf(stderr, "eodm_city: error: %s\n%s", why.c_str(), kUsage);
  std::exit(2);
}

double number(const char* option, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0') usageError(std::string(option) + ": '" + text + "' is not a number");
  return v;
}

uint64_t whole(const char* option, const char* text) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(text, &end, 10);
  if (end == text || *end != '\0' || errno != 0 || text[0] == '-')
    usageError(std::string(option) + ": '" + text + "' is not a whole number from 0 to 2^64 - 1");
  return v;
}

// As eodmc's --max-memory: "123", "512K", "64M", "8G", "1T" (powers of 1024; a trailing "B" or
// "iB" is fine, case does not matter).
uint64_t byteSize(const char* text) {
  const std::string t = text;
  size_t digits = 0;
  while (digits < t.size() && std::isdigit(static_cast<unsigned char>(t[digits]))) ++digits;
  if (digits == 0 || digits > 15) usageError("--max-memory: '" + t + "' is not a size (say 512M or 8G)");
  const uint64_t value = std::stoull(t.substr(0, digits));
  std::string unit;
  for (size_t i = digits; i < t.size(); ++i) unit.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(t[i]))));
  if (unit.size() >= 2 && unit.substr(unit.size() - 2) == "IB") unit.resize(unit.size() - 2);
  else if (!unit.empty() && unit.back() == 'B') unit.pop_back();
  static const std::string kUnits = "KMGT";
  if (unit.size() > 1 || (unit.size() == 1 && kUnits.find(unit[0]) == std::string::npos))
    usageError("--max-memory: '" + t + "': unknown unit (use K, M, G or T)");
  const int shift = unit.empty() ? 0 : 10 * (1 + static_cast<int>(kUnits.find(unit[0])));
  if (shift > 0 && value > (~uint64_t{0} >> shift)) usageError("--max-memory: '" + t + "' is too large");
  return value << shift;
}

uint64_t halfThePhysicalMemory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && pageSize > 0 ? static_cast<uint64_t>(pages) * static_cast<uint64_t>(pageSize) / 2 : 0;
}

std::string megabytes(uint64_t bytes) {
  char s[32];
  std::snprintf(s, sizeof s, "%.1f MB", static_cast<double>(bytes) / 1e6);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  city::CityOptions options;
  std::string out, octomapPath, layoutPath;
  double resolution = 0;
  bool haveResolution = false, haveMaxMemory = false, quiet = false;
  uint64_t maxMemory = 0;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&]() -> const char* {
      if (k + 1 >= argc) usageError(a + " needs a value");
      return argv[++k];
    };
    if (a == "-o" || a == "--output") out = value();
    else if (a == "--octomap") octomapPath = value();
    else if (a == "--resolution") resolution = number("--resolution", value()), haveResolution = true;
    else if (a == "--max-memory") maxMemory = byteSize(value()), haveMaxMemory = true;
    else if (a == "--size") {
      options.sizeX = number("--size", value());
      options.sizeY = number("--size", value());
    } else if (a == "--seed") options.seed = whole("--seed", value());
    else if (a == "--spacing") options.spacing = number("--spacing", value());
    else if (a == "--layout") layoutPath = value();
    else if (a == "-q" || a == "--quiet") quiet = true;
    else if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else usageError("unknown option '" + a + "'");
  }
  if (out.empty() && octomapPath.empty()) usageError("-o FILE or --octomap FILE is required");
  if (octomapPath.empty() && (haveResolution || haveMaxMemory))
    usageError(std::string(haveResolution ? "--resolution" : "--max-memory") + " is for the OctoMap tree: it needs --octomap");
  if (!octomapPath.empty()) {
    if (!haveResolution) usageError("--octomap needs --resolution R, the tree's voxel in metres");
    if (!(resolution > 0) || !std::isfinite(resolution)) usageError("--resolution must be a positive number of metres");
    if (!haveMaxMemory) maxMemory = halfThePhysicalMemory();
  }
  try {
    const city::City town(options);
    std::unique_ptr<city::OctomapSink> tree;
    std::unique_ptr<city::TemporaryFile> treeFile, layoutFile;
    std::unique_ptr<city::PcdStream> cloud;
    if (!octomapPath.empty()) {
      const double reach[3] = {options.sizeX, options.sizeY, 40};  // nothing reaches 40 m (city_layout.cpp)
      tree = std::make_unique<city::OctomapSink>(octomapPath, resolution, maxMemory, reach);
      treeFile = std::make_unique<city::TemporaryFile>(octomapPath);
    }
    if (!out.empty()) cloud = std::make_unique<city::PcdStream>(out);
    if (!layoutPath.empty()) layoutFile = std::make_unique<city::TemporaryFile>(layoutPath);
    city::PointSink sink(cloud.get(), tree.get());
    std::string layout = town.layoutHeader();
    const bool progress = !quiet && ::isatty(2);
    const auto start = std::chrono::steady_clock::now();
    auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    double shown = -1;
    for (size_t k = 0; k < town.blocks(); ++k) {
      city::SurfaceSampler sampler(sink, options.spacing, town.jitterSeed(k));
      town.generateBlock(k, sampler, layout);
      if (layoutFile) layoutFile->write(layout.data(), layout.size());
      layout.clear();
      if (progress && (seconds() - shown >= 0.5 || k + 1 == town.blocks())) {
        shown = seconds();
        std::string what = cloud ? ", " + megabytes(cloud->bytes()) : std::string();
        if (tree) what += ", " + std::to_string(tree->nodes()) + " tree nodes";
        std::fprintf(stderr, "\reodm_city: block %zu/%zu (%.0f%%), %.1f M points%s, %.0f s   ", k + 1,
                     town.blocks(), 100.0 * static_cast<double>(k + 1) / static_cast<double>(town.blocks()),
                     static_cast<double>(sink.points()) / 1e6, what.c_str(), shown);
      }
    }
    if (progress) std::fputc('\n', stderr);
    // Every file complete before any is renamed into place: a failure leaves none of them.
    if (cloud) cloud->finish();
    uint64_t treeBytes = 0;
    if (tree) {
      tree->write(*treeFile);
      treeBytes = static_cast<uint64_t>(std::ftell(treeFile->file()));
      treeFile->finish();
    }
    if (layoutFile) layoutFile->finish();
    if (cloud) cloud->publish();
    if (treeFile) treeFile->publish();
    if (layoutFile) layoutFile->publish();
    if (!quiet) {
      std::fprintf(stderr, "eodm_city: %s: %.0f x %.0f m, seed %llu, spacing %g m: %zu blocks, %llu points",
                   (cloud ? out : octomapPath).c_str(), options.sizeX, options.sizeY,
                   static_cast<unsigned long long>(options.seed), options.spacing, town.blocks(),
                   static_cast<unsigned long long>(sink.points()));
      if (cloud) std::fprintf(stderr, ", %llu bytes", static_cast<unsigned long long>(cloud->bytes()));
      std::fprintf(stderr, ", %.1f s\n", seconds());
      if (tree)
        std::fprintf(stderr, "eodm_city: %s: octomap: resolution %g m, %llu nodes, memoryUsage %llu bytes, file %llu bytes\n",
                     octomapPath.c_str(), resolution, static_cast<unsigned long long>(tree->nodes()),
                     static_cast<unsigned long long>(tree->memoryUsage()), static_cast<unsigned long long>(treeBytes));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eodm_city: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
