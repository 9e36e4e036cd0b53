// Verify::Full: every section's checksum and zero padding, then the structure: the leaf index reaches every node
// once, in Morton order, tiling the world; every node's items lie inside their tables; every
// function reference names a node of the right table; then, along the same walk, the geometry
// (obstacle_verifier.hpp): the black nodes are exactly the boxes' union and every stored bound
// holds. Not needed for safety (the query path clamps every index it reads); it tells a damaged
// or lying file from a good one, and where the damage is, before a planner relies on the answers.
#include <algorithm>
#include <climits>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "eodm/crc32c.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodm/morton.hpp"
#include "box_disjointness.hpp"
#include "map_verify.hpp"
#include "obstacle_verifier.hpp"
#include "open_failure.hpp"

namespace eodm {

namespace fmt = eodm::format;
using detail::fail;
using fmt::NodeKind;

template <int D>
struct ContentVerifier {
  const Map::State& m;
  const Map::Tables& t;
  const fmt::Header& h;
  const std::string& name;
  uint64_t stepsPerByte;  // the geometry's budget (obstacle_verifier.hpp, kStepsPerByte)
  detail::ObstacleVerifier<D>* obstacles = nullptr;  // the geometric checks, fed by the walk
  std::vector<bool> listStart{};        // the words of Lists where a list starts (lists())
  std::vector<uint32_t> sortedLists{};  // Lists with each list's boxes sorted

  // The file offset of record i of a section, for messages.
  uint64_t at(fmt::SectionId id, uint64_t i) const {
    const uint32_t k = static_cast<uint32_t>(id) - 1;
    return h.sections[k].offset + i * fmt::kSections[k].recordSize(D);
  }

  void checksums() const {
    const unsigned char* base = static_cast<const unsigned char*>(m.data);
    for (uint32_t i = 0; i < h.sectionCount; ++i) {
      const fmt::SectionEntry& s = h.sections[i];
      const uint32_t crc = crc32c::compute(base + s.offset, s.size);
      if (crc != s.crc32c)
        fail(name, s.offset,
             std::string("section ") + detail::sectionName(s.id) + " (" + std::to_string(s.size) +
                 " bytes) checksum mismatch (stored " + detail::hex(s.crc32c) + ", computed " + detail::hex(crc) + ")");
    }
  }

  // The bytes no section holds (after the header, between sections for their alignment, after
  // the last) are zero, as the writer leaves them: no checksum covers them, so this is what
  // makes every byte of a verified file one the writer chose.
  void padding() const {
    const unsigned char* base = static_cast<const unsigned char*>(m.data);
    uint64_t from = fmt::kHeaderSize;
    auto zeros = [&](uint64_t begin, uint64_t end) {
      for (uint64_t i = begin; i < end; ++i)
        if (base[i] != 0) fail(name, i, "padding byte is not zero (a byte no section holds)");
    };
    for (uint32_t i = 0; i < h.sectionCount; ++i) {
      const fmt::SectionEntry& s = h.sections[i];
      zeros(from, s.offset);  // open() checked that sections are in order, inside the file
      from = s.offset + s.size;
    }
    zeros(from, m.size);
  }

  // The walk over the index: every cell it reaches, in code order, must continue where the
  // previous one ended, and name the node that starts there or the one still covering it.
  struct Walk {
    uint64_t cursor = 0;       // next code the walk must reach
    uint64_t node = ~uint64_t{0};  // the node being covered
    uint64_t nodeBase = 0, nodeSpan = 0;
    uint64_t blackNodes = 0;
    bool gap = false;  // the walk jumped over cells outside the grid
    bool cellStart = false;  // the next reach is a top cell's first
    uint64_t cellFirst = 0;  // the first node of the current top cell
  };

