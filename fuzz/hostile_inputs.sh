#!/usr/bin/env bash
# The hostile-input table of docs/fuzzing.md: one input per malformed-input class, written to a
# scratch directory and given to eodmc; for each, the message, the exit status, the peak memory
# and the time (/usr/bin/time). The same classes are pass/fail tests in
# tests/hostile_input_test.cpp; this script only measures.
#   bash fuzz/hostile_inputs.sh [build-dir]      (default: build)
set -uo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
eodmc=$(cd "${1:-build}" && pwd)/compiler/eodmc
tests=$(dirname "$(dirname "$eodmc")")/tests/eodm_tests
[ -x "$eodmc" ] || { echo "hostile_inputs.sh: $eodmc not found: build it first" >&2; exit 1; }
command -v /usr/bin/time > /dev/null || { echo "hostile_inputs.sh: /usr/bin/time is needed (Debian: time)" >&2; exit 1; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"

bt() { printf '# Octomap OcTree binary file\n%bdata\n\x01\x00' "$1"; }
pgm() { printf 'P5\n%s\n255\n' "$1"; head -c "$2" /dev/zero; }
yaml() { printf 'image: %s\nresolution: %s\norigin: [0, 0, 0]\n%b' "$1" "${2:-0.05}" "${3:-}"; }
png_header() {  # a PNG signature and an IHDR declaring $1 x $2 pixels, then nothing
  python3 - "$1" "$2" <<'EOF'
import struct, sys, zlib
w, h = int(sys.argv[1]), int(sys.argv[2])
def chunk(t, d): return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
sys.stdout.buffer.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 0, 0, 0, 0)) +
                        chunk(b'IDAT', zlib.compress(b'\0' * (w + 1) * 4)) + chunk(b'IEND', b''))
EOF
}

