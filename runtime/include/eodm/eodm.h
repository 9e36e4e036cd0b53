/* EODM runtime, C API: a thin layer over eodm::Map (eodm/eodm.hpp), for planners written in C or
 * bound from other languages. The C++ API is the primary one; this header adds nothing to it.
 *
 *   eodm_map* map = NULL;
 *   if (eodm_open("scan.eodm", EODM_VERIFY_HEADER, &map) != EODM_OK) {
 *     fprintf(stderr, "%s\n", eodm_last_error());   // names the file and the byte offset
 *     return 1;
 *   }
 *   double p[3] = {1.0, 2.5, 0.75};
 *   double d = eodm_distance(map, p);                 // exact L1 distance, NaN outside the world
 *   int hit = eodm_collides(map, p, 0.3);             // 1 when 0.3 >= d (contact is a collision)
 *   eodm_close(map);
 *
 * Units, metric and outside points are those of eodm.hpp: world units, L1, and a point outside
 * the world box is EODM_OUTSIDE (eodm_collides() reports it as a collision).
 *
 * Errors: of the map calls only eodm_open() and eodm_view() can fail (the atlas calls below say
 * how theirs fail). They return an eodm_result and leave a
 * message for eodm_last_error(), which is per thread and valid until the thread's next failing
 * call. No C++ exception crosses this interface. Queries never fail and never allocate, except
 * eodm_locational_code(), which writes into the caller's buffer.
 *
 * Threads: queries on one eodm_map are safe from any number of threads at once; eodm_close()
 * must not run concurrently with them. Processes opening the same file share its pages. */
#ifndef EODM_EODM_H
#define EODM_EODM_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct eodm_map eodm_map;

typedef enum eodm_result {
  EODM_OK = 0,
  EODM_ERROR_INVALID_ARGUMENT = 1, /* a NULL pointer or an unknown flag */
  EODM_ERROR_BAD_MAP = 2,          /* not a readable, well-formed .eodm (eodm_last_error() says why) */
  EODM_ERROR_OUT_OF_MEMORY = 3
} eodm_result;

typedef enum eodm_status { EODM_FREE = 0, EODM_COLLISION = 1, EODM_OUTSIDE = 2 } eodm_status;

/* How much eodm_open() checks (eodm::Verify): the header and section bounds in O(1), or also
 * every checksum and stored index in O(file size). Both make every later query safe. */
enum { EODM_VERIFY_HEADER = 0, EODM_VERIFY_FULL = 1 };

typedef struct eodm_hit {
  eodm_status status; /* EODM_COLLISION when distance == 0, EODM_FREE otherwise, or EODM_OUTSIDE */
  double distance;    /* world units; +inf when the map has no obstacle, NaN outside */
  uint64_t morton;    /* Morton code of the node's base voxel (finest level) */
  int depth;          /* node depth from the root; -1 when there is no node */
  double point[3];    /* the nearest surface point, world units, when depth >= 0: a nearest obstacle
                         point outside obstacles, a nearest free point inside one */
  double signed_distance; /* eodm_signed_distance(): the distance outside, <= 0 inside */
} eodm_hit;

/* The metric of a query (eodm::Metric): L1, the thesis' and the default of the calls without a
 * metric argument, or Euclidean. Both are exact. */
typedef enum eodm_metric { EODM_L1 = 0, EODM_EUCLIDEAN = 1 } eodm_metric;

/* Opening and closing. `flags` is EODM_VERIFY_HEADER or EODM_VERIFY_FULL. On success *out is a
 * new map; on failure it is set to NULL. eodm_view() maps bytes the caller keeps alive and
 * unchanged until eodm_close(); `name` (may be NULL) is what error messages call them. */
eodm_result eodm_open(const char* path, unsigned flags, eodm_map** out);
eodm_result eodm_view(const void* data, size_t size, const char* name, unsigned flags, eodm_map** out);
void eodm_close(eodm_map* map); /* NULL is fine */

/* The message of this thread's last failing call ("" when there was none). */
const char* eodm_last_error(void);

/* The map's shape: dimension 2 or 3, 2^levels voxels per side, voxel size and origin in world
 * units (origin has dimension entries). */
int eodm_dimension(const eodm_map* map);
int eodm_levels(const eodm_map* map);
double eodm_voxel_size(const eodm_map* map);
const double* eodm_origin(const eodm_map* map);
/* The extent, the part of the world the map answers for: its corners in world units
 * (eodm_dimension() values each). Points outside it are EODM_OUTSIDE. */