  void reach(Walk& w, uint64_t node, uint64_t code, uint64_t cellSpan, int height, uint64_t where) const {
    if (code != w.cursor) fail(name, where, "the leaf index skips or repeats part of the world");
    w.cursor += cellSpan;
    const bool afterGap = w.gap;
    w.gap = false;
    if (node >= t.nodeCount) fail(name, where, "index entry names a node past Nodes");
    if (w.cellStart) w.cellFirst = node, w.cellStart = false;
    if (height > m.levels) fail(name, where, "index entry implies a node larger than the world");
    const uint64_t span = uint64_t{1} << (D * height);
    if (node == w.node) {
      if (span != w.nodeSpan || code < w.nodeBase || code + cellSpan > w.nodeBase + w.nodeSpan)
        fail(name, where, "index entries disagree about the size of node " + std::to_string(node));
      return;
    }
    const uint64_t expected = w.node + 1;  // ~0 + 1 = 0 for the first
    if (node != expected)
      fail(name, where, "the leaf index reaches node " + std::to_string(node) + " where node " +
                            std::to_string(expected) + " comes next (every node once, in Morton order)");
    // A node reaching past the grid is covered where it meets the grid, in pieces.
    if (w.nodeSpan != 0 && code != w.nodeBase + w.nodeSpan && !afterGap)
      fail(name, where, "node " + std::to_string(w.node) + " is not covered whole");
    if (!afterGap && code % span != 0) fail(name, where, "node " + std::to_string(node) + " is not aligned to its size");
    // After a gap the node may start before the cell that reaches it, never inside the last one.
    if (afterGap && w.nodeSpan != 0 && code - code % span < w.nodeBase + w.nodeSpan)
      fail(name, where, "node " + std::to_string(node) + " overlaps node " + std::to_string(w.node));
    w.node = node;
    w.nodeBase = code - code % span;
    w.nodeSpan = span;
    checkNode(node, height);
    if (t.nodes[node].kind() == NodeKind::Outside && meetsExtent(w.nodeBase, height))
      fail(name, where, "node " + std::to_string(node) + " is marked outside but lies in the extent");
    uint32_t base[D];
    morton::decode<D>(w.nodeBase, base);
    obstacles->node(node, base, height, where);
  }

  bool meetsExtent(uint64_t code, int height) const {
    uint32_t base[D];
    morton::decode<D>(code, base);
    for (int a = 0; a < D; ++a)
      if (uint64_t{base[a]} + (uint64_t{1} << height) <= m.extentLo[a] || base[a] >= m.extentHi[a]) return false;
    return true;
  }

  void walk(Walk& w, uint32_t entry, uint64_t code, int cellHeight, int topNodeHeight, uint64_t where, int depth) const {
    if (entry & fmt::kIndexBlock) {
      const uint64_t block = entry & ~fmt::kIndexBlock;
      if (block >= t.indexBlockCount) fail(name, where, "index entry names a block past IndexBlocks");
      if (cellHeight == 0 || depth > m.levels) fail(name, where, "index block below the finest level");
      for (uint64_t c = 0; c < (uint64_t{1} << D); ++c) {
        const uint64_t i = (block << D) + c;
        walk(w, t.indexBlocks[i], code + (c << (D * (cellHeight - 1))), cellHeight - 1, -1,
             at(fmt::SectionId::IndexBlocks, 0) + 4 * i, depth + 1);
      }
      return;
    }
    const int j = (entry >> fmt::kIndexSplitShift) & 7;
    if (j > cellHeight) fail(name, where, "index entry splits its cell below the finest level");
    const uint64_t first = entry & fmt::kIndexNodeMask;
    if (j == 0) {
      const int height = topNodeHeight >= 0 ? topNodeHeight : cellHeight;
      if (height < cellHeight) fail(name, where, "top cell names a node smaller than itself");
      reach(w, first, code, uint64_t{1} << (D * cellHeight), height, where);
      return;
    }
    if (topNodeHeight >= 0 && topNodeHeight != cellHeight - j)
      fail(name, where, "top cell's node height disagrees with its entry");
    const uint64_t span = uint64_t{1} << (D * (cellHeight - j));
    for (uint64_t k = 0; k < (uint64_t{1} << (D * j)); ++k) reach(w, first + k, code + k * span, span, cellHeight - j, where);
  }

