#!/usr/bin/env bash
# Build LIGGGHTS-PUBLIC 3.8.0 from pristine source + engine/patches + src_contact_model/.
#
# The finished engine lives in a content-addressed cache outside the work tree:
#   $ICESHEAR_CACHE/engine/<key>/{bin/liggghts,lib/libliggghts.so,include/}
# where <key> hashes the source tarball (or checkout), the patches, our C++ files and this
# script. `bin/liggghts` and `lib/` in the repo are links into it. A second run with nothing
# changed only re-hashes and re-links (seconds); after an edit in src_contact_model/ the
# compile reuses ccache for every untouched translation unit.
#
# Environment:
#   ENGINE_KEY_ONLY=1  print the cache key of this tree's sources and exit (nothing built or linked)
#   LIGGGHTS_SRC    a LIGGGHTS-PUBLIC tarball (.tar.xz/.tar.gz) or source checkout to use
#                   instead of Debian's source package (no checksum check then)
#   ICESHEAR_CACHE  cache root (default: ~/.cache/iceshear)
#   JOBS            parallel compile jobs (default: nproc)
#
# Variant (first argument, default plain):
#   plain         the clump engine: bin/liggghts, lib/ (its key and flags are the original ones)
#   superquadric  the same sources compiled with SQ_FLAGS below, plus src_superquadric/ and
#                 engine/superquadric.whitelist: bin/liggghts-superquadric (flat-faced blocks,
#                 docs/superquadric.md). A second build, because the flags cost the clump path ~3 %.
set -euo pipefail
VARIANT=${1:-plain}
SQ_FLAGS="-DSUPERQUADRIC_ACTIVE_FLAG -DNONSPHERICAL_ACTIVE_FLAG -DHAVE_TR1_CMATH"
# CMakeLists' default CMAKE_CXX_FLAGS, which setting CMAKE_CXX_FLAGS replaces
CMAKE_DEFAULT_CXX_FLAGS="-O2 -funroll-loops -fstrict-aliasing -Wall -Wno-uninitialized -std=c++11 -Wno-literal-suffix -fPIC"

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
CACHE=${ICESHEAR_CACHE:-$HOME/.cache/iceshear}
JOBS=${JOBS:-$(nproc)}
EXPECTED_SHA256=c18721d9a870c5170f03b91e4f1ffe13335c66ed1f0ff2c64ebd3be91c37867a
TARBALL_NAME=liggghts_3.8.0+repack1.orig.tar.xz

die() { echo "engine/build.sh: error: $*" >&2; exit 1; }
log() { if [ "$VARIANT" = plain ]; then echo "[engine] $*" >&2; else echo "[engine $VARIANT] $*" >&2; fi; }
case "$VARIANT" in plain|superquadric) ;; *)
  die "unknown variant '$VARIANT' (allowed: plain, superquadric)";;
esac

mkdir -p "$CACHE/src"

# ---- 1. locate the source ------------------------------------------------------------
fetch_debian_source() {
  local tb="$CACHE/src/$TARBALL_NAME"
  if [ ! -f "$tb" ]; then
    command -v apt-get >/dev/null || die "apt-get not found; set LIGGGHTS_SRC to a LIGGGHTS tarball or checkout"
    log "fetching Debian source package liggghts (orig tarball only)"
    (cd "$CACHE/src" && apt-get source --tar-only liggghts >/dev/null 2>"$CACHE/src/apt-source.log") ||
      die "apt-get source --tar-only liggghts failed (see $CACHE/src/apt-source.log).
  It needs a deb-src entry for Debian bookworm main (tools/setup.sh adds one) and 'apt-get update'.
  Or set LIGGGHTS_SRC to a LIGGGHTS-PUBLIC 3.8.0 tarball or checkout."
    [ -f "$tb" ] || die "apt-get source did not produce $TARBALL_NAME in $CACHE/src"
  fi
  local sum
  sum=$(sha256sum "$tb" | cut -d' ' -f1)
  if [ "$sum" != "$EXPECTED_SHA256" ]; then
    mv "$tb" "$tb.bad"
    die "SHA-256 of $TARBALL_NAME is $sum, expected $EXPECTED_SHA256.
  The file was moved to $tb.bad; re-run to fetch it again, or set LIGGGHTS_SRC."
  fi
  echo "$tb"
}

if [ -n "${LIGGGHTS_SRC:-}" ]; then
  [ -e "$LIGGGHTS_SRC" ] || die "LIGGGHTS_SRC=$LIGGGHTS_SRC does not exist"
  SRC=$(readlink -f "$LIGGGHTS_SRC")
  if [ -d "$SRC" ]; then
    [ -f "$SRC/src/CMakeLists.txt" ] || die "LIGGGHTS_SRC=$SRC is a directory without src/CMakeLists.txt (not a LIGGGHTS checkout)"
    SRC_HASH=$(cd "$SRC" && find src -type f \( -name '*.cpp' -o -name '*.h' -o -name '*.sh' -o -name '*.txt' \) -print0 | sort -z | xargs -0 sha256sum | sha256sum | cut -d' ' -f1)
  else
    SRC_HASH=$(sha256sum "$SRC" | cut -d' ' -f1)
  fi
  log "using LIGGGHTS_SRC=$SRC"
