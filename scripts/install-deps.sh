#!/usr/bin/env bash
# Install everything mpsflow needs: Debian packages, then Trilinos (Kokkos OpenMP) built
# from Debian's source package into a cache prefix outside the checkout.
#
#   MPSFLOW_DEPS   cache prefix (default: $HOME/.cache/mpsflow-deps)
#
# Idempotent: a stamp holds a hash of the recipe below; an unchanged recipe returns at once.
set -euo pipefail

DEPS="${MPSFLOW_DEPS:-$HOME/.cache/mpsflow-deps}"
JOBS="${MPSFLOW_JOBS:-2}"
say() { printf '[install-deps] %s\n' "$*"; }
fail_with_log() { say "FAILED: $1"; say "last 60 lines of $2:"; tail -n 60 "$2" >&2 || true; exit 1; }

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

# ---------------------------------------------------------------- Debian packages
APT_PACKAGES=(build-essential cmake dpkg-dev openmpi-bin libopenmpi-dev libhdf5-dev libhdf5-openmpi-dev hdf5-tools
              libblas-dev liblapack-dev python3-numpy python3-matplotlib python3-h5py)
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  say "installing Debian packages: ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" \
    > /tmp/mpsflow-apt.log 2>&1 || fail_with_log "apt-get install" /tmp/mpsflow-apt.log
else
  say "Debian packages present"
fi

# The machine's 'deb' entries turned into 'deb-src' lines (enabled entries only).
machine_deb_src_lines() {
  local f
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] || continue
    sed -n 's/^[[:space:]]*deb[[:space:]]\+\(\[[^]]*\][[:space:]]\+\)\?/deb-src /p' "$f"
  done
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    awk 'function flush() { if (types ~ /(^| )deb( |$)/ && enabled != "no")
                              for (i = 1; i <= nu; i++) for (j = 1; j <= ns; j++) print "deb-src", u[i], s[j], comps;
                            types = ""; nu = 0; ns = 0; comps = ""; enabled = "" }
         /^[[:space:]]*$/ { flush(); next }
         /^#/ { next }
         /^Types:/ { types = $0; sub(/^Types:[[:space:]]*/, "", types) }
         /^Enabled:/ { enabled = $2 }
         /^URIs:/ { for (k = 2; k <= NF; k++) u[++nu] = $k }
         /^Suites:/ { for (k = 2; k <= NF; k++) s[++ns] = $k }
         /^Components:/ { comps = $0; sub(/^Components:[[:space:]]*/, "", comps) }
         END { flush() }' "$f"
  done
}

# ---------------------------------------------------------------- Trilinos recipe
TRILINOS_VERSION="13.2.0"
CMAKE_OPTS=(
  -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=ON -DCMAKE_CXX_STANDARD=17
  -DCMAKE_C_COMPILER=mpicc -DCMAKE_CXX_COMPILER=mpicxx
  -DTrilinos_ENABLE_ALL_OPTIONAL_PACKAGES=OFF -DTrilinos_ENABLE_ALL_PACKAGES=OFF
  -DTrilinos_ENABLE_TESTS=OFF -DTrilinos_ENABLE_EXAMPLES=OFF
  -DTrilinos_ENABLE_Kokkos=ON -DTrilinos_ENABLE_KokkosKernels=ON -DTrilinos_ENABLE_Teuchos=ON
  -DTrilinos_ENABLE_Tpetra=ON -DTrilinos_ENABLE_Belos=ON -DTrilinos_ENABLE_Ifpack2=ON
  -DTrilinos_ENABLE_Zoltan2=ON -DTrilinos_ENABLE_Zoltan2Sphynx=OFF
  -DTrilinos_ENABLE_Xpetra=ON -DTrilinos_ENABLE_MueLu=ON -DTrilinos_ENABLE_Amesos2=ON
  -DTrilinos_ENABLE_OpenMP=ON -DKokkos_ENABLE_OPENMP=ON -DKokkos_ENABLE_SERIAL=ON
  -DTpetra_INST_OPENMP=ON -DTpetra_INST_SERIAL=OFF
  -DTpetra_INST_INT_LONG_LONG=ON -DTpetra_INST_INT_INT=OFF -DTpetra_INST_DOUBLE=ON
  -DTpetra_INST_FLOAT=OFF -DTpetra_INST_COMPLEX_DOUBLE=OFF -DTpetra_INST_COMPLEX_FLOAT=OFF
  -DKokkosKernels_INST_EXECSPACE_SERIAL=OFF
  -DTPL_ENABLE_MPI=ON -DTPL_ENABLE_BLAS=ON -DTPL_ENABLE_LAPACK=ON
  -DTrilinos_ENABLE_Fortran=OFF -DTrilinos_ENABLE_EXPLICIT_INSTANTIATION=ON
)
RECIPE_HASH=$(printf '%s\n' "$TRILINOS_VERSION" "${CMAKE_OPTS[@]}" | sha256sum | cut -c1-12)
PREFIX="$DEPS/trilinos-$TRILINOS_VERSION-$RECIPE_HASH"
STAMP="$PREFIX/.mpsflow-recipe"

