/* The C API (eodm/eodm.h) from C, against a brute-force oracle: random voxel maps in 2D and 3D
 * are written as .lin files, compiled by eodmc, opened through eodm_open() and eodm_view(), and
 * every query is compared with the exact L1 distance to the nearest black voxel. Also the error
 * paths: missing and malformed files, NULL arguments. The atlas calls against the map of the
 * same source, on atlases of several tile sizes and halos (0 too).
 *
 *   eodm_c_api_test EODMC_PATH WORK_DIR */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eodm/eodm.h"

enum { kLevels = 4, kSide = 1 << kLevels };

static int failures = 0;
#define CHECK(cond, ...)                               \
  do {                                                 \
    if (!(cond)) {                                     \
      if (++failures <= 10) {                          \
        fprintf(stderr, "%s:%d: ", __FILE__, __LINE__); \
        fprintf(stderr, __VA_ARGS__);                  \
        fputc('\n', stderr);                           \
      }                                                \
    }                                                  \
  } while (0)

/* A deterministic generator, so a failure can be replayed. */
static uint64_t rngState = 88172645463325252ull;
static uint32_t next(void) {
  rngState ^= rngState << 13;
  rngState ^= rngState >> 7;
  rngState ^= rngState << 17;
  return (uint32_t)(rngState >> 11);
}

static unsigned char black[kSide * kSide * kSide];

static int at(int d, const int* c) {
  int i = 0;
  for (int a = d - 1; a >= 0; --a) i = i * kSide + c[a];
  return i;
}

/* Exact L1 (euclidean = 0) or Euclidean distance from p to the nearest black unit voxel. */
static double oracleIn(int d, const double* p, int euclidean) {
  double best = INFINITY;
  const int count = d == 2 ? kSide * kSide : kSide * kSide * kSide;
  for (int i = 0; i < count; ++i) {
    if (!black[i]) continue;
    int c[3] = {i % kSide, (i / kSide) % kSide, i / (kSide * kSide)};
    double s = 0;
    for (int a = 0; a < d; ++a) {
      const double gap = p[a] < c[a] ? c[a] - p[a] : p[a] > c[a] + 1 ? p[a] - (c[a] + 1) : 0.0;
      s += euclidean ? gap * gap : gap;
    }
    if (euclidean) s = sqrt(s);
    if (s < best) best = s;
  }
  return best;
}

/* The locational code of voxel c, root digit first, each digit 4z+2y+x. */
static double oracle(int d, const double* p) { return oracleIn(d, p, 0); }

static void voxelCode(int d, const int* c, char* out) {
  for (int level = 0; level < kLevels; ++level) {
    const int bit = kLevels - 1 - level;
    int digit = 0;
    for (int a = 0; a < d; ++a) digit |= ((c[a] >> bit) & 1) << a;
    out[level] = (char)('0' + digit);
  }
  out[kLevels] = '\0';
}

static void writeLin(int d, const char* path) {
  FILE* f = fopen(path, "w");
  if (!f) {
    perror(path);
    exit(2);
  }
  fprintf(f, "levels %d\n%d %d %d\n", kLevels, kSide, kSide, d == 2 ? 0 : kSide); /* sz 0: a 2D map */
  const int count = d == 2 ? kSide * kSide : kSide * kSide * kSide;
  for (int i = 0; i < count; ++i) {
    if (!black[i]) continue;
    int c[3] = {i % kSide, (i / kSide) % kSide, i / (kSide * kSide)};
    char code[kLevels + 1];
    voxelCode(d, c, code);
    fprintf(f, "%s %d\n", code, kLevels);
  }
  fclose(f);
}

static int near(double a, double b) {
  if (isinf(a) || isinf(b)) return a == b;
  return fabs(a - b) <= 1e-9 * (fabs(b) > 1 ? fabs(b) : 1);
}

/* A query point: on the voxel grid, on the half grid, or anywhere, so faces, edges and corners
 * of the leaves all occur. */
