// The C API's atlas calls (eodm/eodm.h, "Atlases") over eodm::Atlas. An atlas query can throw
// (a tile missing or not the file its manifest names): each call catches at the boundary,
// answers failing closed, leaves the message for eodm_last_error() and counts the failure.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <new>

#include "c_api_shared.hpp"
#include "eodm/atlas.hpp"

struct eodm_atlas {
  eodm::Atlas atlas;
  mutable std::atomic<uint64_t> errors{0};
};

namespace {

using eodm::detail::failC;
using eodm::detail::hitToC;
using eodm::detail::toC;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

eodm::Metric toMetric(eodm_metric m) { return m == EODM_EUCLIDEAN ? eodm::Metric::Euclidean : eodm::Metric::L1; }

// Runs query(); on an exception records it and returns `closed`.
template <class T, class Query>
T guarded(const eodm_atlas* a, T closed, Query query) noexcept {
  try {
    return query();
  } catch (const std::exception& e) {
    a->errors.fetch_add(1, std::memory_order_relaxed);
    failC(EODM_ERROR_BAD_MAP, e.what());
  } catch (...) {
    a->errors.fetch_add(1, std::memory_order_relaxed);
    failC(EODM_ERROR_BAD_MAP, "eodm: unknown error");
  }
  return closed;
}

eodm_hit failedHit() {
  eodm_hit h{};
  h.status = EODM_OUTSIDE;
  h.distance = h.signed_distance = kNaN;
  h.depth = -1;
  return h;
}

// The batch calls in chunks on the stack, so they stay allocation-free (as c_api.cpp's).
template <class T, class Convert>
eodm_result checkInChunks(const eodm_atlas* a, const double* points, const double* radii, size_t n, T* out,
                          Convert convert, eodm_metric metric) {
  constexpr size_t kChunk = 256;
  eodm::Status status[kChunk];
  const size_t d = static_cast<size_t>(a->atlas.dimension());
  for (size_t first = 0; first < n; first += kChunk) {
    const size_t k = std::min(kChunk, n - first);
    const bool ok = guarded(a, false, [&] {
      a->atlas.check(points + first * d, radii + first, k, status, toMetric(metric));
      return true;
    });
    if (!ok) {
      for (size_t i = first; i < n; ++i) out[i] = convert(eodm::Status::Collision);
      return EODM_ERROR_BAD_MAP;
    }
    for (size_t i = 0; i < k; ++i) out[first + i] = convert(status[i]);
  }
  return EODM_OK;
}

}  // namespace

