// The C API (eodm/eodm.h) over eodm::Map (the atlas's calls are in c_api_atlas.cpp). Every entry point that can throw catches at the
// boundary; queries cannot throw, so they pass straight through.
#include "eodm/eodm.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <new>
#include <string>

#include "c_api_shared.hpp"
#include "eodm/eodm.hpp"

struct eodm_map {
  eodm::Map map;
};

namespace {

// The message of the calling thread's last failure. Assigning may allocate; the caller's
// result code is returned even if that fails.
thread_local std::string lastError;

}  // namespace

eodm_result eodm::detail::failC(eodm_result code, const char* message) noexcept {
  try {
    lastError = message;
  } catch (...) {
    lastError.clear();
  }
  return code;
}

eodm_status eodm::detail::toC(eodm::Status s) {
  switch (s) {
    case eodm::Status::Free: return EODM_FREE;
    case eodm::Status::Collision: return EODM_COLLISION;
    case eodm::Status::Outside: break;
  }
  return EODM_OUTSIDE;
}

eodm_hit eodm::detail::hitToC(const eodm::Hit& h) {
  eodm_hit out{toC(h.status), h.distance, h.morton, h.depth, {h.point[0], h.point[1], h.point[2]}, h.signedDistance};
  return out;
}

namespace {

using eodm::detail::hitToC;
using eodm::detail::toC;

eodm_result fail(eodm_result code, const char* message) noexcept { return eodm::detail::failC(code, message); }

template <class MakeMap>
eodm_result create(unsigned flags, eodm_map** out, MakeMap make) noexcept {
  if (out == nullptr) return fail(EODM_ERROR_INVALID_ARGUMENT, "eodm: the output pointer is NULL");
  *out = nullptr;
  if (flags != EODM_VERIFY_HEADER && flags != EODM_VERIFY_FULL)
    return fail(EODM_ERROR_INVALID_ARGUMENT, "eodm: unknown flags (use EODM_VERIFY_HEADER or EODM_VERIFY_FULL)");
  eodm::OpenOptions options;
  options.verify = flags == EODM_VERIFY_FULL ? eodm::Verify::Full : eodm::Verify::Header;
  try {
    *out = new eodm_map{make(options)};
    return EODM_OK;
  } catch (const eodm::Error& e) {
    return fail(EODM_ERROR_BAD_MAP, e.what());
  } catch (const std::bad_alloc&) {
    return fail(EODM_ERROR_OUT_OF_MEMORY, "eodm: out of memory");
  } catch (const std::exception& e) {
    return fail(EODM_ERROR_BAD_MAP, e.what());
  } catch (...) {
    return fail(EODM_ERROR_BAD_MAP, "eodm: unknown error");
  }
}

// The C++ batch writes Status / bool; C callers pass their own element types. Converted in
// chunks on the stack, so the batch stays allocation-free.
eodm::Metric toMetric(eodm_metric m) { return m == EODM_EUCLIDEAN ? eodm::Metric::Euclidean : eodm::Metric::L1; }

template <class T, class Convert>
void checkInChunks(const eodm::Map& map, const double* points, const double* radii, size_t n, T* out, Convert convert,
                   eodm::Metric metric = eodm::Metric::L1) {
  constexpr size_t kChunk = 256;
  eodm::Status status[kChunk];
  const size_t d = static_cast<size_t>(map.dimension());
  for (size_t first = 0; first < n; first += kChunk) {
    const size_t k = std::min(kChunk, n - first);
    map.check(points + first * d, radii + first, k, status, metric);
    for (size_t i = 0; i < k; ++i) out[first + i] = convert(status[i]);
  }
}

}  // namespace