void eodm_extent(const eodm_map* map, double* lo, double* hi);

/* Single queries; p has eodm_dimension() coordinates. `map` must be an open map (not NULL): the
 * query functions do not check it, as the C++ calls they forward to have no null state.
 * Radii fail closed: a NaN or negative r is EODM_COLLISION (collides: 1) at every point of the
 * map, in the single, batch and metric calls alike; outside the map it is EODM_OUTSIDE. */
double eodm_distance(const eodm_map* map, const double* p);
int eodm_collides(const eodm_map* map, const double* p, double r); /* 1 or 0 */
eodm_status eodm_check(const eodm_map* map, const double* p, double r);
eodm_hit eodm_closest(const eodm_map* map, const double* p);

/* The same in a chosen metric; the signed distance (eodm::Map::signedDistance: the distance
 * outside obstacles, minus the distance to the nearest free point inside one, NaN outside the
 * map) and its gradient (eodm::Map::gradient): a unit vector pointing away from obstacles,
 * written to g (eodm_dimension() values); 0 with zeros outside the map or without obstacles,
 * else 1. */
double eodm_distance_metric(const eodm_map* map, const double* p, eodm_metric metric);
int eodm_collides_metric(const eodm_map* map, const double* p, double r, eodm_metric metric);
eodm_status eodm_check_metric(const eodm_map* map, const double* p, double r, eodm_metric metric);
eodm_hit eodm_closest_metric(const eodm_map* map, const double* p, eodm_metric metric);
double eodm_signed_distance(const eodm_map* map, const double* p, eodm_metric metric);
void eodm_signed_distance_batch(const eodm_map* map, const double* points, size_t n, double* out,
                                eodm_metric metric);
int eodm_gradient(const eodm_map* map, const double* p, eodm_metric metric, double* g);

/* Batches: n points packed (eodm_dimension() coordinates each), n radii, n results, answered as
 * the single queries are but faster (the memory reads of independent queries overlap). */
void eodm_collides_batch(const eodm_map* map, const double* points, const double* radii, size_t n,
                         unsigned char* out);
void eodm_check_batch(const eodm_map* map, const double* points, const double* radii, size_t n,
                      eodm_status* out);
void eodm_distance_batch(const eodm_map* map, const double* points, size_t n, double* out);
void eodm_collides_batch_metric(const eodm_map* map, const double* points, const double* radii, size_t n,
                                unsigned char* out, eodm_metric metric);
void eodm_check_batch_metric(const eodm_map* map, const double* points, const double* radii, size_t n,
                             eodm_status* out, eodm_metric metric);
void eodm_distance_batch_metric(const eodm_map* map, const double* points, size_t n, double* out, eodm_metric metric);

/* Motion checks (eodm::Map::firstContact): a sphere of radius r swept from `from` to `to`. The
 * status is EODM_COLLISION with t the first contact, EODM_OUTSIDE with t where the segment
 * leaves the map (0 for a start outside or a non-finite end point), or EODM_FREE with t NaN. A
 * NaN or negative radius is a collision at 0. eodm_collides_motion() is 1 unless it is free.
 * The batch forms take n segments (from and to packed) and n radii. */
typedef struct eodm_motion {
  eodm_status status;
  double t; /* the parameter of from + t (to - from), in [0, 1] */
} eodm_motion;
eodm_motion eodm_first_contact(const eodm_map* map, const double* from, const double* to, double r,
                               eodm_metric metric);
int eodm_collides_motion(const eodm_map* map, const double* from, const double* to, double r, eodm_metric metric);
void eodm_first_contact_batch(const eodm_map* map, const double* from, const double* to, const double* radii,
                              size_t n, eodm_motion* out, eodm_metric metric);

/* The thesis' locational code of a node (eodm::Map::locationalCode): writes at most `size`
 * bytes including the terminating NUL and returns the code's length; a return value >= size
 * means the buffer was too small (and holds a truncated code). */
size_t eodm_locational_code(const eodm_map* map, uint64_t morton, int depth, char* buffer, size_t size);

