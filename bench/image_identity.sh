#!/usr/bin/env bash
# bench/image_identity.sh BASE_BIN NEW_BIN [OUTDIR]
#
# Are two builds of `twopass` bit-identical? For every scene of the library (scenes/manifest.json
# and every scenes/**/*.gltf, stress/ included) and the real country kitchen when present, with
# each binary: pass 1 once (fixed particles, --seed 1) saved to a .tp1 and the two files compared
# byte by byte (but for the 8 bytes of the pass-1 wall time, Pass1Statistics::seconds, and the
# header's checksum over them: TP1_SECONDS_OFFSET overrides where the time is); then every method (path, firstpass, final, guided) rendered for every camera of the
# scene (--camera all: the multi-frame loop runs too), the two-pass methods loading the binary's
# own .tp1. Each pair of EXRs is compared value by value, bit for bit, over every subimage and
# every channel (beauty, direct, indirect, firstpass, albedo, N, Z, elements, ...), by a small
# OpenImageIO program built on first use (its source is below). Metadata (renderSeconds, ...) is
# not compared. Before the first comparison the program proves on a real render that a 1-ulp
# change of any single channel, written to disk and read back, is caught in that channel.
#
# One row per (scene, method): identical, or the number of differing values, the largest
# absolute difference and the channel@camera where it is. Exit 0: all identical; 1: something
# differs; 2: bad usage, a failed run, or a broken comparator.
#
# Settings (environment):
#   PARTICLES=200000        pass-1 particles of the library scenes
#   KITCHEN_PARTICLES=200000  pass-1 particles of the country kitchen
#   SPP=8                   path/final/guided samples per pixel (firstpass keeps its default, 16)
#   WIDTH=96                image width; height from the first camera's aspect
#   THREADS=2  SEED=1
#   METHODS="path firstpass final guided"
#   CAMERAS=all             or "first" (each scene's default camera only)
#   SCENES=""               a subset: paths relative to scenes/ (or absolute), space-separated
#   KITCHEN=/work/shared/scenes/country-kitchen/kitchen.glb   (KITCHEN=none: skip it)
#   TOOLS_DIR=REPO/build-identity/tools   where the comparator is built
#   KEEP_TP1=1              keep the .tp1 files of scenes found identical (deleted otherwise)
# OUTDIR (default REPO/build-identity/image-identity) keeps every .tp1, EXR and log for a look
# after a failure; files there are overwritten.
set -euo pipefail