if [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$RECIPE_HASH" ]; then
  say "Trilinos $TRILINOS_VERSION (recipe $RECIPE_HASH) already in $PREFIX"
else
  mkdir -p "$DEPS/src" "$DEPS/build"
  SRC_DIR=$(ls -d "$DEPS"/src/trilinos-"$TRILINOS_VERSION"* 2>/dev/null | head -n1 || true)
  if [ -z "$SRC_DIR" ] || [ ! -f "$SRC_DIR/CMakeLists.txt" ]; then
    say "fetching Debian source package trilinos into $DEPS/src"
    # A private sources list and state dir, so the machine's apt configuration stays as it is.
    APTDIR="$DEPS/apt"; mkdir -p "$APTDIR/lists/partial"
    # The source entries mirror the machine's own binary entries (one-line and deb822 formats),
    # so the archive is whatever this machine is configured to use.
    machine_deb_src_lines > "$APTDIR/sources.list"
    [ -s "$APTDIR/sources.list" ] || { say "FAILED: no 'deb' entry in /etc/apt/sources.list{,.d/*.sources}"; exit 1; }
    apt-get -o Dir::Etc::sourcelist="$APTDIR/sources.list" -o Dir::Etc::sourceparts=- \
            -o Dir::State::Lists="$APTDIR/lists" update > "$DEPS/apt-src.log" 2>&1 \
      || fail_with_log "apt-get update (deb-src)" "$DEPS/apt-src.log"
    (cd "$DEPS/src" && apt-get -o Dir::Etc::sourcelist="$APTDIR/sources.list" -o Dir::Etc::sourceparts=- \
            -o Dir::State::Lists="$APTDIR/lists" source trilinos >> "$DEPS/apt-src.log" 2>&1) \
      || fail_with_log "apt-get source trilinos" "$DEPS/apt-src.log"
    SRC_DIR=$(ls -d "$DEPS"/src/trilinos-"$TRILINOS_VERSION"* | head -n1)
  fi
  say "source: $SRC_DIR"
  BUILD="$DEPS/build/trilinos-$RECIPE_HASH"
  rm -rf "$BUILD" "$PREFIX"; mkdir -p "$BUILD"
  say "configuring Trilinos (log: $BUILD/configure.log)"
  (cd "$BUILD" && cmake "$SRC_DIR" -DCMAKE_INSTALL_PREFIX="$PREFIX" "${CMAKE_OPTS[@]}" > configure.log 2>&1) \
    || fail_with_log "Trilinos configure" "$BUILD/configure.log"
  say "building Trilinos with make -j$JOBS (about 55 min on 2 cores: 3294 s measured with MueLu, Amesos2 and Zoltan2; log: $BUILD/build.log)"
  start=$(date +%s)
  (cd "$BUILD" && make -j"$JOBS" > build.log 2>&1) || fail_with_log "Trilinos build" "$BUILD/build.log"
  (cd "$BUILD" && make install > install.log 2>&1) || fail_with_log "Trilinos install" "$BUILD/install.log"
  echo "$RECIPE_HASH" > "$STAMP"
  say "Trilinos built in $(( $(date +%s) - start )) s, installed to $PREFIX"
  rm -rf "$BUILD"
fi
ln -sfn "$PREFIX" "$DEPS/trilinos"
say "Trilinos_DIR=$DEPS/trilinos/lib/cmake/Trilinos"
