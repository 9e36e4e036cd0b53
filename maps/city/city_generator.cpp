// eodm_city: a synthetic city as a PCD point cloud of its surfaces, from a seed (maps/README.md,
// "A synthetic city"). The same options give the same bytes. Points are streamed to the file
// block by block; memory is one block's plan and a 768 KiB buffer, whatever the city's size.
// The layout (--layout) is written beside it as text, for tests and benchmarks that need to know
// where the streets and buildings are.
#include <unistd.h>

#include <chrono>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

#include "city_layout.hpp"
#include "pcd_stream.hpp"
#include "surface_sampler.hpp"

namespace {

constexpr const char* kUsage =
    "usage: eodm_city -o CITY.pcd [--size X Y] [--seed S] [--spacing M] [--layout FILE] [-q]\n"
    "  -o FILE        the PCD v0.7 cloud to write (binary, float x y z), replaced only when complete\n"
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

std::string megabytes(uint64_t bytes) {
  char s[32];
  std::snprintf(s, sizeof s, "%.1f MB", static_cast<double>(bytes) / 1e6);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  city::CityOptions options;
  std::string out, layoutPath;
  bool quiet = false;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&]() -> const char* {
      if (k + 1 >= argc) usageError(a + " needs a value");
      return argv[++k];
    };
    if (a == "-o" || a == "--output") out = value();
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
  if (out.empty()) usageError("-o FILE is required");
  std::string tmpLayout;  // removed unless renamed into place
  try {
    const city::City town(options);
    city::PcdStream cloud(out);
    std::string layout = town.layoutHeader();
    std::ofstream layoutFile;
    if (!layoutPath.empty()) {
      // A hidden temporary beside it, named by the process (never an existing file of the user's).
      const size_t slash = layoutPath.rfind('/');
      tmpLayout = (slash == std::string::npos ? std::string() : layoutPath.substr(0, slash + 1)) + "." +
                  layoutPath.substr(slash == std::string::npos ? 0 : slash + 1) + ".tmp-" + std::to_string(::getpid());
      layoutFile.open(tmpLayout, std::ios::binary | std::ios::trunc);
      if (!layoutFile) throw std::runtime_error(layoutPath + ": cannot write " + tmpLayout);
    }
    const bool progress = !quiet && ::isatty(2);
    const auto start = std::chrono::steady_clock::now();
    auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    double shown = -1;
    for (size_t k = 0; k < town.blocks(); ++k) {
      city::SurfaceSampler sampler(cloud, options.spacing, town.jitterSeed(k));
      town.generateBlock(k, sampler, layout);
      if (layoutFile.is_open()) layoutFile << layout;
      layout.clear();
      if (progress && (seconds() - shown >= 0.5 || k + 1 == town.blocks())) {
        shown = seconds();
        std::fprintf(stderr, "\reodm_city: block %zu/%zu (%.0f%%), %.1f M points, %s, %.0f s   ", k + 1,
                     town.blocks(), 100.0 * static_cast<double>(k + 1) / static_cast<double>(town.blocks()),
                     static_cast<double>(cloud.points()) / 1e6, megabytes(cloud.bytes()).c_str(), shown);
      }
    }
    if (progress) std::fputc('\n', stderr);
    cloud.commit();
    if (layoutFile.is_open()) {
      layoutFile.close();
      if (!layoutFile || std::rename(tmpLayout.c_str(), layoutPath.c_str()) != 0)
        throw std::runtime_error(layoutPath + ": write failed");
      tmpLayout.clear();
    }
    if (!quiet)
      std::fprintf(stderr, "eodm_city: %s: %.0f x %.0f m, seed %llu, spacing %g m: %zu blocks, %llu points, %llu bytes, %.1f s\n",
                   out.c_str(), options.sizeX, options.sizeY, static_cast<unsigned long long>(options.seed),
                   options.spacing, town.blocks(), static_cast<unsigned long long>(cloud.points()),
                   static_cast<unsigned long long>(cloud.bytes()), seconds());
  } catch (const std::exception& e) {
    if (!tmpLayout.empty()) std::remove(tmpLayout.c_str());
    std::fprintf(stderr, "eodm_city: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