  void index() const {
    Walk w;
    const int topHeight = m.levels - m.topLevels;
    // The grid's cells in Morton order, which is the order of the nodes.
    std::vector<std::pair<uint64_t, uint64_t>> cells;  // (code, index)
    const uint64_t topCount = uint64_t{m.topDims[0]} * m.topDims[1] * m.topDims[2];
    cells.reserve(topCount);
    for (uint64_t c = 0; c < topCount; ++c) {
      uint32_t base[3];
      fmt::gridCellBase(c, 3, m.topLo, m.topDims, topHeight, base);
      cells.push_back({morton::encode<D>(base), c});
    }
    std::sort(cells.begin(), cells.end());
    for (const auto& [code, c] : cells) {
      if (code != w.cursor) {
        if (code < w.cursor) fail(name, at(fmt::SectionId::TopCells, c), "the top grid repeats part of the world");
        w.cursor = code;
        w.gap = true;
      }
      const fmt::TopCell& top = t.topCells[c];
      const uint64_t where = at(fmt::SectionId::TopCells, c);
      const uint64_t nodesBefore = w.node;
      w.cellStart = true;
      walk(w, top.index, code, topHeight, (top.index & fmt::kIndexBlock) ? -1 : top.nodeHeight, where, 0);
      obstacles->topCell(top, w.cellFirst, w.node, where);
      if ((top.flags & fmt::kCellBlack) && (w.node != nodesBefore + 1 && w.node != nodesBefore))
        fail(name, where, "top cell is marked black but holds several nodes");
      if ((top.flags & fmt::kCellBlack) && !t.nodes[w.node].black())
        fail(name, where, "top cell is marked black but its node is not");
    }
    if (w.node + 1 != t.nodeCount)
      fail(name, at(fmt::SectionId::Nodes, 0), "the leaf index does not reach every node");
  }

  // Every TopLower byte bounds the distance over its cell from below.
  void lowerGrid() const {
    if (t.topLowerMask == 0) return;  // a file before 2.2
    const int height = m.lowerShift;
    const uint64_t count = h.sections[static_cast<uint32_t>(fmt::SectionId::TopLower) - 1].size;
    for (uint64_t c = 0; c < count; ++c) {
      uint32_t base[D];
      fmt::gridCellBase(c, D, m.lowerLo, m.lowerDims, height, base);
      obstacles->lowerGridCell(t.topLower[c], base, height, at(fmt::SectionId::TopLower, c));
    }
  }

  // The Lists section as the writer lays it out (docs/format.md, Lists): lists one after another
  // from word 0, each a count from 1 to the box count, then that many distinct box indices.
  // Read once, in one pass, so that the work is bounded by the section's size: a list that many
  // nodes name is checked, and its boxes sorted for the geometry's membership tests, once (a
  // lying file of 32,768 nodes naming one list of 10^6 entries cost 32,768 sorts of it).
  void lists() {
    listStart.assign(t.listCount, false);
    sortedLists.assign(t.lists, t.lists + t.listCount);
    std::vector<uint64_t> seenIn(t.boxCount, UINT64_MAX);  // the list that last named each box
    for (uint64_t list = 0; list < t.listCount;) {
      const uint64_t count = t.lists[list], where = at(fmt::SectionId::Lists, list);
      const std::string what = "the list at word " + std::to_string(list) + " of Lists";
      if (count > t.listCount - list - 1)
        fail(name, where, "a list past the Lists section: " + what + " counts " + std::to_string(count) + " boxes");
      if (count == 0) fail(name, where, what + " is an empty candidate list");
      if (count > t.boxCount)
        fail(name, where, what + " counts " + std::to_string(count) + " boxes, more than the " +
                              std::to_string(t.boxCount) + " stored");
      for (uint64_t k = list + 1; k <= list + count; ++k) {
        const uint32_t box = t.lists[k];
        if (box >= t.boxCount) fail(name, at(fmt::SectionId::Lists, k), "list entry names a box past Boxes");
        if (seenIn[box] == list)
          fail(name, at(fmt::SectionId::Lists, k), what + " names box " + std::to_string(box) + " twice");
        seenIn[box] = list;
      }
      std::sort(sortedLists.begin() + static_cast<std::ptrdiff_t>(list + 1),
                sortedLists.begin() + static_cast<std::ptrdiff_t>(list + 1 + count));
      listStart[list] = true;
      if (m.euclideanLists) list = euclideanPart(list, list + count + 1, what, seenIn);
      else list += count + 1;
    }
  }