usage() {
  sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//' >&2
  exit 2
}
[[ $# -ge 2 && $# -le 3 ]] || usage
[[ $1 == -h || $1 == --help ]] && usage

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BASE_BIN=$(readlink -f "$1")
NEW_BIN=$(readlink -f "$2")
OUTDIR=${3:-$REPO/build-identity/image-identity}
for bin in "$BASE_BIN" "$NEW_BIN"; do
  [[ -x $bin ]] || { echo "image_identity: $bin is not an executable" >&2; exit 2; }
done
PARTICLES=${PARTICLES:-200000}
KITCHEN_PARTICLES=${KITCHEN_PARTICLES:-200000}
SPP=${SPP:-8}
WIDTH=${WIDTH:-96}
THREADS=${THREADS:-2}
SEED=${SEED:-1}
METHODS=${METHODS:-path firstpass final guided}
CAMERAS=${CAMERAS:-all}
SCENES=${SCENES:-}
KITCHEN=${KITCHEN:-/work/shared/scenes/country-kitchen/kitchen.glb}
TOOLS_DIR=${TOOLS_DIR:-$REPO/build-identity/tools}
mkdir -p "$OUTDIR" "$TOOLS_DIR"
OUTDIR=$(cd "$OUTDIR" && pwd)

# ---------------------------------------------------------------------------------------------
# The comparator: exr_bitdiff A1 B1 [A2 B2 ...] compares each pair bit for bit (every subimage,
# every channel, every pixel) and prints, tab-separated,
#   DIFF  <pair> <subimage> <channel> <differing values> <max |a-b|> <x> <y> <a> <b>
#   PAIR  <pair> identical|differ|error <channels> <values compared> <message>
#   TOTAL identical|differ|error <differing values> <max |a-b|> <channel of the max> <pair of the max> <channels>
# (pairs are numbered from 0; exit 0 identical, 1 differ, 2 error). A difference of a NaN or an
# infinity counts as inf; +0 against -0 differs with |a-b| = 0.
# exr_bitdiff --self-test IMAGE SCRATCH.exr: for each channel of IMAGE, one value moved by one ulp,
# written to SCRATCH.exr, read back and compared: it must differ in that channel only, once.
# exr_bitdiff --tp1 A B [OFFSET]: two pass-1 files byte for byte but for the pass-1 wall time and
# the checksum over it (see compareTp1).
# ---------------------------------------------------------------------------------------------
read -r -d '' COMPARATOR_SOURCE <<'CPP' || true
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

using namespace OIIO;

struct Image {
  std::vector<ImageSpec> specs;
  std::vector<std::vector<float>> pixels;  // per subimage, interleaved, converted to float
};

static bool readAll(const std::string& path, Image& image, std::string& error) {
  auto in = ImageInput::open(path);
  if (!in) {
    error = "cannot open " + path + ": " + OIIO::geterror();
    return false;
  }
  for (int sub = 0; in->seek_subimage(sub, 0); ++sub) {
    const ImageSpec spec = in->spec();
    std::vector<float> pixels(size_t(spec.width) * spec.height * std::max(1, spec.depth) * spec.nchannels);
    if (!in->read_image(sub, 0, 0, spec.nchannels, TypeDesc::FLOAT, pixels.data())) {
      error = "cannot read " + path + ": " + in->geterror();
      return false;
    }
    image.specs.push_back(spec);
    image.pixels.push_back(std::move(pixels));
  }
  in->close();
  if (image.specs.empty()) {
    error = path + ": no subimages";
    return false;
  }
  return true;
}

static uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

struct PairResult {
  enum { Identical, Differ, Error } status = Identical;
  std::string message;
  long long channels = 0, values = 0, differing = 0;
  double maxAbs = -1;  // -1: no difference
  std::string maxChannel;
};

static std::string typeOf(const ImageSpec& s, int c) {
  return (c < int(s.channelformats.size()) ? s.channelformats[c] : s.format).c_str();
}

static PairResult comparePair(int pair, const std::string& pathA, const std::string& pathB, bool print) {
  PairResult r;
  Image a, b;
  std::string error;
  if (!readAll(pathA, a, error) || !readAll(pathB, b, error)) {
    r.status = PairResult::Error;
    r.message = error;
    return r;
  }
  auto structural = [&](const std::string& what) {
    r.status = PairResult::Differ;
    r.maxAbs = std::numeric_limits<double>::infinity();
    r.maxChannel = "(structure)";
    r.message += (r.message.empty() ? "" : "; ") + what;
  };
  if (a.specs.size() != b.specs.size())
    structural(std::to_string(a.specs.size()) + " against " + std::to_string(b.specs.size()) + " subimages");
  const size_t subimages = std::min(a.specs.size(), b.specs.size());
  for (size_t sub = 0; sub < subimages; ++sub) {
    const ImageSpec &sa = a.specs[sub], &sb = b.specs[sub];
    if (sa.width != sb.width || sa.height != sb.height || sa.depth != sb.depth || sa.x != sb.x || sa.y != sb.y) {
      structural("subimage " + std::to_string(sub) + ": size " + std::to_string(sa.width) + "x" +
                 std::to_string(sa.height) + " against " + std::to_string(sb.width) + "x" + std::to_string(sb.height));
      continue;
    }
    if (sa.channelnames != sb.channelnames) {
      std::string na, nb;
      for (auto& n : sa.channelnames) na += (na.empty() ? "" : ",") + n;
      for (auto& n : sb.channelnames) nb += (nb.empty() ? "" : ",") + n;
      structural("subimage " + std::to_string(sub) + ": channels " + na + " against " + nb);
      continue;
    }
    const int nc = sa.nchannels;
    for (int c = 0; c < nc; ++c)
      if (typeOf(sa, c) != typeOf(sb, c))
        structural("channel " + sa.channelnames[c] + ": " + typeOf(sa, c) + " against " + typeOf(sb, c));
    const size_t pixels = a.pixels[sub].size() / size_t(nc);
    r.channels += nc;
    r.values += (long long)a.pixels[sub].size();
    for (int c = 0; c < nc; ++c) {
      long long count = 0;
      double worst = -1;
      size_t worstAt = 0;
      for (size_t p = 0; p < pixels; ++p) {
        const float va = a.pixels[sub][p * nc + c], vb = b.pixels[sub][p * nc + c];
        if (bits(va) == bits(vb)) continue;
        ++count;
        const double d = (std::isfinite(va) && std::isfinite(vb)) ? std::fabs(double(va) - double(vb))
                                                                  : std::numeric_limits<double>::infinity();
        if (d > worst) worst = d, worstAt = p;
      }
      if (!count) continue;
      r.status = PairResult::Differ;
      r.differing += count;
      const std::string name = sa.channelnames[c];
      if (worst > r.maxAbs) r.maxAbs = worst, r.maxChannel = name;
      if (print)
        std::printf("DIFF\t%d\t%zu\t%s\t%lld\t%.9g\t%zu\t%zu\t%.9g\t%.9g\n", pair, sub, name.c_str(), count, worst,
                    worstAt % size_t(sa.width), worstAt / size_t(sa.width), a.pixels[sub][worstAt * nc + c],
                    b.pixels[sub][worstAt * nc + c]);
    }
  }
  return r;
}

static const char* statusName(int s) { return s == PairResult::Identical ? "identical" : s == PairResult::Differ ? "differ" : "error"; }

static int selfTest(const std::string& path, const std::string& scratch) {
  Image image;
  std::string error;
  if (!readAll(path, image, error)) {
    std::printf("SELFTEST\tfail\t%s\n", error.c_str());
    return 2;
  }
  const ImageSpec& spec = image.specs[0];
  const int nc = spec.nchannels;
  const size_t pixels = image.pixels[0].size() / size_t(nc);
  int caught = 0;
  std::string failures;
  for (int c = 0; c < nc; ++c) {
    std::vector<float> changed = image.pixels[0];
    const size_t p = (pixels / 2 + size_t(c) * 7919) % pixels;  // a different pixel per channel
    float& v = changed[p * nc + c];
    v = std::isfinite(v) ? std::nextafter(v, std::numeric_limits<float>::infinity()) : 0.0f;
    ImageSpec out(spec.width, spec.height, nc, TypeDesc::FLOAT);
    out.channelnames = spec.channelnames;
    out.alpha_channel = spec.alpha_channel;
    out.z_channel = spec.z_channel;
    out.attribute("compression", "zip");
    auto writer = ImageOutput::create(scratch);
    if (!writer || !writer->open(scratch, out) || !writer->write_image(TypeDesc::FLOAT, changed.data()) ||
        !writer->close()) {
      std::printf("SELFTEST\tfail\tcannot write %s\n", scratch.c_str());
      return 2;
    }
    // Exactly one value may differ: the writer must not round anything else on the way.
    const PairResult r = comparePair(0, path, scratch, false);
    if (r.status == PairResult::Differ && r.differing == 1 && r.maxChannel == spec.channelnames[c])
      ++caught;
    else
      failures += " " + spec.channelnames[c];
  }
  std::printf("SELFTEST\t%s\t%d\t%d\t%s\n", caught == nc ? "ok" : "fail", caught, nc, failures.c_str());
  return caught == nc ? 0 : 1;
}

// Two pass-1 files byte by byte, except the two fields that hold a wall time: the pass-1
// seconds (Pass1Statistics::seconds, 8 bytes at `secondsOffset`) and the header's checksum over
// the payload (bytes 24-31). Prints
//   TP1 identical|differ|error <bytes> <differing bytes outside the masks> <first such offset> <seconds a> <seconds b> <message>
static int compareTp1(const std::string& pathA, const std::string& pathB, long secondsOffset) {
  auto slurp = [](const std::string& path, std::vector<unsigned char>& bytes) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    unsigned char buffer[1 << 16];
    size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) bytes.insert(bytes.end(), buffer, buffer + n);
    std::fclose(f);
    return true;
  };
  std::vector<unsigned char> a, b;
  if (!slurp(pathA, a) || !slurp(pathB, b)) {
    std::printf("TP1\terror\t0\t0\t-\t-\t-\tcannot read %s or %s\n", pathA.c_str(), pathB.c_str());
    return 2;
  }
  const size_t header = 32;
  if (a.size() < header || b.size() < header || std::memcmp(a.data(), "TWOPASS1", 8) || std::memcmp(b.data(), "TWOPASS1", 8)) {
    std::printf("TP1\terror\t0\t0\t-\t-\t-\tnot pass-1 files\n");
    return 2;
  }
  uint32_t versionA, versionB;
  std::memcpy(&versionA, a.data() + 8, 4);
  std::memcpy(&versionB, b.data() + 8, 4);
  std::string message = "version " + std::to_string(versionA);
  if (secondsOffset < 0) {
    // Solution file version 3 (pass1_solution/solution_file.cpp): 32 header bytes, sceneHash
    // (8), Pass1Settings (69; 94 from version 4), iterations (4), incrementalIterations (4),
    // particles (8), seconds.
    if (versionA == 3) secondsOffset = 32 + 8 + 69 + 4 + 4 + 8;
    else if (versionA == 4) secondsOffset = 32 + 8 + 94 + 4 + 4 + 8;
    else message += ": layout unknown here, set TP1_SECONDS_OFFSET; only the checksum is masked";
  }
  auto masked = [&](size_t i) {
    return (i >= 24 && i < 32) || (secondsOffset >= 0 && i >= size_t(secondsOffset) && i < size_t(secondsOffset) + 8);
  };
  long long outside = 0;
  long long first = -1;
  const size_t common = std::min(a.size(), b.size());
  for (size_t i = 0; i < common; ++i)
    if (a[i] != b[i] && !masked(i)) {
      ++outside;
      if (first < 0) first = (long long)i;
    }
  if (a.size() != b.size()) {
    message += "; sizes " + std::to_string(a.size()) + " and " + std::to_string(b.size());
    if (first < 0) first = (long long)common;
  }
  if (versionA != versionB) message += " against version " + std::to_string(versionB);
  double secondsA = NAN, secondsB = NAN;
  if (secondsOffset >= 0 && size_t(secondsOffset) + 8 <= common) {
    std::memcpy(&secondsA, a.data() + secondsOffset, 8);
    std::memcpy(&secondsB, b.data() + secondsOffset, 8);
    // A wrong offset shows as a wall time no pass 1 takes.
    if (!(secondsA >= 0 && secondsA < 1e7 && secondsB >= 0 && secondsB < 1e7)) {
      std::printf("TP1\terror\t%zu\t0\t-\t%.4g\t%.4g\tthe masked field at offset %ld holds no time: "
                  "wrong TP1_SECONDS_OFFSET?\n", a.size(), secondsA, secondsB, secondsOffset);
      return 2;
    }
  }
  const bool same = outside == 0 && a.size() == b.size() && versionA == versionB;
  std::printf("TP1\t%s\t%zu\t%lld\t%lld\t%.4g\t%.4g\t%s\n", same ? "identical" : "differ", a.size(), outside, first,
              secondsA, secondsB, message.c_str());
  return same ? 0 : 1;
}

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--self-test") return selfTest(argv[2], argv[3]);
  if ((argc == 4 || argc == 5) && std::string(argv[1]) == "--tp1")
    return compareTp1(argv[2], argv[3], argc == 5 ? std::atol(argv[4]) : -1);
  if (argc < 3 || (argc - 1) % 2) {
    std::fprintf(stderr, "usage: exr_bitdiff A1 B1 [A2 B2 ...] | --self-test IMAGE SCRATCH.exr | --tp1 A B [OFFSET]\n");
    return 2;
  }
  int status = PairResult::Identical;
  long long differing = 0, channels = 0;
  double maxAbs = -1;
  std::string maxChannel = "-";
  int maxPair = -1;
  for (int i = 1, pair = 0; i + 1 < argc; i += 2, ++pair) {
    const PairResult r = comparePair(pair, argv[i], argv[i + 1], true);
    std::printf("PAIR\t%d\t%s\t%lld\t%lld\t%s\n", pair, statusName(r.status), r.channels, r.values,
                r.message.empty() ? "-" : r.message.c_str());
    status = std::max(status, int(r.status));
    differing += r.differing;
    channels = std::max(channels, r.channels);
    if (r.status == PairResult::Differ && r.maxAbs > maxAbs) maxAbs = r.maxAbs, maxChannel = r.maxChannel, maxPair = pair;
  }
  std::printf("TOTAL\t%s\t%lld\t%.9g\t%s\t%d\t%lld\n", statusName(status), differing, maxAbs < 0 ? 0.0 : maxAbs,
              maxChannel.c_str(), maxPair, channels);
  return status;
}
CPP

