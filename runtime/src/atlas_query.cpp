// The atlas's queries (docs/atlas.md, "Why the answers are exact"): the tile holding p answers
// with d_T, exact when its ball lies inside the tile's reach; otherwise the tiles whose own
// obstacles could lie nearer are asked through Map::obstacleDistance, and the least answer is
// the distance.
#include "atlas_queries.hpp"

namespace eodm {

double Atlas::distance(const double* p, Metric metric) const { return AtlasQueries{*impl_}.distance(p, metric); }
Status Atlas::check(const double* p, double r, Metric metric) const { return AtlasQueries{*impl_}.check(p, r, metric); }
bool Atlas::collides(const double* p, double r, Metric metric) const { return check(p, r, metric) != Status::Free; }
Hit Atlas::closest(const double* p, Metric metric) const { return AtlasQueries{*impl_}.closest(p, metric); }

void Atlas::distance(const double* points, size_t n, double* out, Metric metric) const {
  for (size_t i = 0; i < n; ++i) out[i] = distance(points + i * impl_->d, metric);
}
void Atlas::check(const double* points, const double* radii, size_t n, Status* out, Metric metric) const {
  for (size_t i = 0; i < n; ++i) out[i] = check(points + i * impl_->d, radii[i], metric);
}
void Atlas::collides(const double* points, const double* radii, size_t n, bool* out, Metric metric) const {
  for (size_t i = 0; i < n; ++i) out[i] = check(points + i * impl_->d, radii[i], metric) != Status::Free;
}

}  // namespace eodm
