#!/usr/bin/env bash
# Regenerates the bundled sample maps from their descriptions as boxes:
#   rooms-64.lin   3D, levels 6: four rooms with doors, furniture and a floating box
#   maze-128.lin   2D, levels 7: a 16x16-cell maze (deterministic, seeded generator)
# Each box [lo, hi) in voxels is written as the octree nodes that tile it (the largest aligned
# nodes inside it), so boxes may overlap: a .lin file's obstacle set is the union of its nodes.
# Needs only bash and a POSIX awk. Usage: bash maps/make_maps.sh [output-dir]
set -euo pipefail

out=${1:-"$(cd "$(dirname "$0")" && pwd)"}

# Boxes to .lin: maps/boxes_to_lin.awk, shared with the other generator.
box_to_lin() { awk -f "$(dirname "$0")/boxes_to_lin.awk"; }

# Rooms: x, y horizontal, z up; walls 2 voxels thick, 24 high. The inner wall at x = 31..33
# is deliberately off the octree grid, so it is cut into many small nodes.
rooms() {
  cat <<'EOF'
3 6
# rooms-64: four rooms in a 64^3 world (boxes lx ly lz hx hy hz, half-open, in voxels)
# floor
0 0 0  64 64 2
# outer walls
0 0 2  2 64 24
62 0 2  64 64 24
0 0 2  64 2 24
0 62 2  64 64 24
# wall between west and east, door at y 12..20 (2 voxels below the top: a lintel)
31 0 2  33 12 24
31 20 2  33 64 24
31 12 18  33 20 24
# wall between south and north rooms, a door in each half
0 40 2  10 42 24
16 40 2  46 42 24
52 40 2  64 42 24
# furniture
8 6 2  20 14 10
46 18 2  50 22 24
50 50 2  58 58 8
36 44 2  40 60 16
# a box hanging in the air (a lamp), for queries from below
20 48 14  26 54 18
EOF
}

# Maze: 16x16 cells of 8 voxels, walls 2 voxels thick centred on the cell lines (1 voxel at
# the world border), carved by a depth-first backtracker driven by the Park-Miller generator
# (exact in awk's doubles, so every awk gives the same maze).
maze() {
  awk -v seed=20240601 '
    function rnd(k) { seed = (seed * 16807) % 2147483647; return seed % k }
    function wall(lx, ly, hx, hy) {
      if (lx < 0) lx = 0; if (ly < 0) ly = 0; if (hx > 128) hx = 128; if (hy > 128) hy = 128
      print lx, ly, hx, hy
    }
    BEGIN {
      N = 16; P = 8
      print "2 7"
      print "# maze-128: a 16x16 maze of 8-voxel cells (boxes lx ly hx hy, half-open, in voxels)"
      for (i = 0; i < N; i++) for (j = 0; j < N; j++) { east[i, j] = 1; north[i, j] = 1 }
      sp = 0; sx[sp] = 0; sy[sp] = 0; seen[0, 0] = 1
      while (sp >= 0) {
        i = sx[sp]; j = sy[sp]; k = 0
        if (i + 1 < N && !seen[i + 1, j]) { cand[k] = 0; k++ }
        if (i > 0 && !seen[i - 1, j]) { cand[k] = 1; k++ }
        if (j + 1 < N && !seen[i, j + 1]) { cand[k] = 2; k++ }
        if (j > 0 && !seen[i, j - 1]) { cand[k] = 3; k++ }
        if (k == 0) { sp--; continue }
        m = cand[rnd(k)]
        if (m == 0) { east[i, j] = 0; i++ }
        else if (m == 1) { i--; east[i, j] = 0 }
        else if (m == 2) { north[i, j] = 0; j++ }
        else { j--; north[i, j] = 0 }
        seen[i, j] = 1; sp++; sx[sp] = i; sy[sp] = j
      }
      # border, with the entrance in the bottom-left cell and the exit in the top-right one
      wall(0, 0, 1, 128); wall(127, 0, 128, 128)
      wall(P, 0, 128, 1); wall(0, 127, 128 - P, 128)
      for (i = 0; i < N; i++) for (j = 0; j < N; j++) {
        if (i + 1 < N && east[i, j]) wall(P * (i + 1) - 1, P * j - 1, P * (i + 1) + 1, P * (j + 1) + 1)
        if (j + 1 < N && north[i, j]) wall(P * i - 1, P * (j + 1) - 1, P * (i + 1) + 1, P * (j + 1) + 1)
      }
    }
  '
}

rooms | box_to_lin > "$out/rooms-64.lin"
maze | box_to_lin > "$out/maze-128.lin"
echo "wrote $out/rooms-64.lin ($(wc -l < "$out/rooms-64.lin") lines), $out/maze-128.lin ($(wc -l < "$out/maze-128.lin") lines)"