/* Atlases (eodm::Atlas, docs/atlas.md): a directory of tiles plus a manifest, answering as the
 * single map of the same source. eodm_atlas_open() maps and checks the manifest only; a tile is
 * mapped the first time a query needs it. `max_mapped_bytes` is AtlasOptions::maxMappedBytes (0:
 * tiles stay mapped once touched). Threads: queries on one eodm_atlas are safe from any number
 * of threads at once; eodm_atlas_refresh() and eodm_atlas_close() must not run concurrently
 * with them.
 *
 * Unlike a map's, an atlas's queries can fail: a tile that is missing or is not the file the
 * manifest names. Such a query fails closed (distance NaN, check EODM_COLLISION, collides 1,
 * closest with status EODM_OUTSIDE and NaN distances), leaves the message for
 * eodm_last_error(), and raises the count eodm_atlas_errors() returns; the batch forms return
 * EODM_ERROR_BAD_MAP. A later query tries the tile again. */
typedef struct eodm_atlas eodm_atlas;
eodm_result eodm_atlas_open(const char* dir, uint64_t max_mapped_bytes, eodm_atlas** out);
void eodm_atlas_close(eodm_atlas* atlas); /* NULL is fine */
/* Moves to the newest generation: 1 when it moved, 0 when there was none, -1 on an error (the
 * atlas stays where it was; eodm_last_error() says why). */
int eodm_atlas_refresh(eodm_atlas* atlas);
uint64_t eodm_atlas_generation(const eodm_atlas* atlas);
uint64_t eodm_atlas_errors(const eodm_atlas* atlas); /* queries that failed so far */
int eodm_atlas_dimension(const eodm_atlas* atlas);
int eodm_atlas_levels(const eodm_atlas* atlas);
double eodm_atlas_voxel_size(const eodm_atlas* atlas);
const double* eodm_atlas_origin(const eodm_atlas* atlas);
void eodm_atlas_extent(const eodm_atlas* atlas, double* lo, double* hi);
size_t eodm_atlas_tile_count(const eodm_atlas* atlas);
size_t eodm_atlas_mapped_tiles(const eodm_atlas* atlas);

double eodm_atlas_distance(const eodm_atlas* atlas, const double* p, eodm_metric metric);
eodm_status eodm_atlas_check(const eodm_atlas* atlas, const double* p, double r, eodm_metric metric);
int eodm_atlas_collides(const eodm_atlas* atlas, const double* p, double r, eodm_metric metric);
eodm_hit eodm_atlas_closest(const eodm_atlas* atlas, const double* p, eodm_metric metric);
eodm_result eodm_atlas_distance_batch(const eodm_atlas* atlas, const double* points, size_t n, double* out,
                                      eodm_metric metric);
eodm_result eodm_atlas_check_batch(const eodm_atlas* atlas, const double* points, const double* radii, size_t n,
                                   eodm_status* out, eodm_metric metric);
eodm_result eodm_atlas_collides_batch(const eodm_atlas* atlas, const double* points, const double* radii, size_t n,
                                      unsigned char* out, eodm_metric metric);
/* The signed distance, its gradient and the motion checks, as the map calls of the same names
 * (eodm::Atlas::signedDistance, gradient, firstContact). On a failed query: signed distance
 * NaN, eodm_atlas_gradient() -1 with zeros (else 1, or 0 as eodm_gradient()), a motion
 * EODM_COLLISION at t 0 and eodm_atlas_collides_motion() 1; the batch forms fill the rest so
 * and return EODM_ERROR_BAD_MAP. */
double eodm_atlas_signed_distance(const eodm_atlas* atlas, const double* p, eodm_metric metric);
eodm_result eodm_atlas_signed_distance_batch(const eodm_atlas* atlas, const double* points, size_t n, double* out,
                                             eodm_metric metric);
int eodm_atlas_gradient(const eodm_atlas* atlas, const double* p, eodm_metric metric, double* g);
eodm_motion eodm_atlas_first_contact(const eodm_atlas* atlas, const double* from, const double* to, double r,
                                     eodm_metric metric);
int eodm_atlas_collides_motion(const eodm_atlas* atlas, const double* from, const double* to, double r,
                               eodm_metric metric);
eodm_result eodm_atlas_first_contact_batch(const eodm_atlas* atlas, const double* from, const double* to,
                                           const double* radii, size_t n, eodm_motion* out, eodm_metric metric);

#ifdef __cplusplus
}
#endif

#endif /* EODM_EODM_H */