  // The Euclidean part (2.3) of the list `what` at word `list`, starting at word `part`: a count,
  // or kNoEuclideanList, then that many boxes, none named twice in the list or its part (seenIn
  // marks the list's own with `list`). Returns the word after it. That the part holds a box nearest in L2
  // everywhere on the node, only the rebuild proves (docs/format.md, "What verify proves").
  uint64_t euclideanPart(uint64_t list, uint64_t part, const std::string& what, std::vector<uint64_t>& seenIn) const {
    if (part >= t.listCount)
      fail(name, at(fmt::SectionId::Lists, part), what + " ends the section without its Euclidean part");
    const uint64_t count = t.lists[part];
    if (count == fmt::kNoEuclideanList) return part + 1;
    const uint64_t where = at(fmt::SectionId::Lists, part);
    if (count > t.listCount - part - 1)
      fail(name, where, "a Euclidean part past the Lists section: " + what + " counts " + std::to_string(count) + " more boxes");
    if (count > t.boxCount)
      fail(name, where, what + "'s Euclidean part counts " + std::to_string(count) + " boxes, more than the " +
                            std::to_string(t.boxCount) + " stored");
    for (uint64_t k = part + 1; k <= part + count; ++k) {
      const uint32_t box = t.lists[k];
      if (box >= t.boxCount) fail(name, at(fmt::SectionId::Lists, k), "Euclidean list entry names a box past Boxes");
      if (seenIn[box] == list)
        fail(name, at(fmt::SectionId::Lists, k), what + " names box " + std::to_string(box) + " twice");
      seenIn[box] = list;
    }
    return part + 1 + count;
  }

  // A node's or a brick's list is one that lists() read: O(1) however long it is.
  void checkList(uint64_t list, uint64_t where, const char* who) const {
    if (list >= t.listCount) fail(name, where, std::string(who) + " has a list past the Lists section");
    if (!listStart[list])
      fail(name, where, std::string(who) + " names word " + std::to_string(list) + " of Lists, where no list starts");
  }

  void checkNode(uint64_t i, int height) const {
    const fmt::NodeRecord& r = t.nodes[i];
    const uint64_t where = at(fmt::SectionId::Nodes, i);
    const std::string who = "node " + std::to_string(i);
    switch (r.kind()) {
      case NodeKind::Black:
      case NodeKind::Bounded:
      case NodeKind::Outside: break;
      case NodeKind::Box:
        if (r.item() >= t.boxCount) fail(name, where, who + " names a box past the Boxes section");
        break;
      case NodeKind::List: checkList(r.item(), where, who.c_str()); break;
      case NodeKind::Faces: {
        uint64_t k = r.item();
        for (int n = 0;; ++n) {
          if (k >= t.faceCount || n >= 2 * D) fail(name, where, who + " has faces past the Faces section");
          if (t.faces[k].last()) break;
          ++k;
        }
        break;
      }
      case NodeKind::Brick:
        if (r.item() >= t.brickCount) fail(name, where, who + " names a brick past the Bricks section");
        if (height != fmt::brickLevels(D)) fail(name, where, who + " is a brick of the wrong size");
        checkList(t.bricks[r.item()].list, at(fmt::SectionId::Bricks, r.item()), ("brick " + std::to_string(r.item())).c_str());
        break;
      default: fail(name, where, who + " has an unknown kind");
    }
  }

  static bool validRef(uint32_t ref, uint64_t cells, uint64_t inners) {
    if (ref == fmt::kNoRef) return true;
    return (ref & fmt::kInnerBit) ? (ref & ~fmt::kInnerBit) < inners : ref < cells;
  }

  void functions() const {
    // Faces and function nodes refer to nodes of the right dimension.
    const uint64_t faceCells = D == 2 ? t.cell1Count : t.cell2Count;
    const uint64_t faceInners = D == 2 ? t.inner1Count : t.inner2Count;
    for (uint64_t i = 0; i < t.faceCount; ++i)
      if (t.faces[i].face() >= 2 * D || !validRef(t.faces[i].ref, faceCells, faceInners))
        fail(name, at(fmt::SectionId::Faces, i), "face entry names a face or function that does not exist");
    // Every reference held by the records of one node table points into the tables it may name.
    auto checkRefs = [&](const auto* records, uint64_t count, fmt::SectionId id, uint64_t cells, uint64_t inners,
                         auto refsOf, const char* what) {
      for (uint64_t i = 0; i < count; ++i)
        for (uint32_t ref : refsOf(records[i]))
          if (!validRef(ref, cells, inners)) fail(name, at(id, i), what);
    };
    checkRefs(t.inner1, t.inner1Count, fmt::SectionId::Inner1, t.cell1Count, t.inner1Count,
              [](const fmt::Inner1& r) -> const auto& { return r.child; }, "Inner1 child does not exist");
    checkRefs(t.inner2, t.inner2Count, fmt::SectionId::Inner2, t.cell2Count, t.inner2Count,
              [](const fmt::Inner2& r) -> const auto& { return r.child; }, "Inner2 child does not exist");
    checkRefs(t.cell2, t.cell2Count, fmt::SectionId::Cell2, t.cell1Count, t.inner1Count,
              [](const fmt::Cell2& r) -> const auto& { return r.edge; }, "Cell2 edge function does not exist");
  }