static double coordinate(void) {
  switch (next() % 3) {
    case 0: return (double)(next() % (kSide + 1));
    case 1: return 0.5 * (next() % (2 * kSide + 1));
    default: return kSide * (next() / 4294967296.0);
  }
}

static void checkQueries(const eodm_map* map, int d) {
  enum { kPoints = 400 };
  double points[kPoints * 3], radii[kPoints], expect[kPoints];
  for (int i = 0; i < kPoints; ++i) {
    double* p = points + i * d;
    for (int a = 0; a < d; ++a) p[a] = coordinate();
    expect[i] = oracle(d, p);
    radii[i] = (next() % 2) ? expect[i] : 0.5 * (next() % 8);
    const double got = eodm_distance(map, p);
    CHECK(near(got, expect[i]), "%dD distance %g, oracle %g", d, got, expect[i]);
    const int want = radii[i] >= expect[i];
    CHECK(eodm_collides(map, p, radii[i]) == want, "%dD collides r=%g d=%g", d, radii[i], expect[i]);
    CHECK(eodm_check(map, p, radii[i]) == (want ? EODM_COLLISION : EODM_FREE), "%dD check", d);
    const eodm_hit hit = eodm_closest(map, p);
    CHECK(near(hit.distance, expect[i]), "%dD closest %g, oracle %g", d, hit.distance, expect[i]);
    CHECK(hit.depth >= 0 && hit.depth <= kLevels, "%dD closest depth %d", d, hit.depth);
    /* The Euclidean calls against their own oracle, the nearest point at the distance. */
    const double e = oracleIn(d, p, 1);
    CHECK(near(eodm_distance_metric(map, p, EODM_EUCLIDEAN), e), "%dD euclidean distance, oracle %g", d, e);
    const eodm_hit eh = eodm_closest_metric(map, p, EODM_EUCLIDEAN);
    double squares = 0;
    for (int a = 0; a < d; ++a) squares += (p[a] - eh.point[a]) * (p[a] - eh.point[a]);
    /* Inside an obstacle the point is the nearest free point, at minus the signed distance. */
    const double reach = e > 0 ? e : -eh.signed_distance;
    CHECK(eh.depth >= 0 && near(sqrt(squares), reach), "%dD euclidean closest point", d);
    CHECK(near(eodm_signed_distance(map, p, EODM_EUCLIDEAN), eh.signed_distance), "%dD signed distance", d);
    {
      double g[3];
      CHECK(eodm_gradient(map, p, EODM_EUCLIDEAN, g) == 1, "%dD gradient, inside too", d);
    }
    if (e > 1e-6) {
      CHECK(eodm_collides_metric(map, p, e * (1 + 1e-9) + 1e-9, EODM_EUCLIDEAN) == 1, "%dD euclidean contact", d);
      CHECK(eodm_check_metric(map, p, e * (1 - 1e-9) - 1e-9, EODM_EUCLIDEAN) == EODM_FREE, "%dD euclidean free", d);
      double g[3];
      CHECK(eodm_gradient(map, p, EODM_EUCLIDEAN, g) == 1, "%dD gradient", d);
    }
  }
  unsigned char hits[kPoints];
  eodm_status status[kPoints];
  double distances[kPoints];
  eodm_collides_batch(map, points, radii, kPoints, hits);
  eodm_check_batch(map, points, radii, kPoints, status);
  eodm_distance_batch(map, points, kPoints, distances);
  for (int i = 0; i < kPoints; ++i) {
    const int want = radii[i] >= expect[i];
    CHECK(hits[i] == want, "%dD batch collides %d", d, i);
    CHECK(status[i] == (want ? EODM_COLLISION : EODM_FREE), "%dD batch check %d", d, i);
    CHECK(near(distances[i], expect[i]), "%dD batch distance %d", d, i);
  }
  /* Motions between consecutive points: a contact found by samples every 1/200 of the segment
   * is a collision no later than it; a free motion has a NaN t. */
  for (int i = 0; i + 1 < kPoints; i += 2) {
    const double* from = points + i * d;
    const double* to = points + (i + 1) * d;
    const double r = 0.25 * (next() % 4);
    const eodm_motion m = eodm_first_contact(map, from, to, r, EODM_L1);
    CHECK(eodm_collides_motion(map, from, to, r, EODM_L1) == (m.status != EODM_FREE), "%dD collides_motion", d);
    if (m.status == EODM_FREE) CHECK(isnan(m.t), "%dD free motion's t", d);
    for (int k = 0; k <= 200; ++k) {
      double q[3];
      for (int a = 0; a < d; ++a) q[a] = from[a] + (to[a] - from[a]) * k / 200.0;
      if (oracle(d, q) <= r) {
        CHECK(m.status == EODM_COLLISION && m.t <= k / 200.0 + 1e-12, "%dD motion missed a contact", d);
        break;
      }
    }
  }
  double lo[3], hi[3];
  eodm_extent(map, lo, hi);
  CHECK(lo[0] == 0 && hi[0] == kSide, "%dD extent", d);
  const double outside[3] = {-1, 1, 1};
  CHECK(eodm_check(map, outside, 0) == EODM_OUTSIDE, "outside point");
  CHECK(eodm_collides(map, outside, 0) == 1, "outside collides");
  CHECK(isnan(eodm_distance(map, outside)), "outside distance");
  /* A NaN or negative radius fails closed: a collision everywhere in the map, single and batch. */
  const double bad[2] = {NAN, -1};
  for (int i = 0; i < 2; ++i) {
    const double pair[6] = {points[0], points[1], points[2], points[3], points[4], points[5]};
    const double r2[2] = {bad[i], bad[i]};
    for (int metric = 0; metric < 2; ++metric) {
      const eodm_metric m = metric ? EODM_EUCLIDEAN : EODM_L1;
      CHECK(eodm_check_metric(map, points, bad[i], m) == EODM_COLLISION, "%dD radius %g check", d, bad[i]);
      CHECK(eodm_collides_metric(map, points, bad[i], m) == 1, "%dD radius %g collides", d, bad[i]);
      eodm_status s2[2];
      unsigned char h2[2];
      eodm_check_batch_metric(map, pair, r2, 2, s2, m);
      eodm_collides_batch_metric(map, pair, r2, 2, h2, m);
      CHECK(s2[0] == EODM_COLLISION && s2[1] == EODM_COLLISION, "%dD radius %g batch check", d, bad[i]);
      CHECK(h2[0] == 1 && h2[1] == 1, "%dD radius %g batch collides", d, bad[i]);
    }
    CHECK(eodm_check(map, points, bad[i]) == EODM_COLLISION, "%dD radius %g", d, bad[i]);
    CHECK(eodm_collides(map, points, bad[i]) == 1, "%dD radius %g", d, bad[i]);
    CHECK(eodm_check(map, outside, bad[i]) == EODM_OUTSIDE, "%dD radius %g outside", d, bad[i]);
  }
}

