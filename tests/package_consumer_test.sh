#!/usr/bin/env bash
# The installed CMake package: `cmake --install` of this build into a temporary prefix, then a project
# outside ilogmr (tests/package_consumer/) configured with find_package(ilogmr CONFIG REQUIRED)
# against that prefix only, built and run (it learns a function and checks a prediction).
# Environment: ILOGMR_BUILD (this build tree), ILOGMR_SOURCE, CXX_COMPILER (the build's compiler),
# ILOGMR_SANITIZE (the build's sanitizers, if any).
set -euo pipefail
tmp=$(mktemp -d /tmp/ilogmr-package.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "package_consumer_test: FAIL: $*" >&2; exit 1; }

cmake --install "$ILOGMR_BUILD" --prefix "$tmp/prefix" --component core >"$tmp/install.log" \
  || fail "cmake --install: $(cat "$tmp/install.log")"
for f in include/ilogmr/model.hpp include/ilogmr/options.hpp lib/libilogmr_core.a \
         lib/cmake/ilogmr/ilogmrConfig.cmake lib/cmake/ilogmr/ilogmrConfigVersion.cmake \
         lib/cmake/ilogmr/ilogmrTargets.cmake; do
  [[ -f $tmp/prefix/$f ]] || fail "not installed: $f ($(cd "$tmp/prefix" && find . -type f | tr '\n' ' '))"
done
# The internal headers stay inside the library.
[[ -z $(find "$tmp/prefix/include" -name '*.hpp' ! -name model.hpp ! -name options.hpp) ]] \
  || fail "internal headers installed"
echo "  installed: $(cd "$tmp/prefix" && find . -type f | sort | tr '\n' ' ')"

# A sanitizer build installs an instrumented library: the consumer links the same runtime.
san=()
if [[ -n ${ILOGMR_SANITIZE:-} ]]; then
  san=("-DCMAKE_CXX_FLAGS=-fsanitize=$ILOGMR_SANITIZE" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=$ILOGMR_SANITIZE")
fi
cmake -S "$ILOGMR_SOURCE/tests/package_consumer" -B "$tmp/consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$CXX_COMPILER" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON \
  "${san[@]}" >"$tmp/configure.log" 2>&1 || fail "configure: $(cat "$tmp/configure.log")"
grep -q "ilogmr_DIR:PATH=$tmp/prefix/lib/cmake/ilogmr" "$tmp/consumer/CMakeCache.txt" \
  || fail "the consumer did not find the package in the prefix: $(grep ilogmr_DIR "$tmp/consumer/CMakeCache.txt")"
cmake --build "$tmp/consumer" >"$tmp/build.log" 2>&1 || fail "build: $(cat "$tmp/build.log")"
"$tmp/consumer/consumer" || fail "the consumer's prediction is wrong"

# A version the package does not provide is refused (the version file works).
mkdir -p "$tmp/v9"
printf 'cmake_minimum_required(VERSION 3.16)\nproject(v9 LANGUAGES CXX)\nfind_package(ilogmr 9.0 CONFIG REQUIRED)\n' \
  >"$tmp/v9/CMakeLists.txt"
if cmake -S "$tmp/v9" -B "$tmp/v9/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" >"$tmp/v9.log" 2>&1; then
  fail "find_package(ilogmr 9.0) succeeded"
fi
echo "package_consumer_test: OK (installed, found, built, predicted; version 9.0 refused)"
