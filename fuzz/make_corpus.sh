#!/usr/bin/env bash
# Writes the fuzzers' seed corpora (docs/fuzzing.md):
#   fuzz/corpus/lin/   .lin files: the bundled maps/*.lin and a few small generated ones
#   fuzz/corpus/map/   those .lin files compiled by BUILD_DIR/compiler/eodmc, each twice: with
#                      the default candidate lists and with --max-list-length 0 (faces only)
#   and the readers', the atlas manifests' (with their tiles) and the request heads' (below)
# Seeds are (re)written under fixed names and nothing else is removed, so what the fuzzers have
# added to the corpora survives. A compiled map larger than MAX_SEED_BYTES (default 64 KiB) is
# left out: big seeds slow every execution down and the generated maps cover the same ground.
#
# Usage: bash fuzz/make_corpus.sh BUILD_DIR      (any build with eodmc, e.g. build or build-fuzz)
set -euo pipefail

if [ $# -ne 1 ]; then
  echo "usage: $0 BUILD_DIR" >&2
  exit 2
fi
build=$(cd "$1" && pwd)
cd "$(dirname "$0")/.."
eodmc="$build/compiler/eodmc"
[ -x "$eodmc" ] || { echo "make_corpus: $eodmc not found: build it first" >&2; exit 1; }
max_bytes=${MAX_SEED_BYTES:-65536}

lin=fuzz/corpus/lin
map=fuzz/corpus/map
mkdir -p "$lin" "$map"

# Boxes to .lin: maps/boxes_to_lin.awk, shared with the other generator.
boxes_to_lin() { awk -f "maps/boxes_to_lin.awk"; }

# "D L COUNT SEED" -> COUNT overlapping random nodes of the deepest three levels (Park-Miller,
# exact in awk's doubles, so the file is the same everywhere).
random_nodes_lin() {
  awk -v D="$1" -v L="$2" -v count="$3" -v seed="$4" '
    function rnd(k) { seed = (seed * 16807) % 2147483647; return seed % k }
    BEGIN {
      n = 2 ^ L; print L; print n, n, (D == 3 ? n : 0)
      for (i = 0; i < count; i++) {
        depth = L - rnd(3); lc = ""
        for (j = 0; j < depth; j++) lc = lc rnd(2 ^ D)
        sub(/^0+/, "", lc); print (lc == "" ? "0" : lc), depth
      }
    }'
}

# The small generated maps: both dimensions, an empty world, a full one, large sparse worlds,
# walls off the octree grid (many small nodes, long candidate lists and face functions),
# overlapping random nodes.
printf 'levels 3\n8 8 0\n# a 2D corner and a wall\n0 1\n12 2\n13 3\n31 3\n' > "$lin/tiny-2d.lin"
printf 'levels 3\n8 8 8\n7 1\n12 3\n\n# a comment\n25 2\n0 3\n' > "$lin/tiny-3d.lin"
printf 'levels 4\n16 16 16\n# no obstacle at all\n' > "$lin/empty-3d.lin"
printf '2\n4 4 0\n0 0\n' > "$lin/full-2d.lin"
printf '1\n2 2 2\n3 1\n' > "$lin/one-voxel-3d.lin"
# Large sparse worlds (levels 16) in a few KB: deep descents, distances far beyond the leaves.
printf 'levels 16\n65536 65536 65536\n1234567 16\n7 1\n' > "$lin/sparse-3d.lin"
printf 'levels 16\n65536 65536 0\n123 16\n3210 16\n33333 16\n' > "$lin/sparse-2d.lin"
boxes_to_lin > "$lin/walls-2d.lin" <<'EOF'
2 6
0 0 64 1
0 0 1 64
15 0 17 40
31 20 33 64
47 5 49 50
20 44 28 52
EOF
boxes_to_lin > "$lin/rooms-3d.lin" <<'EOF'
3 4
0 0 0 16 16 1
7 0 1 9 6 10
7 9 1 9 16 10
2 2 1 5 5 4
11 11 5 13 13 8
EOF
random_nodes_lin 2 7 120 20240612 > "$lin/random-2d.lin"
random_nodes_lin 3 4 40 4242 > "$lin/random-3d.lin"
cp maps/*.lin "$lin/"

made=0
skipped=()
for f in "$lin"/*.lin; do
  name=$(basename "$f" .lin)
  for variant in lists faces; do
    out="$map/$name-$variant.eodm"
    opts=()
    [ "$variant" = faces ] && opts=(--max-list-length 0)
    "$eodmc" build "$f" -o "$out" "${opts[@]}" > /dev/null
    if [ "$(stat -c %s "$out")" -gt "$max_bytes" ]; then
      rm -f "$out"
      skipped+=("$name-$variant")
    else
      made=$((made + 1))
    fi
  done
done
echo "make_corpus: $(ls "$lin" | wc -l) files in $lin, $(ls "$map" | wc -l) in $map ($made seed maps written${skipped:+; over $max_bytes bytes, left out: ${skipped[*]}})"

# The readers' corpora: small files of each kind, generated, plus the small real maps of
# ../shared/maps when it is there (read from there, never copied into the repository: the corpora
# are build products, ignored by git).
shared=../shared/maps
for d in octomap_bt octomap_ot movingai pgm png yaml zstd; do mkdir -p "fuzz/corpus/$d"; done
# .bt: one occupied leaf under the root (01 in child 0), and the tiny ORB-SLAM3 scan.
printf '# Octomap OcTree binary file\nid OcTree\nsize 2\nres 0.1\ndata\n\x01\x00' > fuzz/corpus/octomap_bt/one-leaf.bt
printf '# Octomap OcTree binary file\nid OcTree\nsize 3\nres 0.05\ndata\n\x03\x40\x00\x00' \
  > fuzz/corpus/octomap_bt/inner-and-free.bt
[ -f "$shared/octomap/orbslam3_tiny_map.bt" ] && cp "$shared/octomap/orbslam3_tiny_map.bt" fuzz/corpus/octomap_bt/
# .ot: per node a float log-odds and a child bitmask; a root with one occupied child.
printf '# Octomap OcTree file\nid OcTree\nsize 2\nres 0.1\ndata\n\x00\x00\x80\x3f\x01\x00\x00\x80\x3f\x00' \
  > fuzz/corpus/octomap_ot/two-nodes.ot
printf '# Octomap OcTree file\nid ColorOcTree\nsize 1\nres 0.2\ndata\n\x00\x00\x80\x3f\x10\x20\x30\x00' \
  > fuzz/corpus/octomap_ot/color.ot
# MovingAI and ROS maps.
printf 'type octile\nheight 3\nwidth 4\nmap\n@..T\n.W..\n..G.\n' > fuzz/corpus/movingai/small.map
[ -f "$shared/movingai/den312d.map" ] && cp "$shared/movingai/den312d.map" fuzz/corpus/movingai/
printf 'P5\n3 2\n255\n\x00\xfe\xcd\xff\x64\x00' > fuzz/corpus/pgm/small-p5.pgm
printf 'P2\n# a comment\n3 2\n255\n0 254 205\n255 100 0\n' > fuzz/corpus/pgm/small-p2.pgm
[ -f "$shared/ros/lse_arena.pgm" ] && cp "$shared/ros/lse_arena.pgm" fuzz/corpus/pgm/
printf 'image: ok.pgm\nresolution: 0.05\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n' \
  > fuzz/corpus/yaml/full.yaml
printf 'image: "ok.pgm"\nresolution: 1\norigin: [0, 0, 0]\nmode: trinary\n' > fuzz/corpus/yaml/quoted.yaml
# PNG and zstd seeds from eodmc itself: a render of a small map, and packed small maps.
"$eodmc" render "$map/tiny-2d-lists.eodm" -o fuzz/corpus/png/render.png --size 16 > /dev/null
for f in tiny-2d-lists tiny-3d-faces one-voxel-3d-lists; do
  [ -f "$map/$f.eodm" ] && "$eodmc" pack "$map/$f.eodm" -o "fuzz/corpus/zstd/$f.eodm.zst" > /dev/null
done
echo "make_corpus: readers' seeds in fuzz/corpus/{octomap_bt,octomap_ot,movingai,pgm,png,yaml,zstd}"

# Atlas manifests (atlas_manifest_fuzzer): small atlases of the generated maps, 2D and 3D, tiles
# of 1 to 32 voxels, halos 0 to 2. The manifests are the corpus; their tiles, named by content
# hash, all go to fuzz/corpus/atlas_tiles/, where the fuzzer opens what a manifest names.
mkdir -p fuzz/corpus/atlas_manifest fuzz/corpus/atlas_tiles
atlases=$(mktemp -d)
while read -r name tile halo; do
  out="$atlases/$name-$tile-$halo"
  "$eodmc" atlas build "$lin/$name.lin" -o "$out" --tile-size "$tile" --halo "$halo" -q
  cp "$out/manifest.eodm-atlas" "fuzz/corpus/atlas_manifest/$name-$tile-$halo.eodm-atlas"
  cp "$out"/tiles/*.eodm fuzz/corpus/atlas_tiles/
done <<'EOF'
tiny-2d 2 0
tiny-2d 4 1
walls-2d 16 2
random-2d 32 1
tiny-3d 4 0
rooms-3d 4 1
one-voxel-3d 1 0
EOF
rm -rf "$atlases"
echo "make_corpus: $(ls fuzz/corpus/atlas_manifest | wc -l) atlas manifests in fuzz/corpus/atlas_manifest, $(ls fuzz/corpus/atlas_tiles | wc -l) tiles in fuzz/corpus/atlas_tiles"

# Request heads (http_request_fuzzer): what a browser sends, and shapes the parser refuses.
http=fuzz/corpus/http_request
mkdir -p "$http"
printf 'GET / HTTP/1.1\r\nHost: 127.0.0.1:8765\r\nConnection: keep-alive\r\nUser-Agent: Mozilla/5.0 (X11; Linux x86_64)\r\nAccept: text/html,*/*;q=0.8\r\nAccept-Encoding: gzip, deflate, br\r\nAccept-Language: en-GB,en;q=0.9\r\n\r\n' > "$http/browser.txt"
printf 'GET /points.bin?t=1 HTTP/1.1\r\nHost: localhost:8765\r\n\r\n' > "$http/query.txt"
printf 'HEAD /map.eodm HTTP/1.0\r\n\r\n' > "$http/head-1.0.txt"
printf 'GET / HTTP/1.1\r\nHost: 127.0.0.1:8765\r\nhost: evil\r\n\r\n' > "$http/two-hosts.txt"
printf 'GET / HTTP/1.1\r\nHost: a\r\nContent-Length: 0\r\n\r\n' > "$http/content-length.txt"
printf 'GET / HTTP/1.1\nHost: a\n\n' > "$http/bare-lf.txt"
printf '\r\nPOST /x HTTP/1.1\r\nHost: a\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n' > "$http/chunked.txt"
echo "make_corpus: $(ls "$http" | wc -l) request heads in $http"

# PCD point clouds: ascii, binary (a padding field, an organized 2 x 2 cloud with a NaN point)
# and binary_compressed (one LZF literal run: its control byte, length - 1, then the bytes), and
# the first 64 points of the shared FAST-LIO map, its header made to say so.
mkdir -p fuzz/corpus/pcd
printf 'VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0 0 0 1\n1.5 2 -1 7\nnan 0 0 0\n' \
  > fuzz/corpus/pcd/small-ascii.pcd
python3 - "$shared/pointclouds/fastlio_mid360_scans.pcd" <<'PY'
import struct, sys
def header(fields, sizes, types, counts, width, height, data):
    return ('# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\n'
            'WIDTH %d\nHEIGHT %d\nVIEWPOINT 0.5 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n'
            % (fields, sizes, types, counts, width, height, width * height, data)).encode()
points = [(0.0, 0.0, 0.0), (1.25, -2.0, 0.5), (float('nan'), 0.0, 0.0), (3.0, 1.0, 2.0)]
records = b''.join(struct.pack('<fff', *p) + b'\0' * 4 + struct.pack('<Bd', 9, 0.5) for p in points)
open('fuzz/corpus/pcd/organized-binary.pcd', 'wb').write(
    header('x y z _ ring time', '4 4 4 1 1 8', 'F F F U U F', '1 1 1 4 1 1', 2, 2, 'binary') + records)
planes = b''.join(struct.pack('<%dd' % len(points), *[p[a] for p in points]) for a in range(3))
lzf = b''.join(bytes([len(planes[i:i + 32]) - 1]) + planes[i:i + 32] for i in range(0, len(planes), 32))
open('fuzz/corpus/pcd/doubles-compressed.pcd', 'wb').write(
    header('x y z', '8 8 8', 'F F F', '1 1 1', 4, 1, 'binary_compressed') +
    struct.pack('<II', len(lzf), len(planes)) + lzf)
try:
    data = open(sys.argv[1], 'rb').read()
    at = data.index(b'DATA binary\n') + 12
    open('fuzz/corpus/pcd/fastlio-64.pcd', 'wb').write(
        header('x y z intensity normal_x normal_y normal_z curvature', '4 4 4 4 4 4 4 4', 'F F F F F F F F',
               '1 1 1 1 1 1 1 1', 64, 1, 'binary') + data[at:at + 64 * 32])
except (OSError, ValueError):
    pass
PY
echo "make_corpus: readers' seeds in fuzz/corpus/{octomap_bt,octomap_ot,movingai,pgm,png,yaml,zstd,pcd}"
