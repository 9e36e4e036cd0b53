// The atlas's motion checks (docs/atlas.md, "Motions"): the single map's walk along the segment
// (swept_sphere.hpp), with the atlas's exact checks proving pieces free, and each short piece
// solved against the boxes of every tile whose own obstacles the swept sphere can reach on it.
// A tile's own motion call is never asked: it clips the segment to the tile's extent, and a
// sphere outside that extent can still touch the tile's obstacles.
#include "atlas_queries.hpp"
#include "query_engine.hpp"
#include "swept_sphere.hpp"

namespace eodm {

namespace {

template <int D>
struct AtlasSweep {
  const AtlasQueries& a;

  // v (voxels, a rounding error off the extent at most) as the world point the checks take.
  void toWorld(const double* v, double* p) const {
    for (int k = 0; k < D; ++k) {
      const double w = std::min(std::max(v[k], double(a.m.extentLo[k])), double(a.m.extentHi[k]));
      p[k] = a.m.origin[k] + w * a.m.voxelSize;
    }
  }
  Status checkL1(const double* v, double R) const {
    double p[D];
    toWorld(v, p);
    return a.check(p, R * a.m.voxelSize, Metric::L1);
  }
  Status checkL2(const double* v, double R) const {
    double p[D];
    toWorld(v, p);
    return a.check(p, R * a.m.voxelSize, Metric::Euclidean);
  }
  // Every obstacle the sphere can touch on the span lies within `reach` of its middle: where
  // the tile holding the middle decides that radius, its map holds them all and its nodes'
  // lists solve the span as the single map's do; otherwise each tile whose own obstacles lie
  // within reach is solved against its box tree (which holds them: its map's boxes are the
  // source's over its reach, all real), and the least contact is the first.
  double exact(const detail::SweptSphere<D>& s, double from, double to, const double* mid, double reach) const {
    double p[D];
    toWorld(mid, p);
    AtlasQueries::Located q;
    if (!a.locate(p, q)) return kInf;  // not reached: mid is clamped into the extent
    const double bound = reach * a.m.voxelSize;
    if (a.decidedByTile(q, bound)) {
      const TileUse u = a.m.use(q.tile);
      return from == to ? QueryEngine<D>(*u).firstContactInTree(s, from, to)
                        : QueryEngine<D>(*u).firstContactThroughNodes(s, from, to);
    }
    double best = QueryEngine<D>(*a.m.use(q.tile)).firstContactInTree(s, from, to);
    a.forNeighbours(q, s.metric, &bound, [&](size_t i) {
      if (best > from) best = std::min(best, QueryEngine<D>(*a.m.use(i)).firstContactInTree(s, from, std::min(to, best)));
      return best <= from;  // nothing comes before the span's start
    });
    return best;
  }
};

template <int D>
Motion atlasMotion(const AtlasQueries& queries, const double* from, const double* to, double r, Metric metric,
                   bool anyContact) {
  const auto& m = queries.m;
  const detail::SweepFrame frame{m.origin, m.invVoxelSize, m.extentLo, m.extentHi};
  return detail::sweepSphere<D>(AtlasSweep<D>{queries}, frame, from, to, r, metric, anyContact);
}

}  // namespace

Motion Atlas::firstContact(const double* from, const double* to, double r, Metric metric) const {
  const AtlasQueries q{*impl_};
  return impl_->d == 2 ? atlasMotion<2>(q, from, to, r, metric, false) : atlasMotion<3>(q, from, to, r, metric, false);
}

bool Atlas::collides(const double* from, const double* to, double r, Metric metric) const {
  const bool any = true;  // any contact will do: the first need not be found
  const AtlasQueries q{*impl_};
  const Motion m = impl_->d == 2 ? atlasMotion<2>(q, from, to, r, metric, any) : atlasMotion<3>(q, from, to, r, metric, any);
  return m.status != Status::Free;
}

void Atlas::firstContact(const double* from, const double* to, const double* radii, size_t n, Motion* out,
                         Metric metric) const {
  const size_t d = static_cast<size_t>(impl_->d);
  for (size_t i = 0; i < n; ++i) out[i] = firstContact(from + i * d, to + i * d, radii[i], metric);
}

void Atlas::collides(const double* from, const double* to, const double* radii, size_t n, bool* out, Metric metric) const {
  const size_t d = static_cast<size_t>(impl_->d);
  for (size_t i = 0; i < n; ++i) out[i] = collides(from + i * d, to + i * d, radii[i], metric);
}

}  // namespace eodm