/* The atlas calls against the map of the same source: an atlas of `tile`-voxel tiles with a
 * `halo`-voxel halo answers every query kind, single and batch, in both metrics, as the map
 * does (the same real number: within the oracle's tolerance), and both as the oracle. */
static void checkAtlas(const char* eodmc, const char* lin, const char* dir, const eodm_map* map, int d, int tile, int halo) {
  char command[20000]; /* room for four paths of PATH_MAX: never cut */
  snprintf(command, sizeof command, "rm -rf '%s' && '%s' atlas build '%s' -o '%s' --tile-size %d --halo %d -q", dir, eodmc,
           lin, dir, tile, halo);
  if (system(command) != 0) {
    fprintf(stderr, "failed: %s\n", command);
    exit(2);
  }
  eodm_atlas* atlas = NULL;
  CHECK(eodm_atlas_open(dir, 0, &atlas) == EODM_OK && atlas != NULL, "eodm_atlas_open(%s): %s", dir, eodm_last_error());
  if (!atlas) return;
  CHECK(eodm_atlas_dimension(atlas) == d && eodm_atlas_levels(atlas) == kLevels, "atlas shape");
  CHECK(eodm_atlas_voxel_size(atlas) == 1.0 && eodm_atlas_origin(atlas)[0] == 0.0, "atlas units");
  CHECK(eodm_atlas_mapped_tiles(atlas) == 0 && eodm_atlas_tile_count(atlas) >= 1, "opening maps no tile");
  CHECK(eodm_atlas_generation(atlas) == 1, "generation");
  enum { kAtlasPoints = 200 };
  double points[kAtlasPoints * 3], radii[kAtlasPoints];
  for (int i = 0; i < kAtlasPoints; ++i) {
    for (int a = 0; a < d; ++a) points[i * d + a] = (next() % (kSide * 8 + 1)) / 8.0; /* faces and corners too */
    radii[i] = (next() % 17) / 4.0;
  }
  for (int metric = 0; metric < 2; ++metric) {
    const eodm_metric m = metric ? EODM_EUCLIDEAN : EODM_L1;
    double distances[kAtlasPoints];
    eodm_status status[kAtlasPoints];
    unsigned char hits[kAtlasPoints];
    CHECK(eodm_atlas_distance_batch(atlas, points, kAtlasPoints, distances, m) == EODM_OK, "atlas distance batch");
    CHECK(eodm_atlas_check_batch(atlas, points, radii, kAtlasPoints, status, m) == EODM_OK, "atlas check batch");
    CHECK(eodm_atlas_collides_batch(atlas, points, radii, kAtlasPoints, hits, m) == EODM_OK, "atlas collides batch");
    for (int i = 0; i < kAtlasPoints; ++i) {
      const double* p = points + i * d;
      const double want = eodm_distance_metric(map, p, m);
      CHECK(near(want, oracleIn(d, p, metric)), "%dD map against the oracle", d);
      const double got = eodm_atlas_distance(atlas, p, m);
      CHECK(near(got, want), "%dD tile %d halo %d metric %d: atlas distance %.17g, map %.17g", d, tile, halo, metric, got, want);
      CHECK(near(distances[i], want), "%dD atlas batch distance %d", d, i);
      const eodm_status s = eodm_check_metric(map, p, radii[i], m);
      CHECK(eodm_atlas_check(atlas, p, radii[i], m) == s, "%dD atlas check r=%g d=%g", d, radii[i], want);
      CHECK(status[i] == s, "%dD atlas batch check %d", d, i);
      CHECK(eodm_atlas_collides(atlas, p, radii[i], m) == (s != EODM_FREE), "%dD atlas collides", d);
      CHECK(hits[i] == (s != EODM_FREE), "%dD atlas batch collides %d", d, i);
      const eodm_hit h = eodm_atlas_closest(atlas, p, m);
      CHECK(near(h.distance, want) && h.depth >= 0 && h.depth <= kLevels, "%dD atlas closest %g, map %g", d, h.distance, want);
      const double sd = eodm_signed_distance(map, p, m);
      CHECK(near(eodm_atlas_signed_distance(atlas, p, m), sd), "%dD atlas signed distance %.17g, map %.17g", d,
            eodm_atlas_signed_distance(atlas, p, m), sd);
      CHECK(near(h.signed_distance, sd), "%dD atlas closest signed distance", d);
      double g[3] = {0, 0, 0}, gm[3] = {0, 0, 0};
      CHECK(eodm_atlas_gradient(atlas, p, m, g) == eodm_gradient(map, p, m, gm), "%dD atlas gradient found", d);
      /* A segment from this point to the next: the same motion, the same first contact. */
      const double* q = points + ((i + 1) % kAtlasPoints) * d;
      const eodm_motion want_motion = eodm_first_contact(map, p, q, radii[i] / 4, m);
      const eodm_motion got_motion = eodm_atlas_first_contact(atlas, p, q, radii[i] / 4, m);
      CHECK(got_motion.status == want_motion.status &&
                (got_motion.t == want_motion.t || (isnan(got_motion.t) && isnan(want_motion.t)) ||
                 fabs(got_motion.t - want_motion.t) <= 1e-9),
            "%dD atlas motion t %.17g, map %.17g", d, got_motion.t, want_motion.t);
      CHECK(eodm_atlas_collides_motion(atlas, p, q, radii[i] / 4, m) == eodm_collides_motion(map, p, q, radii[i] / 4, m),
            "%dD atlas collides motion", d);
    }
    double sds[kAtlasPoints];
    eodm_motion motions[kAtlasPoints];
    CHECK(eodm_atlas_signed_distance_batch(atlas, points, kAtlasPoints, sds, m) == EODM_OK, "atlas signed batch");
    CHECK(eodm_atlas_first_contact_batch(atlas, points, points + d, radii, kAtlasPoints - 1, motions, m) == EODM_OK,
          "atlas motion batch");
    for (int i = 0; i < kAtlasPoints; ++i) CHECK(sds[i] == eodm_atlas_signed_distance(atlas, points + i * d, m), "signed batch %d", i);
    for (int i = 0; i + 1 < kAtlasPoints; ++i) {
      const eodm_motion one = eodm_atlas_first_contact(atlas, points + i * d, points + (i + 1) * d, radii[i], m);
      CHECK(motions[i].status == one.status && (motions[i].t == one.t || (isnan(one.t) && isnan(motions[i].t))), "motion batch %d", i);
    }
  }
  const double outside[3] = {-1, 1, 1};
  CHECK(isnan(eodm_atlas_distance(atlas, outside, EODM_L1)), "atlas outside distance");
  CHECK(eodm_atlas_check(atlas, outside, 0, EODM_L1) == EODM_OUTSIDE, "atlas outside check");
  CHECK(eodm_atlas_collides(atlas, outside, 0, EODM_L1) == 1, "atlas outside collides");
  CHECK(eodm_atlas_errors(atlas) == 0, "no query failed");
  CHECK(eodm_atlas_refresh(atlas) == 0, "refresh without a new generation");
  eodm_atlas_close(atlas);
}