extern "C" {

eodm_result eodm_open(const char* path, unsigned flags, eodm_map** out) {
  if (path == nullptr) {
    if (out != nullptr) *out = nullptr;
    return fail(EODM_ERROR_INVALID_ARGUMENT, "eodm_open: the path is NULL");
  }
  return create(flags, out, [path](const eodm::OpenOptions& o) { return eodm::Map::open(path, o); });
}

eodm_result eodm_view(const void* data, size_t size, const char* name, unsigned flags, eodm_map** out) {
  if (data == nullptr) {
    if (out != nullptr) *out = nullptr;
    return fail(EODM_ERROR_INVALID_ARGUMENT, "eodm_view: the data pointer is NULL");
  }
  return create(flags, out, [=](eodm::OpenOptions o) {
    o.name = name;
    return eodm::Map::view(data, size, o);
  });
}

void eodm_close(eodm_map* map) { delete map; }

const char* eodm_last_error(void) { return lastError.c_str(); }

int eodm_dimension(const eodm_map* map) { return map ? map->map.dimension() : 0; }
int eodm_levels(const eodm_map* map) { return map ? map->map.levels() : 0; }
double eodm_voxel_size(const eodm_map* map) { return map ? map->map.voxelSize() : std::nan(""); }
const double* eodm_origin(const eodm_map* map) { return map ? map->map.origin() : nullptr; }

double eodm_distance(const eodm_map* map, const double* p) { return map->map.distance(p); }

int eodm_collides(const eodm_map* map, const double* p, double r) { return map->map.collides(p, r) ? 1 : 0; }

eodm_status eodm_check(const eodm_map* map, const double* p, double r) { return toC(map->map.check(p, r)); }

eodm_hit eodm_closest(const eodm_map* map, const double* p) { return hitToC(map->map.closest(p)); }

void eodm_extent(const eodm_map* map, double* lo, double* hi) { map->map.extent(lo, hi); }

double eodm_distance_metric(const eodm_map* map, const double* p, eodm_metric metric) {
  return map->map.distance(p, toMetric(metric));
}

int eodm_collides_metric(const eodm_map* map, const double* p, double r, eodm_metric metric) {
  return map->map.collides(p, r, toMetric(metric)) ? 1 : 0;
}

eodm_status eodm_check_metric(const eodm_map* map, const double* p, double r, eodm_metric metric) {
  return toC(map->map.check(p, r, toMetric(metric)));
}

eodm_hit eodm_closest_metric(const eodm_map* map, const double* p, eodm_metric metric) {
  return hitToC(map->map.closest(p, toMetric(metric)));
}

double eodm_signed_distance(const eodm_map* map, const double* p, eodm_metric metric) {
  return map->map.signedDistance(p, toMetric(metric));
}

void eodm_signed_distance_batch(const eodm_map* map, const double* points, size_t n, double* out,
                                eodm_metric metric) {
  map->map.signedDistance(points, n, out, toMetric(metric));
}

eodm_motion eodm_first_contact(const eodm_map* map, const double* from, const double* to, double r,
                               eodm_metric metric) {
  const eodm::Motion m = map->map.firstContact(from, to, r, toMetric(metric));
  return eodm_motion{toC(m.status), m.t};
}

int eodm_collides_motion(const eodm_map* map, const double* from, const double* to, double r, eodm_metric metric) {
  return map->map.collides(from, to, r, toMetric(metric)) ? 1 : 0;
}

void eodm_first_contact_batch(const eodm_map* map, const double* from, const double* to, const double* radii,
                              size_t n, eodm_motion* out, eodm_metric metric) {
  const size_t d = static_cast<size_t>(map->map.dimension());
  for (size_t i = 0; i < n; ++i) out[i] = eodm_first_contact(map, from + i * d, to + i * d, radii[i], metric);
}

int eodm_gradient(const eodm_map* map, const double* p, eodm_metric metric, double* g) {
  return map->map.gradient(p, toMetric(metric), g) ? 1 : 0;
}

void eodm_collides_batch_metric(const eodm_map* map, const double* points, const double* radii, size_t n,
                                unsigned char* out, eodm_metric metric) {
  checkInChunks(map->map, points, radii, n, out,
                [](eodm::Status s) { return static_cast<unsigned char>(s != eodm::Status::Free); }, toMetric(metric));
}

void eodm_check_batch_metric(const eodm_map* map, const double* points, const double* radii, size_t n,
                             eodm_status* out, eodm_metric metric) {
  checkInChunks(map->map, points, radii, n, out, toC, toMetric(metric));
}

void eodm_distance_batch_metric(const eodm_map* map, const double* points, size_t n, double* out, eodm_metric metric) {
  map->map.distance(points, n, out, toMetric(metric));
}

void eodm_collides_batch(const eodm_map* map, const double* points, const double* radii, size_t n,
                         unsigned char* out) {
  checkInChunks(map->map, points, radii, n, out,
                [](eodm::Status s) { return static_cast<unsigned char>(s != eodm::Status::Free); });
}

void eodm_check_batch(const eodm_map* map, const double* points, const double* radii, size_t n, eodm_status* out) {
  checkInChunks(map->map, points, radii, n, out, toC);
}

void eodm_distance_batch(const eodm_map* map, const double* points, size_t n, double* out) {
  map->map.distance(points, n, out);
}

size_t eodm_locational_code(const eodm_map* map, uint64_t morton, int depth, char* buffer, size_t size) {
  return map->map.locationalCode(morton, depth, buffer, buffer ? size : 0);
}

}  // extern "C"