else
  SRC=$(fetch_debian_source)
  SRC_HASH=$EXPECTED_SHA256
fi

# ---- 2. cache key ----------------------------------------------------------------------
OUR_FILES=$(cd "$REPO" && find engine/patches engine/build.sh engine/user.whitelist src_contact_model \
  -type f \( -name "*.patch" -o -name "*.sh" -o -name "*.whitelist" -o -name "*.h" -o -name "*.cpp" \) | LC_ALL=C sort)
if [ "$VARIANT" = plain ]; then
  KEY=$( { echo "$SRC_HASH"; (cd "$REPO" && sha256sum $OUR_FILES); } | sha256sum | cut -c1-16)
else
  # the plain key's inputs, then the variant's flags and its own files
  SQ_FILES=$(cd "$REPO" && find src_superquadric engine/superquadric.whitelist \
    -type f \( -name "*.whitelist" -o -name "*.h" -o -name "*.cpp" -o -name "*.patch" \) | LC_ALL=C sort)
  KEY=$( { echo "$SRC_HASH"; (cd "$REPO" && sha256sum $OUR_FILES); echo "variant superquadric: $SQ_FLAGS";
           (cd "$REPO" && sha256sum $SQ_FILES); } | sha256sum | cut -c1-16)
fi
PREFIX="$CACHE/engine/$KEY"
# ENGINE_KEY_ONLY=1: print the key of this tree's sources and stop (tools/bench_contact.py's stamp)
if [ -n "${ENGINE_KEY_ONLY:-}" ]; then echo "$KEY"; exit 0; fi

# (re)point a link only when its target changes, so its mtime stays put for Snakemake
relink() { [ "$(readlink "$2" 2>/dev/null)" = "$1" ] || ln -sfn "$1" "$2"; }
link_into_repo() {
  mkdir -p "$REPO/bin"
  if [ "$VARIANT" = plain ]; then
    relink "$PREFIX/bin/liggghts" "$REPO/bin/liggghts"
    relink "$PREFIX/lib" "$REPO/lib"
    relink "$PREFIX/src" "$REPO/engine/src.current"
    [ "$(cat "$REPO/engine/.current-key" 2>/dev/null)" = "$KEY" ] || echo "$KEY" > "$REPO/engine/.current-key"
  else
    relink "$PREFIX/bin/liggghts" "$REPO/bin/liggghts-$VARIANT"
    relink "$PREFIX/src" "$REPO/engine/src.$VARIANT"
    [ "$(cat "$REPO/engine/.current-key-$VARIANT" 2>/dev/null)" = "$KEY" ] || echo "$KEY" > "$REPO/engine/.current-key-$VARIANT"
  fi
}

if [ -x "$PREFIX/bin/liggghts" ] && [ -f "$PREFIX/lib/libliggghts.so" ] && [ -f "$PREFIX/.complete" ]; then
  link_into_repo
  log "up to date: $KEY (cached in $PREFIX)"
  exit 0
fi

# ---- 3. prepare a patched tree at a fixed path (fixed so ccache hits across keys) --------
WORK="$CACHE/work"
# the variant keeps its own tree and build dir, so switching does not recompile the plain one
[ "$VARIANT" = plain ] || WORK="$CACHE/work-$VARIANT"
# one build at a time per cache (two clones building at once would share $WORK)
mkdir -p "$CACHE"
exec 9>"$CACHE/.build.lock"
if ! flock -n 9; then
  log "another build holds $CACHE/.build.lock; waiting"
  flock 9
fi
if [ -x "$PREFIX/bin/liggghts" ] && [ -f "$PREFIX/.complete" ]; then
  link_into_repo; log "built meanwhile by another process: $KEY"; exit 0
fi
TREE="$WORK/LIGGGHTS-PUBLIC"
rm -rf "$TREE"
mkdir -p "$TREE"
if [ -d "$SRC" ]; then
  cp -a "$SRC/." "$TREE/"
else
  tar -xf "$SRC" -C "$TREE" --strip-components=1
fi
[ -f "$TREE/src/CMakeLists.txt" ] || die "source has no src/CMakeLists.txt"