# name | how the input is made | the eodmc arguments
bt 'id OcTree\nsize 0x08\nres 0.1\n' > hex-size.bt
bt 'id OcTree\nsize 1.5\nres 0.1\n' > fraction-size.bt
bt 'id OcTree\nsize 2\nres 1e307\n' > huge-res.bt
bt 'id OcTree\nsize 2\nres 0.1\nres 0.2\n' > twice-res.bt
bt 'id Bogus\nsize 2\nres 0.1\n' > bogus-id.bt
bt 'id OcTree\nsize 4000000000\nres 0.1\n' > declared-nodes.bt
pgm '65536 65536' 80 > huge.pgm && yaml huge.pgm > huge-pgm.yaml
png_header 60000 60000 > bomb.png && yaml bomb.png > bomb-png.yaml
png_header 70000 1 > wide.png && yaml wide.png > wide-png.yaml
pgm '2 2' 4 > ok.pgm
yaml ok.pgm 1e-320 > tiny-resolution.yaml
yaml ok.pgm 0.05 'occupied_thresh: 5\n' > bad-threshold.yaml
yaml ok.pgm 0.05 'mode: raw\n' > raw-mode.yaml
yaml ok.pgm 0.05 'resolution: 0.1\n' > twice-key.yaml
printf 'type octile\nheight 65536\nwidth 65536\nmap\n' > claim.map
printf 'type octile\nheight 2.5\nwidth 2\nmap\n..\n..\n' > fraction.map
printf 'type octile\nheight 1\nwidth 2\nmap\n..\n..\n' > more-rows.map
mkfifo fifo.map fifo.eodm
printf 'P5\n2 2\n100\n\0\0\310\0' > above-maxval.pgm && yaml above-maxval.pgm > above-maxval.yaml
printf 'image: "ok.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n' > open-quote.yaml
printf 'image: ok#1.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n' > hash-name.yaml
printf '2\n4 4 0\n0 2\n' > one.lin
cp one.lin self.lin
"$eodmc" build one.lin -o one.zst --zstd -q && cat one.zst one.zst > two-frames.zst
# Outputs over inputs, and FIFOs in an atlas: its manifest, and every tile of a copy.
"$eodmc" build one.lin -o one.eodm -q
printf '1 1 0.5\n' > q.txt
"$eodmc" atlas build one.lin -o one.atlas --tile-size 2 -q
mkdir -p fifo.atlas/tiles && mkfifo fifo.atlas/manifest.eodm-atlas
cp -r one.atlas fifo-tiles.atlas && for t in fifo-tiles.atlas/tiles/*; do rm "$t" && mkfifo "$t"; done
{ printf '4\n16 16 0\n'; head -c 30000000 /dev/zero | tr '\0' '7'; printf ' 4\n'; } > long-token.lin
head -c 2147483648 /dev/zero | zstd -q -3 --stream-size=2147483648 -c > zeros.zst 2> /dev/null ||
  echo "(zstd not installed: the packed cases are skipped)" >&2
# Maps that lie, their checksums recomputed (format/include/eodm/format.hpp's layout): a box
# grown into free space with its box tree bounds to match, a candidate list naming another box,
# and the candidate lists of two list nodes swapped (the $3-th pair of list nodes with different
# lists: the first whose swap Verify::Full passes is kept).
"$eodmc" build "$root/maps/rooms-64.lin" -o honest.eodm -q
lie() {
  python3 - "$1" "$2" "${3:-0}" <<'EOF'
import struct, sys
def crc32c(data, table=[]):
    if not table:
        for i in range(256):
            c = i
            for _ in range(8): c = (c >> 1) ^ 0x82F63B78 if c & 1 else c >> 1
            table.append(c)
    c = 0xFFFFFFFF
    for b in data: c = table[(c ^ b) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF
b = bytearray(open('honest.eodm', 'rb').read())
count, d = struct.unpack_from('<I', b, 20)[0], b[12]
sec = {struct.unpack_from('<I', b, 176 + 24 * i)[0]: 176 + 24 * i for i in range(count)}
off = lambda sid: struct.unpack_from('<Q', b, sec[sid] + 8)[0]
if sys.argv[1] == 'grow':  # box 0's low x one voxel lower, and every box tree bound that held it
    lo = struct.unpack_from('<i', b, off(7))[0]
    struct.pack_into('<i', b, off(7), lo - 1)
    tree, n = off(12), struct.unpack_from('<Q', b, sec[12] + 16)[0] // (8 * d)
    for k in range(n):
        if struct.unpack_from('<i', b, tree + 8 * d * k)[0] == lo:
            struct.pack_into('<i', b, tree + 8 * d * k, lo - 1)
elif sys.argv[1] == 'swap':  # node records: a word (kind in bits 29-31, item below), two bounds
    nodes, n = off(1), struct.unpack_from('<Q', b, sec[1] + 16)[0] // 8
    lists = [i for i in range(n) if struct.unpack_from('<I', b, nodes + 8 * i)[0] >> 29 == 3]
    pairs = [(i, j) for i, j in zip(lists, lists[1:])
             if struct.unpack_from('<I', b, nodes + 8 * i)[0] != struct.unpack_from('<I', b, nodes + 8 * j)[0]]
    i, j = pairs[int(sys.argv[3])]
    wi, wj = struct.unpack_from('<I', b, nodes + 8 * i)[0], struct.unpack_from('<I', b, nodes + 8 * j)[0]
    struct.pack_into('<I', b, nodes + 8 * i, wj)
    struct.pack_into('<I', b, nodes + 8 * j, wi)
else:  # the first list's first box: the next one
    struct.pack_into('<I', b, off(6) + 4, struct.unpack_from('<I', b, off(6) + 4)[0] + 1)
for sid, at in sec.items():
    o, size = struct.unpack_from('<QQ', b, at + 8)
    struct.pack_into('<I', b, at + 4, crc32c(b[o:o + size]))
struct.pack_into('<I', b, 108, 0)
struct.pack_into('<I', b, 108, crc32c(b[:512]))
open(sys.argv[2], 'wb').write(b)
EOF
}
lie grow grown-box.eodm
lie list wrong-list.eodm
for k in $(seq 0 50); do lie swap swapped-lists.eodm "$k" && "$eodmc" verify --quick swapped-lists.eodm > /dev/null 2>&1 && break; done
# Maps that make verify's work or memory outgrow the file, written by the tests that refuse them
# (tests/verify_cost_test.cpp, tests/lying_map_test.cpp): 12,544 boxes permuted so that no box
# tree node prunes (0.93 MB), and 1,792 bytes whose header claims a rebuild of 12 M obstacle nodes.
if [ -x "$tests" ]; then
  EODM_VERIFY_COST_LATTICE=112 EODM_VERIFY_COST_UNPRUNED=unpruned.eodm "$tests" \
    --gtest_filter='VerifyCost.ABoxTreeThatDoesNotPrune*' > /dev/null
  EODM_HOLLOW_WORLD_MAP=hollow.eodm "$tests" --gtest_filter='LyingRebuild.TheRebuildIsBoundedBeforeItAllocates' > /dev/null
else
  echo "($tests not built: the unpruned and hollow maps are skipped)" >&2
fi
# PCD point clouds: headers that lie, truncation, points no sensor measures, compressed sizes
# that lie (pcd() writes a header of $1 points, DATA $2, then stdin).
pcd() { printf 'VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH %s\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %s\nDATA %s\n' "$1" "$1" "$2"; cat; }
head -c 120 /dev/zero | pcd 1000 binary > more-points.pcd
printf '0 0 0\n' | pcd 2 ascii | sed 's/^WIDTH 2$/WIDTH 4294967295/; s/^HEIGHT 1$/HEIGHT 4294967295/; s/^POINTS 2$/POINTS 18446744065119617025/' > huge-points.pcd
printf '0 0 0\n' | pcd 1 ascii | sed 's/^FIELDS x y z$/FIELDS x y w/' > no-z.pcd
printf '0 0 0\n' | pcd 1 ascii | sed 's/^TYPE F F F$/TYPE F F D/' > bad-type.pcd
printf '0 0 0\n' | pcd 1 ascii | sed 's/^DATA ascii$/DATA binary_lzma/' > bad-data.pcd
printf '0 0 0\n1 1 1\n2 2' | pcd 3 ascii > cut-line.pcd
printf '0 0 0\n1 inf 1\n' | pcd 2 ascii > inf-point.pcd
# binary_compressed: 8,400 bytes declared unpacked from 2 bytes, and a 4 GiB block declared.
printf '\x02\x00\x00\x00\xd0\x20\x00\x00\x1f\x00' | pcd 700 binary_compressed > lzf-ratio.pcd
printf '\xff\xff\xff\xff\xfc\xff\xff\xff' | pcd 357913941 binary_compressed > lzf-huge.pcd
awk 'BEGIN { srand(1); print 10; print 1024, 1024, 1024; for (i = 0; i < 20000; i++) {
  x = int(rand() * 1024); y = int(rand() * 1024); z = int(rand() * 1024); lc = "";
  for (l = 9; l >= 0; l--) lc = lc (int(z / 2^l) % 2 * 4 + int(y / 2^l) % 2 * 2 + int(x / 2^l) % 2);
  print lc, 10 } }' > scattered.lin

cases=(
  "OctoMap size in hex|build hex-size.bt -o out.eodm"
  "OctoMap fractional size|build fraction-size.bt -o out.eodm"
  "OctoMap res 1e307|build huge-res.bt -o out.eodm"
  "OctoMap key twice|build twice-res.bt -o out.eodm"
  "OctoMap unknown tree type|build bogus-id.bt -o out.eodm"
  "OctoMap 4e9 nodes declared, 1 present|build declared-nodes.bt -o out.eodm"
  "PGM 100 bytes declaring 65536 x 65536|build huge-pgm.yaml -o out.eodm"
  "PNG of 312 bytes declaring 60000 x 60000|build bomb-png.yaml -o out.eodm"
  "PNG 70000 x 1|build wide-png.yaml -o out.eodm"
  "yaml resolution 1e-320|build tiny-resolution.yaml -o out.eodm"
  "yaml occupied_thresh 5|build bad-threshold.yaml -o out.eodm"
  "yaml mode raw|build raw-mode.yaml -o out.eodm"
  "yaml key twice|build twice-key.yaml -o out.eodm"
  "MovingAI 41-byte header declaring 65536^2|build claim.map -o out.eodm"
  "MovingAI height 2.5|build fraction.map -o out.eodm"
  "MovingAI more rows than height|build more-rows.map -o out.eodm"
  "a FIFO as the map|build fifo.map -o out.eodm"
  "a FIFO as the map to verify|verify fifo.eodm"
  "a P5 pixel above maxval|build above-maxval.yaml -o out.eodm"
  "yaml image name with an unterminated quote|build open-quote.yaml -o out.eodm"
  "yaml image name with a #|build hash-name.yaml -o out.eodm"
  "--resolution 1e-320|build one.lin -o out.eodm --resolution 1e-320"
  "--origin 1e300,0|build one.lin -o out.eodm --origin 1e300,0"
  "the input as the output|build self.lin -o self.lin"
  "the map as its own pack output|pack one.eodm -o one.eodm"
  "the spheres as the query output|query one.eodm --in q.txt --out q.txt"
  "an atlas's manifest as the query output|atlas query one.atlas --in q.txt -o one.atlas/manifest.eodm-atlas"
  "an atlas pulled into itself|atlas pull one.atlas one.atlas"
  "a FIFO as an atlas's manifest|verify fifo.atlas"
  "a FIFO as the manifest of the atlas to update|atlas update fifo.atlas one.lin"
  "FIFOs as an atlas's tiles|query fifo-tiles.atlas --in q.txt"
  "info on two zstd frames|info two-frames.zst"
  "a 30 MB .lin token|build long-token.lin -o out.eodm"
  "20,000 scattered voxels, faces only, --max-memory 100M|build scattered.lin -o out.eodm --max-list-length 0 --max-memory 100M"
  "zstd frame of 66 KB declaring 2 GiB|unpack zeros.zst -o out.eodm"
  "info on that frame|info zeros.zst"
  "PCD POINTS 1000 over 120 bytes of data|build more-points.pcd -o out.eodm --resolution 0.1"
  "PCD WIDTH x HEIGHT of 2^64 points, ascii|build huge-points.pcd -o out.eodm --resolution 0.1"
  "PCD without z|build no-z.pcd -o out.eodm --resolution 0.1"
  "PCD TYPE D|build bad-type.pcd -o out.eodm --resolution 0.1"
  "PCD DATA binary_lzma|build bad-data.pcd -o out.eodm --resolution 0.1"
  "PCD cut inside its last point|build cut-line.pcd -o out.eodm --resolution 0.1"
  "PCD point at infinity|build inf-point.pcd -o out.eodm --resolution 0.1"
  "PCD 2 LZF bytes declared to unpack to 8400|build lzf-ratio.pcd -o out.eodm --resolution 0.1"
  "PCD LZF block declared 4 GiB, 8 bytes present|build lzf-huge.pcd -o out.eodm --resolution 0.1"
  "a map with a box grown into free space (checksums right)|verify grown-box.eodm"
  "a map whose candidate list names another box (checksums right)|verify wrong-list.eodm"
  "a map whose candidate lists were swapped (checksums right), install --full|install swapped-lists.eodm out.eodm --full"
  "a map whose 12,544 boxes are permuted so that its box tree never prunes (checksums right)|verify --quick unpruned.eodm"
  "1,792 bytes whose header claims a rebuild of 12 M obstacle nodes (checksums right)|verify hollow.eodm"
)
echo "| input | eodmc | exit | time | peak memory | message |"
echo "|---|---|---:|---:|---:|---|"
for c in "${cases[@]}"; do
  name=${c%%|*}
  args=${c#*|}
  case $args in *zeros.zst*) [ -s zeros.zst ] || continue ;; *unpruned.eodm | *hollow.eodm) [ -s "${args##* }" ] || continue ;; esac
  # shellcheck disable=SC2086
  timeout 120 /usr/bin/time -f "%e %M" -o time.txt "$eodmc" $args > out.txt 2> err.txt
  status=$?
  read -r secs kb < <(tail -1 time.txt)
  message=$(grep -m1 'eodmc: error' err.txt | sed 's/^eodmc: error: //; s/|/\\|/g' | cut -c1-150)
  [ -e out.eodm ] && message="$message (OUTPUT WRITTEN)"
  rm -f out.eodm
  printf '| %s | `eodmc %s` | %s | %s s | %s MB | %s |\n' "$name" "${args%% -o*}" "$status" "$secs" "$((kb / 1024))" "$message"
done
