# Boxes to a thesis .lin file, for the generators (maps/make_maps.sh, fuzz/make_corpus.sh).
# Input: a first line "D L" (dimension, levels), then box lines "lx ly [lz] hx hy [hz]"
# (half-open, voxels); '#' comment lines are copied, blank lines dropped. Each box is written as
# the largest aligned octree nodes inside it, locational codes as the thesis writes them: base
# 2^D digits, root first, leading zeros dropped ("0" for the root). Boxes may overlap.
function lcText(lc) { sub(/^0+/, "", lc); return lc == "" ? "0" : lc }
function cover(bx, by, bz, depth, lc,    size, half, c) {
  size = 2 ^ (L - depth)
  if (bx >= hx || bx + size <= lx || by >= hy || by + size <= ly) return
  if (D == 3 && (bz >= hz || bz + size <= lz)) return
  if (bx >= lx && bx + size <= hx && by >= ly && by + size <= hy &&
      (D == 2 || (bz >= lz && bz + size <= hz))) {
    print lcText(lc), depth
    return
  }
  half = size / 2
  # Child digit = 4z + 2y + x, the thesis order.
  for (c = 0; c < 2 ^ D; c++)
    cover(bx + (c % 2) * half, by + (int(c / 2) % 2) * half, bz + int(c / 4) * half, depth + 1, lc c)
}
NR == 1 {
  D = $1; L = $2; n = 2 ^ L
  print "levels " L
  print n, n, (D == 3 ? n : 0)
  next
}
/^#/ || NF == 0 { if ($0 != "") print; next }
{
  if (D == 2) { lx = $1; ly = $2; hx = $3; hy = $4; lz = 0; hz = 1 }
  else { lx = $1; ly = $2; lz = $3; hx = $4; hy = $5; hz = $6 }
  cover(0, 0, 0, 0, "")
}