for p in "$REPO"/engine/patches/*.patch; do
  log "patch $(basename "$p")"
  patch -d "$TREE" -p1 --forward --batch --silent < "$p" ||
    die "patch $(basename "$p") does not apply to this source (is it LIGGGHTS-PUBLIC 3.8.0?)"
done

# Our contact sub-models and fixes: LIGGGHTS discovers styles by scanning src/*.h, so copying
# them in registers them (Make.sh style / models run at build time).
for f in "$REPO"/src_contact_model/*.h "$REPO"/src_contact_model/*.cpp; do
  [ -e "$f" ] || continue
  cp "$f" "$TREE/src/"
done
# Our combinations go on the fast templated path (Make.sh merges the user whitelist).
cp "$REPO/engine/user.whitelist" "$TREE/src/style_contact_model_user.whitelist"
if [ "$VARIANT" = superquadric ]; then
  # fixes of LIGGGHTS' superquadric code, for this variant only (the plain build does not compile it)
  for p in "$REPO"/src_superquadric/patches/*.patch; do
    [ -e "$p" ] || continue
    log "patch $(basename "$p") (superquadric)"
    patch -d "$TREE" -p1 --forward --batch --silent < "$p" ||
      die "patch $(basename "$p") does not apply to this source (is it LIGGGHTS-PUBLIC 3.8.0?)"
  done
  cp "$REPO"/src_superquadric/*.h "$REPO"/src_superquadric/*.cpp "$TREE/src/"
  cat "$REPO/engine/superquadric.whitelist" >> "$TREE/src/style_contact_model_user.whitelist"
fi
# Every source of this tree newer than every object in the shared build dir: the tarball keeps its
# 2018 mtimes, so make would keep an object another tree's build compiled from other patches or
# headers (e.g. a patched fix_contact_history_mesh.cpp) and link it with this tree's objects: a
# class layout mismatch (heap corruption, a crash in PairGran::init_style was seen). ccache, keyed on
# content, makes the recompile of unchanged files cheap.
find "$TREE" -type f -exec touch {} +
# Stable version string (Make.sh stamps date/user/git into version_liggghts.h, which would
# defeat ccache for every file including it).
sed -i 's/^  builddate=.*/  builddate=iceshear-'"$KEY"'/; s/^  wai=.*/  wai=iceshear/' "$TREE/src/Make.sh"

# ---- 4. configure + compile ------------------------------------------------------------
BUILD="$WORK/build"
mkdir -p "$BUILD"
LAUNCH=()
FLAGS=()
[ "$VARIANT" = plain ] || FLAGS=(-DCMAKE_CXX_FLAGS="$CMAKE_DEFAULT_CXX_FLAGS $SQ_FLAGS")
if command -v ccache >/dev/null; then
  export CCACHE_DIR=${CCACHE_DIR:-$CACHE/ccache}
  export CCACHE_BASEDIR="$WORK"
  export CCACHE_SLOPPINESS=time_macros,include_file_mtime,include_file_ctime
  ccache -M 5G >/dev/null
  LAUNCH=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
else
  log "ccache not found: rebuilds will be cold"
fi
log "configure (key $KEY)"
cmake -S "$TREE/src" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_POSITION_INDEPENDENT_CODE=ON -DCMAKE_DISABLE_FIND_PACKAGE_VTK=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_JPEG=ON "${LAUNCH[@]}" "${FLAGS[@]}" \
  -DCMAKE_INSTALL_PREFIX="$PREFIX" > "$WORK/cmake.log" 2>&1 || { tail -30 "$WORK/cmake.log"; die "cmake failed (log: $WORK/cmake.log)"; }
log "compile with $JOBS jobs (cold: ~4 min on 2 cores here; log: $WORK/make.log)"
start=$(date +%s)
if ! make -C "$BUILD" -j"$JOBS" > "$WORK/make.log" 2>&1; then
  grep -E "error|Error" "$WORK/make.log" | head -30
  die "compile failed (log: $WORK/make.log)"
fi
log "compiled in $(( $(date +%s) - start )) s"

# ---- 5. install into the cache ---------------------------------------------------------
rm -rf "$PREFIX"
mkdir -p "$PREFIX/bin" "$PREFIX/lib" "$PREFIX/include"
cp "$BUILD/liggghts" "$PREFIX/bin/liggghts"
# the build key next to the binary: inputs/lib/checks.sh finds it from the running process, so
# packings and checkpoints record which engine made them (docs/decks.md, Checks)
echo "$KEY" > "$PREFIX/bin/ENGINE_KEY"
cp "$BUILD/libliggghts.so" "$PREFIX/lib/libliggghts.so"
cp "$TREE/src/library.h" "$PREFIX/include/"
# keep the patched sources of this key: tests compare them with pristine + patches
mkdir -p "$PREFIX/src"
cp "$TREE"/src/*.h "$TREE"/src/*.cpp "$PREFIX/src/"
echo "$SRC_HASH" > "$PREFIX/SOURCE_SHA256"
touch "$PREFIX/.complete"
link_into_repo
log "installed $PREFIX"