static void checkMap(const char* eodmc, const char* work, int d, int round) {
  memset(black, 0, sizeof black);
  const int count = d == 2 ? kSide * kSide : kSide * kSide * kSide;
  const int boxes = 1 + (int)(next() % 4);
  for (int b = 0; b < boxes; ++b) {
    int lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    for (int a = 0; a < d; ++a) {
      lo[a] = (int)(next() % kSide);
      hi[a] = lo[a] + 1 + (int)(next() % (kSide - lo[a]));
    }
    for (int i = 0; i < count; ++i) {
      int c[3] = {i % kSide, (i / kSide) % kSide, i / (kSide * kSide)};
      int in = 1;
      for (int a = 0; a < d; ++a) in &= c[a] >= lo[a] && c[a] < hi[a];
      if (in) black[at(d, c)] = 1;
    }
  }
  char lin[4096], out[4096], command[9000];
  snprintf(lin, sizeof lin, "%s/c_api_%dd_%d.lin", work, d, round);
  snprintf(out, sizeof out, "%s/c_api_%dd_%d.eodm", work, d, round);
  writeLin(d, lin);
  snprintf(command, sizeof command, "'%s' build '%s' -o '%s' > /dev/null", eodmc, lin, out);
  if (system(command) != 0) {
    fprintf(stderr, "failed: %s\n", command);
    exit(2);
  }

  eodm_map* map = NULL;
  const eodm_result r = eodm_open(out, round % 2 ? EODM_VERIFY_FULL : EODM_VERIFY_HEADER, &map);
  CHECK(r == EODM_OK && map != NULL, "eodm_open(%s): %s", out, eodm_last_error());
  if (!map) return;
  CHECK(eodm_dimension(map) == d && eodm_levels(map) == kLevels, "shape");
  CHECK(eodm_voxel_size(map) == 1.0 && eodm_origin(map)[0] == 0.0, "units");
  checkQueries(map, d);
  {
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/c_api_%dd_%d.atlas", work, d, round);
    checkAtlas(eodmc, lin, dir, map, d, 2 << (round % 3), round % 3);
  }
  char code[8];
  const size_t length = eodm_locational_code(map, 0, kLevels, code, sizeof code);
  CHECK(length == kLevels && strcmp(code, "0000") == 0, "locational code '%s'", code);
  CHECK(eodm_locational_code(map, 0, kLevels, code, 2) == kLevels && strcmp(code, "0") == 0, "truncated code");
  eodm_close(map);

  /* The same bytes through eodm_view(). */
  FILE* f = fopen(out, "rb");
  fseek(f, 0, SEEK_END);
  const long size = ftell(f);
  fseek(f, 0, SEEK_SET);
  /* The format asks for 64-byte alignment of the buffer. */
  void* bytes = aligned_alloc(64, (size_t)((size + 63) / 64 * 64));
  CHECK(fread(bytes, 1, (size_t)size, f) == (size_t)size, "read %s", out);
  fclose(f);
  CHECK(eodm_view(bytes, (size_t)size, "in-memory", EODM_VERIFY_FULL, &map) == EODM_OK, "view: %s", eodm_last_error());
  if (map) checkQueries(map, d);
  eodm_close(map);
  /* A truncated buffer is refused, and the message uses the given name. */
  CHECK(eodm_view(bytes, (size_t)size / 2, "half", EODM_VERIFY_HEADER, &map) == EODM_ERROR_BAD_MAP && map == NULL,
        "truncated view accepted");
  CHECK(strstr(eodm_last_error(), "half") != NULL, "message '%s' does not name the buffer", eodm_last_error());
  free(bytes);
}