extern "C" {

eodm_result eodm_atlas_open(const char* dir, uint64_t max_mapped_bytes, eodm_atlas** out) {
  if (out == nullptr) return failC(EODM_ERROR_INVALID_ARGUMENT, "eodm_atlas_open: the output pointer is NULL");
  *out = nullptr;
  if (dir == nullptr) return failC(EODM_ERROR_INVALID_ARGUMENT, "eodm_atlas_open: the directory is NULL");
  try {
    eodm::AtlasOptions options;
    options.maxMappedBytes = max_mapped_bytes;
    *out = new eodm_atlas{eodm::Atlas::open(dir, options)};
    return EODM_OK;
  } catch (const std::bad_alloc&) {
    return failC(EODM_ERROR_OUT_OF_MEMORY, "eodm: out of memory");
  } catch (const std::exception& e) {
    return failC(EODM_ERROR_BAD_MAP, e.what());
  } catch (...) {
    return failC(EODM_ERROR_BAD_MAP, "eodm: unknown error");
  }
}

void eodm_atlas_close(eodm_atlas* atlas) { delete atlas; }

int eodm_atlas_refresh(eodm_atlas* atlas) {
  try {
    return atlas->atlas.refresh() ? 1 : 0;
  } catch (const std::exception& e) {
    failC(EODM_ERROR_BAD_MAP, e.what());
  } catch (...) {
    failC(EODM_ERROR_BAD_MAP, "eodm: unknown error");
  }
  return -1;
}

uint64_t eodm_atlas_generation(const eodm_atlas* atlas) { return atlas->atlas.generation(); }
uint64_t eodm_atlas_errors(const eodm_atlas* atlas) { return atlas->errors.load(std::memory_order_relaxed); }
int eodm_atlas_dimension(const eodm_atlas* atlas) { return atlas->atlas.dimension(); }
int eodm_atlas_levels(const eodm_atlas* atlas) { return atlas->atlas.levels(); }
double eodm_atlas_voxel_size(const eodm_atlas* atlas) { return atlas->atlas.voxelSize(); }
const double* eodm_atlas_origin(const eodm_atlas* atlas) { return atlas->atlas.origin(); }
void eodm_atlas_extent(const eodm_atlas* atlas, double* lo, double* hi) { atlas->atlas.extent(lo, hi); }
size_t eodm_atlas_tile_count(const eodm_atlas* atlas) { return atlas->atlas.tileCount(); }
size_t eodm_atlas_mapped_tiles(const eodm_atlas* atlas) { return atlas->atlas.mappedTiles(); }

double eodm_atlas_distance(const eodm_atlas* atlas, const double* p, eodm_metric metric) {
  return guarded(atlas, kNaN, [&] { return atlas->atlas.distance(p, toMetric(metric)); });
}

eodm_status eodm_atlas_check(const eodm_atlas* atlas, const double* p, double r, eodm_metric metric) {
  return guarded(atlas, EODM_COLLISION, [&] { return toC(atlas->atlas.check(p, r, toMetric(metric))); });
}

int eodm_atlas_collides(const eodm_atlas* atlas, const double* p, double r, eodm_metric metric) {
  return guarded(atlas, 1, [&] { return atlas->atlas.collides(p, r, toMetric(metric)) ? 1 : 0; });
}

eodm_hit eodm_atlas_closest(const eodm_atlas* atlas, const double* p, eodm_metric metric) {
  return guarded(atlas, failedHit(), [&] { return hitToC(atlas->atlas.closest(p, toMetric(metric))); });
}

eodm_result eodm_atlas_distance_batch(const eodm_atlas* atlas, const double* points, size_t n, double* out,
                                      eodm_metric metric) {
  const bool ok = guarded(atlas, false, [&] {
    atlas->atlas.distance(points, n, out, toMetric(metric));
    return true;
  });
  if (ok) return EODM_OK;
  std::fill(out, out + n, kNaN);
  return EODM_ERROR_BAD_MAP;
}

eodm_result eodm_atlas_check_batch(const eodm_atlas* atlas, const double* points, const double* radii, size_t n,
                                   eodm_status* out, eodm_metric metric) {
  return checkInChunks(atlas, points, radii, n, out, toC, metric);
}

eodm_result eodm_atlas_collides_batch(const eodm_atlas* atlas, const double* points, const double* radii, size_t n,
                                      unsigned char* out, eodm_metric metric) {
  return checkInChunks(
      atlas, points, radii, n, out, [](eodm::Status s) { return static_cast<unsigned char>(s != eodm::Status::Free); },
      metric);
}

double eodm_atlas_signed_distance(const eodm_atlas* atlas, const double* p, eodm_metric metric) {
  return guarded(atlas, kNaN, [&] { return atlas->atlas.signedDistance(p, toMetric(metric)); });
}

eodm_result eodm_atlas_signed_distance_batch(const eodm_atlas* atlas, const double* points, size_t n, double* out,
                                             eodm_metric metric) {
  const bool ok = guarded(atlas, false, [&] {
    atlas->atlas.signedDistance(points, n, out, toMetric(metric));
    return true;
  });
  if (ok) return EODM_OK;
  std::fill(out, out + n, kNaN);
  return EODM_ERROR_BAD_MAP;
}

int eodm_atlas_gradient(const eodm_atlas* atlas, const double* p, eodm_metric metric, double* g) {
  const int found = guarded(atlas, -1, [&] { return atlas->atlas.gradient(p, toMetric(metric), g) ? 1 : 0; });
  if (found < 0) std::fill(g, g + atlas->atlas.dimension(), 0.0);
  return found;
}

eodm_motion eodm_atlas_first_contact(const eodm_atlas* atlas, const double* from, const double* to, double r,
                                     eodm_metric metric) {
  return guarded(atlas, eodm_motion{EODM_COLLISION, 0.0}, [&] {
    const eodm::Motion m = atlas->atlas.firstContact(from, to, r, toMetric(metric));
    return eodm_motion{toC(m.status), m.t};
  });
}

int eodm_atlas_collides_motion(const eodm_atlas* atlas, const double* from, const double* to, double r,
                               eodm_metric metric) {
  return guarded(atlas, 1, [&] { return atlas->atlas.collides(from, to, r, toMetric(metric)) ? 1 : 0; });
}

eodm_result eodm_atlas_first_contact_batch(const eodm_atlas* atlas, const double* from, const double* to,
                                           const double* radii, size_t n, eodm_motion* out, eodm_metric metric) {
  const size_t d = static_cast<size_t>(atlas->atlas.dimension());
  for (size_t i = 0; i < n; ++i) {
    const bool ok = guarded(atlas, false, [&] {
      const eodm::Motion m = atlas->atlas.firstContact(from + i * d, to + i * d, radii[i], toMetric(metric));
      out[i] = eodm_motion{toC(m.status), m.t};
      return true;
    });
    if (!ok) {
      std::fill(out + i, out + n, eodm_motion{EODM_COLLISION, 0.0});
      return EODM_ERROR_BAD_MAP;
    }
  }
  return EODM_OK;
}

}  // extern "C"