  void boxes() const {
    const int64_t world = int64_t{1} << m.levels;
    for (uint64_t i = 0; i < t.boxCount; ++i) {
      const int32_t* b = t.boxes + 2 * D * i;
      for (int a = 0; a < D; ++a)
        if (b[a] < 0 || b[a] >= b[D + a] || b[D + a] > world)
          fail(name, at(fmt::SectionId::Boxes, i), "box " + std::to_string(i) + " is empty or outside the world");
    }
  }

  // Each box tree node's bounds are exactly the bounding box of its boxes; returns them.
  void boxTreeNode(uint64_t node, uint64_t first, uint64_t count, int32_t* lo, int32_t* hi) const {
    if (count <= fmt::kBoxTreeLeafBoxes) {
      for (int a = 0; a < D; ++a) lo[a] = INT32_MAX, hi[a] = INT32_MIN;
      for (uint64_t i = first; i < first + count; ++i)
        for (int a = 0; a < D; ++a)
          lo[a] = std::min(lo[a], t.boxes[2 * D * i + a]), hi[a] = std::max(hi[a], t.boxes[2 * D * i + D + a]);
    } else {
      const uint64_t half = count / 2;
      int32_t l2[D], h2[D];
      boxTreeNode(node + 1, first, half, lo, hi);
      boxTreeNode(node + 1 + fmt::boxTreeNodes(half), first + half, count - half, l2, h2);
      for (int a = 0; a < D; ++a) lo[a] = std::min(lo[a], l2[a]), hi[a] = std::max(hi[a], h2[a]);
    }
    const int32_t* b = t.boxTree + 2 * D * node;
    for (int a = 0; a < D; ++a)
      if (b[a] != lo[a] || b[D + a] != hi[a])
        fail(name, at(fmt::SectionId::BoxTree, node), "box tree node " + std::to_string(node) + " does not bound its boxes");
  }

  // No two boxes overlap with volume (touching faces may): once, over them all, in O(n log^2 n)
  // (box_disjointness.hpp), where a check per mixed node of every pair it holds cost the square of
  // the boxes that a lying file puts in one node, or crosses many nodes with.
  void disjointBoxes() const {
    uint64_t a = 0, b = 0;
    if (detail::BoxDisjointness<D>(t.boxes, t.boxCount).findOverlap(a, b))
      fail(name, at(fmt::SectionId::Boxes, b),
           "boxes " + std::to_string(a) + " and " + std::to_string(b) + " overlap (the boxes must be disjoint)");
  }

  void boxTree() const {
    if (t.boxCount == 0) return;
    int32_t lo[D], hi[D];
    boxTreeNode(0, 0, t.boxCount, lo, hi);
  }

  uint64_t run() {
    checksums();
    padding();
    boxes();
    boxTree();
    disjointBoxes();
    functions();
    lists();
    detail::ObstacleVerifier<D> geometry(t, sortedLists.data(), m.levels, m.boundShift, name, m.size, stepsPerByte);
    obstacles = &geometry;
    index();
    lowerGrid();
    geometry.finish(at(fmt::SectionId::Boxes, 0));
    return geometry.steps();
  }

  static uint64_t check(const Map& map, const std::string& name, uint64_t stepsPerByte) {
    return ContentVerifier{map.s_, map.s_.t, map.header(), name, stepsPerByte}.run();
  }
};

namespace detail {

uint64_t verifyContents(const Map& map, const std::string& name, uint64_t stepsPerByte) {
  return map.dimension() == 2 ? ContentVerifier<2>::check(map, name, stepsPerByte)
                              : ContentVerifier<3>::check(map, name, stepsPerByte);
}

}  // namespace detail

void Map::verifyContents(const std::string& name) const {
  detail::verifyContents(*this, name, detail::kStepsPerByte);
}

}  // namespace eodm