static void checkErrors(const char* work) {
  eodm_map* map = (eodm_map*)&failures; /* must be reset to NULL on failure */
  char path[4096];
  snprintf(path, sizeof path, "%s/no-such-file.eodm", work);
  CHECK(eodm_open(path, EODM_VERIFY_HEADER, &map) == EODM_ERROR_BAD_MAP, "missing file opened");
  CHECK(map == NULL, "*out not reset");
  CHECK(strstr(eodm_last_error(), "no-such-file.eodm") != NULL, "message '%s' does not name the file", eodm_last_error());

  snprintf(path, sizeof path, "%s/garbage.eodm", work);
  FILE* f = fopen(path, "w");
  fputs("this is not a map\n", f);
  fclose(f);
  CHECK(eodm_open(path, EODM_VERIFY_FULL, &map) == EODM_ERROR_BAD_MAP && map == NULL, "garbage opened");
  CHECK(strstr(eodm_last_error(), "garbage.eodm") != NULL, "message '%s'", eodm_last_error());

  CHECK(eodm_open(NULL, 0, &map) == EODM_ERROR_INVALID_ARGUMENT, "NULL path");
  CHECK(eodm_open(path, 0, NULL) == EODM_ERROR_INVALID_ARGUMENT, "NULL out");
  CHECK(eodm_open(path, 7, &map) == EODM_ERROR_INVALID_ARGUMENT, "bad flags");
  CHECK(eodm_view(NULL, 10, NULL, 0, &map) == EODM_ERROR_INVALID_ARGUMENT, "NULL data");
  eodm_close(NULL);

  /* Atlases: a missing directory, NULL arguments; a query whose tile is gone fails closed. */
  eodm_atlas* atlas = (eodm_atlas*)&failures;
  snprintf(path, sizeof path, "%s/no-such.atlas", work);
  CHECK(eodm_atlas_open(path, 0, &atlas) == EODM_ERROR_BAD_MAP && atlas == NULL, "missing atlas opened");
  CHECK(strstr(eodm_last_error(), "no-such.atlas") != NULL, "message '%s' does not name the atlas", eodm_last_error());
  CHECK(eodm_atlas_open(NULL, 0, &atlas) == EODM_ERROR_INVALID_ARGUMENT, "NULL directory");
  CHECK(eodm_atlas_open(path, 0, NULL) == EODM_ERROR_INVALID_ARGUMENT, "NULL atlas out");
  eodm_atlas_close(NULL);
  char command[9000];
  snprintf(path, sizeof path, "%s/c_api_2d_0.atlas", work);
  snprintf(command, sizeof command, "rm -f '%s'/tiles/*.eodm", path);
  if (system(command) != 0) exit(2);
  CHECK(eodm_atlas_open(path, 0, &atlas) == EODM_OK, "open without tiles: %s", eodm_last_error());
  if (atlas) {
    const double p[2] = {1, 1}, two[4] = {1, 1, 2, 2}, r2[2] = {0, 0};
    double out[2];
    eodm_status s2[2];
    CHECK(isnan(eodm_atlas_distance(atlas, p, EODM_L1)), "distance on a missing tile");
    CHECK(strstr(eodm_last_error(), "tiles/") != NULL, "message '%s' does not name the tile", eodm_last_error());
    CHECK(eodm_atlas_check(atlas, p, 0, EODM_L1) == EODM_COLLISION, "check on a missing tile fails closed");
    CHECK(eodm_atlas_collides(atlas, p, 0, EODM_EUCLIDEAN) == 1, "collides on a missing tile fails closed");
    CHECK(eodm_atlas_closest(atlas, p, EODM_L1).status == EODM_OUTSIDE, "closest on a missing tile");
    CHECK(eodm_atlas_distance_batch(atlas, two, 2, out, EODM_L1) == EODM_ERROR_BAD_MAP && isnan(out[1]), "batch distance");
    CHECK(eodm_atlas_check_batch(atlas, two, r2, 2, s2, EODM_L1) == EODM_ERROR_BAD_MAP && s2[1] == EODM_COLLISION, "batch check");
    CHECK(isnan(eodm_atlas_signed_distance(atlas, p, EODM_L1)), "signed distance on a missing tile");
    double g[2] = {5, 5};
    CHECK(eodm_atlas_gradient(atlas, p, EODM_L1, g) == -1 && g[0] == 0 && g[1] == 0, "gradient on a missing tile");
    const eodm_motion m = eodm_atlas_first_contact(atlas, p, two + 2, 0.5, EODM_L1);
    CHECK(m.status == EODM_COLLISION && m.t == 0, "motion on a missing tile fails closed");
    CHECK(eodm_atlas_collides_motion(atlas, p, two + 2, 0.5, EODM_EUCLIDEAN) == 1, "collides motion on a missing tile");
    eodm_motion ms[2];
    CHECK(eodm_atlas_first_contact_batch(atlas, two, two, r2, 2, ms, EODM_L1) == EODM_ERROR_BAD_MAP &&
              ms[1].status == EODM_COLLISION, "batch motion");
    CHECK(eodm_atlas_errors(atlas) == 11, "failed queries counted: %llu", (unsigned long long)eodm_atlas_errors(atlas));
    eodm_atlas_close(atlas);
  }
}

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: %s EODMC WORK_DIR\n", argv[0]);
    return 2;
  }
  for (int round = 0; round < 12; ++round) checkMap(argv[1], argv[2], 2 + round % 2, round);
  checkErrors(argv[2]);
  if (failures) {
    fprintf(stderr, "%d failures\n", failures);
    return 1;
  }
  printf("C API: all checks passed\n");
  return 0;
}