COMPARATOR=$TOOLS_DIR/exr_bitdiff
build_comparator() {
  local src=$TOOLS_DIR/exr_bitdiff.cpp
  if [[ ! -f $src ]] || [[ $(cat "$src") != "$COMPARATOR_SOURCE" ]]; then
    printf '%s\n' "$COMPARATOR_SOURCE" >"$src"
  fi
  if [[ ! -x $COMPARATOR || $src -nt $COMPARATOR ]]; then
    echo "image_identity: building the comparator $COMPARATOR" >&2
    # shellcheck disable=SC2046
    c++ -std=c++17 -O2 -Wall -Wextra -o "$COMPARATOR.tmp" "$src" \
      $(pkg-config --cflags --libs OpenImageIO 2>/dev/null || echo -lOpenImageIO -lOpenImageIO_Util)
    mv "$COMPARATOR.tmp" "$COMPARATOR"
  fi
}
build_comparator

# ---------------------------------------------------------------------------------------------
# The scenes.
# ---------------------------------------------------------------------------------------------
scene_list() {
  {
    if [[ -f $REPO/scenes/manifest.json ]] && command -v python3 >/dev/null; then
      python3 -c 'import json,sys; [print(k) for k in json.load(open(sys.argv[1]))["scenes"]]' \
        "$REPO/scenes/manifest.json"
    fi
    (cd "$REPO/scenes" && find . -name '*.gltf' -not -path './tools/*' | sed 's|^\./||')
  } | sort -u
}
declare -a SCENE_PATHS=() SCENE_LABELS=() SCENE_PARTICLES=()
if [[ -n $SCENES ]]; then
  for s in $SCENES; do
    if [[ $s == /* ]]; then SCENE_PATHS+=("$s"); SCENE_LABELS+=("$(basename "$(dirname "$s")")/$(basename "$s")")
    else SCENE_PATHS+=("$REPO/scenes/$s"); SCENE_LABELS+=("$s"); fi
    SCENE_PARTICLES+=("$PARTICLES")
  done
else
  while read -r s; do
    SCENE_PATHS+=("$REPO/scenes/$s"); SCENE_LABELS+=("$s"); SCENE_PARTICLES+=("$PARTICLES")
  done < <(scene_list)
  if [[ $KITCHEN != none && -f $KITCHEN ]]; then
    SCENE_PATHS+=("$KITCHEN"); SCENE_LABELS+=("shared/$(basename "$(dirname "$KITCHEN")")/$(basename "$KITCHEN")")
    SCENE_PARTICLES+=("$KITCHEN_PARTICLES")
  elif [[ $KITCHEN != none ]]; then
    echo "image_identity: $KITCHEN is absent: the country kitchen is skipped" >&2
  fi
fi

# ---------------------------------------------------------------------------------------------
# The runs.
# ---------------------------------------------------------------------------------------------
START=$SECONDS
DIFFERENT=0
ERRORS=0
ROWS=0
SELF_TESTED=0
fmt_row() { printf '%-38s %-10s %-10s %-8s %-12s %s\n' "$@"; }

# run LOG BIN ARGS...: the exit status, output in LOG.
run() {
  local log=$1
  shift
  local rc=0
  "$@" >"$log" 2>&1 || rc=$?
  return $rc
}

echo "image_identity: base $BASE_BIN"
echo "image_identity: new  $NEW_BIN"
echo "image_identity: ${#SCENE_PATHS[@]} scenes; pass 1 $PARTICLES particles (country kitchen $KITCHEN_PARTICLES)," \
  "--seed $SEED, --threads $THREADS; renders $WIDTH wide, --spp $SPP (firstpass its default), cameras: $CAMERAS;" \
  "methods: $METHODS; output in $OUTDIR"
echo
fmt_row "scene" "method" "result" "cameras" "max|diff|" "channel@camera (differing values / values compared)"
fmt_row "-----" "------" "------" "-------" "---------" "---------------------------------------------------"

for i in "${!SCENE_PATHS[@]}"; do
  scene=${SCENE_PATHS[$i]}
  label=${SCENE_LABELS[$i]}
  particles=${SCENE_PARTICLES[$i]}
  scene_start=$SECONDS
  scene_different=$DIFFERENT
  scene_errors=$ERRORS
  dir=$OUTDIR/$(echo "$label" | tr '/' '_' | sed 's/\.[a-z]*$//')
  mkdir -p "$dir/base" "$dir/new"
  if [[ ! -f $scene ]]; then
    fmt_row "$label" "-" "ERROR" "-" "-" "scene file missing"
    ERRORS=$((ERRORS + 1)); continue
  fi

  # Resolution: WIDTH wide, the first camera's aspect (4:3 without one), for every camera.
  aspect=""
  if run "$dir/info.log" "$BASE_BIN" info "$scene"; then
    aspect=$(sed -n 's/^ *\[0\] .*, aspect \([0-9.eE+-]*\).*/\1/p' "$dir/info.log" | head -1)
  fi
  height=$(awk -v w="$WIDTH" -v a="${aspect:-1.3333333}" 'BEGIN { h = int(w / a + 0.5); print (h < 1 ? 1 : h) }')
  resolution=${WIDTH}x$height
  camera_args=()
  [[ $CAMERAS == all ]] && camera_args=(--camera all)

  # Pass 1, once per binary.
  pass1_ok=1
  for side in base new; do
    bin=$BASE_BIN; [[ $side == new ]] && bin=$NEW_BIN
    rm -f "$dir/$side/pass1.tp1"
    if ! run "$dir/$side/pass1.log" "$bin" pass1 "$scene" -o "$dir/$side/pass1.tp1" --particles "$particles" \
        --seed "$SEED" --threads "$THREADS" -q; then
      fmt_row "$label" "pass1" "ERROR" "-" "-" "$side binary failed: $(tail -1 "$dir/$side/pass1.log")"
      ERRORS=$((ERRORS + 1)); pass1_ok=0
    fi
  done
  ROWS=$((ROWS + 1))
  if [[ $pass1_ok == 1 ]]; then
    tp1_args=("$dir/base/pass1.tp1" "$dir/new/pass1.tp1")
    [[ -n ${TP1_SECONDS_OFFSET:-} ]] && tp1_args+=("$TP1_SECONDS_OFFSET")
    rc=0
    tp1=$("$COMPARATOR" --tp1 "${tp1_args[@]}") || rc=$?
    IFS=$'\t' read -r _ _ size outside first sa sb note <<<"$tp1"
    # Once per run: one flipped payload byte outside the masked fields must be caught.
    if [[ $i == 0 && $rc == 0 ]]; then
      scratch=$dir/selftest.tp1
      cp "$dir/base/pass1.tp1" "$scratch"
      offset=$((size / 2))
      byte=$(od -An -tu1 -j "$offset" -N1 "$scratch" | tr -d ' ')
      printf '%b' "\\$(printf %03o $((byte ^ 1)))" | dd of="$scratch" bs=1 seek="$offset" conv=notrunc status=none
      flipped=$("$COMPARATOR" --tp1 "$dir/base/pass1.tp1" "$scratch" "${tp1_args[@]:2}" || true)
      rm -f "$scratch"
      if [[ $(cut -f2,4,5 <<<"$flipped") != $'differ\t1\t'$offset ]]; then
        echo "image_identity: .tp1 self-test FAILED (byte $offset flipped): $flipped" >&2
        exit 2
      fi
      SELF_TEST_TEXT+="pass1 .tp1 byte $offset of $size; "
    fi
    if [[ $rc == 0 ]]; then
      fmt_row "$label" "pass1" "identical" "-" "0" ".tp1 $size bytes but the wall time (${sa} s / ${sb} s) and its checksum"
    elif [[ $rc == 1 ]]; then
      fmt_row "$label" "pass1" "DIFFERS" "-" "-" ".tp1: $outside bytes differ, the first at offset $first ($note)"
      DIFFERENT=$((DIFFERENT + 1))
    else
      fmt_row "$label" "pass1" "ERROR" "-" "-" "${note:-$tp1}"
      ERRORS=$((ERRORS + 1))
    fi
  fi

  for method in $METHODS; do
    ROWS=$((ROWS + 1))
    method_args=(--method "$method" --resolution "$resolution" --seed "$SEED" --threads "$THREADS" -q)
    [[ $method != firstpass ]] && method_args+=(--spp "$SPP")
    failed=""
    for side in base new; do
      bin=$BASE_BIN; [[ $side == new ]] && bin=$NEW_BIN
      rm -f "$dir/$side/$method"-*.exr
      pass1_args=()
      if [[ $method != path ]]; then
        [[ $pass1_ok == 1 ]] || { failed="no pass-1 file"; continue; }
        pass1_args=(--pass1 "$dir/$side/pass1.tp1")
      fi
      if ! run "$dir/$side/$method.log" "$bin" render "$scene" "${method_args[@]}" "${pass1_args[@]}" \
          "${camera_args[@]}" -o "$dir/$side/$method-{camera}.exr"; then
        failed="$side binary failed: $(tail -1 "$dir/$side/$method.log")"
      fi
    done
    if [[ -n $failed ]]; then
      fmt_row "$label" "$method" "ERROR" "-" "-" "$failed"
      ERRORS=$((ERRORS + 1)); continue
    fi

    # Pair the outputs by file name; one missing on either side is a difference.
    pairs=(); cams=(); missing=""
    for f in "$dir/base/$method"-*.exr; do
      [[ -e $f ]] || continue
      name=$(basename "$f")
      if [[ -f $dir/new/$name ]]; then pairs+=("$f" "$dir/new/$name"); cams+=("${name#"$method"-}")
      else missing+=" $name"; fi
    done
    for f in "$dir/new/$method"-*.exr; do
      [[ -e $f && ! -f $dir/base/$(basename "$f") ]] && missing+=" new:$(basename "$f")"
    done
    if [[ ${#pairs[@]} == 0 ]]; then
      fmt_row "$label" "$method" "ERROR" "-" "-" "no output images"
      ERRORS=$((ERRORS + 1)); continue
    fi

    # Once per run, on a real image of every method: a 1-ulp change of any channel is caught there.
    if [[ $i == 0 ]]; then
      selftest=$("$COMPARATOR" --self-test "${pairs[0]}" "$dir/selftest-$method.exr" || true)
      IFS=$'\t' read -r _ st_status st_caught st_channels _ <<<"$selftest"
      rm -f "$dir/selftest-$method.exr"
      if [[ $st_status != ok ]]; then
        echo "image_identity: comparator self-test FAILED on $(basename "${pairs[0]}"): $selftest" >&2
        exit 2
      fi
      SELF_TESTED=$((SELF_TESTED + 1))
      SELF_TEST_TEXT+="$method $st_caught/$st_channels; "
    fi

    rc=0
    "$COMPARATOR" "${pairs[@]}" >"$dir/$method.diff" 2>&1 || rc=$?
    IFS=$'\t' read -r _ _ differing max channel max_pair channels < <(grep '^TOTAL' "$dir/$method.diff" || echo)
    values=$(awk -F'\t' '$1 == "PAIR" { n += $5 } END { print n + 0 }' "$dir/$method.diff")
    ncams=${#cams[@]}
    if [[ $rc == 0 && -z $missing ]]; then
      fmt_row "$label" "$method" "identical" "$ncams" "0" "all $channels channels ($values values)"
    elif [[ $rc == 1 || ( $rc == 0 && -n $missing ) ]]; then
      where="-"
      if [[ $rc == 1 ]]; then
        cam=${cams[$max_pair]%.exr}
        nch=$(awk -F'\t' '$1 == "DIFF" { print $4 }' "$dir/$method.diff" | sort -u | wc -l)
        where="$channel@$cam ($differing / $values values differ, in $nch of $channels channels)"
        structure=$(awk -F'\t' '$1 == "PAIR" && $3 == "differ" && $6 != "-" { print $6; exit }' "$dir/$method.diff")
        [[ -n $structure ]] && where+="; $structure"
      fi
      [[ -n $missing ]] && where+="; only on one side:$missing"
      fmt_row "$label" "$method" "DIFFERS" "$ncams" "${max:--}" "$where"
      DIFFERENT=$((DIFFERENT + 1))
    else
      fmt_row "$label" "$method" "ERROR" "$ncams" "-" "comparator: $(grep -m1 '^PAIR.*error' "$dir/$method.diff" | cut -f6)"
      ERRORS=$((ERRORS + 1))
    fi
  done
  # The .tp1 files (192 MB each for the country kitchen) are kept only when something differed.
  if [[ $DIFFERENT == "$scene_different" && $ERRORS == "$scene_errors" && -z ${KEEP_TP1:-} ]]; then
    rm -f "$dir/base/pass1.tp1" "$dir/new/pass1.tp1"
  fi
  echo "    ($label: $((SECONDS - scene_start)) s, $resolution)"
done

echo
echo "image_identity: self-tests on the first scene (one flipped .tp1 byte outside the wall time caught; a 1-ulp" \
  "change of each channel of a real image of each method, written and read back, caught in that channel only):" \
  "${SELF_TEST_TEXT:-not run}"
echo "image_identity: $ROWS rows, $DIFFERENT differ, $ERRORS errors, $((SECONDS - START)) s"
if [[ $ERRORS -gt 0 ]]; then
  echo "image_identity: FAILED (runs failed; logs in $OUTDIR)"; exit 2
elif [[ $DIFFERENT -gt 0 ]]; then
  echo "image_identity: DIFFERENT (per-channel details in $OUTDIR/*/*.diff)"; exit 1
fi
echo "image_identity: all identical"
